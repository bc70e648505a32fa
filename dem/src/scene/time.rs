//! `[time]`: the time step and the run's duration.

use serde::{Deserialize, Serialize};

use super::check::{in_range, positive};
use crate::error::{invalid, Result};

/// `[time]`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TimeSpec {
    /// Time step; default: the shortest pair contact time over `steps_per_contact`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dt_s: Option<f64>,
    /// Steps per shortest contact time when `dt_s` is not given.
    #[serde(default = "default_steps_per_contact")]
    pub steps_per_contact: f64,
    /// Simulated time after the drum starts.
    pub duration_s: f64,
}

impl TimeSpec {
    /// Checks the duration (> 0) and steps_per_contact (10 or more).
    pub fn validate(&self) -> Result<()> {
        positive("time.duration_s", self.duration_s)?;
        in_range(
            "time.steps_per_contact",
            self.steps_per_contact,
            10.0,
            1e6,
            "10 or more (dt at most t_c / 10)",
        )
    }

    /// The time step for the shortest pair contact time `tc_s`: `dt_s` as
    /// given (at most t_c / 10), else the largest dt below
    /// t_c / steps_per_contact that divides `profiles_every_s`, so that
    /// samples land on round times.
    pub fn dt_s(&self, tc_s: f64, profiles_every_s: f64) -> Result<f64> {
        let tc = tc_s;
        match self.dt_s {
            Some(dt) => {
                positive("time.dt_s", dt)?;
                if dt > tc / 10.0 * (1.0 + 1e-9) {
                    return Err(invalid(
                        "time.dt_s",
                        dt,
                        &format!(
                            "at most t_c / 10 = {:.4e} s (the shortest pair contact time is {tc:.4e} s)",
                            tc / 10.0
                        ),
                    ));
                }
                Ok(dt)
            }
            None => {
                let dt = tc / self.steps_per_contact;
                let every = profiles_every_s;
                Ok(if every.is_finite() && every > 0.0 {
                    every / (every / dt).ceil()
                } else {
                    dt
                })
            }
        }
    }
}

fn default_steps_per_contact() -> f64 {
    15.0
}

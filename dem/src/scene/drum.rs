//! `[drum]`: the rotating cylinder.

use serde::{Deserialize, Serialize};

use super::check::{in_range, non_negative, positive};
use crate::error::{invalid, Result};

/// The most cells the neighbour grid may have (8 bytes each in its index,
/// 400 MB at the cap).
pub const MAX_GRID_CELLS: f64 = 5e7;

/// `[drum]`: the cylinder; its mantle and both end caps rotate with it about
/// the z axis, gravity points along -y.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DrumSpec {
    /// Inner radius.
    pub radius_mm: f64,
    /// Inner length (between the end caps).
    pub length_mm: f64,
    /// Rotation speed.
    pub omega_rpm: f64,
    /// Gravitational acceleration.
    #[serde(default = "default_gravity")]
    pub gravity_m_s2: f64,
}

impl DrumSpec {
    /// Checks the drum's keys: a positive size, |omega| <= 1e4 rpm, gravity >= 0.
    pub fn validate(&self) -> Result<()> {
        positive("drum.radius_mm", self.radius_mm)?;
        positive("drum.length_mm", self.length_mm)?;
        in_range(
            "drum.omega_rpm",
            self.omega_rpm,
            -1.0e4,
            1.0e4,
            "a finite number with |omega| <= 1e4 rpm",
        )?;
        non_negative("drum.gravity_m_s2", self.gravity_m_s2)
    }

    /// Checks that the neighbour grid, which tiles the drum's box with cells
    /// about 1.2 of the largest diameter `d_max_mm` (the default skin), stays
    /// below [`MAX_GRID_CELLS`]: its size follows the drum, not the particle
    /// count (200 particles in a 2 m drum asked for gigabytes and aborted:
    /// issue 21, item 11).
    pub fn validate_grid(&self, d_max_mm: f64) -> Result<()> {
        if d_max_mm <= 0.0 {
            return Ok(());
        }
        let h = 1.2 * d_max_mm;
        let cells = (2.0 * self.radius_mm / h).floor().max(1.0).powi(2)
            * (self.length_mm / h).floor().max(1.0);
        if cells > MAX_GRID_CELLS {
            return Err(invalid(
                "drum.radius_mm",
                self.radius_mm,
                &format!(
                    "a drum whose neighbour grid (cells of 1.2 times the largest diameter, {d_max_mm} mm) holds at most {MAX_GRID_CELLS:e} cells; with drum.length_mm = {} it would hold {cells:.3e} (a drum at most a few hundred diameters across and along)",
                    self.length_mm
                ),
            ));
        }
        Ok(())
    }

    /// Revolutions in `duration_s`.
    pub fn revolutions(&self, duration_s: f64) -> f64 {
        duration_s * self.omega_rpm.abs() / 60.0
    }
}

fn default_gravity() -> f64 {
    9.81
}

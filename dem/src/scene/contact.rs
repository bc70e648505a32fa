//! `[contact]`: the contact law's keys.

use serde::{Deserialize, Serialize};

use super::check::{in_range, positive};
use crate::error::Result;

/// `[contact]`: Eq. (fn), Eq. (fric1), Eq. (fric2) and rolling resistance.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ContactSpec {
    /// Y~ of Eq. (fn), the normal stiffness (the paper's 8e3 Pa m = N/m).
    #[serde(default = "default_y")]
    pub y_n_m: f64,
    /// Normal restitution between particles; gamma_n of every pair of species
    /// follows from its own effective mass.
    #[serde(default = "default_e_pp")]
    pub restitution_pp: f64,
    /// Normal restitution against the walls.
    #[serde(default = "default_e_pw")]
    pub restitution_pw: f64,
    /// gamma_s of Eq. (fric1) over the pair's gamma_n.
    #[serde(default = "default_half")]
    pub gamma_s_ratio: f64,
    /// k_s of Eq. (fric2) over Y~ (2/7 keeps the tangential and normal
    /// oscillations of a sphere in step).
    #[serde(default = "default_ks_ratio")]
    pub k_s_ratio: f64,
    /// Damping of the wall's tangential spring over the wall gamma_n (Eq.
    /// fric2 has none; LAMMPS's hooke/history uses 0.5).
    #[serde(default)]
    pub wall_gamma_s_ratio: f64,
    /// Friction coefficient at the walls, mu_w.
    #[serde(default = "default_mu_wall")]
    pub mu_wall: f64,
    /// Rolling resistance: a torque mu_r R_eff |F_n| against the relative
    /// rolling (dimensionless; 0 turns it off).
    #[serde(default)]
    pub rolling_friction: f64,
}

impl Default for ContactSpec {
    fn default() -> Self {
        ContactSpec {
            y_n_m: default_y(),
            restitution_pp: default_e_pp(),
            restitution_pw: default_e_pw(),
            gamma_s_ratio: default_half(),
            k_s_ratio: default_ks_ratio(),
            wall_gamma_s_ratio: 0.0,
            mu_wall: default_mu_wall(),
            rolling_friction: 0.0,
        }
    }
}

impl ContactSpec {
    /// Checks every key: Y~ > 0, restitutions in (0, 1], ratios 0 to 100,
    /// mu_w 0 to 10, mu_r 0 to 1.
    pub fn validate(&self) -> Result<()> {
        let c = self;
        positive("contact.y_n_m", c.y_n_m)?;
        in_range(
            "contact.restitution_pp",
            c.restitution_pp,
            1e-3,
            1.0,
            "(0, 1]",
        )?;
        in_range(
            "contact.restitution_pw",
            c.restitution_pw,
            1e-3,
            1.0,
            "(0, 1]",
        )?;
        in_range(
            "contact.gamma_s_ratio",
            c.gamma_s_ratio,
            0.0,
            100.0,
            "0 to 100",
        )?;
        in_range("contact.k_s_ratio", c.k_s_ratio, 0.0, 100.0, "0 to 100")?;
        in_range(
            "contact.wall_gamma_s_ratio",
            c.wall_gamma_s_ratio,
            0.0,
            100.0,
            "0 to 100",
        )?;
        in_range("contact.mu_wall", c.mu_wall, 0.0, 10.0, "0 to 10")?;
        in_range(
            "contact.rolling_friction",
            c.rolling_friction,
            0.0,
            1.0,
            "0 to 1",
        )
    }
}

fn default_y() -> f64 {
    8.0e3
}
fn default_e_pp() -> f64 {
    0.58
}
fn default_e_pw() -> f64 {
    0.76
}
fn default_half() -> f64 {
    0.5
}
fn default_ks_ratio() -> f64 {
    2.0 / 7.0
}
fn default_mu_wall() -> f64 {
    0.4
}

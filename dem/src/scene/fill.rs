//! `[fill]`: how the drum is filled and the bed settled.

use serde::{Deserialize, Serialize};

use super::check::{in_range, non_negative};
use super::drum::DrumSpec;
use crate::error::{invalid, Result};
use crate::species::Species;

/// How the particles are placed before settling.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Arrangement {
    /// The first species left of the interface, the second right (Fig. sketch).
    Segregated,
    /// Both species at random over the whole drum.
    Mixed,
    /// One species only (the paper's "unary" case).
    Unary,
}

/// `[fill]`: filling and settling.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FillSpec {
    /// Bed volume (solid / packing fraction) over drum volume; needed when the
    /// species give `volume_share`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fill_fraction: Option<f64>,
    /// Solid fraction of the settled bed used to turn `fill_fraction` into
    /// particle counts (random packing: about 0.6).
    #[serde(default = "default_packing")]
    pub packing_fraction: f64,
    /// Initial arrangement.
    pub arrangement: Arrangement,
    /// Axial position of the initial interface, from the left end cap
    /// (default: the middle).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interface_mm: Option<f64>,
    /// Settling time under gravity before the drum starts.
    #[serde(default = "default_settle")]
    pub settle_s: f64,
    /// Seed of the random jitter and species placement.
    #[serde(default = "default_seed")]
    pub seed: u64,
}

impl FillSpec {
    /// Checks the arrangement against the `n_species` listed, the packing
    /// fraction (0.1 to 0.74) and the settling time.
    pub fn validate(&self, n_species: usize) -> Result<()> {
        match self.arrangement {
            Arrangement::Unary if n_species != 1 => {
                return Err(invalid(
                    "species",
                    format!("{n_species} entries"),
                    "exactly 1 [[species]] for fill.arrangement = \"unary\"",
                ))
            }
            Arrangement::Segregated | Arrangement::Mixed if n_species != 2 => {
                return Err(invalid(
                    "species",
                    format!("{n_species} entries"),
                    "exactly 2 [[species]] for a segregated or mixed binary bed",
                ))
            }
            _ => {}
        }
        in_range(
            "fill.packing_fraction",
            self.packing_fraction,
            0.1,
            0.74,
            "0.1 to 0.74 (random packing: about 0.6)",
        )?;
        non_negative("fill.settle_s", self.settle_s)
    }

    /// The solid volume of the fill, `fill_fraction packing_fraction
    /// V_drum`, where the species give volume shares (`use_share`; then
    /// `fill_fraction` is required), else None (and `fill_fraction` must be
    /// absent: the counts fix the fill).
    pub fn solid_volume_m3(&self, use_share: bool, drum_volume_m3: f64) -> Result<Option<f64>> {
        if use_share {
            let ff = self.fill_fraction.ok_or_else(|| {
                invalid(
                    "fill.fill_fraction",
                    "missing",
                    "a value in (0, 0.95] when the species give volume_share",
                )
            })?;
            in_range("fill.fill_fraction", ff, 1e-6, 0.95, "(0, 0.95]")?;
            Ok(Some(ff * self.packing_fraction * drum_volume_m3))
        } else {
            if let Some(ff) = self.fill_fraction {
                return Err(invalid(
                    "fill.fill_fraction",
                    ff,
                    "absent when the species give `count` (the counts fix the fill)",
                ));
            }
            Ok(None)
        }
    }

    /// Checks the particle count (1 to 5e7) and that the bed of `species`
    /// at the packing fraction fits 95 % of the drum's volume.
    pub fn validate_bed(&self, species: &[Species], drum_volume_m3: f64) -> Result<()> {
        let total: usize = species.iter().map(|s| s.count).sum();
        if total == 0 {
            return Err(invalid("species[*].count", 0, "at least one particle"));
        }
        if total > 50_000_000 {
            return Err(invalid(
                "species[*].count",
                total,
                "at most 5e7 particles in all",
            ));
        }
        let solid: f64 = species
            .iter()
            .map(|s| s.count as f64 * 4.0 / 3.0 * std::f64::consts::PI * s.radius_m.powi(3))
            .sum();
        let bed = solid / self.packing_fraction;
        if bed > 0.95 * drum_volume_m3 {
            return Err(invalid(
                "fill",
                format!(
                    "a bed of {:.1} cm^3 ({} particles at packing {})",
                    bed * 1e6,
                    total,
                    self.packing_fraction
                ),
                &format!(
                    "a bed that fits the drum: at most 95% of its {:.1} cm^3",
                    drum_volume_m3 * 1e6
                ),
            ));
        }
        Ok(())
    }

    /// The interface position, m from the left end cap (default: the middle).
    pub fn interface_m(&self, drum: &DrumSpec) -> Result<f64> {
        match self.interface_mm {
            Some(z) => {
                in_range(
                    "fill.interface_mm",
                    z,
                    0.0,
                    drum.length_mm,
                    &format!("0 to drum.length_mm = {}", drum.length_mm),
                )?;
                Ok(z * 1e-3)
            }
            None => Ok(0.5 * (drum.length_mm * 1e-3)),
        }
    }
}

fn default_packing() -> f64 {
    0.6
}
fn default_settle() -> f64 {
    0.5
}
fn default_seed() -> u64 {
    1
}

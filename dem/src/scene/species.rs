//! `[[species]]`: the kinds of sphere, and their particle counts.

use serde::{Deserialize, Serialize};

use super::check::{in_range, positive};
use super::drum::DrumSpec;
use crate::error::{invalid, Result};
use crate::species::Species;

/// `[[species]]`: one kind of sphere.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SpeciesSpec {
    /// A name for outputs (e.g. "small").
    pub name: String,
    /// Diameter.
    pub diameter_mm: f64,
    /// Material density.
    pub density_kg_m3: f64,
    /// Friction coefficient with its own species (Eq. fric1); mixed pairs use
    /// sqrt(mu_a mu_b), as in the paper.
    pub mu: f64,
    /// Number of particles (give this or `volume_share`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub count: Option<usize>,
    /// Share of the solid volume (give this or `count`; the shares add up to 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub volume_share: Option<f64>,
}

impl SpeciesSpec {
    /// Checks species `k` against the drum and the species listed before
    /// it (`earlier`); `use_share`: whether the list gives volume shares.
    /// Returns its volume share, if it gives one.
    pub fn validate(
        &self,
        k: usize,
        drum: &DrumSpec,
        earlier: &[SpeciesSpec],
        use_share: bool,
    ) -> Result<Option<f64>> {
        let s = self;
        let key = |name: &str| format!("species[{k}].{name}");
        if s.name.trim().is_empty() {
            return Err(invalid(&key("name"), "\"\"", "a non-empty name"));
        }
        positive(&key("diameter_mm"), s.diameter_mm)?;
        in_range(
            &key("density_kg_m3"),
            s.density_kg_m3,
            10.0,
            30_000.0,
            "10 to 30000 kg/m^3, from expanded polystyrene to tungsten (a density in g/cm^3? multiply it by 1000)",
        )?;
        if let Some(j) = earlier.iter().position(|o| o.name == s.name) {
            return Err(invalid(
                &key("name"),
                format!("{:?}", s.name),
                &format!("a name of its own (species[{j}] has it; outputs tell species by name)"),
            ));
        }
        in_range(&key("mu"), s.mu, 0.0, 10.0, "0 to 10")?;
        if s.diameter_mm >= drum.radius_mm {
            return Err(invalid(
                &key("diameter_mm"),
                s.diameter_mm,
                &format!("less than drum.radius_mm = {}", drum.radius_mm),
            ));
        }
        if s.diameter_mm >= drum.length_mm {
            return Err(invalid(
                &key("diameter_mm"),
                s.diameter_mm,
                &format!("less than drum.length_mm = {}", drum.length_mm),
            ));
        }
        match (s.count, s.volume_share) {
            (Some(_), Some(_)) | (None, None) => Err(invalid(
                &key("count"),
                format!("{:?} with volume_share {:?}", s.count, s.volume_share),
                "exactly one of `count` and `volume_share`",
            )),
            (Some(_), None) if use_share => Err(invalid(
                &key("count"),
                s.count.unwrap(),
                "either every species gives `volume_share` or every one gives `count`",
            )),
            (None, Some(v)) => {
                in_range(&key("volume_share"), v, 0.0, 1.0, "0 to 1")?;
                Ok(Some(v))
            }
            _ => Ok(None),
        }
    }

    /// The species in SI, its count given, or its share of
    /// `solid_volume_m3` (the fill's solid volume when the list gives shares).
    pub fn to_species(&self, solid_volume_m3: Option<f64>) -> Species {
        let r = 0.5 * self.diameter_mm * 1e-3;
        let v = 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
        let count = match (self.count, solid_volume_m3) {
            (Some(n), _) => n,
            (None, Some(vs)) => (self.volume_share.unwrap() * vs / v).round() as usize,
            (None, None) => unreachable!("validate() asks for a count or a share"),
        };
        Species {
            name: self.name.clone(),
            radius_m: r,
            density_kg_m3: self.density_kg_m3,
            mass_kg: self.density_kg_m3 * v,
            mu: self.mu,
            count,
        }
    }
}

/// Checks every species (see [`SpeciesSpec::validate`]) and that volume
/// shares, where given, add up to 1. Returns whether the list gives shares.
pub fn validate_all(species: &[SpeciesSpec], drum: &DrumSpec) -> Result<bool> {
    let use_share = species.iter().any(|s| s.volume_share.is_some());
    let mut shares = 0.0;
    for (k, s) in species.iter().enumerate() {
        if let Some(v) = s.validate(k, drum, &species[..k], use_share)? {
            shares += v;
        }
    }
    if use_share && (shares - 1.0).abs() > 1e-9 {
        return Err(invalid(
            "species[*].volume_share",
            format!("sum {shares}"),
            "shares that add up to 1",
        ));
    }
    Ok(use_share)
}

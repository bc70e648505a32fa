//! The scene file (TOML): the drum, the species, the filling, the contact
//! law, the time step and what to measure, validated into a [`Scene`] in SI
//! units. Every key carries its unit in its name; an unknown key, a missing
//! key or a value out of range is an error that names the key.
//!
//! The first species listed is the *tracer*: it is the one whose volume
//! fraction C(z, t) the profiles report, and it fills the left part of the
//! drum (z below the interface) in the `segregated` arrangement. List the
//! small particles first to get the paper's C.

use serde::{Deserialize, Serialize};

use crate::error::{invalid, DemError, Result};
use crate::species::PairTable;

/// The embedded default scene (a small demo of the paper's setup).
pub const DEMO_SCENE: &str = include_str!("../../scenes/demo.toml");

/// The scene as written in the file, with defaults filled in (this is what
/// run.json records).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// The rotating cylinder.
    pub drum: DrumSpec,
    /// The particle species (one for a unary bed, two for a binary mixture).
    pub species: Vec<SpeciesSpec>,
    /// Filling and settling.
    pub fill: FillSpec,
    /// The contact law.
    #[serde(default)]
    pub contact: ContactSpec,
    /// Time step and duration.
    pub time: TimeSpec,
    /// What to measure and how often.
    #[serde(default)]
    pub output: OutputSpec,
}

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

/// `[output]`: only what is listed is measured.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Axial slices of the concentration profile (the paper: 14 or 22).
    #[serde(default = "default_slices")]
    pub slices: usize,
    /// Interval of profiles.csv.
    #[serde(default = "default_profiles_every")]
    pub profiles_every_s: f64,
    /// energy.csv (kinetic, potential, dissipated) at this interval.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub energy_every_s: Option<f64>,
    /// Dynamic angle of repose per slice.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angle: Option<AngleSpec>,
    /// Radial segregation q over concentric rings.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radial: Option<RadialSpec>,
    /// Particle trajectories (a LAMMPS-style dump, tracks.dump).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tracks: Option<TracksSpec>,
    /// Particle snapshots as VTK (.vtp) at this interval.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vtk_every_s: Option<f64>,
    /// Cross-section snapshots (Fig. axial_08).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub section: Option<SectionSpec>,
    /// Checkpoint interval (simulated time).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub checkpoint_every_s: Option<f64>,
}

impl Default for OutputSpec {
    fn default() -> Self {
        OutputSpec {
            slices: default_slices(),
            profiles_every_s: default_profiles_every(),
            energy_every_s: None,
            angle: None,
            radial: None,
            tracks: None,
            vtk_every_s: None,
            section: None,
            checkpoint_every_s: None,
        }
    }
}

/// `[output.angle]`: the centre-of-mass method of Section "Dynamic Angle of Repose".
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AngleSpec {
    /// Slices (the paper: 22).
    #[serde(default = "default_angle_slices")]
    pub slices: usize,
    /// Sampling interval.
    #[serde(default = "default_angle_every")]
    pub every_s: f64,
    /// Start of the averaging window (after the first avalanches).
    #[serde(default = "default_angle_from")]
    pub average_from_s: f64,
    /// Length of the averaging window (the paper: 2 s).
    #[serde(default = "default_angle_window")]
    pub average_s: f64,
}

/// `[output.radial]`: radial segregation over concentric rings.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RadialSpec {
    /// Number of equal-area rings about the drum axis.
    #[serde(default = "default_rings")]
    pub rings: usize,
    /// Sampling interval.
    #[serde(default = "default_radial_every")]
    pub every_s: f64,
}

/// `[output.tracks]`: z_i(t) of every particle, tagged by species and slice of origin.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TracksSpec {
    /// Sampling interval.
    pub every_s: f64,
    /// Start, in drum revolutions (the paper: one eighth).
    #[serde(default = "default_tracks_from")]
    pub from_revolutions: f64,
}

/// `[output.section]`: particles in a thin axial slab, coloured by species.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SectionSpec {
    /// Times of the snapshots.
    pub times_s: Vec<f64>,
    /// Centre of the slab, from the left end cap (default: the interface).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub z_mm: Option<f64>,
    /// Thickness of the slab.
    #[serde(default = "default_section_thickness")]
    pub thickness_mm: f64,
}

fn default_gravity() -> f64 {
    9.81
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
fn default_steps_per_contact() -> f64 {
    15.0
}
fn default_slices() -> usize {
    14
}
fn default_profiles_every() -> f64 {
    0.5
}
fn default_angle_slices() -> usize {
    22
}
fn default_angle_every() -> f64 {
    0.05
}
fn default_angle_from() -> f64 {
    1.0
}
fn default_angle_window() -> f64 {
    2.0
}
fn default_rings() -> usize {
    8
}
fn default_radial_every() -> f64 {
    1.0
}
fn default_tracks_from() -> f64 {
    0.125
}
fn default_section_thickness() -> f64 {
    3.0
}

/// One species in SI units, with its particle count fixed.
#[derive(Debug, Clone, PartialEq)]
pub struct Species {
    /// Name.
    pub name: String,
    /// Radius, m.
    pub radius_m: f64,
    /// Density, kg/m^3.
    pub density_kg_m3: f64,
    /// Mass of one particle, kg.
    pub mass_kg: f64,
    /// Friction coefficient with its own kind.
    pub mu: f64,
    /// Number of particles.
    pub count: usize,
}

/// A validated scene in SI units.
#[derive(Debug, Clone)]
pub struct Scene {
    /// The file as read, defaults filled in.
    pub file: SceneFile,
    /// Drum radius, m.
    pub radius_m: f64,
    /// Drum length, m.
    pub length_m: f64,
    /// Angular velocity of the drum, rad/s (positive: counter-clockwise seen from +z).
    pub omega_rad_s: f64,
    /// Gravity, m/s^2 (along -y).
    pub gravity_m_s2: f64,
    /// The species, tracer first.
    pub species: Vec<Species>,
    /// Contact parameters of every pair of species and of the walls.
    pub pairs: PairTable,
    /// Time step, s.
    pub dt_s: f64,
    /// Duration after the drum starts, s.
    pub duration_s: f64,
    /// Interface position, m from the left end cap.
    pub interface_m: f64,
}

/// The most axial slices a run measures (and a model.json predicts on).
pub const MAX_SLICES: usize = 10_000;

/// The most cells the neighbour grid may have (8 bytes each in its index,
/// 400 MB at the cap).
pub const MAX_GRID_CELLS: f64 = 5e7;

fn positive(key: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(invalid(key, v, "a finite number > 0"))
    }
}

fn non_negative(key: &str, v: f64) -> Result<()> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(invalid(key, v, "a finite number >= 0"))
    }
}

fn in_range(key: &str, v: f64, lo: f64, hi: f64, allowed: &str) -> Result<()> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(invalid(key, v, allowed))
    }
}

impl SceneFile {
    /// Sets `time.duration_s` (a `--duration-s` or a sweep's override) and
    /// drops the outputs the shorter run would never take: the section times
    /// after its end, the tracks that would start after it. Returns what was
    /// dropped, one line each, for the caller to say; in a scene file itself
    /// the same outputs are errors.
    pub fn set_duration(&mut self, duration_s: f64) -> Vec<String> {
        self.time.duration_s = duration_s;
        let mut dropped = vec![];
        if let Some(sec) = &mut self.output.section {
            let late: Vec<f64> = sec
                .times_s
                .iter()
                .copied()
                .filter(|&t| t > duration_s)
                .collect();
            if !late.is_empty() {
                sec.times_s.retain(|&t| t <= duration_s);
                dropped.push(format!(
                    "output.section.times_s {late:?} s are after the run's end at {duration_s} s: not taken"
                ));
            }
            if sec.times_s.is_empty() {
                self.output.section = None;
            }
        }
        if let Some(tr) = &self.output.tracks {
            let revolutions = duration_s * self.drum.omega_rpm.abs() / 60.0;
            if tr.from_revolutions > revolutions {
                dropped.push(format!(
                    "output.tracks start at {} revolutions, after the run's {revolutions} (duration {duration_s} s): no tracks",
                    tr.from_revolutions
                ));
                self.output.tracks = None;
            }
        }
        dropped
    }
}

impl Scene {
    /// Parses and validates a scene; `path` only names the file in errors.
    pub fn from_toml(text: &str, path: &str) -> Result<Scene> {
        let file: SceneFile = toml::from_str(text).map_err(|e| DemError::Parse {
            path: path.into(),
            message: e.to_string().trim_end().to_string(),
        })?;
        Scene::from_file(file)
    }

    /// Reads and validates a scene file.
    pub fn read(path: &std::path::Path) -> Result<Scene> {
        let text = std::fs::read_to_string(path).map_err(crate::error::read_err(path))?;
        Scene::from_toml(&text, &path.display().to_string())
    }

    /// The embedded demo scene.
    pub fn demo() -> Scene {
        Scene::from_toml(DEMO_SCENE, "<embedded demo scene>").expect("the demo scene is valid")
    }

    /// Validates a parsed scene.
    pub fn from_file(file: SceneFile) -> Result<Scene> {
        let d = &file.drum;
        positive("drum.radius_mm", d.radius_mm)?;
        positive("drum.length_mm", d.length_mm)?;
        in_range(
            "drum.omega_rpm",
            d.omega_rpm,
            -1.0e4,
            1.0e4,
            "a finite number with |omega| <= 1e4 rpm",
        )?;
        non_negative("drum.gravity_m_s2", d.gravity_m_s2)?;
        let radius_m = d.radius_mm * 1e-3;
        let length_m = d.length_mm * 1e-3;

        let f = &file.fill;
        let n_species = file.species.len();
        match f.arrangement {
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
            f.packing_fraction,
            0.1,
            0.74,
            "0.1 to 0.74 (random packing: about 0.6)",
        )?;
        non_negative("fill.settle_s", f.settle_s)?;

        // The neighbour grid tiles the drum's box with cells about 1.2 of
        // the largest diameter (the default skin): its size follows the
        // drum, not the particle count (200 particles in a 2 m drum asked
        // for gigabytes and aborted: issue 21, item 11).
        let d_max = file
            .species
            .iter()
            .map(|s| s.diameter_mm)
            .fold(0.0, f64::max);
        if d_max > 0.0 {
            let h = 1.2 * d_max;
            let cells = (2.0 * d.radius_mm / h).floor().max(1.0).powi(2)
                * (d.length_mm / h).floor().max(1.0);
            if cells > MAX_GRID_CELLS {
                return Err(invalid(
                    "drum.radius_mm",
                    d.radius_mm,
                    &format!(
                        "a drum whose neighbour grid (cells of 1.2 times the largest diameter, {d_max} mm) holds at most {MAX_GRID_CELLS:e} cells; with drum.length_mm = {} it would hold {cells:.3e} (a drum at most a few hundred diameters across and along)",
                        d.length_mm
                    ),
                ));
            }
        }
        let drum_volume = std::f64::consts::PI * radius_m * radius_m * length_m;
        let use_share = file.species.iter().any(|s| s.volume_share.is_some());
        let mut shares = 0.0;
        for (k, s) in file.species.iter().enumerate() {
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
            if let Some(j) = file.species[..k].iter().position(|o| o.name == s.name) {
                return Err(invalid(
                    &key("name"),
                    format!("{:?}", s.name),
                    &format!(
                        "a name of its own (species[{j}] has it; outputs tell species by name)"
                    ),
                ));
            }
            in_range(&key("mu"), s.mu, 0.0, 10.0, "0 to 10")?;
            if s.diameter_mm >= d.radius_mm {
                return Err(invalid(
                    &key("diameter_mm"),
                    s.diameter_mm,
                    &format!("less than drum.radius_mm = {}", d.radius_mm),
                ));
            }
            if s.diameter_mm >= d.length_mm {
                return Err(invalid(
                    &key("diameter_mm"),
                    s.diameter_mm,
                    &format!("less than drum.length_mm = {}", d.length_mm),
                ));
            }
            match (s.count, s.volume_share) {
                (Some(_), Some(_)) | (None, None) => {
                    return Err(invalid(
                        &key("count"),
                        format!("{:?} with volume_share {:?}", s.count, s.volume_share),
                        "exactly one of `count` and `volume_share`",
                    ))
                }
                (Some(_), None) if use_share => {
                    return Err(invalid(
                        &key("count"),
                        s.count.unwrap(),
                        "either every species gives `volume_share` or every one gives `count`",
                    ))
                }
                (None, Some(v)) => {
                    in_range(&key("volume_share"), v, 0.0, 1.0, "0 to 1")?;
                    shares += v;
                }
                _ => {}
            }
        }
        if use_share && (shares - 1.0).abs() > 1e-9 {
            return Err(invalid(
                "species[*].volume_share",
                format!("sum {shares}"),
                "shares that add up to 1",
            ));
        }
        let solid_volume_of_fill = if use_share {
            let ff = f.fill_fraction.ok_or_else(|| {
                invalid(
                    "fill.fill_fraction",
                    "missing",
                    "a value in (0, 0.95] when the species give volume_share",
                )
            })?;
            in_range("fill.fill_fraction", ff, 1e-6, 0.95, "(0, 0.95]")?;
            Some(ff * f.packing_fraction * drum_volume)
        } else {
            if let Some(ff) = f.fill_fraction {
                return Err(invalid(
                    "fill.fill_fraction",
                    ff,
                    "absent when the species give `count` (the counts fix the fill)",
                ));
            }
            None
        };
        let mut species = vec![];
        for s in &file.species {
            let r = 0.5 * s.diameter_mm * 1e-3;
            let v = 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
            let count = match (s.count, solid_volume_of_fill) {
                (Some(n), _) => n,
                (None, Some(vs)) => (s.volume_share.unwrap() * vs / v).round() as usize,
                (None, None) => unreachable!(),
            };
            species.push(Species {
                name: s.name.clone(),
                radius_m: r,
                density_kg_m3: s.density_kg_m3,
                mass_kg: s.density_kg_m3 * v,
                mu: s.mu,
                count,
            });
        }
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
        let bed = solid / f.packing_fraction;
        if bed > 0.95 * drum_volume {
            return Err(invalid(
                "fill",
                format!(
                    "a bed of {:.1} cm^3 ({} particles at packing {})",
                    bed * 1e6,
                    total,
                    f.packing_fraction
                ),
                &format!(
                    "a bed that fits the drum: at most 95% of its {:.1} cm^3",
                    drum_volume * 1e6
                ),
            ));
        }
        let interface_m = match f.interface_mm {
            Some(z) => {
                in_range(
                    "fill.interface_mm",
                    z,
                    0.0,
                    d.length_mm,
                    &format!("0 to drum.length_mm = {}", d.length_mm),
                )?;
                z * 1e-3
            }
            None => 0.5 * length_m,
        };

        let c = &file.contact;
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
        )?;
        let pairs = PairTable::new(&species, c);

        let t = &file.time;
        positive("time.duration_s", t.duration_s)?;
        in_range(
            "time.steps_per_contact",
            t.steps_per_contact,
            10.0,
            1e6,
            "10 or more (dt at most t_c / 10)",
        )?;
        let tc = pairs.shortest_contact_time_s();
        let dt_s = match t.dt_s {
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
                dt
            }
            // The largest dt below t_c / steps_per_contact that divides the
            // profile interval, so that samples land on round times.
            None => {
                let dt = tc / t.steps_per_contact;
                let every = file.output.profiles_every_s;
                if every.is_finite() && every > 0.0 {
                    every / (every / dt).ceil()
                } else {
                    dt
                }
            }
        };

        let o = &file.output;
        in_range(
            "output.slices",
            o.slices as f64,
            1.0,
            MAX_SLICES as f64,
            &format!("1 to {MAX_SLICES}"),
        )?;
        positive("output.profiles_every_s", o.profiles_every_s)?;
        if let Some(e) = o.energy_every_s {
            positive("output.energy_every_s", e)?;
        }
        if let Some(a) = &o.angle {
            in_range(
                "output.angle.slices",
                a.slices as f64,
                1.0,
                10_000.0,
                "1 to 10000",
            )?;
            positive("output.angle.every_s", a.every_s)?;
            non_negative("output.angle.average_from_s", a.average_from_s)?;
            positive("output.angle.average_s", a.average_s)?;
        }
        if let Some(r) = &o.radial {
            in_range(
                "output.radial.rings",
                r.rings as f64,
                2.0,
                1000.0,
                "2 to 1000",
            )?;
            positive("output.radial.every_s", r.every_s)?;
        }
        let duration = file.time.duration_s;
        if let Some(tr) = &o.tracks {
            positive("output.tracks.every_s", tr.every_s)?;
            // tracks that start after the run's end wrote an empty file
            // reported as written (issue 21, item 13)
            let revolutions = duration * d.omega_rpm.abs() / 60.0;
            in_range(
                "output.tracks.from_revolutions",
                tr.from_revolutions,
                0.0,
                revolutions,
                &format!(
                    "0 to the run's {revolutions} revolutions (time.duration_s = {duration} at drum.omega_rpm = {})",
                    d.omega_rpm
                ),
            )?;
        }
        if let Some(v) = o.vtk_every_s {
            positive("output.vtk_every_s", v)?;
        }
        if let Some(s) = &o.section {
            for (k, &t) in s.times_s.iter().enumerate() {
                in_range(
                    &format!("output.section.times_s[{k}]"),
                    t,
                    0.0,
                    duration,
                    &format!("0 to time.duration_s = {duration} (a section after the end is never taken)"),
                )?;
            }
            positive("output.section.thickness_mm", s.thickness_mm)?;
            if let Some(z) = s.z_mm {
                in_range(
                    "output.section.z_mm",
                    z,
                    0.0,
                    d.length_mm,
                    &format!("0 to drum.length_mm = {}", d.length_mm),
                )?;
            }
        }
        if let Some(c) = o.checkpoint_every_s {
            positive("output.checkpoint_every_s", c)?;
        }

        Ok(Scene {
            radius_m,
            length_m,
            omega_rad_s: d.omega_rpm * 2.0 * std::f64::consts::PI / 60.0,
            gravity_m_s2: d.gravity_m_s2,
            species,
            pairs,
            dt_s,
            duration_s: t.duration_s,
            interface_m,
            file,
        })
    }

    /// Total number of particles.
    pub fn particles(&self) -> usize {
        self.species.iter().map(|s| s.count).sum()
    }

    /// The scene as TOML, defaults filled in (what a run records).
    pub fn to_toml(&self) -> String {
        toml::to_string(&self.file).expect("a scene serialises")
    }

    /// A 64-bit FNV-1a hash of [`Scene::to_toml`], as 16 hex digits.
    pub fn hash(&self) -> String {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for b in self.to_toml().bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
        format!("{h:016x}")
    }

    /// Froude number omega^2 R / g (above 1 the bed centrifuges).
    pub fn froude(&self) -> f64 {
        self.omega_rad_s * self.omega_rad_s * self.radius_m / self.gravity_m_s2.max(1e-300)
    }

    /// Period of one revolution, s (infinite for a drum at rest).
    pub fn revolution_s(&self) -> f64 {
        2.0 * std::f64::consts::PI / self.omega_rad_s.abs()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(text: &str) -> String {
        Scene::from_toml(text, "t").unwrap_err().to_string()
    }

    fn with(old: &str, new: &str) -> String {
        assert!(DEMO_SCENE.contains(old), "{old}");
        DEMO_SCENE.replacen(old, new, 1)
    }

    #[test]
    fn the_embedded_scenes_are_valid() {
        let d = Scene::demo();
        assert!(d.particles() > 500);
        let p = Scene::from_toml(include_str!("../../scenes/paper.toml"), "paper").unwrap();
        assert!(
            (12_000..13_300).contains(&p.particles()),
            "{}",
            p.particles()
        );
        assert!(p.dt_s <= p.pairs.shortest_contact_time_s() / 10.0);
    }

    #[test]
    fn bad_scenes_name_the_key() {
        let e = err(&with("radius_mm = 20.0", "radius_mm = 20.0\nradius_cm = 2"));
        assert!(e.contains("radius_cm"), "{e}");
        let e = err(&with("diameter_mm = 3.0", "diameter_mm = -3.0"));
        assert!(
            e.contains("species[0].diameter_mm") && e.contains("-3"),
            "{e}"
        );
        let e = err(&with("radius_mm = 20.0", "radius_mm = 2.0"));
        assert!(
            e.contains("species[0].diameter_mm") && e.contains("drum.radius_mm"),
            "{e}"
        );
        let e = err(&with("length_mm = 70.0", "length_mm = -1.0"));
        assert!(e.contains("drum.length_mm"), "{e}");
        let e = err(&with("fill_fraction = 0.5", "fill_fraction = 0.99"));
        assert!(e.contains("fill.fill_fraction"), "{e}");
        let counts = DEMO_SCENE
            .replace("volume_share = 0.5", "count = 9000")
            .replace("fill_fraction = 0.5\n", "");
        let e = err(&counts);
        assert!(e.contains("`fill`") && e.contains("fits the drum"), "{e}");
        let e = err(&DEMO_SCENE.replacen("volume_share = 0.5", "count = 9", 1));
        assert!(e.contains("species[0].count"), "{e}");
        let e = err(&with("duration_s = 4.0", "duration_s = 4.0\ndt_s = 1e-3"));
        assert!(e.contains("time.dt_s") && e.contains("t_c / 10"), "{e}");
        let e = err(&with("restitution_pp = 0.58", "restitution_pp = 1.5"));
        assert!(e.contains("contact.restitution_pp"), "{e}");
        let e = err(&with(
            "arrangement = \"segregated\"",
            "arrangement = \"sorted\"",
        ));
        assert!(e.contains("arrangement") || e.contains("sorted"), "{e}");
        let e = err(&with("volume_share = 0.5\n", "volume_share = 0.7\n"));
        assert!(e.contains("volume_share"), "{e}");
    }

    #[test]
    fn requests_a_run_would_ignore_are_errors() {
        // issue 21, item 13: each of these ran without a word
        let e = err(&with("density_kg_m3 = 1066.0", "density_kg_m3 = 1.066"));
        assert!(
            e.contains("species[0].density_kg_m3") && e.contains("g/cm^3"),
            "{e}"
        );
        let e = err(&with("name = \"large\"", "name = \"small\""));
        assert!(
            e.contains("species[1].name") && e.contains("species[0]"),
            "{e}"
        );
        let e = err(&with("times_s = [0.0, 4.0]", "times_s = [0.0, 5.0]"));
        assert!(
            e.contains("output.section.times_s[1]") && e.contains("time.duration_s = 4"),
            "{e}"
        );
        let e = err(&with(
            "tracks = { every_s = 0.1 }",
            "tracks = { every_s = 0.1, from_revolutions = 2.0 }",
        ));
        assert!(
            e.contains("output.tracks.from_revolutions") && e.contains("1 revolutions"),
            "{e}"
        );
    }

    #[test]
    fn the_hash_follows_the_scene() {
        let a = Scene::demo();
        let b = Scene::from_toml(&with("omega_rpm = 15.0", "omega_rpm = 16.0"), "t").unwrap();
        assert_ne!(a.hash(), b.hash());
        assert_eq!(a.hash(), Scene::demo().hash());
    }
}

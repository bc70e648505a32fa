//! The scene file (TOML): the drum, the species, the filling, the contact
//! law, the time step and what to measure, validated into a [`Scene`] in SI
//! units. Every key carries its unit in its name; an unknown key, a missing
//! key or a value out of range is an error that names the key.
//!
//! The first species listed is the *tracer*: it is the one whose volume
//! fraction C(z, t) the profiles report, and it fills the left part of the
//! drum (z below the interface) in the `segregated` arrangement. List the
//! small particles first to get the paper's C.
//!
//! Each table of the file is a spec type in a module of its own with its
//! `validate()`: [`drum`], [`species`], [`fill`], [`contact`], [`time`],
//! [`output`]; [`Scene::from_file`] calls them in turn and derives the SI
//! quantities (the particle counts, the pair table, the time step).

use serde::{Deserialize, Serialize};

use crate::error::{DemError, Result};
use crate::species::PairTable;

mod check;
pub mod contact;
pub mod drum;
pub mod fill;
pub mod output;
pub mod species;
pub mod time;

pub use crate::species::Species;
pub use contact::ContactSpec;
pub use drum::{DrumSpec, MAX_GRID_CELLS};
pub use fill::{Arrangement, FillSpec};
pub use output::{AngleSpec, OutputSpec, RadialSpec, SectionSpec, TracksSpec, MAX_SLICES};
pub use species::SpeciesSpec;
pub use time::TimeSpec;

/// The embedded default scene (a small demo of the paper's setup).
pub const DEMO_SCENE: &str = include_str!("../../../scenes/demo.toml");

/// A 64-bit FNV-1a hash of a scene's TOML ([`Scene::to_toml`]), as 16 hex
/// digits: what a checkpoint and run.json record to name their scene.
pub fn hash_toml(toml: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in toml.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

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
            let revolutions = self.drum.revolutions(duration_s);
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

    /// Validates a parsed scene: each spec's `validate()`, in the order of
    /// the file, then what depends on several (the species against the
    /// drum, the bed against the drum's volume, the time step against the
    /// contact times, the outputs against the duration).
    pub fn from_file(file: SceneFile) -> Result<Scene> {
        let d = &file.drum;
        d.validate()?;
        let f = &file.fill;
        f.validate(file.species.len())?;
        let d_max = file
            .species
            .iter()
            .map(|s| s.diameter_mm)
            .fold(0.0, f64::max);
        d.validate_grid(d_max)?;
        let radius_m = d.radius_mm * 1e-3;
        let length_m = d.length_mm * 1e-3;
        let drum_volume = std::f64::consts::PI * radius_m * radius_m * length_m;
        let use_share = species::validate_all(&file.species, d)?;
        let solid_volume_of_fill = f.solid_volume_m3(use_share, drum_volume)?;
        let species: Vec<Species> = file
            .species
            .iter()
            .map(|s| s.to_species(solid_volume_of_fill))
            .collect();
        f.validate_bed(&species, drum_volume)?;
        let interface_m = f.interface_m(d)?;
        file.contact.validate()?;
        let pairs = PairTable::new(&species, &file.contact);
        let t = &file.time;
        t.validate()?;
        let dt_s = t.dt_s(
            pairs.shortest_contact_time_s(),
            file.output.profiles_every_s,
        )?;
        file.output.validate(d, t.duration_s)?;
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
        hash_toml(&self.to_toml())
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
        let p = Scene::from_toml(include_str!("../../../scenes/paper.toml"), "paper").unwrap();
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

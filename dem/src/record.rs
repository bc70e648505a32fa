//! The run folder's contract: the names of the files a run writes and
//! run.json ([`RunRecord`]), written here and read by the stages after the
//! DEM, so that a renamed key is a compile error rather than a silent
//! default.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{DemError, Result};
use crate::scene::SceneFile;

/// The files of a run folder, by what they hold.
#[derive(Debug, Clone)]
pub struct RunDir {
    dir: PathBuf,
}

macro_rules! run_files {
    ($($(#[$doc:meta])* $fn:ident, $c:ident => $name:literal,)*) => {
        /// File names of a run folder.
        pub mod file {
            $($(#[$doc])* pub const $c: &str = $name;)*
        }
        impl RunDir {
            $($(#[$doc])* pub fn $fn(&self) -> PathBuf { self.dir.join($name) })*
        }
    };
}

run_files! {
    /// run.json: [`crate::record::RunRecord`].
    run_json, RUN_JSON => "run.json",
    /// Slice concentrations C(z, t) (tidy CSV `t_s,z_cm,c`).
    profiles, PROFILES => "profiles.csv",
    /// Kinetic energies in time.
    energy, ENERGY => "energy.csv",
    /// Dynamic angle of repose per slice in time.
    angles, ANGLES => "angles.csv",
    /// The angle per slice averaged over the scene's window.
    angles_mean, ANGLES_MEAN => "angles_mean.csv",
    /// Radial concentration per ring in time.
    radial, RADIAL => "radial.csv",
    /// The radial segregation q in time.
    segregation, SEGREGATION => "segregation.csv",
    /// Trajectories (a LAMMPS custom dump).
    tracks, TRACKS => "tracks.dump",
    /// The checkpoint a killed run resumes from.
    checkpoint, CHECKPOINT => "checkpoint.ckpt",
    /// The settled bed, for runs that start from it.
    settled, SETTLED => "settled.ckpt",
    /// ParaView's index of the VTK snapshots.
    snapshots, SNAPSHOTS => "snapshots.pvd",
    /// The fitted reduced model.
    model, MODEL => "model.json",
    /// D_m and the drift per slice of origin.
    micro, MICRO => "micro.csv",
    /// The reduced model's error against the DEM time it saves.
    savings, SAVINGS => "savings.csv",
    /// The prediction's slice averages (tidy CSV).
    prediction, PREDICTION => "prediction.csv",
    /// The prediction's interface, mixing index and time to 0.95.
    predict_json, PREDICT_JSON => "predict.json",
    /// The page of figures.
    index_html, INDEX_HTML => "index.html",
}

impl RunDir {
    /// The run folder `dir`.
    pub fn new(dir: impl Into<PathBuf>) -> RunDir {
        RunDir { dir: dir.into() }
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.dir
    }

    /// A file of the folder by name.
    pub fn join(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }

    /// Cross-section `k` (`section_NNN.csv`).
    pub fn section(&self, k: usize) -> PathBuf {
        self.dir.join(format!("section_{k:03}.csv"))
    }
}

/// One species as run.json records it.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct SpeciesRecord {
    /// Name.
    pub name: String,
    /// Particles.
    pub count: usize,
    /// Diameter, mm.
    pub diameter_mm: f64,
    /// Density, kg/m^3.
    pub density_kg_m3: f64,
    /// Mass of one particle, kg.
    pub mass_kg: f64,
    /// Friction coefficient.
    pub mu: f64,
}

/// One pair's contact parameters as run.json records them.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct PairRecord {
    /// `a-b` or `a-wall`.
    pub pair: String,
    /// Effective mass, kg.
    pub m_eff_kg: f64,
    /// Normal damping, kg/s.
    pub gamma_n_kg_s: f64,
    /// Tangential damping, kg/s.
    pub gamma_s_kg_s: f64,
    /// Tangential stiffness, N/m (walls only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k_s_n_m: Option<f64>,
    /// Friction coefficient.
    pub mu: f64,
    /// Restitution coefficient.
    pub restitution: f64,
    /// Contact time, s.
    pub contact_time_s: f64,
}

/// Wall time per stage of the time step, s.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct StageWall {
    /// Integration.
    pub integrate: f64,
    /// Neighbour lists.
    pub neighbor: f64,
    /// Forces.
    pub forces: f64,
    /// Measurements and outputs.
    pub measure: f64,
}

/// What `kiln run` adds to run.json after the DEM.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct PipelineRecord {
    /// The command that made the folder.
    pub command: String,
    /// The reduced model's file.
    pub model: String,
    /// The prediction's horizon, s.
    pub until_s: f64,
    /// The figures written.
    pub figures: Vec<String>,
}

/// run.json: what a DEM run did and how to repeat it.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct RunRecord {
    /// kiln's version.
    pub kiln_version: String,
    /// The scene's hash (a checkpoint belongs to one scene).
    pub scene_hash: String,
    /// The scene with every default filled in.
    pub scene: SceneFile,
    /// The same as TOML.
    pub scene_toml: String,
    /// Particles.
    pub particles: usize,
    /// The species.
    pub species: Vec<SpeciesRecord>,
    /// Time step, s.
    pub dt_s: f64,
    /// Steps of settling before the drum turns.
    pub settle_steps: u64,
    /// Steps of the whole run.
    pub steps_total: u64,
    /// Steps of the last process.
    pub steps: u64,
    /// Simulated time of rotation, s.
    pub duration_s: f64,
    /// Drum length, cm.
    pub length_cm: f64,
    /// Drum radius, cm.
    pub radius_cm: f64,
    /// Slices of the profiles.
    pub slices: usize,
    /// Where the species meet at the start, cm from the middle.
    pub interface_z_cm: f64,
    /// Froude number omega^2 R / g.
    pub froude: f64,
    /// Wall time of all the run's processes, s.
    pub wall_s: f64,
    /// Wall time of the last process, s.
    pub segment_wall_s: f64,
    /// Processes that ran the run (1 for a run never resumed).
    pub segments: u32,
    /// Particle-steps per second of the last process.
    pub particle_steps_per_s: f64,
    /// Worker threads.
    pub threads: usize,
    /// Whether the last process resumed from a checkpoint.
    pub resumed: bool,
    /// The settled bed the run started from.
    pub settled_from: Option<String>,
    /// Wall time per stage of the last process.
    pub stage_wall_s: StageWall,
    /// Neighbour-list builds.
    pub neighbor_builds: u64,
    /// Listed pairs per particle at the end.
    pub neighbor_pairs_per_particle: f64,
    /// Contact parameters per pair.
    pub pairs: Vec<PairRecord>,
    /// The shortest contact time of any pair, s.
    pub shortest_contact_time_s: f64,
    /// The paper's contact time, s.
    pub paper_contact_time_s: f64,
    /// Kinetic energy at the end, J.
    pub kinetic_energy_j: f64,
    /// Energy dissipated in contacts, J.
    pub dissipated_j: f64,
    /// Work done by the walls, J.
    pub wall_work_j: f64,
    /// Files written.
    pub files: Vec<String>,
    /// What `kiln run` did after the DEM.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pipeline: Option<PipelineRecord>,
    /// Keys this version does not know (notes added by hand), kept.
    #[serde(flatten)]
    pub extra: BTreeMap<String, serde_json::Value>,
}

impl RunRecord {
    /// Simulated time of the whole run (settling included), s.
    pub fn simulated_s(&self) -> f64 {
        self.duration_s + self.settle_steps as f64 * self.dt_s
    }

    /// Reads `dir/run.json`.
    pub fn read(dir: &RunDir) -> Result<RunRecord> {
        let path = dir.run_json();
        let text = std::fs::read_to_string(&path).map_err(|error| DemError::Read {
            path: path.display().to_string(),
            error,
        })?;
        serde_json::from_str(&text).map_err(|e| DemError::Parse {
            path: path.display().to_string(),
            message: format!("not a kiln run.json: {e}"),
        })
    }

    /// Writes `dir/run.json` atomically, its keys in alphabetical order.
    pub fn write(&self, dir: &RunDir) -> Result<()> {
        // through a Value, whose map sorts the keys at every depth
        let v = serde_json::to_value(self).expect("json");
        crate::checkpoint::write_atomic(
            &dir.run_json(),
            serde_json::to_string_pretty(&v).expect("json").as_bytes(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn run_json_keeps_its_keys_sorted_and_the_keys_it_does_not_know() {
        let dir = std::env::temp_dir().join(format!("kiln_record_{}", std::process::id()));
        let rd = RunDir::new(&dir);
        let sc = crate::Scene::demo();
        let mut extra = BTreeMap::new();
        extra.insert("wall_s_note".to_string(), serde_json::json!("by hand"));
        let r = RunRecord {
            kiln_version: "t".into(),
            scene_hash: sc.hash(),
            scene: sc.file.clone(),
            scene_toml: sc.to_toml(),
            particles: 3,
            species: vec![],
            dt_s: 1e-5,
            settle_steps: 10,
            steps_total: 20,
            steps: 20,
            duration_s: 0.0001,
            length_cm: 7.0,
            radius_cm: 3.5,
            slices: 14,
            interface_z_cm: 0.0,
            froude: 0.1,
            wall_s: 1.0,
            segment_wall_s: 1.0,
            segments: 1,
            particle_steps_per_s: 60.0,
            threads: 1,
            resumed: false,
            settled_from: None,
            stage_wall_s: StageWall {
                integrate: 0.1,
                neighbor: 0.2,
                forces: 0.3,
                measure: 0.4,
            },
            neighbor_builds: 1,
            neighbor_pairs_per_particle: 2.0,
            pairs: vec![],
            shortest_contact_time_s: 1e-4,
            paper_contact_time_s: 8.5e-5,
            kinetic_energy_j: 0.0,
            dissipated_j: 0.0,
            wall_work_j: 0.0,
            files: vec![],
            pipeline: None,
            extra,
        };
        r.write(&rd).unwrap();
        assert_eq!(RunRecord::read(&rd).unwrap(), r);
        let text = std::fs::read_to_string(rd.run_json()).unwrap();
        let keys: Vec<&str> = text
            .lines()
            .filter(|l| l.starts_with("  \""))
            .map(|l| l.trim().split('"').nth(1).unwrap())
            .collect();
        let mut sorted = keys.clone();
        sorted.sort();
        assert_eq!(keys, sorted);
        assert!(keys.contains(&"wall_s_note"));
        // a renamed key is an error naming it, not a silent default
        std::fs::write(rd.run_json(), text.replace("\"length_cm\"", "\"length\"")).unwrap();
        let e = RunRecord::read(&rd).unwrap_err().to_string();
        assert!(e.contains("length_cm"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn the_committed_runs_read_as_records() {
        for d in ["../figures/run", "../figures/paper_run"] {
            let rd = RunDir::new(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(d));
            let r = RunRecord::read(&rd).unwrap();
            assert!(r.length_cm > 0.0 && r.slices > 0, "{d}");
        }
    }
}

//! The commands: each parses its flags, calls the library and prints.

pub mod analytic;
pub mod bench;
pub mod criteria;
pub mod dem;
pub mod demo;
pub mod dump;
pub mod figures;
pub mod fit;
pub mod pde;
pub mod predict;
pub mod run;
pub mod sweep;

use std::path::PathBuf;

use kiln_dem::{DemError, Scene};

use crate::error::{input, CmdResult};

/// Reads the scene of the flags (a file or the demo), with the duration override.
pub fn scene_of(scene: &Option<PathBuf>, demo: bool, duration_s: Option<f64>) -> CmdResult<Scene> {
    let mut sc = match (scene, demo) {
        (Some(p), false) => Scene::read(p)?,
        (None, true) => Scene::demo(),
        _ => {
            return Err(input(
                "give a scene file or --demo (e.g. kiln dem scenes/paper.toml --out run)".into(),
            ))
        }
    };
    if let Some(d) = duration_s {
        let mut f = sc.file.clone();
        for w in f.set_duration(d) {
            eprintln!("kiln: warning: {w}");
        }
        sc = Scene::from_file(f).map_err(|e| match e {
            DemError::InvalidScene {
                key,
                value,
                allowed,
                ..
            } if key == "time.duration_s" => input(format!(
                "invalid `--duration-s` = {value}: allowed {allowed}"
            )),
            e => e.into(),
        })?;
    }
    Ok(sc)
}

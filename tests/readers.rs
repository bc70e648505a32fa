//! Property tests of kiln's readers (issue 21): any bytes given as a
//! profile CSV, a LAMMPS dump, a scene, a model file or a model.json give
//! a value or a clear error, never a panic, an abort or more than a second.
//! The inputs are valid files with random edits (bytes deleted, inserted,
//! replaced, the file cut short), which reach far deeper into a reader
//! than random bytes do; the case counts are bounded so that CI stays short.

use std::path::Path;
use std::time::{Duration, Instant};

use proptest::prelude::*;

const PROFILES: &str = "t_s,z_cm,c\n0,-2.625,1\n0,-0.875,1\n0,0.875,0\n0,2.625,0\n\
                        1.5,-2.625,0.9\n1.5,-0.875,0.62\n1.5,0.875,0.38\n1.5,2.625,0.1\n\
                        3,-2.625,0.8\n3,-0.875,0.58\n3,0.875,0.42\n3,2.625,0.2\n";
const DUMP: &str = "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n4\nITEM: BOX BOUNDS ff ff ff\n-1 1\n-1 1\n0 4\n\
                    ITEM: ATOMS id type radius x y z\n1 1 0.1 0 0 0.5\n2 1 0.1 0 0 1.5\n3 2 0.1 0 0 2.5\n4 2 0.1 0 0 3.5\n\
                    ITEM: TIMESTEP\n100\nITEM: NUMBER OF ATOMS\n4\nITEM: BOX BOUNDS ff ff ff\n-1 1\n-1 1\n0 4\n\
                    ITEM: ATOMS id type radius x y z\n1 1 0.1 0 0 0.7\n2 1 0.1 0 0 1.3\n3 2 0.1 0 0 2.4\n4 2 0.1 0 0 3.6\n";
const MODEL: &str = "length_cm = 7.0\ncells = 60\ntimes_s = [1.0, 10.0]\nscheme = \"tr-bdf2\"\n\
                     [diffusion]\nkind = \"linear\"\nd0_cm2_s = 0.01\nd1_cm2_s = 0.02\n\
                     [drift]\nkind = \"exchange\"\nu_cm_s = -0.01\nprofile = \"uniform\"\n[initial]\nkind = \"step\"\n";
const SCENE: &str = include_str!("../scenes/demo.toml");
const MODEL_JSON: &str = include_str!("../figures/paper_run/model.json");

/// Bytes that make numbers, separators and structure: edits with them
/// reach past the first syntax check more often than arbitrary bytes.
fn byte() -> impl Strategy<Value = u8> {
    prop_oneof![
        3 => proptest::sample::select(b"0123456789.-+eE,;: \n\t#\"'[]{}=_xyzcts".to_vec()),
        1 => any::<u8>(),
    ]
}

/// `base` with up to 8 random edits and possibly cut short.
fn mutated(base: &'static str) -> impl Strategy<Value = String> {
    (
        proptest::collection::vec((any::<prop::sample::Index>(), 0u8..3, byte()), 0..8),
        proptest::option::of(any::<prop::sample::Index>()),
    )
        .prop_map(move |(edits, cut)| {
            let mut b = base.as_bytes().to_vec();
            for (at, op, x) in edits {
                let k = at.index(b.len() + 1);
                match op {
                    0 if k < b.len() => {
                        b.remove(k);
                    }
                    1 => b.insert(k.min(b.len()), x),
                    _ if k < b.len() => b[k] = x,
                    _ => {}
                }
            }
            if let Some(c) = cut {
                b.truncate(c.index(b.len() + 1));
            }
            String::from_utf8_lossy(&b).into_owned()
        })
}

/// Runs `f` and fails if it takes more than a second.
fn quick<T>(what: &str, f: impl FnOnce() -> T) -> T {
    let t = Instant::now();
    let v = f();
    assert!(
        t.elapsed() < Duration::from_secs(1),
        "{what} took {:?}",
        t.elapsed()
    );
    v
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn profile_csv(text in mutated(PROFILES)) {
        quick("profiles", || {
            if let Ok(p) = kiln_pde::file::Profiles::parse(&text, "p.csv") {
                let _ = kiln_fits::data::SliceData::from_profiles(&p, None);
            }
        });
    }

    #[test]
    fn lammps_dump(text in mutated(DUMP)) {
        quick("dump", || {
            if let Ok(s) = kiln_fits::dump::parse(&text, "z") {
                let lay = kiln_fits::dump::Layout { z_min: 0.0, length: 4.0, slices: 2, small_type: 2 };
                let _ = kiln_fits::dump::profiles(&s, &lay);
            }
        });
    }

    #[test]
    fn model_file(text in mutated(MODEL)) {
        quick("model file", || {
            let _ = kiln_pde::file::ModelFile::parse(&text, Path::new("."), "m.toml");
        });
    }

    #[test]
    fn scene_file(text in mutated(SCENE)) {
        quick("scene", || {
            let _ = kiln_dem::Scene::from_toml(&text, "scene.toml");
        });
    }
}

proptest! {
    // model.json is long: fewer cases, each a full read with its checks
    #![proptest_config(ProptestConfig { cases: 100, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn model_json(text in mutated(MODEL_JSON)) {
        quick("model.json", || {
            let _ = kiln_pipeline::model::ReducedModel::from_json(&text, "model.json");
        });
    }
}

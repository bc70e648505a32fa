//! The sweep file and the scene of each point.

use std::path::Path;

use kiln_dem::Scene;
use serde::{Deserialize, Serialize};

use crate::error::Result;
use crate::input;

/// The sweep file.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// "demo" or a scene path.
    pub scene: String,
    /// The swept parameter.
    pub parameter: Parameter,
    /// Its values.
    pub values: Vec<f64>,
    /// Override of the scene's duration.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration_s: Option<f64>,
    /// Override of the scene's duration in drum revolutions: each point
    /// runs `duration_revolutions * 60 / omega_rpm` s, so that a sweep over
    /// Omega measures every point on the same number of turns (the
    /// campaign's fixed window of 5). Not with `duration_s`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration_revolutions: Option<f64>,
    /// Derive each point's time step from its own shortest contact time,
    /// dt = t_c / steps_per_contact (the scene's `dt_s` dropped): a sweep
    /// over the density ratio shortens t_c with the lighter grains.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steps_per_contact: Option<f64>,
    /// Prediction horizon.
    #[serde(default = "default_until")]
    pub until_s: f64,
    /// Whether each point also gets its savings.csv and savings.svg.
    #[serde(default = "default_point_savings")]
    pub point_savings: bool,
    /// Parameters other than the swept one, set on the base scene for every
    /// point (a `[fixed]` table: `density_ratio = 1.0`, `mu = 0.15`), so that
    /// a trend at another setting needs no copy of the scene file.
    #[serde(default, skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub fixed: std::collections::BTreeMap<String, f64>,
}

fn default_point_savings() -> bool {
    true
}

fn default_until() -> f64 {
    600.0
}

/// The parameter a sweep varies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub enum Parameter {
    /// The first (small) species' friction coefficient.
    Mu,
    /// The drum's rotation speed, rpm.
    OmegaRpm,
    /// The first species' density over the second's, rho/rho_l.
    DensityRatio,
    /// The fraction of the drum the bed fills.
    FillFraction,
    /// The fill's random seed (an ensemble of realisations).
    Seed,
}

impl Parameter {
    /// Every parameter.
    pub const ALL: [Parameter; 5] = [
        Parameter::Mu,
        Parameter::OmegaRpm,
        Parameter::DensityRatio,
        Parameter::FillFraction,
        Parameter::Seed,
    ];

    /// The name in the sweep file.
    pub fn name(self) -> &'static str {
        match self {
            Parameter::Mu => "mu",
            Parameter::OmegaRpm => "omega_rpm",
            Parameter::DensityRatio => "density_ratio",
            Parameter::FillFraction => "fill_fraction",
            Parameter::Seed => "seed",
        }
    }

    /// The parameter as figures and pages name it, typeset with its unit.
    pub fn label(self) -> &'static str {
        match self {
            Parameter::Mu => "mu of the small particles",
            Parameter::OmegaRpm => "Omega (rpm)",
            Parameter::DensityRatio => "rho/rho_l",
            Parameter::FillFraction => "fill fraction",
            Parameter::Seed => "seed",
        }
    }

    /// The parameter's symbol in a formula (`D = a + b Omega`).
    pub fn symbol(self) -> &'static str {
        match self {
            Parameter::Mu => "mu",
            Parameter::OmegaRpm => "Omega",
            Parameter::DensityRatio => "rho/rho_l",
            Parameter::FillFraction => "fill fraction",
            Parameter::Seed => "seed",
        }
    }

    /// "per rpm", or "per unit of mu" where the parameter has no unit.
    pub fn per_unit(self) -> String {
        match self {
            Parameter::OmegaRpm => "per rpm".into(),
            p => format!("per unit of {}", p.symbol()),
        }
    }

    /// One value of the parameter as a legend names it (`Omega = 30 rpm`).
    pub fn value_label(self, v: f64) -> String {
        match self {
            Parameter::Mu => format!("mu = {v}"),
            Parameter::OmegaRpm => format!("Omega = {v} rpm"),
            Parameter::DensityRatio => format!("rho/rho_l = {v}"),
            Parameter::FillFraction => format!("fill fraction = {v}"),
            Parameter::Seed => format!("seed {v}"),
        }
    }

    /// Whether the points share one settled bed (the fill's particles do
    /// not change with the parameter).
    pub fn shares_settled_bed(self) -> bool {
        !matches!(self, Parameter::FillFraction | Parameter::Seed)
    }
}

impl std::fmt::Display for Parameter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl TryFrom<String> for Parameter {
    type Error = String;
    fn try_from(s: String) -> std::result::Result<Parameter, String> {
        Parameter::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| {
                format!(
                    "invalid `parameter` = {s}: allowed {}",
                    Parameter::ALL.map(|p| p.name()).join(" | ")
                )
            })
    }
}

impl From<Parameter> for String {
    fn from(p: Parameter) -> String {
        p.name().into()
    }
}

/// The base scene of a sweep file in folder `dir`, its `[fixed]` parameters set.
pub fn base_scene(sw: &SweepFile, dir: &Path) -> Result<Scene> {
    let sc = if sw.scene == "demo" {
        Scene::demo()
    } else {
        let p = dir.join(&sw.scene);
        Scene::read(&p)?
    };
    if sw.fixed.is_empty() {
        return Ok(sc);
    }
    let mut f = sc.file.clone();
    for (p, v) in fixed_parameters(sw)? {
        set_parameter(&mut f, p, v).map_err(|e| input(format!("in `[fixed]`: {e}")))?;
    }
    Scene::from_file(f).map_err(|e| input(format!("the sweep's `[fixed]` settings: {e}")))
}

/// The `[fixed]` table as parameters, checked: known names, not the swept one.
fn fixed_parameters(sw: &SweepFile) -> Result<Vec<(Parameter, f64)>> {
    sw.fixed
        .iter()
        .map(|(k, &v)| {
            let p =
                Parameter::try_from(k.clone()).map_err(|e| input(format!("in `[fixed]`: {e}")))?;
            if p == sw.parameter {
                return Err(input(format!(
                    "invalid `fixed.{k}`: {k} is the swept parameter; allowed any other of {}",
                    Parameter::ALL.map(|p| p.name()).join(" | ")
                )));
            }
            if !v.is_finite() {
                return Err(input(format!(
                    "invalid `fixed.{k}` = {v}: allowed a finite number"
                )));
            }
            Ok((p, v))
        })
        .collect()
}

/// The scene of one point.
pub fn point_scene(base: &Scene, sw: &SweepFile, v: f64) -> Result<Scene> {
    let mut f = base.file.clone();
    set_parameter(&mut f, sw.parameter, v)?;
    if let Some(n) = sw.steps_per_contact {
        f.time.dt_s = None;
        f.time.steps_per_contact = n;
    }
    let duration = match (sw.duration_s, sw.duration_revolutions) {
        (Some(d), _) => Some(d),
        (None, Some(n)) => Some(n * 60.0 / f.drum.omega_rpm),
        (None, None) => None,
    };
    if let Some(d) = duration {
        // the sweep's window: outputs after it are dropped, as the sweep asks
        let _ = f.set_duration(d);
    }
    Scene::from_file(f).map_err(|e| input(format!("sweep value {v} of `{}`: {e}", sw.parameter)))
}

/// Sets parameter `p` of a scene file to `v`.
fn set_parameter(f: &mut kiln_dem::scene::SceneFile, p: Parameter, v: f64) -> Result<()> {
    match p {
        Parameter::Mu => f.species[0].mu = v,
        Parameter::OmegaRpm => f.drum.omega_rpm = v,
        Parameter::DensityRatio => {
            let rho_l = f.species.get(1).map(|s| s.density_kg_m3).ok_or_else(|| {
                input("invalid `parameter` = density_ratio: the scene has one species".into())
            })?;
            f.species[0].density_kg_m3 = v * rho_l
        }
        Parameter::FillFraction => f.fill.fill_fraction = Some(v),
        Parameter::Seed => {
            if !(v.is_finite() && v >= 0.0 && v.fract() == 0.0 && v < 9.0e15) {
                return Err(input(format!(
                    "invalid sweep value `seed` = {v}: allowed a whole number >= 0"
                )));
            }
            f.fill.seed = v as u64
        }
    }
    Ok(())
}

/// Reads and checks a sweep file.
pub fn read_sweep(path: &Path) -> Result<SweepFile> {
    let text =
        std::fs::read_to_string(path).map_err(|e| input(format!("{}: {e}", path.display())))?;
    let sw: SweepFile = toml::from_str(&text)
        .map_err(|e| input(format!("{}: {}", path.display(), e.to_string().trim_end())))?;
    if sw.values.is_empty() {
        return Err(input(
            "invalid `values` = []: allowed at least one value".into(),
        ));
    }
    crate::check_until("until_s", sw.until_s).map_err(input)?;
    fixed_parameters(&sw)?;
    if let Some(n) = sw.duration_revolutions {
        if sw.duration_s.is_some() {
            return Err(input(format!(
                "{}: give `duration_s` or `duration_revolutions`, not both",
                path.display()
            )));
        }
        if !(n.is_finite() && n > 0.0 && n <= 1.0e4) {
            return Err(input(format!(
                "invalid `duration_revolutions` = {n}: allowed 0 < n <= 10000"
            )));
        }
    }
    Ok(sw)
}

/// One of `n` machines' share of a sweep's points: those k with k % n == i.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This machine, 0 <= i < n.
    pub i: usize,
    /// Machines.
    pub n: usize,
}

impl Default for Shard {
    fn default() -> Shard {
        Shard { i: 0, n: 1 }
    }
}

impl std::str::FromStr for Shard {
    type Err = String;
    /// Parses `i/n`.
    fn from_str(s: &str) -> std::result::Result<Shard, String> {
        let bad = || format!("invalid `--shard` = {s}: allowed i/n with 0 <= i < n");
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let (i, n): (usize, usize) = (
            i.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if n == 0 || i >= n {
            return Err(bad());
        }
        Ok(Shard { i, n })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parameters_and_shards_parse_or_name_what_is_allowed() {
        for p in Parameter::ALL {
            assert_eq!(Parameter::try_from(p.name().to_string()), Ok(p));
        }
        let e = Parameter::try_from("speed".to_string()).unwrap_err();
        assert!(
            e.contains("`parameter` = speed") && e.contains("omega_rpm"),
            "{e}"
        );
        assert_eq!("1/3".parse::<Shard>(), Ok(Shard { i: 1, n: 3 }));
        for bad in ["3/3", "0/0", "1", "a/b", "-1/2"] {
            let e = bad.parse::<Shard>().unwrap_err();
            assert!(e.contains("--shard"), "{bad}: {e}");
        }
        let sw: SweepFile =
            toml::from_str("scene = \"demo\"\nparameter = \"seed\"\nvalues = [1.0]\n").unwrap();
        assert_eq!(sw.parameter, Parameter::Seed);
        assert!(!sw.parameter.shares_settled_bed());
        let e =
            toml::from_str::<SweepFile>("scene = \"demo\"\nparameter = \"x\"\nvalues = [1.0]\n")
                .unwrap_err()
                .to_string();
        assert!(e.contains("invalid `parameter` = x"), "{e}");
    }

    #[test]
    fn a_window_in_revolutions_gives_each_speed_the_same_turns() {
        let dir = std::env::temp_dir().join(format!("kiln-sweep-rev-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = |extra: &str| {
            let p = dir.join("s.toml");
            std::fs::write(
                &p,
                format!(
                    "scene = \"demo\"\nparameter = \"omega_rpm\"\nvalues = [7.5, 45.0]\n{extra}"
                ),
            )
            .unwrap();
            read_sweep(&p)
        };
        let sw = file("duration_revolutions = 0.5\n").unwrap();
        let base = Scene::demo();
        for (w, t) in [(7.5, 4.0), (45.0, 2.0 / 3.0)] {
            let sc = point_scene(&base, &sw, w).unwrap();
            assert!(
                (sc.duration_s - t).abs() < 1e-12,
                "{w} rpm: {}",
                sc.duration_s
            );
        }
        for (bad, says) in [
            (
                "duration_revolutions = 0.0\n",
                "invalid `duration_revolutions` = 0",
            ),
            ("duration_revolutions = -5.0\n", "allowed 0 < n <= 10000"),
            (
                "duration_s = 20.0\nduration_revolutions = 5.0\n",
                "not both",
            ),
        ] {
            let e = file(bad).unwrap_err().to_string();
            assert!(e.contains(says), "{bad}: {e}");
        }
        // dt from each point's contact time: shorter for the lighter grains
        let sw = file("steps_per_contact = 13.0\n[fixed]\ndensity_ratio = 0.5\n").unwrap();
        let b = base_scene(&sw, &dir).unwrap();
        let (slow, fast) = (
            point_scene(&b, &sw, 7.5).unwrap(),
            point_scene(&b, &sw, 45.0).unwrap(),
        );
        assert!(slow.file.time.dt_s.is_none() && slow.file.time.steps_per_contact == 13.0);
        assert_eq!(slow.dt_s, fast.dt_s);
        let sw = file("steps_per_contact = 5.0\n").unwrap();
        let e = point_scene(&b, &sw, 15.0).unwrap_err().to_string();
        assert!(
            e.contains("time.steps_per_contact") && e.contains("10 or more"),
            "{e}"
        );
        // the Omega trend's setting, fixed on the base scene for every point
        let sw = file("[fixed]\ndensity_ratio = 1.0\nmu = 0.15\n").unwrap();
        let b = base_scene(&sw, &dir).unwrap();
        let sp = &b.file.species;
        assert_eq!((sp[0].density_kg_m3, sp[0].mu), (sp[1].density_kg_m3, 0.15));
        let sc = point_scene(&b, &sw, 45.0).unwrap();
        assert_eq!(
            (sc.file.drum.omega_rpm, sc.file.species[0].mu),
            (45.0, 0.15)
        );
        // a trend's second seed (docs/campaign.md): the fill's seed fixed on
        // the base scene, so the shared settled bed is that realisation's
        let sw = file("[fixed]\nseed = 2.0\n").unwrap();
        let b = base_scene(&sw, &dir).unwrap();
        assert_eq!(b.file.fill.seed, 2);
        assert_eq!(point_scene(&b, &sw, 45.0).unwrap().file.fill.seed, 2);
        let sw = file("[fixed]\nseed = 2.5\n").unwrap();
        let e = base_scene(&sw, &dir).unwrap_err().to_string();
        assert!(
            e.contains("in `[fixed]`") && e.contains("`seed` = 2.5") && e.contains("whole number"),
            "{e}"
        );
        for (bad, says) in [
            (
                "[fixed]\nomega_rpm = 30.0\n",
                "invalid `fixed.omega_rpm`: omega_rpm is the swept parameter",
            ),
            (
                "[fixed]\nfriction = 0.1\n",
                "in `[fixed]`: invalid `parameter` = friction",
            ),
        ] {
            let e = file(bad).unwrap_err().to_string();
            assert!(e.contains(says), "{bad}: {e}");
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn the_paper_scene_at_half_the_density_steps_at_a_thirteenth_of_its_contact_time() {
        // issue 19: rho/rho_l = 0.5 needs dt = 3.2e-6 s (t_c = 4.2e-5 s)
        let dir = std::env::temp_dir().join(format!("kiln-sweep-dt-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("rho.toml");
        let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes/paper.toml");
        std::fs::write(
            &p,
            format!("scene = {scene:?}\nparameter = \"density_ratio\"\nvalues = [0.5, 2.0]\nsteps_per_contact = 13.0\n"),
        )
        .unwrap();
        let sw = read_sweep(&p).unwrap();
        let b = base_scene(&sw, &dir).unwrap();
        let dt = |v: f64| point_scene(&b, &sw, v).unwrap().dt_s;
        assert!((dt(0.5) - 3.2e-6).abs() < 0.05e-6, "{}", dt(0.5));
        assert!(dt(2.0) > dt(0.5));
        let _ = std::fs::remove_dir_all(&dir);
    }
}

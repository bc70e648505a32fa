//! The campaign's trends as points, each with sigma(ln D) from the scatter
//! between seeds (see the module above), read from the collected sweep
//! folders `seeds/`, `mu/`, `omega/`, `rho/` (and a trend's further seeds
//! in `mu_seed2/` and so on).

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::checked::PointCheck;
use super::core::{latest_core, CoreFraction};
use crate::error::Result;
use crate::input;
use crate::model::ReducedModel;
use crate::run_dir::{file, RunDir, RunRecord};
use crate::sweep::collect::{read_micro, MicroProfile, TrendRow};
use crate::sweep::file::{read_sweep, Parameter};
use crate::sweep::trends_file::TrendsFile;

/// The scatter of D between realisations of the reference point (stage 0).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Scatter {
    /// Realisations.
    pub seeds: usize,
    /// Their mean D, cm^2/s.
    pub d_mean_cm2_s: f64,
    /// Their standard deviation over the mean: sigma(ln D) of one run.
    pub relative_sd: f64,
}

/// One point of a trend.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TrendPoint {
    /// The parameter's value.
    pub value: f64,
    /// Constant D (FV, t0 free, on the point's 5 revolutions), cm^2/s; the
    /// mean over realisations where there are several.
    pub d_cm2_s: f64,
    /// sigma(ln D) from the scatter between seeds, NaN without stage 0.
    pub sigma_ln_d: f64,
    /// Realisations averaged.
    pub realisations: usize,
    /// D of the constant+exchange candidate (the drift taken out), cm^2/s.
    pub d_exchange_cm2_s: f64,
    /// Its exchange-drift amplitude u, cm/s.
    pub u_exchange_cm_s: f64,
    /// u's standard error from the fit (over sqrt(n) for a mean), cm/s.
    pub u_exchange_stderr_cm_s: f64,
    /// The largest |v| of the microscopic drift over the slices, cm/s.
    pub v_micro_peak_cm_s: f64,
    /// Delta D_m = max D_m(large) - max D_m(small), cm^2/s.
    pub delta_dm_cm2_s: f64,
    /// Whole-drum radial segregation q at the end of the run.
    pub q_final: f64,
    /// The radial core of the latest interface section.
    pub core: Option<CoreFraction>,
    /// D_m(z) and v(z) of all particles, the mean over the realisations
    /// with its standard error (micro.csv; Figs. micro_1, micro_3).
    #[serde(skip)]
    pub micro: Option<MicroProfile>,
    /// Where it comes from (`mu/point_000`, or `seeds/` for the reference).
    pub from: String,
}

impl TrendPoint {
    /// The point as a sweep's trends row, its D error from the scatter
    /// between seeds (for the figures a collected sweep draws).
    pub fn to_row(&self) -> TrendRow {
        TrendRow {
            value: self.value,
            d_cm2_s: self.d_cm2_s,
            d_stderr_cm2_s: self.d_cm2_s * self.sigma_ln_d,
            t0_s: f64::NAN,
            d_norm_cm2_s: f64::NAN,
            q_final: self.q_final,
            angle_central_deg: f64::NAN,
            d_bootstrap_stderr_cm2_s: f64::NAN,
            selected: crate::model::CandidateName::Constant,
            u_exchange_cm_s: self.u_exchange_cm_s,
            u_exchange_stderr_cm_s: self.u_exchange_stderr_cm_s,
            d_exchange_cm2_s: self.d_exchange_cm2_s,
            v_micro_peak_cm_s: self.v_micro_peak_cm_s,
            delta_dm_cm2_s: self.delta_dm_cm2_s,
            h_d_cm: f64::NAN,
        }
    }
}

/// The stage-0 scene's settings that the trends vary.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Setting {
    mu: f64,
    density_ratio: f64,
    omega_rpm: f64,
}

impl Setting {
    fn of(rec: &RunRecord) -> Option<Setting> {
        let s = &rec.scene;
        let (a, b) = (s.species.first()?, s.species.get(1)?);
        Some(Setting {
            mu: a.mu,
            density_ratio: a.density_kg_m3 / b.density_kg_m3,
            omega_rpm: s.drum.omega_rpm,
        })
    }

    fn get(self, p: Parameter) -> f64 {
        match p {
            Parameter::Mu => self.mu,
            Parameter::DensityRatio => self.density_ratio,
            Parameter::OmegaRpm => self.omega_rpm,
            Parameter::FillFraction | Parameter::Seed => f64::NAN,
        }
    }

    /// Whether `self` and `o` agree in everything but `p`.
    fn matches_but(self, o: Setting, p: Parameter) -> bool {
        let same = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0);
        [Parameter::Mu, Parameter::DensityRatio, Parameter::OmegaRpm]
            .into_iter()
            .filter(|&q| q != p)
            .all(|q| same(self.get(q), o.get(q)))
    }
}

/// The campaign's folders, read.
#[derive(Debug, Clone, Default)]
pub struct Campaign {
    /// Stage 0's scatter, None before `seeds/` is collected.
    pub scatter: Option<Scatter>,
    /// D(mu) by the small grains' friction, sorted; None before `mu/`.
    pub mu: Option<Vec<TrendPoint>>,
    /// D(Omega), sorted; None before `omega/`.
    pub omega: Option<Vec<TrendPoint>>,
    /// D(rho/rho_l), sorted; None before `rho/`.
    pub rho: Option<Vec<TrendPoint>>,
    /// What was read and assumed, in words.
    pub notes: Vec<String>,
    /// Every realisation read, with its flow and window (stage 0's first).
    pub checks: Vec<PointCheck>,
}

fn nan_mean(v: impl Iterator<Item = f64>) -> f64 {
    let v: Vec<f64> = v.filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        f64::NAN
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

/// A collected sweep folder: its trends.json rows with their point folders.
struct Folder {
    parameter: Parameter,
    ensemble: Option<crate::sweep::trends_file::EnsembleRecord>,
    rows: Vec<Row>,
    setting: Option<Setting>,
    checks: Vec<PointCheck>,
}

fn read_folder(dir: &Path, name: &str) -> Result<Option<Folder>> {
    let d = dir.join(name);
    if !d.is_dir() {
        return Ok(None);
    }
    let tf = TrendsFile::read(&d)?;
    let sw = read_sweep(&d.join("sweep.toml"))?;
    let mut rows = vec![];
    let mut setting = None;
    let mut checks = vec![];
    for r in tf.rows {
        let k = sw.values.iter().position(|&v| v == r.value);
        let point = k.map(|k| format!("point_{k:03}")).unwrap_or_default();
        let pd = d.join(&point);
        let rec = k.and_then(|_| RunRecord::read(&RunDir::new(&pd)).ok());
        let core = rec.as_ref().and_then(|rec| {
            let small = rec.scene.species.first()?.name.clone();
            latest_core(&pd, &small, rec.scene.drum.omega_rpm)
        });
        if setting.is_none() {
            setting = rec.as_ref().and_then(Setting::of);
        }
        if let Some(rec) = &rec {
            let growth = ReducedModel::read(&pd.join(file::MODEL))
                .ok()
                .and_then(|m| m.selection.and_then(|s| s.growth_at_end));
            checks.push(PointCheck::of(name, &point, &r, rec, growth));
        }
        let micro = match k {
            Some(_) => read_micro(&pd.join(file::MICRO))?.map(|m| m.0),
            None => None,
        };
        rows.push((r, format!("{name}/{point}"), core, micro));
    }
    Ok(Some(Folder {
        parameter: tf.parameter,
        ensemble: tf.fits.ensemble,
        rows,
        setting,
        checks,
    }))
}

impl Campaign {
    /// Reads `dir`'s `seeds/`, `mu/`, `omega/` and `rho/` (each optional).
    pub fn read(dir: &Path) -> Result<Campaign> {
        if !dir.is_dir() {
            return Err(input(format!(
                "{}: not a folder (the campaign's folder holds seeds/, mu/, omega/, rho/)",
                dir.display()
            )));
        }
        let mut c = Campaign::default();
        let seeds = read_folder(dir, "seeds")?;
        let mut reference: Option<(Setting, TrendPoint)> = None;
        if let Some(f) = &seeds {
            expect_parameter(f, "seeds", Parameter::Seed)?;
            c.checks.extend(f.checks.iter().cloned());
            // the scatter `kiln sweep --collect` measured over the seeds
            if let Some(e) = f.ensemble.as_ref().filter(|e| e.seeds >= 2) {
                let s = Scatter {
                    seeds: e.seeds,
                    d_mean_cm2_s: e.d_mean_cm2_s,
                    relative_sd: e.d_sd_cm2_s / e.d_mean_cm2_s,
                };
                c.notes.push(format!(
                    "stage 0: {} realisations of the reference point (seeds/), D = {:.5} cm^2/s, scatter {:.1} %: each point's sigma(ln D) is {:.3} per seed",
                    s.seeds,
                    s.d_mean_cm2_s,
                    100.0 * s.relative_sd,
                    s.relative_sd
                ));
                if let Some(set) = f.setting {
                    let all: Vec<&Row> = f.rows.iter().collect();
                    let mut p = mean_point(f64::NAN, &all, s.relative_sd);
                    p.from = "seeds/ (their mean)".into();
                    reference = Some((set, p));
                }
                c.scatter = Some(s);
            } else {
                c.notes.push(
                    "stage 0: seeds/ has fewer than 2 realisations: no scatter, every criterion that needs an error is pending".into(),
                );
            }
        }
        let s = c
            .scatter
            .as_ref()
            .map(|s| s.relative_sd)
            .unwrap_or(f64::NAN);
        for (name, p) in [
            ("mu", Parameter::Mu),
            ("omega", Parameter::OmegaRpm),
            ("rho", Parameter::DensityRatio),
        ] {
            let Some(f) = read_trend(dir, name, p)? else {
                continue;
            };
            c.checks.extend(f.checks.iter().cloned());
            let mut pts = group(&f, s);
            if let (Some((rs, rp)), Some(fs)) = (&reference, f.setting) {
                let v = rs.get(p);
                if rs.matches_but(fs, p) && !pts.iter().any(|q| q.value == v) {
                    let mut rp = rp.clone();
                    rp.value = v;
                    c.notes.push(format!(
                        "{name}: the reference point {} is the mean of stage 0's {} realisations",
                        p.value_label(v),
                        rp.realisations
                    ));
                    pts.push(rp);
                }
            }
            pts.sort_by(|a, b| a.value.total_cmp(&b.value));
            match p {
                Parameter::Mu => c.mu = Some(pts),
                Parameter::OmegaRpm => c.omega = Some(pts),
                _ => c.rho = Some(pts),
            }
        }
        Ok(c)
    }
}

/// A trend's folder `name/` and its further seeds `name_seed2/`,
/// `name_seed3/`, ... (sweep folders of the same values with `[fixed] seed`),
/// their rows together: [`group`] averages the realisations of a value.
fn read_trend(dir: &Path, name: &str, p: Parameter) -> Result<Option<Folder>> {
    let Some(mut f) = read_folder(dir, name)? else {
        return Ok(None);
    };
    expect_parameter(&f, name, p)?;
    let prefix = format!("{name}_seed");
    let mut more: Vec<String> = std::fs::read_dir(dir)
        .map_err(|e| input(format!("reading {}: {e}", dir.display())))?
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| {
            n.strip_prefix(&prefix)
                .is_some_and(|k| !k.is_empty() && k.bytes().all(|b| b.is_ascii_digit()))
        })
        .collect();
    more.sort();
    for m in more {
        if let Some(g) = read_folder(dir, &m)? {
            expect_parameter(&g, &m, p)?;
            f.rows.extend(g.rows);
            f.checks.extend(g.checks);
        }
    }
    Ok(Some(f))
}

fn expect_parameter(f: &Folder, name: &str, p: Parameter) -> Result<()> {
    if f.parameter == p {
        Ok(())
    } else {
        Err(input(format!(
            "{name}/trends.json: `parameter` = {}, expected {p} in the campaign's {name}/ folder",
            f.parameter
        )))
    }
}

/// A trends row with its point folder, the core of its latest section and
/// its D_m(z), v(z).
type Row = (TrendRow, String, Option<CoreFraction>, Option<MicroProfile>);

/// The mean of the rows `of` as one point at `value`, sigma(ln D) = s / sqrt(n).
fn mean_point(value: f64, of: &[&Row], s: f64) -> TrendPoint {
    let n = of.len() as f64;
    let m = |g: fn(&TrendRow) -> f64| nan_mean(of.iter().map(|r| g(&r.0)));
    TrendPoint {
        value,
        d_cm2_s: m(|r| r.d_cm2_s),
        sigma_ln_d: s / n.sqrt(),
        realisations: of.len(),
        d_exchange_cm2_s: m(|r| r.d_exchange_cm2_s),
        u_exchange_cm_s: m(|r| r.u_exchange_cm_s),
        u_exchange_stderr_cm_s: m(|r| r.u_exchange_stderr_cm_s) / n.sqrt(),
        v_micro_peak_cm_s: m(|r| r.v_micro_peak_cm_s),
        delta_dm_cm2_s: m(|r| r.delta_dm_cm2_s),
        q_final: m(|r| r.q_final),
        core: CoreFraction::mean(&of.iter().map(|r| r.2).collect::<Vec<_>>()),
        micro: MicroProfile::mean(&of.iter().filter_map(|r| r.3.as_ref()).collect::<Vec<_>>()),
        from: of
            .iter()
            .map(|r| r.1.as_str())
            .collect::<Vec<_>>()
            .join(", "),
    }
}

/// The rows of one folder as points, realisations of one value averaged.
fn group(f: &Folder, s: f64) -> Vec<TrendPoint> {
    let mut values: Vec<f64> = f.rows.iter().map(|r| r.0.value).collect();
    values.sort_by(f64::total_cmp);
    values.dedup();
    values
        .into_iter()
        .map(|v| {
            let of: Vec<&Row> = f.rows.iter().filter(|r| r.0.value == v).collect();
            mean_point(v, &of, s)
        })
        .collect()
}

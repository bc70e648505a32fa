//! Held values from reference runs (`kiln fit --out DIR --hold-from
//! FILE`): a CSV whose header names parameters in file units and whose
//! rows are the values of reference runs of the same scene, e.g. the
//! counter-flux each realisation's 0-50 s fit found,
//!
//! ```text
//! tau_s,u_inf_cm_s
//! 21.0,-0.061
//! 20.2,-0.061
//! ```
//!
//! The fit holds their means, `theta_held = (1/K) sum_k theta_k`. Resample
//! `r` of the chosen candidate's bootstrap holds a draw of what a new run
//! of the same scene would have ([`HeldReferences::predictive_draws`]), so
//! that the prediction's interval carries the scatter between runs beside
//! the new data's noise. With the p held parameters mapped onto the real
//! line (`y = ln tau`, a drift as it is: [`fv::held::to_free`]) and taken
//! as normal with unknown mean and covariance, a new run's `y` follows the
//! posterior predictive of K runs (Jeffreys prior; Gelman et al., Bayesian
//! Data Analysis, sect. 3.6), a multivariate Student t:
//!
//! ```text
//! y_new ~ t_nu( ybar, (1 + 1/K) (K - 1) / nu  S ),   nu = K - p,
//! ```
//!
//! `ybar` and `S` the rows' mean and covariance (divisor K - 1). Its 95 %
//! region holds a new run 95 % of the time; the K rows themselves, held in
//! turn, span only their own range, which holds a new run with
//! probability (K - 1)/(K + 1) (71 % for six runs). With K <= p the
//! parameters are drawn independently (nu = K - 1, their correlation left
//! out).

use std::path::Path;

use kiln_fits::fv;
use serde::{Deserialize, Serialize};

use crate::error::Result;

/// The fewest reference rows: a mean and a scatter need two.
pub const MIN_ROWS: usize = 2;

/// The reference runs' values (file units), as model.json records them.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct HeldReferences {
    /// Where they were read from.
    pub file: String,
    /// The parameters, in file units (`tau_s`, `u_inf_cm_s`, ...).
    pub names: Vec<String>,
    /// One row per reference run, in the order of `names`.
    pub rows: Vec<Vec<f64>>,
}

impl HeldReferences {
    /// Reads FILE; every problem is an input error naming the file, the
    /// line and what is allowed.
    pub fn read(path: &Path) -> Result<HeldReferences> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| crate::input(format!("reading {}: {e}", path.display())))?;
        HeldReferences::parse(&text, &path.display().to_string())
    }

    /// Parses the CSV text (`#` starts a comment; blank lines are skipped).
    pub fn parse(text: &str, file: &str) -> Result<HeldReferences> {
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.split('#').next().unwrap_or("").trim()))
            .filter(|(_, l)| !l.is_empty());
        let (_, header) = lines.next().ok_or_else(|| {
            crate::input(format!(
                "{file}: empty: allowed a header of parameter names (tau_s,u_inf_cm_s) and rows of values"
            ))
        })?;
        let names: Vec<String> = header.split(',').map(|s| s.trim().to_string()).collect();
        for (k, n) in names.iter().enumerate() {
            if fv::held::parse_name_cm(n).is_none() {
                return Err(crate::input(format!(
                    "{file}: header column {} `{n}`: allowed {}, or a drift in proportion to D: {}",
                    k + 1,
                    fv::FvParameter::NAMES_CM,
                    fv::held::PER_D_NAMES_CM
                )));
            }
            if names[..k].contains(n) {
                return Err(crate::input(format!(
                    "{file}: header column {} `{n}` appears twice: allowed once",
                    k + 1
                )));
            }
        }
        let mut rows = vec![];
        for (line, l) in lines {
            let v: Vec<&str> = l.split(',').map(str::trim).collect();
            if v.len() != names.len() {
                return Err(crate::input(format!(
                    "{file}: line {line}: {} values: allowed {} ({})",
                    v.len(),
                    names.len(),
                    names.join(",")
                )));
            }
            let mut row = vec![];
            for (x, n) in v.iter().zip(&names) {
                let x: f64 = x.parse().map_err(|_| {
                    crate::input(format!(
                        "{file}: line {line}: `{n}` = `{x}` is not a number"
                    ))
                })?;
                row.push(x);
            }
            rows.push(row);
        }
        let r = HeldReferences {
            file: file.to_string(),
            names,
            rows,
        };
        if r.rows.len() < MIN_ROWS {
            return Err(crate::input(format!(
                "{file}: {} rows of values: allowed at least {MIN_ROWS} (one per reference run)",
                r.rows.len()
            )));
        }
        // every row, and so the mean, must be a valid hold
        for k in 0..r.rows.len() {
            r.row(k)
                .map_err(|e| crate::input(format!("{file}: row {}: {}", k + 1, words(e))))?;
        }
        Ok(r)
    }

    /// Row `k` as holds (SI).
    pub fn row(&self, k: usize) -> std::result::Result<fv::Held, kiln_fits::FitError> {
        let pairs: Vec<(String, f64)> = self
            .names
            .iter()
            .cloned()
            .zip(self.rows[k].iter().copied())
            .collect();
        fv::Held::from_cm(&pairs)
    }

    /// Every row as holds (SI).
    pub fn rows_held(&self) -> Result<Vec<fv::Held>> {
        (0..self.rows.len())
            .map(|k| {
                self.row(k)
                    .map_err(|e| crate::input(format!("{}: {e}", self.file)))
            })
            .collect()
    }

    /// The rows' means as holds (SI): what the fit holds.
    pub fn mean(&self) -> Result<fv::Held> {
        let n = self.rows.len() as f64;
        let pairs: Vec<(String, f64)> = self
            .names
            .iter()
            .enumerate()
            .map(|(j, name)| {
                (
                    name.clone(),
                    self.rows.iter().map(|r| r[j]).sum::<f64>() / n,
                )
            })
            .collect();
        fv::Held::from_cm(&pairs).map_err(|e| crate::input(format!("{}: {}", self.file, words(e))))
    }

    /// `n` draws of the values a new run of the same scene would have
    /// (the Student t of the module's doc), as holds (SI), from `seed`:
    /// the same draws on every machine and any number of threads.
    pub fn predictive_draws(&self, n: usize, seed: u64) -> Result<Vec<fv::Held>> {
        let (k, p) = (self.rows.len(), self.names.len());
        let params: Vec<(fv::FvParameter, bool)> = self
            .names
            .iter()
            .map(|name| {
                fv::held::parse_name_cm(name).ok_or_else(|| {
                    crate::input(format!("{}: unknown parameter `{name}`", self.file))
                })
            })
            .collect::<Result<_>>()?;
        let free = |j: usize, v: f64| match params[j] {
            (q, false) => fv::held::to_free(q, v),
            (_, true) => v,
        };
        let y: Vec<Vec<f64>> = self
            .rows
            .iter()
            .map(|row| row.iter().enumerate().map(|(j, &v)| free(j, v)).collect())
            .collect();
        let mean: Vec<f64> = (0..p)
            .map(|j| y.iter().map(|r| r[j]).sum::<f64>() / k as f64)
            .collect();
        let mut cov = vec![vec![0.0; p]; p];
        for (a, row) in cov.iter_mut().enumerate() {
            for (b, c) in row.iter_mut().enumerate() {
                *c = y
                    .iter()
                    .map(|r| (r[a] - mean[a]) * (r[b] - mean[b]))
                    .sum::<f64>()
                    / (k - 1) as f64;
            }
        }
        let nu = if k > p {
            k - p
        } else {
            // too few runs for a covariance: each parameter on its own
            for (a, row) in cov.iter_mut().enumerate() {
                for (b, c) in row.iter_mut().enumerate() {
                    if a != b {
                        *c = 0.0;
                    }
                }
            }
            k - 1
        };
        let scale = (1.0 + 1.0 / k as f64) * (k - 1) as f64 / nu as f64;
        let l = cholesky(&cov);
        let mut rng = kiln_fits::uncertainty::SplitMix64(seed);
        (0..n)
            .map(|_| {
                let z: Vec<f64> = (0..p).map(|_| rng.normal()).collect();
                let w: f64 = (0..nu).map(|_| rng.normal().powi(2)).sum();
                let t = (scale * nu as f64 / w.max(1e-300)).sqrt();
                let pairs: Vec<(String, f64)> = (0..p)
                    .map(|a| {
                        let ya = mean[a] + t * (0..=a).map(|b| l[a][b] * z[b]).sum::<f64>();
                        let v = match params[a] {
                            (q, false) => fv::held::from_free(q, ya),
                            (_, true) => ya,
                        };
                        (self.names[a].clone(), v)
                    })
                    .collect();
                fv::Held::from_cm(&pairs)
                    .map_err(|e| crate::input(format!("{}: a draw: {}", self.file, words(e))))
            })
            .collect()
    }

    /// `6 reference runs' tau_s, u_inf_cm_s (refs.csv)`, for reports.
    pub fn words(&self) -> String {
        format!(
            "{} reference runs' {} ({})",
            self.rows.len(),
            self.names.join(", "),
            self.file
        )
    }
}

/// The lower triangle `L` of `S = L L^T` for a covariance `S`; a
/// direction in which the rows do not vary (a pivot at or below 1e-12 of
/// its diagonal: every run the same) gets a zero column, so that draws
/// keep the common value there.
fn cholesky(s: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let p = s.len();
    let mut l = vec![vec![0.0; p]; p];
    for j in 0..p {
        let d = s[j][j] - (0..j).map(|k| l[j][k] * l[j][k]).sum::<f64>();
        if s[j][j] <= 0.0 || d <= 1e-12 * s[j][j] {
            continue;
        }
        l[j][j] = d.sqrt();
        for i in j + 1..p {
            l[i][j] = (s[i][j] - (0..j).map(|k| l[i][k] * l[j][k]).sum::<f64>()) / l[j][j];
        }
    }
    l
}

/// A hold's error without kiln-fits' `data:` prefix.
fn words(e: kiln_fits::FitError) -> String {
    match e {
        kiln_fits::FitError::Data(m) => m,
        e => e.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn references_hold_their_mean_and_each_row() {
        let r = HeldReferences::parse(
            "# seeds 1 and 2\ntau_s, u_inf_cm_s\n20, -0.06\n\n22,-0.08 # seed 2\n",
            "refs.csv",
        )
        .unwrap();
        assert_eq!(r.rows, vec![vec![20.0, -0.06], vec![22.0, -0.08]]);
        let m = r.mean().unwrap();
        assert_eq!(m.value(fv::FvParameter::Tau), Some(21.0));
        assert!((m.value(fv::FvParameter::DriftInf).unwrap() + 7e-4).abs() < 1e-15);
        let rows = r.rows_held().unwrap();
        assert_eq!(rows[1].value(fv::FvParameter::Tau), Some(22.0));
        assert!(r.words().starts_with("2 reference runs' tau_s, u_inf_cm_s"));
    }

    /// The 2.5 and 97.5 percentiles of `v`.
    fn central_95(mut v: Vec<f64>) -> (f64, f64) {
        v.sort_by(f64::total_cmp);
        let at = |f: f64| v[(f * (v.len() - 1) as f64).round() as usize];
        (at(0.025), at(0.975))
    }

    /// Regression: the bootstrap held the K reference rows in turn, so that
    /// the interval spanned their range, which holds a new run (K-1)/(K+1)
    /// of the time; on the paper scene's leave-one-out (six references) it
    /// held the left-out realisation's mixing index on four of seven.
    #[test]
    fn the_draws_hold_a_new_run_95_percent_of_the_time_where_the_rows_range_does_not() {
        let mut rng = kiln_fits::uncertainty::SplitMix64(7);
        let (trials, k) = (1000, 6);
        let (mut drawn, mut range) = (0, 0);
        for trial in 0..trials {
            // K references and one new run of the same population
            let runs: Vec<f64> = (0..=k).map(|_| -0.066 + 0.01 * rng.normal()).collect();
            let (refs, new) = (&runs[..k], runs[k]);
            let r = HeldReferences {
                file: "refs.csv".into(),
                names: vec!["u_inf_cm_s".into()],
                rows: refs.iter().map(|&u| vec![u]).collect(),
            };
            let u: Vec<f64> = r
                .predictive_draws(1000, trial)
                .unwrap()
                .iter()
                .map(|h| h.value(fv::FvParameter::DriftInf).unwrap() * 100.0)
                .collect();
            let (lo, hi) = central_95(u);
            drawn += usize::from(lo <= new && new <= hi);
            let (min, max) = refs
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                    (a.min(x), b.max(x))
                });
            range += usize::from(min <= new && new <= max);
        }
        let (drawn, range) = (drawn as f64 / trials as f64, range as f64 / trials as f64);
        assert!((0.93..=0.97).contains(&drawn), "draws hold {drawn}");
        // (K-1)/(K+1) = 0.71
        assert!(
            (0.65..=0.78).contains(&range),
            "the rows' range holds {range}"
        );
    }

    #[test]
    fn draws_stay_in_range_keep_the_correlation_and_a_common_value() {
        // tau and u_inf move together in the runs; t0 is the same in all
        let r = HeldReferences::parse(
            "tau_s,u_inf_cm_s,t0_s\n12,-0.05,0.1\n20,-0.066,0.1\n31,-0.085,0.1\n18,-0.06,0.1\n25,-0.075,0.1\n",
            "refs.csv",
        )
        .unwrap();
        let d = r.predictive_draws(2000, 1).unwrap();
        let tau: Vec<f64> = d
            .iter()
            .map(|h| h.value(fv::FvParameter::Tau).unwrap())
            .collect();
        let u: Vec<f64> = d
            .iter()
            .map(|h| h.value(fv::FvParameter::DriftInf).unwrap())
            .collect();
        assert!(tau.iter().all(|&t| t.is_finite() && t > 0.0));
        assert!(d
            .iter()
            .all(|h| (h.value(fv::FvParameter::T0).unwrap() - 0.1).abs() < 1e-12));
        let (mt, mu) = (
            tau.iter().map(|t| t.ln()).sum::<f64>() / tau.len() as f64,
            u.iter().sum::<f64>() / u.len() as f64,
        );
        let cov: f64 = tau
            .iter()
            .zip(&u)
            .map(|(t, v)| (t.ln() - mt) * (v - mu))
            .sum();
        assert!(cov < 0.0, "{cov}");
        // the same seed, the same draws
        let words = |d: Vec<fv::Held>| d.iter().map(fv::Held::describe).collect::<Vec<_>>();
        assert_eq!(
            words(r.predictive_draws(3, 9).unwrap()),
            words(r.predictive_draws(3, 9).unwrap())
        );
        // two runs for two parameters: each drawn on its own, still valid
        let two = HeldReferences::parse("tau_s,u_inf_per_d_per_cm\n20,-1.8\n22,-1.9\n", "refs.csv")
            .unwrap();
        for h in two.predictive_draws(50, 2).unwrap() {
            assert!(h.value(fv::FvParameter::Tau).unwrap() > 0.0);
            assert!(h.per_d(fv::FvParameter::DriftInf).unwrap().is_finite());
        }
    }

    #[test]
    fn bad_reference_files_are_named_with_what_is_allowed() {
        let err = |t: &str| {
            HeldReferences::parse(t, "refs.csv")
                .unwrap_err()
                .to_string()
        };
        for (text, needle) in [
            ("", "empty"),
            ("tau,u_inf_cm_s\n1,2\n3,4\n", "column 1 `tau`"),
            ("tau_s,tau_s\n1,2\n3,4\n", "appears twice"),
            ("tau_s,u_inf_cm_s\n1,2\n3\n", "line 3: 1 values: allowed 2"),
            ("tau_s\n1\nx\n", "line 3: `tau_s` = `x` is not a number"),
            ("tau_s\n20\n", "1 rows of values: allowed at least 2"),
            ("tau_s\n20\n-1\n", "row 2: held `tau_s` = -1"),
        ] {
            let e = err(text);
            assert!(
                e.contains("refs.csv") && e.contains(needle),
                "{text:?}: {e}"
            );
        }
    }
}

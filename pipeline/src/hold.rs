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
//! The fit holds their means, `theta_held = (1/K) sum_k theta_k`, and the
//! bootstrap of the chosen candidate holds row `r mod K` in resample `r`,
//! so that the prediction's interval carries the scatter between the
//! reference runs beside the new data's noise: the interval for a new run
//! of [`crate::new_run`], not the refits' percentiles, which span only the
//! rows' range.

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

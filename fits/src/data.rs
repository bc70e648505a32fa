//! Concentration profiles to fit: tidy CSV `t_s,z_cm,c` at slice centres.

use kiln_pde::file::Profiles;

use crate::error::{FitError, Result};

/// Profiles on equal slices of a cylinder (SI inside).
#[derive(Debug, Clone)]
pub struct SliceData {
    /// Cylinder length in m.
    pub length_m: f64,
    /// Times in s, increasing.
    pub times_s: Vec<f64>,
    /// Slice averages, one vector per time.
    pub c: Vec<Vec<f64>>,
}

impl SliceData {
    /// Builds slice data from profiles at slice centres. The length is
    /// `length_cm` when given; otherwise it is inferred from equally spaced
    /// centres that start half a slice from `-L/2` (the layout kiln writes).
    pub fn from_profiles(p: &Profiles, length_cm: Option<f64>) -> Result<Self> {
        let n = p.z_cm.len();
        if n < 2 {
            return Err(FitError::Data(format!(
                "{n} slice position(s): at least 2 are needed"
            )));
        }
        if p.times_s.len() < 2 {
            return Err(FitError::Data(format!(
                "{} time(s): at least 2 are needed",
                p.times_s.len()
            )));
        }
        for (k, row) in p.c.iter().enumerate() {
            if let Some(i) = row.iter().position(|c| !c.is_finite()) {
                return Err(FitError::Data(format!(
                    "t_s = {}: c = {} at z_cm = {} is not finite",
                    p.times_s[k], row[i], p.z_cm[i]
                )));
            }
        }
        let w = p.z_cm[1] - p.z_cm[0];
        for k in 1..n {
            let wk = p.z_cm[k] - p.z_cm[k - 1];
            if (wk - w).abs() > 1e-6 * w.abs() {
                return Err(FitError::Data(format!(
                    "slice centres are not equally spaced ({} cm then {} cm): a slice missing?",
                    w, wk
                )));
            }
        }
        let length_cm = match length_cm {
            Some(l) if l.is_finite() && l > 0.0 => l,
            Some(l) => {
                return Err(FitError::Data(format!(
                    "--length-cm = {l}: allowed a finite length > 0"
                )))
            }
            None => {
                let l = w * n as f64;
                if (p.z_cm[0] - (-0.5 * l + 0.5 * w)).abs() > 1e-6 * l {
                    return Err(FitError::Data(format!(
                        "cannot infer the cylinder length: centres from {} cm with spacing {} cm are not centred on z = 0; give --length-cm",
                        p.z_cm[0], w
                    )));
                }
                l
            }
        };
        let all_same =
            p.c.iter()
                .all(|row| row.iter().all(|&c| (c - p.c[0][0]).abs() < 1e-12));
        if all_same {
            return Err(FitError::Data(
                "every value is the same: a constant field carries no information on D".into(),
            ));
        }
        Ok(SliceData {
            length_m: length_cm * 1e-2,
            times_s: p.times_s.clone(),
            c: p.c.clone(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn profiles(z: Vec<f64>, c: Vec<Vec<f64>>) -> Profiles {
        Profiles {
            times_s: (0..c.len()).map(|k| k as f64).collect(),
            z_cm: z,
            c,
        }
    }

    #[test]
    fn degenerate_data_are_clear_errors() {
        // issue 5: constant, a single time, NaN, a slice missing
        let z = vec![-1.5, -0.5, 0.5, 1.5];
        let err = |p: &Profiles| SliceData::from_profiles(p, None).unwrap_err().to_string();
        let ok = profiles(
            z.clone(),
            vec![vec![1.0, 1.0, 0.0, 0.0], vec![1.0, 0.7, 0.3, 0.0]],
        );
        assert!(SliceData::from_profiles(&ok, None).is_ok());
        assert!(err(&profiles(z.clone(), vec![vec![0.5; 4]; 3])).contains("constant"));
        assert!(err(&profiles(z.clone(), vec![vec![1.0, 1.0, 0.0, 0.0]])).contains("1 time(s)"));
        let mut nan = ok.clone();
        nan.c[1][2] = f64::NAN;
        let e = err(&nan);
        assert!(e.contains("not finite") && e.contains("z_cm = 0.5"), "{e}");
        let gap = profiles(
            vec![-1.5, -0.5, 1.5],
            vec![vec![1.0, 1.0, 0.0], vec![1.0, 0.6, 0.1]],
        );
        assert!(err(&gap).contains("a slice missing"));
    }
}

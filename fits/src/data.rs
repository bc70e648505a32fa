//! Concentration profiles to fit: tidy CSV `t_s,z_cm,c` at slice centres.

use kiln_pde::file::Profiles;

use crate::error::{FitError, Result};

/// Profiles on equal slices of a cylinder (SI inside).
#[derive(Debug, Clone)]
pub struct SliceData {
    /// Cylinder length in m.
    pub length_m: f64,
    /// Where the initial step lies, m (z = 0 the middle): the species that
    /// `c` counts fills `[-L/2, interface_m]` at t = 0 (see
    /// [`SliceData::from_profiles`]).
    pub interface_m: f64,
    /// Times in s, increasing.
    pub times_s: Vec<f64>,
    /// Slice averages, one vector per time.
    pub c: Vec<Vec<f64>>,
}

/// The fraction of a cylinder of length `length` that the species `c`
/// counts fills when its step lies at `interface` (z = 0 the middle, the
/// same unit): `f = 1/2 + z_s / L`, the value every slice takes when mixed.
pub fn fill_fraction(length: f64, interface: f64) -> f64 {
    0.5 + interface / length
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
        let (w, length_inferred) = spacing(&p.z_cm)?;
        let length_cm = match length_cm {
            Some(l) if l.is_finite() && l > 0.0 => l,
            Some(l) => {
                return Err(FitError::Data(format!(
                    "--length-cm = {l}: allowed a finite length > 0"
                )))
            }
            None => length_inferred.ok_or_else(|| {
                FitError::Data(format!(
                    "cannot infer the cylinder length: centres from {} to {} cm with spacing {w} cm are not centred on z = 0; give --length-cm",
                    p.z_cm[0],
                    p.z_cm[n - 1]
                ))
            })?,
        };
        let all_same =
            p.c.iter()
                .all(|row| row.iter().all(|&c| (c - p.c[0][0]).abs() < 1e-12));
        if all_same {
            return Err(FitError::Data(
                "every value is the same: a constant field carries no information on D".into(),
            ));
        }
        let interface_m = initial_interface(p, length_cm * 1e-2)?;
        Ok(SliceData {
            length_m: length_cm * 1e-2,
            interface_m,
            times_s: p.times_s.clone(),
            c: p.c.clone(),
        })
    }
}

/// How far, in slice widths, the step that the first profile's mass puts
/// may lie from the middle or from a slice face and still be taken to lie
/// there: a DEM's first profile holds 0.03 to 0.05 of a slice more or less
/// than its step at the middle (the packing of the bed), and a step placed
/// at the middle or at a face must be fitted there, not a few hundredths
/// of a slice off it.
pub const FACE_TOLERANCE_SLICES: f64 = 0.1;

/// Every model of kiln starts from a step, the species that `c` counts on
/// the left: `c = 1` for `z < z_s`, `0` beyond. Mass is conserved between
/// closed end caps, so the first profile's mass places the step:
/// `z_s = -L/2 + L mean(c)` (the mean over the slices), taken to lie at
/// the middle, or else on the nearest slice face, when within
/// [`FACE_TOLERANCE_SLICES`] of it. A
/// first profile with the species on the right, or with a step within a
/// slice of an end, would be fitted to a wrong or empty initial state:
/// they are errors that say what the data hold.
fn initial_interface(p: &Profiles, length_m: f64) -> Result<f64> {
    let n = p.z_cm.len();
    let first = &p.c[0];
    let mean = first.iter().sum::<f64>() / n as f64;
    let half = n / 2;
    let left = first[..half].iter().sum::<f64>() / half as f64;
    let right = first[n - half..].iter().sum::<f64>() / half as f64;
    if right > left + 0.05 {
        return Err(FitError::Data(format!(
            "the first profile (t_s = {}) holds the species that c counts on the right: mean c {left:.3} for z < 0 and {right:.3} for z > 0; kiln's models start with it on the left: write -z_cm for z_cm (a mirror), or 1 - c for c (the other species)",
            p.times_s[0]
        )));
    }
    // in slices from the left end: the middle (a slice's centre for an odd
    // number), then the nearest face
    let filled = mean * n as f64;
    let filled = [0.5 * n as f64, filled.round()]
        .into_iter()
        .find(|x| (filled - x).abs() <= FACE_TOLERANCE_SLICES)
        .unwrap_or(filled);
    if !(1.0..=(n - 1) as f64).contains(&filled) {
        return Err(FitError::Data(format!(
            "the first profile (t_s = {}) has a mean of c over the slices of {mean:.3}: the species that c counts fills {:.1} % of the length, a step within one slice of an end; allowed a mean from 1/{n} to {}/{n} (the step at least one slice from either end)",
            p.times_s[0],
            100.0 * mean,
            n - 1
        )));
    }
    Ok(length_m * (filled / n as f64 - 0.5))
}

/// The decimal exponent and the number of mantissa decimals of `x` in its
/// shortest exact form (-3.34091 -> (0, 5)).
fn printed_digits(x: f64) -> (i32, i32) {
    let s = format!("{x:e}");
    let (mantissa, exp) = s.split_once('e').unwrap_or((&s, "0"));
    let decimals = mantissa.split_once('.').map_or(0, |(_, d)| d.len()) as i32;
    (exp.parse().unwrap_or(0), decimals)
}

/// The rounding of each of `z` as printed: half a unit in the last digit
/// of the precision the set shows. A value with trailing zeros (1.75 among
/// numpy's `%g` centres) was printed as finely as the others, so the set's
/// significant digits (for `%g`) and its decimals (for `%.4f`) are the
/// widest of any of its values.
fn printed_rounding(z: &[f64]) -> Vec<f64> {
    let d: Vec<(i32, i32)> = z.iter().map(|&x| printed_digits(x)).collect();
    let sig = d.iter().map(|&(_, m)| m + 1).max().unwrap_or(17);
    let decimals = d.iter().map(|&(e, m)| (m - e).max(0)).max().unwrap_or(17);
    d.iter()
        .map(|&(e, _)| 0.5 * 10f64.powi(e - sig + 1).max(10f64.powi(-decimals)))
        .collect()
}

/// The spacing of slice centres `z` (in cm) and the length they imply
/// (None where they are not centred on z = 0). Equal spacing is checked to
/// the precision the centres were printed with (issue 21, item 7), and a
/// gap of a whole number of spacings is reported as missing slices.
fn spacing(z: &[f64]) -> Result<(f64, Option<f64>)> {
    let n = z.len();
    let r = printed_rounding(z).into_iter().fold(0.0, f64::max);
    let span = z[n - 1] - z[0];
    // two spacings differ by at most four roundings, plus float noise
    let tol = 4.0 * r + 1e-9 * span.abs();
    let mut gaps: Vec<f64> = z.windows(2).map(|w| w[1] - w[0]).collect();
    let mut sorted = gaps.clone();
    sorted.sort_by(f64::total_cmp);
    // the lower median: missing slices only widen gaps
    let median = sorted[(sorted.len() - 1) / 2];
    for (k, g) in gaps.iter_mut().enumerate() {
        if (*g - median).abs() <= tol {
            continue;
        }
        let m = *g / median;
        let whole = m.round();
        return Err(FitError::Data(
            if whole >= 2.0 && (*g - whole * median).abs() <= whole * tol {
                format!(
                "{} slice(s) missing between z_cm = {} and {}: their spacing is {g} cm where the others' is {median} cm",
                whole - 1.0,
                z[k],
                z[k + 1]
            )
            } else {
                format!(
                "slice centres are not equally spaced: z_cm = {} to {} is {g} cm where the others are {median} cm apart, beyond the precision the centres are printed with (+- {r:e} cm)",
                z[k],
                z[k + 1]
            )
            },
        ));
    }
    let w = span / (n - 1) as f64;
    let centred = (z[0] + z[n - 1]).abs() <= tol;
    Ok((w, centred.then_some(w * n as f64)))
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
        assert!(err(&gap).contains("1 slice(s) missing between z_cm = -0.5 and 1.5"));
    }

    /// Regression: data with the species on the right, or with the step
    /// off the middle (a fill of 36 % of it), were fitted to a step at the
    /// middle with the species on the left: D = inf or 0.092 cm^2/s for a
    /// field of 0.03, with no word of the cause. The first is an error; the
    /// second's step is placed by the first profile's mass.
    #[test]
    fn a_step_on_the_right_is_an_error_and_one_off_the_middle_is_placed_by_its_mass() {
        let z = vec![-1.5, -0.5, 0.5, 1.5];
        let data = |c: Vec<Vec<f64>>| SliceData::from_profiles(&profiles(z.clone(), c), None);
        let e = data(vec![vec![0.0, 0.0, 1.0, 1.0], vec![0.0, 0.3, 0.7, 1.0]])
            .unwrap_err()
            .to_string();
        assert!(e.contains("on the right") && e.contains("-z_cm"), "{e}");
        // one slice of four filled: the step at z = -1 cm
        let d = data(vec![vec![1.0, 0.0, 0.0, 0.0], vec![0.8, 0.2, 0.0, 0.0]]).unwrap();
        assert!((d.interface_m + 0.01).abs() < 1e-15, "{}", d.interface_m);
        // a step inside a slice, from its mass: 1.6 slices
        let d = data(vec![vec![1.0, 0.6, 0.0, 0.0], vec![0.8, 0.6, 0.2, 0.0]]).unwrap();
        assert!((d.interface_m + 0.004).abs() < 1e-12, "{}", d.interface_m);
        // a DEM's stray of the mean stays at the middle
        let d = data(vec![vec![0.95, 0.95, 0.05, 0.0], vec![0.9, 0.5, 0.3, 0.1]]).unwrap();
        assert_eq!(d.interface_m, 0.0);
        // a step within a slice of an end holds (nearly) nothing to mix
        let e = data(vec![vec![0.5, 0.0, 0.0, 0.0], vec![0.3, 0.2, 0.0, 0.0]])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("mean of c over the slices of 0.125") && e.contains("from 1/4 to 3/4"),
            "{e}"
        );
    }

    #[test]
    fn centres_printed_with_six_digits_are_equally_spaced() {
        // issue 21, item 7: 22 slices of 7 cm as numpy's %g writes them
        let z: Vec<f64> = (0..22)
            .map(|k| {
                format!("{:.5e}", (k as f64 + 0.5) * 7.0 / 22.0 - 3.5)
                    .parse()
                    .unwrap()
            })
            .collect();
        let c0: Vec<f64> = (0..22).map(|k| if k < 11 { 1.0 } else { 0.0 }).collect();
        let c1: Vec<f64> = (0..22).map(|k| 1.0 - k as f64 / 21.0).collect();
        let d = SliceData::from_profiles(&profiles(z.clone(), vec![c0.clone(), c1.clone()]), None)
            .unwrap();
        assert!((d.length_m - 0.07).abs() < 1e-7, "{}", d.length_m);
        // a slice taken out is reported as missing, not as rounding
        let mut zm = z.clone();
        zm.remove(5);
        let (mut a, mut b) = (c0.clone(), c1.clone());
        a.remove(5);
        b.remove(5);
        let e = SliceData::from_profiles(&profiles(zm, vec![a, b]), None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("1 slice(s) missing"), "{e}");
        // a centre off by more than its printed precision is not
        let mut zo = z;
        zo[7] = format!("{:.5e}", zo[7] + 1e-3).parse().unwrap();
        let e = SliceData::from_profiles(&profiles(zo, vec![c0, c1]), None)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("not equally spaced") && e.contains("precision"),
            "{e}"
        );
    }
}

//! Parameters held at given values in a finite-volume fit: the fit
//! minimises the sum of squares over the other parameters only,
//!
//! ```text
//! min over p_free of  sum_k || c_k - model(p_free, p_held) ||^2,
//! ```
//!
//! so that a value known from elsewhere (a reference run's counter-flux, a
//! t0 measured in the DEM) is not refitted to data that cannot determine
//! it. A held parameter has no standard error (reported as 0), counts in
//! neither AIC nor BIC, and is not warned about.
//!
//! A drift may instead be held in proportion to the fitted constant D,
//!
//! ```text
//! u = r D    (r in 1/m; u_per_d_per_cm, u_inf_per_d_per_cm in 1/cm),
//! ```
//!
//! so that what is borrowed is the ratio r, the inverse of the Péclet
//! length D/|u| over which the counter-flux balances diffusion (the width
//! of the arrested interface, `D dC/dz = u C (1 - C)`), while D is fitted.
//! Such a drift is not free either (not counted in AIC or BIC); its
//! standard error is |r| times D's.

use super::FvParameter;
use crate::error::{FitError, Result};

/// How a parameter is held.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Hold {
    /// At this value (SI).
    At(f64),
    /// A drift at `r` times the constant D (`r` in 1/m): `u = r D`.
    PerD(f64),
}

/// The parameters that may be held in proportion to D: the drifts.
const PER_D: [FvParameter; 2] = [FvParameter::Drift, FvParameter::DriftInf];

/// The file-unit names of the holds in proportion to D, for messages.
pub const PER_D_NAMES_CM: &str = "u_per_d_per_cm | u_inf_per_d_per_cm";

/// Parameters held in a fit, with their values in SI (a small fixed set,
/// so that [`super::FvSpec`] stays `Copy`). Two are equal when they hold
/// the same parameters in the same way, in whatever order.
#[derive(Debug, Clone, Copy, Default)]
pub struct Held {
    entries: [Option<(FvParameter, Hold)>; Held::MAX],
}

impl PartialEq for Held {
    fn eq(&self, other: &Held) -> bool {
        self.iter().count() == other.iter().count()
            && self.iter().all(|(q, h)| other.hold(q) == Some(h))
    }
}

/// The parameter and the way of holding that a file-unit name means:
/// a parameter's name ([`FvParameter::name_cm`]) holds it at a value,
/// `u_per_d_per_cm` and `u_inf_per_d_per_cm` hold a drift in proportion to
/// D. The second value is true for the latter.
pub fn parse_name_cm(name: &str) -> Option<(FvParameter, bool)> {
    if let Some(base) = name.strip_suffix("_per_d_per_cm") {
        let q = FvParameter::from_name_cm(&format!("{base}_cm_s"))?;
        return PER_D.contains(&q).then_some((q, true));
    }
    FvParameter::from_name_cm(name).map(|q| (q, false))
}

impl Held {
    /// The most parameters that can be held at once.
    pub const MAX: usize = 4;

    /// Nothing held: every parameter fitted.
    pub const NONE: Held = Held {
        entries: [None; Held::MAX],
    };

    /// Holds `q` at `value_si` (SI: m^2/s, m/s, s). Errors name the
    /// parameter, the value and the allowed range: a value outside the
    /// parameter's range (a diffusivity, tau, n, k or beta_core must be
    /// positive; phi_core in (0, 0.95]), a parameter held twice, or more
    /// than [`Held::MAX`].
    pub fn with(self, q: FvParameter, value_si: f64) -> Result<Held> {
        let v_cm = value_si * q.cm_per_si();
        let range = allowed_range(q);
        if !value_si.is_finite() || !range.contains(v_cm) {
            return Err(FitError::Data(format!(
                "held `{}` = {v_cm}: allowed {}",
                q.name_cm(),
                range.words
            )));
        }
        self.push(q, Hold::At(value_si))
    }

    /// Holds the drift `q` (`u` or `u_inf`) at `r_per_m` times the fitted
    /// constant D. Errors as [`Held::with`], and for a parameter that is
    /// not a drift.
    pub fn with_per_d(self, q: FvParameter, r_per_m: f64) -> Result<Held> {
        if !PER_D.contains(&q) {
            return Err(FitError::Data(format!(
                "`{}` held in proportion to D: allowed a drift ({PER_D_NAMES_CM})",
                q.name_cm()
            )));
        }
        if !r_per_m.is_finite() {
            return Err(FitError::Data(format!(
                "held `{}` = {}: allowed a finite number",
                per_d_name_cm(q),
                r_per_m / 100.0
            )));
        }
        self.push(q, Hold::PerD(r_per_m))
    }

    fn push(mut self, q: FvParameter, h: Hold) -> Result<Held> {
        if self.hold(q).is_some() {
            return Err(FitError::Data(format!(
                "`{}` held twice: allowed once",
                q.name_cm()
            )));
        }
        match self.entries.iter_mut().find(|e| e.is_none()) {
            Some(e) => *e = Some((q, h)),
            None => {
                return Err(FitError::Data(format!(
                    "more than {} parameters held (`{}` is one too many): allowed at most {}",
                    Held::MAX,
                    q.name_cm(),
                    Held::MAX
                )))
            }
        }
        Ok(self)
    }

    /// Holds the parameters named in file units (`tau_s`, `u_inf_cm_s`,
    /// `d_cm2_s`, ...; [`FvParameter::name_cm`]), with values in those
    /// units, and the drifts named `u_per_d_per_cm`, `u_inf_per_d_per_cm`
    /// in proportion to D ([`parse_name_cm`]), with the ratio in 1/cm.
    pub fn from_cm(pairs: &[(String, f64)]) -> Result<Held> {
        let mut h = Held::NONE;
        for (name, v) in pairs {
            h = match parse_name_cm(name) {
                Some((q, false)) => h.with(q, v * q.si_per_cm())?,
                Some((q, true)) => h.with_per_d(q, v * 1e2)?,
                None => {
                    return Err(FitError::Data(format!(
                        "held parameter `{name}`: allowed {}, or a drift in proportion to D: {PER_D_NAMES_CM}",
                        FvParameter::NAMES_CM
                    )))
                }
            };
        }
        Ok(h)
    }

    /// How `q` is held, if it is.
    pub fn hold(&self, q: FvParameter) -> Option<Hold> {
        self.iter().find(|(p, _)| *p == q).map(|(_, h)| h)
    }

    /// The value `q` is held at in SI, if it is held at a value.
    pub fn value(&self, q: FvParameter) -> Option<f64> {
        match self.hold(q) {
            Some(Hold::At(v)) => Some(v),
            _ => None,
        }
    }

    /// The ratio r (1/m) of `u = r D` where the drift `q` is held in
    /// proportion to D.
    pub fn per_d(&self, q: FvParameter) -> Option<f64> {
        match self.hold(q) {
            Some(Hold::PerD(r)) => Some(r),
            _ => None,
        }
    }

    /// The held parameters and how, in the order given.
    pub fn iter(&self) -> impl Iterator<Item = (FvParameter, Hold)> + '_ {
        self.entries.iter().flatten().copied()
    }

    /// Whether nothing is held.
    pub fn is_empty(&self) -> bool {
        self.entries.iter().all(|e| e.is_none())
    }

    /// Those of the held parameters that are among `parameters` (a
    /// candidate's; a drift held in proportion to D only where D is among
    /// them too): one list of holds applied to every candidate that has
    /// the parameter.
    pub fn restricted_to(&self, parameters: &[FvParameter]) -> Held {
        let mut h = Held::NONE;
        for (k, (q, v)) in self
            .iter()
            .filter(|(q, h)| {
                parameters.contains(q)
                    && (matches!(h, Hold::At(_)) || parameters.contains(&FvParameter::D))
            })
            .enumerate()
        {
            h.entries[k] = Some((q, v));
        }
        h
    }

    /// These holds with `other`'s where both hold a parameter, and
    /// `other`'s further ones added (at most [`Held::MAX`] in all).
    pub fn overridden_by(&self, other: &Held) -> Result<Held> {
        let mut h = *other;
        for (q, v) in self.iter().filter(|(q, _)| other.hold(*q).is_none()) {
            h = h.push(q, v)?;
        }
        Ok(h)
    }

    /// `tau_s = 21, u_inf_cm_s = -0.066` or `u_inf_per_d_per_cm = -1.9`
    /// (file units), for reports.
    pub fn describe(&self) -> String {
        self.iter()
            .map(|(q, h)| match h {
                Hold::At(v) => format!("{} = {}", q.name_cm(), v * q.cm_per_si()),
                Hold::PerD(r) => format!("{} = {}", per_d_name_cm(q), r / 100.0),
            })
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// `u_inf_per_d_per_cm` for `u_inf`: the name of a drift held in
/// proportion to D.
pub fn per_d_name_cm(q: FvParameter) -> String {
    format!("{}_per_d_per_cm", q.name_cm().trim_end_matches("_cm_s"))
}

struct Range {
    lo: f64,
    hi: f64,
    lo_open: bool,
    words: &'static str,
}

impl Range {
    fn contains(&self, v: f64) -> bool {
        (if self.lo_open {
            v > self.lo
        } else {
            v >= self.lo
        }) && v <= self.hi
    }
}

/// The range a held value must lie in, in file units: what the model runs
/// with (kiln-pde's checks and the fit's own bounds of the core).
fn allowed_range(q: FvParameter) -> Range {
    use FvParameter::*;
    let positive = Range {
        lo: 0.0,
        hi: f64::INFINITY,
        lo_open: true,
        words: "a finite number > 0",
    };
    match q {
        D | D0 | D1 | Node(_) | Exponent | Tau | CoreRate => positive,
        CoreBias => Range {
            lo: 1.0 / super::CORE_BIAS_MAX,
            hi: super::CORE_BIAS_MAX,
            lo_open: false,
            words: "0.001 to 1000",
        },
        CoreFraction => Range {
            lo: 0.0,
            hi: super::CORE_FRACTION_MAX,
            lo_open: true,
            words: "above 0 and at most 0.95",
        },
        Beta | Drift | DriftInf | T0 => Range {
            lo: f64::NEG_INFINITY,
            hi: f64::INFINITY,
            lo_open: false,
            words: "a finite number",
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn held_values_are_read_in_file_units_and_kept_in_si() {
        let h = Held::from_cm(&[("tau_s".into(), 21.0), ("u_inf_cm_s".into(), -0.066)]).unwrap();
        assert_eq!(h.value(FvParameter::Tau), Some(21.0));
        assert!((h.value(FvParameter::DriftInf).unwrap() + 6.6e-4).abs() < 1e-15);
        assert_eq!(h.value(FvParameter::D), None);
        assert_eq!(h.describe(), "tau_s = 21, u_inf_cm_s = -0.066");
        let r = h.restricted_to(&[FvParameter::D, FvParameter::Tau, FvParameter::T0]);
        assert_eq!(r.iter().count(), 1);
        assert!(Held::NONE.is_empty() && !h.is_empty());
    }

    #[test]
    fn a_drift_is_held_in_proportion_to_d() {
        let h =
            Held::from_cm(&[("tau_s".into(), 21.0), ("u_inf_per_d_per_cm".into(), -1.9)]).unwrap();
        assert_eq!(h.per_d(FvParameter::DriftInf), Some(-190.0));
        assert_eq!(h.value(FvParameter::DriftInf), None, "not held at a value");
        assert_eq!(h.describe(), "tau_s = 21, u_inf_per_d_per_cm = -1.9");
        use FvParameter::*;
        let without_d = h.restricted_to(&[D0, D1, DriftInf, Tau, T0]);
        assert_eq!(without_d.iter().count(), 1, "no D, no tie: {without_d:?}");
        assert_eq!(h.restricted_to(&[D, DriftInf, Tau, T0]), h);
        let e = Held::from_cm(&[("tau_per_d_per_cm".into(), 1.0)])
            .unwrap_err()
            .to_string();
        assert!(e.contains("u_inf_per_d_per_cm"), "{e}");
        let e = Held::NONE.with_per_d(Tau, 1.0).unwrap_err().to_string();
        assert!(e.contains("`tau_s`") && e.contains("a drift"), "{e}");
        let e = Held::from_cm(&[("u_per_d_per_cm".into(), f64::INFINITY)])
            .unwrap_err()
            .to_string();
        assert!(e.contains("u_per_d_per_cm") && e.contains("finite"), "{e}");
        let e = Held::from_cm(&[
            ("u_inf_cm_s".into(), -0.06),
            ("u_inf_per_d_per_cm".into(), -1.9),
        ])
        .unwrap_err()
        .to_string();
        assert!(e.contains("twice"), "{e}");
        let at = Held::NONE.with(DriftInf, -6e-4).unwrap();
        assert_ne!(at, Held::NONE.with_per_d(DriftInf, -6e-4).unwrap());
        let both = h.overridden_by(&at).unwrap();
        assert_eq!(both.value(DriftInf), Some(-6e-4), "the other's hold wins");
        assert_eq!(both.value(Tau), Some(21.0));
    }

    #[test]
    fn bad_held_values_are_named_with_their_range() {
        let err = |pairs: &[(&str, f64)]| {
            let v: Vec<(String, f64)> = pairs.iter().map(|(n, v)| (n.to_string(), *v)).collect();
            Held::from_cm(&v).unwrap_err().to_string()
        };
        let e = err(&[("tau", 21.0)]);
        assert!(e.contains("`tau`") && e.contains("tau_s"), "{e}");
        let e = err(&[("tau_s", -1.0)]);
        assert!(e.contains("`tau_s` = -1") && e.contains("> 0"), "{e}");
        let e = err(&[("d_cm2_s", f64::NAN)]);
        assert!(e.contains("d_cm2_s") && e.contains("finite"), "{e}");
        let e = err(&[("phi_core", 0.99)]);
        assert!(e.contains("0.95"), "{e}");
        let e = err(&[("tau_s", 1.0), ("tau_s", 2.0)]);
        assert!(e.contains("twice"), "{e}");
        let e = err(&[
            ("d_cm2_s", 0.03),
            ("t0_s", 0.0),
            ("tau_s", 9.0),
            ("u_inf_cm_s", 0.0),
            ("n", 1.0),
        ]);
        assert!(e.contains("at most 4"), "{e}");
    }
}

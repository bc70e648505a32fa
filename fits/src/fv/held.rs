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

use super::FvParameter;
use crate::error::{FitError, Result};

/// Parameters held in a fit, with their values in SI (a small fixed set,
/// so that [`super::FvSpec`] stays `Copy`). Two are equal when they hold
/// the same parameters at the same values, in whatever order.
#[derive(Debug, Clone, Copy, Default)]
pub struct Held {
    entries: [Option<(FvParameter, f64)>; Held::MAX],
}

impl PartialEq for Held {
    fn eq(&self, other: &Held) -> bool {
        self.iter().count() == other.iter().count()
            && self.iter().all(|(q, v)| other.value(q) == Some(v))
    }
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
    pub fn with(mut self, q: FvParameter, value_si: f64) -> Result<Held> {
        let v_cm = value_si * q.cm_per_si();
        let range = allowed_range(q);
        if !value_si.is_finite() || !range.contains(v_cm) {
            return Err(FitError::Data(format!(
                "held `{}` = {v_cm}: allowed {}",
                q.name_cm(),
                range.words
            )));
        }
        if self.value(q).is_some() {
            return Err(FitError::Data(format!(
                "`{}` held twice: allowed once",
                q.name_cm()
            )));
        }
        match self.entries.iter_mut().find(|e| e.is_none()) {
            Some(e) => *e = Some((q, value_si)),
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
    /// units.
    pub fn from_cm(pairs: &[(String, f64)]) -> Result<Held> {
        let mut h = Held::NONE;
        for (name, v) in pairs {
            let q = FvParameter::from_name_cm(name).ok_or_else(|| {
                FitError::Data(format!(
                    "held parameter `{name}`: allowed {}",
                    FvParameter::NAMES_CM
                ))
            })?;
            h = h.with(q, v * q.si_per_cm())?;
        }
        Ok(h)
    }

    /// The held value of `q` in SI, if it is held.
    pub fn value(&self, q: FvParameter) -> Option<f64> {
        self.iter().find(|(p, _)| *p == q).map(|(_, v)| v)
    }

    /// The held parameters and their values in SI, in the order given.
    pub fn iter(&self) -> impl Iterator<Item = (FvParameter, f64)> + '_ {
        self.entries.iter().flatten().copied()
    }

    /// Whether nothing is held.
    pub fn is_empty(&self) -> bool {
        self.entries.iter().all(|e| e.is_none())
    }

    /// Those of the held parameters that are among `parameters` (a
    /// candidate's): one list of holds applied to every candidate that has
    /// the parameter.
    pub fn restricted_to(&self, parameters: &[FvParameter]) -> Held {
        let mut h = Held::NONE;
        for (k, (q, v)) in self
            .iter()
            .filter(|(q, _)| parameters.contains(q))
            .enumerate()
        {
            h.entries[k] = Some((q, v));
        }
        h
    }

    /// These holds with `other`'s values where both hold a parameter, and
    /// `other`'s further ones added (at most [`Held::MAX`] in all).
    pub fn overridden_by(&self, other: &Held) -> Result<Held> {
        let mut h = *other;
        for (q, v) in self.iter().filter(|(q, _)| other.value(*q).is_none()) {
            h = h.with(q, v)?;
        }
        Ok(h)
    }

    /// `tau_s = 21, u_inf_cm_s = -0.066` (file units), for reports.
    pub fn describe(&self) -> String {
        self.iter()
            .map(|(q, v)| format!("{} = {}", q.name_cm(), v * q.cm_per_si()))
            .collect::<Vec<_>>()
            .join(", ")
    }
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

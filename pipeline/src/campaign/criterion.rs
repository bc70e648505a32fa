//! The criteria of the paper-trend campaign ("what counts as reproduced",
//! docs/campaign.md) and their verdicts. The paper's absolute D is uncertain
//! by a factor of about 2.5, so most criteria are ratios and slopes.

use serde::{Deserialize, Serialize};

use super::points::{Campaign, TrendPoint};
use crate::sweep::file::Parameter;

/// A criterion's verdict.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    /// kiln's DEM meets it.
    Met,
    /// kiln's DEM does not: kiln's result, reported.
    Failed,
    /// Points it needs are not run yet.
    Pending,
}

impl Verdict {
    /// As the table writes it.
    pub fn word(self) -> &'static str {
        match self {
            Verdict::Met => "met",
            Verdict::Failed => "failed",
            Verdict::Pending => "pending",
        }
    }
}

/// One criterion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Criterion {
    /// Stage 0: the scatter of D between realisations.
    SeedScatter,
    /// D(0.1) > D(0.4) by more than 3 standard errors of ln D.
    MuRatioSignificant,
    /// D(0.1) / D(0.4) in [1.3, 3.3].
    MuRatioRange,
    /// D non-increasing in mu within 1 standard error.
    MuNonIncreasing,
    /// The radial core at the interface is stronger at mu 0.4 than at 0.1.
    MuCore,
    /// D(0.2) within a factor 2.5 of the paper's.
    MuReferenceD,
    /// D grows with Omega at every step.
    OmegaMonotonic,
    /// D(45) / D(7.5) >= 4.
    OmegaRatio,
    /// The slope of ln D against ln Omega over 7.5-15 rpm is 1 +- 0.35.
    OmegaHoggSlope,
    /// Super-linear over the whole range, as the paper finds.
    OmegaSuperLinear,
    /// D / Omega at 15 rpm and below within a factor 2.5 of the paper's.
    OmegaPerRpm,
    /// The minimum of D lies in [0.82, 1.25].
    RhoMinimum,
    /// The same for D with the exchange drift taken out.
    RhoMinimumWithoutDrift,
    /// D(0.5) / D(1) >= 2.
    RhoLowRatio,
    /// D(2) / D(1) >= 2.
    RhoHighRatio,
    /// Delta D_m changes sign between 0.5 and 1.25.
    RhoDeltaDmSign,
    /// Delta D_m's slope in rho is positive, within a factor 2 of the paper's.
    RhoDeltaDmSlope,
    /// The exchange drift's amplitude grows with |rho/rho_l - 1|.
    RhoDriftGrows,
}

/// A criterion judged.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Judgement {
    /// Which.
    pub criterion: Criterion,
    /// Its trend (`stage 0`, `mu`, `Omega`, `rho`).
    pub trend: String,
    /// What it asks.
    pub statement: String,
    /// The paper's value.
    pub paper: String,
    /// kiln's value, or what is missing.
    pub kiln: String,
    /// The verdict.
    pub verdict: Verdict,
}

/// kiln's value in words and whether it meets the criterion, or why it
/// cannot be judged yet.
type Outcome = std::result::Result<(String, bool), String>;

/// The paper's D at mu = 0.2 (Fig. dep_mu), cm^2/s.
const PAPER_D_MU_02_CM2_S: f64 = 0.021;
/// The paper's D / Omega in the linear range (Fig. diff_omega), cm^2/s per rpm.
const PAPER_D_PER_RPM: f64 = 8.33e-4;
/// The paper's slope of Delta D_m in rho/rho_l (Fig. delta_d), cm^2/s.
const PAPER_DELTA_DM_SLOPE_CM2_S: f64 = 0.044;
/// The factor within which an absolute value counts as the paper's.
const ABSOLUTE_FACTOR: f64 = 2.5;

impl Criterion {
    /// Every criterion, in the table's order.
    pub const ALL: [Criterion; 18] = [
        Criterion::SeedScatter,
        Criterion::MuRatioSignificant,
        Criterion::MuRatioRange,
        Criterion::MuNonIncreasing,
        Criterion::MuCore,
        Criterion::MuReferenceD,
        Criterion::OmegaMonotonic,
        Criterion::OmegaRatio,
        Criterion::OmegaHoggSlope,
        Criterion::OmegaSuperLinear,
        Criterion::OmegaPerRpm,
        Criterion::RhoMinimum,
        Criterion::RhoMinimumWithoutDrift,
        Criterion::RhoLowRatio,
        Criterion::RhoHighRatio,
        Criterion::RhoDeltaDmSign,
        Criterion::RhoDeltaDmSlope,
        Criterion::RhoDriftGrows,
    ];

    /// Its trend.
    pub fn trend(self) -> &'static str {
        use Criterion::*;
        match self {
            SeedScatter => "stage 0",
            MuRatioSignificant | MuRatioRange | MuNonIncreasing | MuCore | MuReferenceD => "mu",
            OmegaMonotonic | OmegaRatio | OmegaHoggSlope | OmegaSuperLinear | OmegaPerRpm => {
                "Omega"
            }
            _ => "rho",
        }
    }

    /// What it asks.
    pub fn statement(self) -> &'static str {
        use Criterion::*;
        match self {
            SeedScatter => "scatter of D between realisations <= 5 % (then one seed per point)",
            MuRatioSignificant => "D(0.1) > D(0.4), ln[D(0.1)/D(0.4)] above 3 standard errors",
            MuRatioRange => "D(0.1)/D(0.4) in [1.3, 3.3]",
            MuNonIncreasing => "D non-increasing in mu within 1 standard error",
            MuCore => "radial core at the interface stronger at mu 0.4 than at 0.1, same revolution",
            MuReferenceD => "D(0.2) within a factor 2.5 of the paper's",
            OmegaMonotonic => "D increases with Omega at every step",
            OmegaRatio => "D(45)/D(7.5) >= 4",
            OmegaHoggSlope => "slope of ln D against ln Omega over 7.5-15 rpm in 1.0 +- 0.35",
            OmegaSuperLinear => "super-linear over 7.5-45 rpm (slope > 1 by 2 standard errors, or the quadratic preferred by AIC)",
            OmegaPerRpm => "D/Omega at 15 rpm and below within a factor 2.5 of the paper's",
            RhoMinimum => "the minimum of D over the points in [0.82, 1.25]",
            RhoMinimumWithoutDrift => "the same for D with the exchange drift taken out",
            RhoLowRatio => "D(0.5)/D(1) >= 2",
            RhoHighRatio => "D(2)/D(1) >= 2",
            RhoDeltaDmSign => "Delta D_m changes sign between 0.5 and 1.25",
            RhoDeltaDmSlope => "Delta D_m's slope in rho/rho_l positive, within a factor 2 of the paper's",
            RhoDriftGrows => "|u| of the exchange drift grows with |rho/rho_l - 1| (slope > 2 standard errors)",
        }
    }

    /// The paper's value.
    pub fn paper(self) -> &'static str {
        use Criterion::*;
        match self {
            SeedScatter => "(the campaign's protocol)",
            MuRatioSignificant => "D(0.1) > D(0.4)",
            MuRatioRange => "2.07",
            MuNonIncreasing => "decreasing",
            MuCore => "stronger at higher mu (Fig. axial_08)",
            MuReferenceD => "0.021 cm^2/s",
            OmegaMonotonic => "increasing",
            OmegaRatio => "8.6",
            OmegaHoggSlope => "0.96",
            OmegaSuperLinear => "super-linear",
            OmegaPerRpm => "8.3e-4 cm^2/s per rpm",
            RhoMinimum => "1.0",
            RhoMinimumWithoutDrift => "(drift folded into D)",
            RhoLowRatio => "16.6",
            RhoHighRatio => "18.4",
            RhoDeltaDmSign => "changes sign near 1",
            RhoDeltaDmSlope => "0.044 cm^2/s per unit rho/rho_l",
            RhoDriftGrows => "grows",
        }
    }

    /// Judges the criterion on the campaign's points.
    pub fn judge(self, c: &Campaign) -> Judgement {
        let outcome = self.outcome(c);
        let (kiln, verdict) = match outcome {
            Ok((k, true)) => (k, Verdict::Met),
            Ok((k, false)) => (k, Verdict::Failed),
            Err(why) => (why, Verdict::Pending),
        };
        Judgement {
            criterion: self,
            trend: self.trend().into(),
            statement: self.statement().into(),
            paper: self.paper().into(),
            kiln,
            verdict,
        }
    }

    fn outcome(self, c: &Campaign) -> Outcome {
        use Criterion::*;
        let mu = || need(c.mu.as_deref(), "mu/", Parameter::Mu);
        let om = || need(c.omega.as_deref(), "omega/", Parameter::OmegaRpm);
        let rho = || need(c.rho.as_deref(), "rho/", Parameter::DensityRatio);
        match self {
            SeedScatter => {
                let s = c
                    .scatter
                    .as_ref()
                    .ok_or("needs stage 0 (seeds/ with 2 realisations or more)")?;
                Ok((
                    format!(
                        "{:.1} % over {} realisations",
                        100.0 * s.relative_sd,
                        s.seeds
                    ),
                    s.relative_sd <= 0.05,
                ))
            }
            MuRatioSignificant => {
                let p = mu()(&[0.1, 0.4])?;
                let (r, sr) = ln_ratio(p[0], p[1])?;
                Ok((
                    format!("ln ratio {r:.3} +- {sr:.3} ({:.1} standard errors)", r / sr),
                    r > 3.0 * sr,
                ))
            }
            MuRatioRange => {
                let p = mu()(&[0.1, 0.4])?;
                ratio_at_least(p[0], p[1], 1.3, Some(3.3))
            }
            MuNonIncreasing => {
                let p = mu()(&[0.1, 0.2, 0.4])?;
                let mut ok = true;
                for w in p.windows(2) {
                    let (d, s) = difference(w[1], w[0])?;
                    ok &= d <= s;
                }
                Ok((list_d(&p, Parameter::Mu), ok))
            }
            MuCore => {
                let p = mu()(&[0.1, 0.4])?;
                let (a, b) = match (p[0].core, p[1].core) {
                    (Some(a), Some(b)) => (a, b),
                    _ => return Err("needs a section after the start at mu = 0.1 and 0.4".into()),
                };
                if (a.revolutions - b.revolutions).abs() > 1e-6 {
                    return Err(format!(
                        "the latest sections are at {:.2} and {:.2} revolutions, not the same",
                        a.revolutions, b.revolutions
                    ));
                }
                Ok((
                    format!(
                        "q_core {:.3} at mu 0.4 against {:.3} at 0.1, {:.2} revolutions (whole-drum q at the end {:.3} against {:.3})",
                        b.q_core, a.q_core, a.revolutions, p[1].q_final, p[0].q_final
                    ),
                    b.q_core > a.q_core,
                ))
            }
            MuReferenceD => {
                let p = mu()(&[0.2])?;
                within_factor(p[0].d_cm2_s, PAPER_D_MU_02_CM2_S, "cm^2/s")
            }
            OmegaMonotonic => {
                let p = om()(&[7.5, 15.0, 30.0, 45.0])?;
                let ok = p.windows(2).all(|w| w[1].d_cm2_s > w[0].d_cm2_s);
                Ok((list_d(&p, Parameter::OmegaRpm), ok))
            }
            OmegaRatio => {
                let p = om()(&[7.5, 45.0])?;
                ratio_at_least(p[1], p[0], 4.0, None)
            }
            OmegaHoggSlope => {
                let p = om()(&[7.5, 15.0])?;
                let (r, sr) = ln_ratio(p[1], p[0])?;
                let l = (15.0f64 / 7.5).ln();
                let (b, sb) = (r / l, sr / l);
                Ok((format!("{b:.2} +- {sb:.2}"), (b - 1.0).abs() <= 0.35))
            }
            OmegaSuperLinear => {
                let p = om()(&[7.5, 15.0, 30.0, 45.0])?;
                let (b, sb) = log_slope(&p)?;
                let x: Vec<f64> = p.iter().map(|q| q.value).collect();
                let y: Vec<f64> = p.iter().map(|q| q.d_cm2_s).collect();
                let aic = match (
                    kiln_fits::trends::line(&x, &y),
                    kiln_fits::trends::quadratic(&x, &y),
                ) {
                    (Ok(l), Ok(q)) => Some((l.aic, q.aic, q.values[2])),
                    _ => None,
                };
                // the quadratic counts where it bends upwards: a concave one
                // preferred by AIC is sub-linear
                let quad = aic.is_some_and(|(l, q, c2)| q < l && c2 > 0.0);
                Ok((
                    format!(
                        "slope of ln D in ln Omega {b:.2} +- {sb:.2}{}",
                        aic.map(|(l, q, c2)| format!(
                            "; AIC line {l:.1}, quadratic {q:.1} (curvature {c2:.2e})"
                        ))
                        .unwrap_or_default()
                    ),
                    b > 1.0 + 2.0 * sb || quad,
                ))
            }
            OmegaPerRpm => {
                let p = om()(&[7.5, 15.0])?;
                let r: Vec<f64> = p.iter().map(|q| q.d_cm2_s / q.value).collect();
                let ok = r
                    .iter()
                    .all(|&v| within(v, PAPER_D_PER_RPM, ABSOLUTE_FACTOR));
                Ok((
                    format!(
                        "{:.2e} at 7.5 rpm, {:.2e} at 15 rpm (cm^2/s per rpm)",
                        r[0], r[1]
                    ),
                    ok,
                ))
            }
            RhoMinimum | RhoMinimumWithoutDrift => {
                let p = rho()(&[0.5, 0.82, 1.0, 1.25, 2.0])?;
                let d = |q: &TrendPoint| {
                    if self == RhoMinimum {
                        q.d_cm2_s
                    } else {
                        q.d_exchange_cm2_s
                    }
                };
                if p.iter().any(|q| !d(q).is_finite()) {
                    return Err("needs the constant+exchange candidate at every point".into());
                }
                let min = p
                    .iter()
                    .min_by(|a, b| d(a).total_cmp(&d(b)))
                    .expect("five points");
                Ok((
                    format!("at rho/rho_l = {} (D = {:.4} cm^2/s)", min.value, d(min)),
                    (0.82..=1.25).contains(&min.value),
                ))
            }
            RhoLowRatio => {
                let p = rho()(&[0.5, 1.0])?;
                ratio_at_least(p[0], p[1], 2.0, None)
            }
            RhoHighRatio => {
                let p = rho()(&[1.0, 2.0])?;
                ratio_at_least(p[1], p[0], 2.0, None)
            }
            RhoDeltaDmSign => {
                let p = rho()(&[0.5, 1.25])?;
                let (a, b) = (p[0].delta_dm_cm2_s, p[1].delta_dm_cm2_s);
                if !(a.is_finite() && b.is_finite()) {
                    return Err("needs trajectories (micro.csv) at 0.5 and 1.25".into());
                }
                Ok((
                    format!("{a:.4} at 0.5, {b:.4} cm^2/s at 1.25"),
                    a.signum() != b.signum(),
                ))
            }
            RhoDeltaDmSlope => {
                let p = rho()(&[0.5, 0.82, 1.0, 1.25, 2.0])?;
                let (x, y): (Vec<f64>, Vec<f64>) = p
                    .iter()
                    .map(|q| (q.value, q.delta_dm_cm2_s))
                    .filter(|q| q.1.is_finite())
                    .unzip();
                let l = kiln_fits::trends::line(&x, &y)
                    .map_err(|_| "needs Delta D_m at 3 points or more".to_string())?;
                let (b, sb) = (l.values[1], l.stderr[1]);
                Ok((
                    format!("{b:.4} +- {sb:.4} cm^2/s per unit rho/rho_l"),
                    within(b, PAPER_DELTA_DM_SLOPE_CM2_S, 2.0),
                ))
            }
            RhoDriftGrows => {
                let p = rho()(&[0.5, 0.82, 1.0, 1.25, 2.0])?;
                let (x, y): (Vec<f64>, Vec<f64>) = p
                    .iter()
                    .map(|q| ((q.value - 1.0).abs(), q.u_exchange_cm_s.abs()))
                    .filter(|q| q.1.is_finite())
                    .unzip();
                let l = kiln_fits::trends::line(&x, &y)
                    .map_err(|_| "needs the exchange drift at 3 points or more".to_string())?;
                let (b, sb) = (l.values[1], l.stderr[1]);
                Ok((
                    format!("d|u|/d|rho/rho_l - 1| = {b:.4} +- {sb:.4} cm/s"),
                    b > 2.0 * sb,
                ))
            }
        }
    }
}

/// A closure that finds `values` among a trend's points, or says which are
/// missing.
fn need<'a>(
    pts: Option<&'a [TrendPoint]>,
    folder: &'static str,
    p: Parameter,
) -> impl Fn(&[f64]) -> std::result::Result<Vec<&'a TrendPoint>, String> {
    move |values| {
        let Some(pts) = pts else {
            return Err(format!(
                "needs {folder} (points {})",
                values
                    .iter()
                    .map(|v| v.to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        };
        let found: Vec<Option<&TrendPoint>> = values
            .iter()
            .map(|&v| {
                pts.iter()
                    .find(|q| (q.value - v).abs() <= 1e-9 * v.abs().max(1.0))
            })
            .collect();
        let missing: Vec<String> = values
            .iter()
            .zip(&found)
            .filter(|(_, f)| f.is_none())
            .map(|(v, _)| v.to_string())
            .collect();
        if missing.is_empty() {
            Ok(found.into_iter().flatten().collect())
        } else {
            Err(format!("needs {} = {}", p.symbol(), missing.join(", ")))
        }
    }
}

/// ln(D_a / D_b) and its standard error.
fn ln_ratio(a: &TrendPoint, b: &TrendPoint) -> std::result::Result<(f64, f64), String> {
    let s = a.sigma_ln_d.hypot(b.sigma_ln_d);
    if !s.is_finite() {
        return Err("needs stage 0's scatter (seeds/) for the errors".into());
    }
    Ok(((a.d_cm2_s / b.d_cm2_s).ln(), s))
}

/// D_a - D_b and its standard error.
fn difference(a: &TrendPoint, b: &TrendPoint) -> std::result::Result<(f64, f64), String> {
    let s = (a.d_cm2_s * a.sigma_ln_d).hypot(b.d_cm2_s * b.sigma_ln_d);
    if !s.is_finite() {
        return Err("needs stage 0's scatter (seeds/) for the errors".into());
    }
    Ok((a.d_cm2_s - b.d_cm2_s, s))
}

/// D_a / D_b with its error, met when in [lo, hi].
fn ratio_at_least(a: &TrendPoint, b: &TrendPoint, lo: f64, hi: Option<f64>) -> Outcome {
    let (r, sr) = ln_ratio(a, b)?;
    let ratio = r.exp();
    Ok((
        format!("{ratio:.2} +- {:.2}", ratio * sr),
        ratio >= lo && hi.is_none_or(|h| ratio <= h),
    ))
}

/// A value against the paper's, met within [`ABSOLUTE_FACTOR`].
fn within_factor(v: f64, paper: f64, unit: &str) -> Outcome {
    Ok((
        format!("{v:.4} {unit} ({:.2} times the paper's)", v / paper),
        within(v, paper, ABSOLUTE_FACTOR),
    ))
}

/// Whether `v` lies within a factor `f` of `paper` (both positive).
fn within(v: f64, paper: f64, f: f64) -> bool {
    (paper / f..=paper * f).contains(&v)
}

/// The least-squares slope of ln D against ln x through points of equal
/// sigma(ln D) = s, and its error s / sqrt(sum (ln x - mean)^2).
fn log_slope(p: &[&TrendPoint]) -> std::result::Result<(f64, f64), String> {
    let s = p.iter().map(|q| q.sigma_ln_d).fold(f64::NAN, f64::max);
    if !s.is_finite() {
        return Err("needs stage 0's scatter (seeds/) for the errors".into());
    }
    let x: Vec<f64> = p.iter().map(|q| q.value.ln()).collect();
    let y: Vec<f64> = p.iter().map(|q| q.d_cm2_s.ln()).collect();
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxx: f64 = x.iter().map(|v| (v - mx).powi(2)).sum();
    let sxy: f64 = x.iter().zip(&y).map(|(a, b)| (a - mx) * (b - my)).sum();
    Ok((sxy / sxx, s / sxx.sqrt()))
}

fn list_d(p: &[&TrendPoint], par: Parameter) -> String {
    format!(
        "D = {} cm^2/s at {} = {}",
        p.iter()
            .map(|q| format!("{:.4}", q.d_cm2_s))
            .collect::<Vec<_>>()
            .join(", "),
        par.symbol(),
        p.iter()
            .map(|q| q.value.to_string())
            .collect::<Vec<_>>()
            .join(", ")
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::campaign::points::Scatter;

    fn pt(value: f64, d: f64) -> TrendPoint {
        TrendPoint {
            value,
            d_cm2_s: d,
            sigma_ln_d: 0.05,
            realisations: 1,
            d_exchange_cm2_s: d,
            u_exchange_cm_s: -0.01 * (value - 1.0).abs(),
            u_exchange_stderr_cm_s: 0.001,
            v_micro_peak_cm_s: f64::NAN,
            delta_dm_cm2_s: 0.044 * (value - 0.9),
            q_final: 0.03,
            core: None,
            micro: None,
            from: String::new(),
        }
    }

    fn verdict(k: Criterion, c: &Campaign) -> Verdict {
        k.judge(c).verdict
    }

    #[test]
    fn an_empty_campaign_leaves_every_criterion_pending() {
        let c = Campaign::default();
        for k in Criterion::ALL {
            let j = k.judge(&c);
            assert_eq!(j.verdict, Verdict::Pending, "{k:?}");
            assert!(j.kiln.starts_with("needs"), "{k:?}: {}", j.kiln);
        }
    }

    #[test]
    fn the_mu_criteria_follow_the_points() {
        // the paper's ratio of 2.07, well above 3 standard errors of 0.05 sqrt 2
        let mut c = Campaign {
            mu: Some(vec![pt(0.1, 0.0414), pt(0.2, 0.03), pt(0.4, 0.02)]),
            ..Campaign::default()
        };
        assert_eq!(verdict(Criterion::MuRatioSignificant, &c), Verdict::Met);
        assert_eq!(verdict(Criterion::MuRatioRange, &c), Verdict::Met);
        assert_eq!(verdict(Criterion::MuNonIncreasing, &c), Verdict::Met);
        assert_eq!(verdict(Criterion::MuReferenceD, &c), Verdict::Met);
        // a rise from 0.1 to 0.2 beyond one standard error, and a ratio of 1.1
        c.mu = Some(vec![pt(0.1, 0.022), pt(0.2, 0.03), pt(0.4, 0.02)]);
        assert_eq!(verdict(Criterion::MuNonIncreasing, &c), Verdict::Failed);
        assert_eq!(verdict(Criterion::MuRatioSignificant, &c), Verdict::Failed);
        assert_eq!(verdict(Criterion::MuRatioRange, &c), Verdict::Failed);
        // one end point missing
        c.mu = Some(vec![pt(0.2, 0.03), pt(0.4, 0.02)]);
        let j = Criterion::MuRatioRange.judge(&c);
        assert_eq!(j.verdict, Verdict::Pending);
        assert_eq!(j.kiln, "needs mu = 0.1");
        // without stage 0's scatter no error, so no verdict on significance
        c.mu = Some(vec![pt(0.1, 0.04), pt(0.4, 0.02)]);
        c.mu.as_mut().unwrap()[0].sigma_ln_d = f64::NAN;
        let j = Criterion::MuRatioSignificant.judge(&c);
        assert_eq!(j.verdict, Verdict::Pending, "{}", j.kiln);
    }

    #[test]
    fn the_omega_criteria_follow_the_points() {
        // D = 8.33e-4 Omega^1.2: monotonic, ratio 8.6, super-linear
        let d = |w: f64| 8.33e-4 * 7.5 * (w / 7.5f64).powf(1.2);
        let mut c = Campaign {
            omega: Some([7.5, 15.0, 30.0, 45.0].map(|w| pt(w, d(w))).to_vec()),
            ..Campaign::default()
        };
        for k in Criterion::ALL.into_iter().filter(|k| k.trend() == "Omega") {
            assert_eq!(verdict(k, &c), Verdict::Met, "{k:?}: {}", k.judge(&c).kiln);
        }
        // D ~ Omega^0.9: Hogg's slope within its band, but sub-linear
        let d = |w: f64| 8.33e-4 * 7.5 * (w / 7.5f64).powf(0.9);
        c.omega = Some([7.5, 15.0, 30.0, 45.0].map(|w| pt(w, d(w))).to_vec());
        assert_eq!(verdict(Criterion::OmegaHoggSlope, &c), Verdict::Met);
        assert_eq!(verdict(Criterion::OmegaSuperLinear, &c), Verdict::Failed);
        // a dip at 30 rpm
        c.omega.as_mut().unwrap()[2].d_cm2_s = 0.01;
        assert_eq!(verdict(Criterion::OmegaMonotonic, &c), Verdict::Failed);
    }

    #[test]
    fn the_rho_criteria_follow_the_points() {
        // a minimum at 1, D doubling away from it
        let d = |r: f64| 0.01 + 0.1 * (r - 1.0).abs();
        let mut c = Campaign {
            rho: Some([0.5, 0.82, 1.0, 1.25, 2.0].map(|r| pt(r, d(r))).to_vec()),
            ..Campaign::default()
        };
        for k in Criterion::ALL.into_iter().filter(|k| k.trend() == "rho") {
            assert_eq!(verdict(k, &c), Verdict::Met, "{k:?}: {}", k.judge(&c).kiln);
        }
        // the minimum moved to 0.5 once the drift is taken out of D
        c.rho.as_mut().unwrap()[0].d_exchange_cm2_s = 0.001;
        assert_eq!(verdict(Criterion::RhoMinimum, &c), Verdict::Met);
        assert_eq!(
            verdict(Criterion::RhoMinimumWithoutDrift, &c),
            Verdict::Failed
        );
    }

    #[test]
    fn the_stage_0_scatter_decides_one_seed_per_point() {
        let mut c = Campaign {
            scatter: Some(Scatter {
                seeds: 4,
                d_mean_cm2_s: 0.028,
                relative_sd: 0.043,
            }),
            ..Campaign::default()
        };
        let j = Criterion::SeedScatter.judge(&c);
        assert_eq!(
            (j.verdict, j.kiln.as_str()),
            (Verdict::Met, "4.3 % over 4 realisations")
        );
        c.scatter.as_mut().unwrap().relative_sd = 0.08;
        assert_eq!(verdict(Criterion::SeedScatter, &c), Verdict::Failed);
    }
}

//! The long-time prediction of a reduced model: slice averages at chosen
//! times, the mixing index 1 - std(C)/std(C0), the interface's position and
//! width, and the time the mixing index reaches a level (0.95 unless
//! asked: `kiln predict --level`).

use crate::error::Result;
use crate::model::ReducedModel;
use kiln_pde::file::Profiles;

/// Mixing index of slice concentrations: 1 - std(C) / std of the fully
/// segregated start, `sqrt(f (1 - f))` for a step that fills a fraction
/// `fill` = f of the drum (1/2 for the paper's half fill;
/// [`ReducedModel::fill`]): 0 segregated, 1 mixed.
pub fn mixing_index(c: &[f64], fill: f64) -> f64 {
    let n = c.len() as f64;
    let mean = c.iter().sum::<f64>() / n;
    let var = c.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n;
    1.0 - var.sqrt() / (fill * (1.0 - fill)).sqrt()
}

/// Interface position (where C crosses 1/2, linear between slice centres)
/// and width (between the crossings of 0.84 and 0.16, which is 2 sigma for
/// an erf profile), in cm; None where C does not cross.
pub fn interface(z_cm: &[f64], c: &[f64]) -> (Option<f64>, Option<f64>) {
    let cross = |level: f64| {
        (0..c.len().saturating_sub(1)).find_map(|k| {
            let (a, b) = (c[k] - level, c[k + 1] - level);
            (a >= 0.0 && b < 0.0).then(|| z_cm[k] + a / (a - b) * (z_cm[k + 1] - z_cm[k]))
        })
    };
    let w = match (cross(0.84), cross(0.16)) {
        (Some(a), Some(b)) => Some(b - a),
        _ => None,
    };
    (cross(0.5), w)
}

/// The mixing level whose time a prediction reports unless asked.
pub const DEFAULT_LEVEL: f64 = 0.95;

/// Checks a mixing level given as `name` (`--level`): the message names
/// the value and the allowed range.
pub fn check_level(name: &str, level: f64) -> std::result::Result<(), String> {
    if level.is_finite() && level > 0.0 && level < 1.0 {
        Ok(())
    } else {
        Err(format!(
            "invalid `{name}` = {level:?}: allowed a mixing index > 0 and < 1 (0 segregated, 1 mixed; the default is {DEFAULT_LEVEL})"
        ))
    }
}

/// The long-time prediction of a model.
#[derive(Debug, Clone)]
pub struct Prediction {
    /// Times, s (DEM clock).
    pub times_s: Vec<f64>,
    /// Slice centres, cm from the middle.
    pub z_cm: Vec<f64>,
    /// Slice averages per time.
    pub c: Vec<Vec<f64>>,
    /// Mixing index per time.
    pub mixing: Vec<f64>,
    /// The fraction of the drum the species fills ([`ReducedModel::fill`]):
    /// the mixing index of data beside the prediction uses it too.
    pub fill: f64,
    /// The mixing level whose time is reported ([`DEFAULT_LEVEL`] unless asked).
    pub level: f64,
    /// Time at which the mixing index reaches `level`, if before `until`.
    pub t_mixed_s: Option<f64>,
    /// The prediction with D at the ends of its 95 % interval, where the
    /// model states D's error.
    pub spread: Option<Spread>,
    /// The 95 % interval from the selected candidate's bootstrap, where
    /// model.json holds its refits.
    pub interval: Option<Interval>,
    /// The candidates that predicted the held-out data about as well
    /// ([`crate::rivals`]), where [`crate::process::write_prediction_at`]
    /// ran them.
    pub rivals: Option<crate::rivals::Rivals>,
}

/// The 95 % interval of a prediction over the selected candidate's
/// bootstrap refits (`Candidate::bootstrap_values`), the model run with
/// each resample's parameters: their 2.5 and 97.5 percentiles, or, where
/// the refits held reference runs' values in turn (`kiln fit
/// --hold-from`), the interval for a new run of [`crate::new_run`].
#[derive(Debug, Clone)]
pub struct Interval {
    /// Refits the interval is over.
    pub resamples: usize,
    /// The mixing index at the last time: 2.5 and 97.5 percentiles.
    pub mixing_end: (f64, f64),
    /// The time to the mixing level: its 2.5 and 97.5 percentiles
    /// (None: beyond `until`).
    pub t_mixed_s: (Option<f64>, Option<f64>),
    /// Refits that reach the level before `until`.
    pub reached: usize,
    /// The mixing index at each of the prediction's times: 2.5 ...
    pub mixing_lo: Vec<f64>,
    /// ... and 97.5 percentiles.
    pub mixing_hi: Vec<f64>,
    /// The reference runs whose rows the refits held in turn (`kiln fit
    /// --hold-from`; 0: none): the interval is then for a new run.
    pub references: usize,
}

impl Interval {
    /// What it is over: `64 bootstrap refits`, or `64 bootstrap refits,
    /// each holding one of 6 reference runs' values, for a new run`.
    pub fn over(&self) -> String {
        if self.references > 0 {
            format!(
                "{} bootstrap refits, each holding one of {} reference runs' values, for a new run",
                self.resamples, self.references
            )
        } else {
            format!("{} bootstrap refits", self.resamples)
        }
    }

    /// [`Interval::over`] short enough for a legend: `64 refits, for a
    /// new run (6 references)`.
    pub fn over_short(&self) -> String {
        if self.references > 0 {
            format!(
                "{} refits, for a new run ({} references)",
                self.resamples, self.references
            )
        } else {
            format!("{} bootstrap refits", self.resamples)
        }
    }
}

/// The fewest bootstrap refits an [`Interval`] is drawn from.
pub const MIN_INTERVAL_REFITS: usize = 8;

/// The [`Interval`] of `m`'s prediction at `times_s` to `until_s`, with
/// the time to `level`; None without enough refits of its selected
/// candidate.
pub fn interval(
    m: &ReducedModel,
    times_s: &[f64],
    until_s: f64,
    level: f64,
) -> Result<Option<Interval>> {
    let Some(c) = m.selected_candidate() else {
        return Ok(None);
    };
    if c.bootstrap_values.len() < MIN_INTERVAL_REFITS {
        return Ok(None);
    }
    // the reference rows the refits held, where the candidate holds them
    let references = m
        .held_references
        .as_ref()
        .filter(|r| {
            c.parameters
                .iter()
                .any(|p| p.held && r.names.contains(&p.name))
        })
        .map_or(0, |r| r.rows.len());
    let by_row = references > 0 && c.bootstrap_rows.len() == c.bootstrap_values.len();
    let (mut ends, mut t_mix, mut curves, mut held_rows) = (vec![], vec![], vec![], vec![]);
    for (j, values) in c.bootstrap_values.iter().enumerate() {
        let mut r = m.clone();
        let Some(rc) = r.candidates.iter_mut().find(|k| k.name == m.selected) else {
            return Ok(None);
        };
        if values.len() != rc.parameters.len() {
            continue;
        }
        for (p, &v) in rc.parameters.iter_mut().zip(values) {
            p.value = v;
        }
        rc.bootstrap_values.clear();
        let Ok(rows) = r.predict_many(times_s) else {
            continue;
        };
        let mix: Vec<f64> = rows.iter().map(|c| mixing_index(c, r.fill())).collect();
        ends.push(*mix.last().unwrap_or(&f64::NAN));
        t_mix.push(first_crossing(&r, level, times_s, &mix, until_s)?.unwrap_or(f64::INFINITY));
        curves.push(mix);
        if by_row {
            held_rows.push(c.bootstrap_rows[j]);
        }
    }
    if ends.len() < MIN_INTERVAL_REFITS {
        return Ok(None);
    }
    // for a new run: the mixing index at each time, and the log of the
    // time to the level where every refit reaches it
    let new_run = |v: &[f64]| {
        by_row
            .then(|| crate::new_run::interval_95(v, &held_rows))
            .flatten()
            .map(|(lo, hi)| (lo, hi.min(1.0)))
    };
    let end_new = new_run(&ends);
    let curves_new: Option<Vec<(f64, f64)>> = (0..times_s.len())
        .map(|k| new_run(&curves.iter().map(|m| m[k]).collect::<Vec<_>>()))
        .collect();
    let t_new = (by_row && t_mix.iter().all(|t| t.is_finite() && *t > 0.0))
        .then(|| {
            let ln: Vec<f64> = t_mix.iter().map(|t| t.ln()).collect();
            crate::new_run::interval_95(&ln, &held_rows)
        })
        .flatten()
        .map(|(lo, hi)| (lo.exp(), hi.exp()));
    ends.sort_by(f64::total_cmp);
    t_mix.sort_by(f64::total_cmp);
    let q = |v: &[f64], p: f64| {
        let x = p * (v.len() - 1) as f64;
        let (i, f) = (x.floor() as usize, x - x.floor());
        if f == 0.0 || i + 1 >= v.len() {
            v[i]
        } else {
            v[i] + f * (v[i + 1] - v[i])
        }
    };
    let finite = |x: f64| x.is_finite().then_some(x);
    let (mut mixing_lo, mut mixing_hi) = (vec![], vec![]);
    match curves_new {
        Some(b) => (mixing_lo, mixing_hi) = b.into_iter().unzip(),
        None => {
            for k in 0..times_s.len() {
                let mut at: Vec<f64> = curves.iter().map(|m| m[k]).collect();
                at.sort_by(f64::total_cmp);
                mixing_lo.push(q(&at, 0.025));
                mixing_hi.push(q(&at, 0.975));
            }
        }
    }
    let t_mixed_s = match t_new {
        Some((lo, hi)) => (Some(lo), Some(hi)),
        // some refits never reach the level: no upper end for a new run
        None if by_row => (finite(q(&t_mix, 0.025)), None),
        None => (finite(q(&t_mix, 0.025)), finite(q(&t_mix, 0.975))),
    };
    Ok(Some(Interval {
        mixing_lo,
        mixing_hi,
        resamples: ends.len(),
        mixing_end: end_new.unwrap_or((q(&ends, 0.025), q(&ends, 0.975))),
        t_mixed_s,
        reached: t_mix.iter().filter(|t| t.is_finite()).count(),
        references: if by_row { references } else { 0 },
    }))
}

/// How far a prediction moves when D moves within its error: every
/// diffusivity of the predicting model scaled by `1 -+ 1.96 s` (s the
/// relative standard error of the constant D, the bootstrap's where it ran),
/// t0 and the drift held. A sensitivity of the prediction to D, not a full
/// interval over every parameter.
#[derive(Debug, Clone)]
pub struct Spread {
    /// The factors on D: (low, high).
    pub factors: (f64, f64),
    /// Mixing index per time with D low ...
    pub mixing_low_d: Vec<f64>,
    /// ... and with D high.
    pub mixing_high_d: Vec<f64>,
    /// The time to the mixing level with D high (the earliest) and with D
    /// low (None: after `until`).
    pub t_mixed_s: (Option<f64>, Option<f64>),
    /// The basis, in words.
    pub basis: String,
}

/// `m` with every diffusivity scaled by `f`.
fn scaled(m: &ReducedModel, f: f64) -> ReducedModel {
    let mut s = m.clone();
    s.d_cm2_s.value *= f;
    if let Some(c) = s.candidates.iter_mut().find(|c| c.name == m.selected) {
        for p in c
            .parameters
            .iter_mut()
            .filter(|p| p.name.ends_with("_cm2_s"))
        {
            p.value *= f;
        }
    }
    s
}

/// The [`Spread`] of a prediction at `times_s` up to `until_s`, with the
/// time to `level`; None where the model gives D no finite error.
pub fn spread(
    m: &ReducedModel,
    times_s: &[f64],
    until_s: f64,
    level: f64,
) -> Result<Option<Spread>> {
    let d = m.d_cm2_s;
    let (se, kind) = match d.bootstrap_stderr {
        Some(b) if b.is_finite() && b > 0.0 => (b, "bootstrap"),
        _ => (d.stderr, "Jacobian"),
    };
    let rel = se / d.value;
    if !(rel.is_finite() && rel > 0.0) {
        return Ok(None);
    }
    // D stays positive: at most a tenth of itself at the low end
    let factors = ((1.0 - 1.96 * rel).max(0.1), 1.0 + 1.96 * rel);
    let mut mix = vec![];
    let mut t_mix = vec![];
    for f in [factors.0, factors.1] {
        let s = scaled(m, f);
        let mx: Vec<f64> = s
            .predict_many(times_s)?
            .iter()
            .map(|c| mixing_index(c, s.fill()))
            .collect();
        t_mix.push(first_crossing(&s, level, times_s, &mx, until_s)?);
        mix.push(mx);
    }
    Ok(Some(Spread {
        factors,
        mixing_high_d: mix.pop().unwrap_or_default(),
        mixing_low_d: mix.pop().unwrap_or_default(),
        t_mixed_s: (t_mix[1], t_mix[0]),
        basis: format!(
            "D scaled by {:.3} and {:.3} (1 -+ 1.96 {kind} standard errors of the constant D, {:.1} %), t0 and the drift held",
            factors.0,
            factors.1,
            100.0 * rel
        ),
    }))
}

/// The longest prediction: 1e18 s (3e10 years). Far beyond it the
/// solver's steps stop growing (at about 4e14 s on average on the demo's
/// model), so that `kiln predict --until 1e25` ran 50 million steps for four
/// minutes before it failed. No mixing time comes near it: the slowest mode
/// of the step decays to a mixing index of 0.95 in about 0.3 L^2 / D, about
/// 700 s for the paper's drum and 3e13 s for a 100 m kiln at D = 1e-6 cm^2/s.
pub const MAX_UNTIL_S: f64 = 1e18;

/// Checks a prediction's end time `until_s` given as `name`: the message
/// names the value and the allowed range.
pub fn check_until(name: &str, until_s: f64) -> std::result::Result<(), String> {
    if until_s.is_finite() && until_s > 0.0 && until_s <= MAX_UNTIL_S {
        Ok(())
    } else {
        Err(format!(
            "invalid `{name}` = {until_s:?}: allowed a time > 0 s and at most {MAX_UNTIL_S:e} s"
        ))
    }
}

/// Predicts from 0 to `until_s` at `points` times, and finds when the
/// mixing index first reaches `level` (see [`first_crossing`]: the time
/// does not depend on `until_s` or `points`).
pub fn predict(m: &ReducedModel, until_s: f64, points: usize, level: f64) -> Result<Prediction> {
    check_until("--until", until_s).map_err(crate::input)?;
    let n = points.max(2);
    let times_s: Vec<f64> = (0..n)
        .map(|k| until_s * k as f64 / (n - 1) as f64)
        .collect();
    predict_at(m, times_s, until_s, level)
}

/// The most output times a prediction writes (`--times-s`, `--every-s`).
pub const MAX_OUTPUT_TIMES: usize = 100_000;

/// The output times `0, dt, 2 dt, ...` up to `until_s` (`--every-s DT
/// --until T`; `until_s` itself is the last when it is not a multiple).
pub fn every(dt_s: f64, until_s: f64) -> std::result::Result<Vec<f64>, String> {
    check_until("--until", until_s)?;
    let n = until_s / dt_s;
    if !(dt_s.is_finite() && dt_s > 0.0 && n <= MAX_OUTPUT_TIMES as f64) {
        return Err(format!(
            "invalid `--every-s` = {dt_s:?}: allowed a step > 0 s giving at most {MAX_OUTPUT_TIMES} times up to --until = {until_s} s (at least {:e} s)",
            until_s / MAX_OUTPUT_TIMES as f64
        ));
    }
    let mut t: Vec<f64> = (0..=n.floor() as usize).map(|k| k as f64 * dt_s).collect();
    if t.last().is_some_and(|&l| until_s - l > 1e-9 * until_s) {
        t.push(until_s);
    }
    Ok(t)
}

/// Checks a list of output times given as `name` (`--times-s`): finite,
/// non-negative, at most [`MAX_UNTIL_S`], strictly increasing, at most
/// [`MAX_OUTPUT_TIMES`] of them, the last positive.
pub fn check_times(name: &str, times_s: &[f64]) -> std::result::Result<(), String> {
    if times_s.is_empty() || times_s.len() > MAX_OUTPUT_TIMES {
        return Err(format!(
            "invalid `{name}`: {} times: allowed 1 to {MAX_OUTPUT_TIMES}",
            times_s.len()
        ));
    }
    for (k, &t) in times_s.iter().enumerate() {
        if !(t.is_finite() && (0.0..=MAX_UNTIL_S).contains(&t)) {
            return Err(format!(
                "invalid `{name}` value {k} = {t:?}: allowed a time >= 0 s and at most {MAX_UNTIL_S:e} s"
            ));
        }
        if k > 0 && t <= times_s[k - 1] {
            return Err(format!(
                "invalid `{name}` value {k} = {t} s: allowed strictly increasing times (value {} is {} s)",
                k - 1,
                times_s[k - 1]
            ));
        }
    }
    check_until(name, times_s[times_s.len() - 1])
}

/// Predicts at exactly `times_s` (increasing, checked by [`check_times`]),
/// and finds when the mixing index first reaches `level` up to `until_s`.
pub fn predict_at(
    m: &ReducedModel,
    times_s: Vec<f64>,
    until_s: f64,
    level: f64,
) -> Result<Prediction> {
    check_until("--until", until_s).map_err(crate::input)?;
    check_level("--level", level).map_err(crate::input)?;
    let z_cm = kiln_pde::grid::slice_centres(m.length_cm, m.slices);
    let c = m.predict_many(&times_s)?;
    let mixing: Vec<f64> = c.iter().map(|c| mixing_index(c, m.fill())).collect();
    let t_mixed_s = first_crossing(m, level, &times_s, &mixing, until_s)?;
    let spread = spread(m, &times_s, until_s, level)?;
    let interval = interval(m, &times_s, until_s, level)?;
    Ok(Prediction {
        times_s,
        z_cm,
        c,
        mixing,
        fill: m.fill(),
        level,
        t_mixed_s,
        spread,
        interval,
        rivals: None,
    })
}

/// The first time at which the mixing index of `m` reaches `level`, if
/// before `until_s`; `times_s` and `mixing` are a prediction already made.
///
/// The crossing is bracketed on those times together with a grid of 8
/// times per decade from 1e-12 `until_s`, so that it does not depend on the
/// output grid (issue 21, item 2: it was read off the output times, 59 s with
/// `--until 100` and 78,833 s with `--until 1e9`), and then narrowed by
/// rounds of 16 sub-intervals, each round one evaluation of the model (one
/// kiln-pde solve for a D(C) model), to 1e-9 of the time.
pub fn first_crossing(
    m: &ReducedModel,
    level: f64,
    times_s: &[f64],
    mixing: &[f64],
    until_s: f64,
) -> Result<Option<f64>> {
    let decades = 12;
    let log: Vec<f64> = (0..=8 * decades)
        .map(|k| until_s * 10f64.powf(k as f64 / 8.0 - decades as f64))
        .collect();
    let log_mix: Vec<f64> = m
        .predict_many(&log)?
        .iter()
        .map(|c| mixing_index(c, m.fill()))
        .collect();
    let mut scan: Vec<(f64, f64)> = times_s
        .iter()
        .copied()
        .zip(mixing.iter().copied())
        .chain(log.into_iter().zip(log_mix))
        .filter(|(t, _)| *t <= until_s)
        .collect();
    scan.sort_by(|a, b| a.0.total_cmp(&b.0));
    let Some(k) = scan.iter().position(|&(_, v)| v >= level) else {
        return Ok(None);
    };
    if k == 0 {
        return Ok(Some(scan[0].0));
    }
    let (mut a, mut b) = (scan[k - 1], scan[k]);
    for _ in 0..10 {
        if b.0 - a.0 <= 1e-9 * b.0 {
            break;
        }
        let inner: Vec<f64> = (1..16)
            .map(|i| a.0 + (b.0 - a.0) * i as f64 / 16.0)
            .collect();
        let mix = m.predict_many(&inner)?;
        let mut prev = a;
        for (t, c) in inner.into_iter().zip(mix) {
            let v = mixing_index(&c, m.fill());
            if v >= level {
                b = (t, v);
                break;
            }
            prev = (t, v);
        }
        a = prev;
    }
    let w = ((level - a.1) / (b.1 - a.1)).clamp(0.0, 1.0);
    Ok(Some(a.0 + w * (b.0 - a.0)))
}

/// The mixing index at which the prediction has levelled off, if it has:
/// it moved by less than 0.005 over the second half of its times and is
/// below the prediction's level (a counter-flux that balances diffusion:
/// mixing arrests).
pub fn arrest(pr: &Prediction) -> Option<f64> {
    let (&t_end, &m_end) = (pr.times_s.last()?, pr.mixing.last()?);
    let k = pr.times_s.iter().position(|&t| t >= 0.5 * t_end)?;
    (t_end > 0.0 && m_end < pr.level && (m_end - pr.mixing[k]).abs() < 0.005).then_some(m_end)
}

/// The time to the prediction's mixing level in words, with its interval
/// or spread: "954 s (658 s to 1730 s, the 95 % interval over 64 bootstrap
/// refits)", "954 s (658 to 1730 s with D in its 95 % interval)", "beyond
/// 600 s", "beyond 600 s: the model arrests at a mixing index of 0.213".
pub fn mixed_words(pr: &Prediction, until_s: f64) -> String {
    let level = pr.level;
    let beyond = match (arrest(pr), &pr.interval) {
        (Some(m), Some(i)) => format!(
            "beyond {until_s} s: the model arrests at a mixing index of {m:.3} ({:.3} to {:.3}, the 95 % interval over {})",
            i.mixing_end.0, i.mixing_end.1, i.over()
        ),
        (Some(m), None) => {
            format!("beyond {until_s} s: the model arrests at a mixing index of {m:.3}")
        }
        (None, Some(i)) => format!(
            "beyond {until_s} s ({} of {} reach {level} by {until_s} s{}; the mixing index at {until_s} s lies between {:.3} and {:.3}, their 95 % interval)",
            i.reached,
            i.over(),
            i.t_mixed_s
                .0
                .map(|a| format!(", the first 2.5 % by {a:.0} s"))
                .unwrap_or_default(),
            i.mixing_end.0,
            i.mixing_end.1
        ),
        (None, None) => format!("beyond {until_s} s"),
    };
    // the bootstrap interval where it ran, else the sensitivity to D
    let spread = pr.spread.as_ref().map(|s| s.t_mixed_s);
    match (pr.t_mixed_s, &pr.interval, spread) {
        (Some(t), Some(i), _) => match i.t_mixed_s {
            (Some(a), hi) => format!(
                "{t:.0} s ({a:.0} s to {}, the 95 % interval over {})",
                hi.map(|b| format!("{b:.0} s"))
                    .unwrap_or_else(|| format!("beyond {until_s} s")),
                i.over()
            ),
            (None, _) => format!("{t:.0} s"),
        },
        (None, Some(_), _) => beyond,
        (Some(t), None, Some((Some(a), Some(b)))) => {
            format!("{t:.0} s ({a:.0} to {b:.0} s with D in its 95 % interval)")
        }
        (Some(t), None, Some((Some(a), None))) => {
            format!("{t:.0} s ({a:.0} s to {beyond} with D in its 95 % interval)")
        }
        (Some(t), None, _) => format!("{t:.0} s"),
        (None, None, Some((Some(a), _))) => {
            format!("{beyond} (from {a:.0} s with D at the top of its 95 % interval)")
        }
        (None, None, _) => beyond,
    }
}

/// Where the prediction's own mixing index at its last time lies outside
/// its bootstrap [`Interval`], the warning to state beside it: the refits
/// do not scatter about the fit (on the paper's scene, seed 6, the
/// counter-flux's tau of 202 s sits at its bound and its refits saturate
/// sooner: 0.149 against an interval of 0.151 to 0.362), so neither the
/// point nor the interval alone says what the model expects.
pub fn interval_warning(pr: &Prediction) -> Option<String> {
    let i = pr.interval.as_ref()?;
    let (&end, &t) = (pr.mixing.last()?, pr.times_s.last()?);
    let (lo, hi) = i.mixing_end;
    (end < lo || end > hi).then(|| {
        format!(
            "the mixing index at {t} s, {end:.3}, lies {} its own 95 % bootstrap interval ({lo:.3} to {hi:.3}, over {}): the refits do not scatter about the fit (a parameter at or near its bound, or held reference values the fit's own are not central among), so read the prediction as the range from {:.3} to {:.3}",
            if end < lo { "below" } else { "above" },
            i.over(),
            end.min(lo),
            end.max(hi)
        )
    })
}

/// The prediction as tidy CSV (`t_s,z_cm,c`).
pub fn prediction_profiles(pr: &Prediction) -> Profiles {
    Profiles {
        times_s: pr.times_s.clone(),
        z_cm: pr.z_cm.clone(),
        c: pr.c.clone(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::CandidateName;

    /// The paper run's model (model.json of figures/paper_run), its
    /// selected candidate refitted to `refits` perturbed parameter sets.
    fn paper_model(refits: usize) -> ReducedModel {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../figures/paper_run/model.json"
        );
        let mut m = ReducedModel::read(std::path::Path::new(path)).unwrap();
        let selected = m.selected;
        let c = m
            .candidates
            .iter_mut()
            .find(|c| c.name == selected)
            .expect("a selected candidate");
        let base: Vec<f64> = c.parameters.iter().map(|p| p.value).collect();
        // D from 0.8 to 1.2 times its value, the rest held
        c.bootstrap_values = (0..refits)
            .map(|k| {
                let mut v = base.clone();
                v[0] *= 0.8 + 0.4 * k as f64 / (refits.max(2) - 1) as f64;
                v
            })
            .collect();
        m
    }

    /// The interval says it held the reference runs only where its
    /// candidate holds their values (`kiln fit --hold-from`).
    #[test]
    fn an_interval_names_reference_runs_only_where_its_candidate_holds_them() {
        let mut m = paper_model(9);
        m.held_references = Some(crate::hold::HeldReferences {
            file: "refs.csv".into(),
            names: vec!["tau_s".into(), "u_inf_cm_s".into()],
            rows: vec![vec![20.0, -0.06], vec![22.0, -0.07]],
        });
        let times = [0.0, 25.0, 50.0];
        let i = interval(&m, &times, 50.0, DEFAULT_LEVEL).unwrap().unwrap();
        assert_eq!(i.references, 0);
        assert_eq!(i.over(), "9 bootstrap refits");
        let selected = m.selected;
        let c = m
            .candidates
            .iter_mut()
            .find(|c| c.name == selected)
            .unwrap();
        assert_eq!(c.name, CandidateName::ConstantBuildingExchange);
        c.parameters
            .iter_mut()
            .filter(|p| p.name == "tau_s")
            .for_each(|p| p.held = true);
        // a model.json without the rows each refit held: the percentiles
        let pct = interval(&m, &times, 50.0, DEFAULT_LEVEL).unwrap().unwrap();
        assert_eq!(pct.references, 0);
        let selected = m.selected;
        let c = m
            .candidates
            .iter_mut()
            .find(|c| c.name == selected)
            .unwrap();
        c.bootstrap_rows = (0..c.bootstrap_values.len()).map(|r| r % 2).collect();
        let i = interval(&m, &times, 50.0, DEFAULT_LEVEL).unwrap().unwrap();
        assert_eq!(i.references, 2);
        assert!(i
            .over()
            .ends_with("each holding one of 2 reference runs' values, for a new run"));
        // for a new run of two references (t_1): wider than the percentiles
        assert!(
            i.mixing_end.1 - i.mixing_end.0 > pct.mixing_end.1 - pct.mixing_end.0,
            "{i:?} {pct:?}"
        );
        assert!(i.mixing_lo[2] < pct.mixing_lo[2] && i.mixing_hi[2] > pct.mixing_hi[2]);
    }

    #[test]
    fn the_interval_brackets_the_prediction() {
        let m = paper_model(9);
        assert_ne!(m.selected, CandidateName::Constant);
        let pr = predict_at(&m, vec![0.0, 25.0, 50.0, 300.0], 300.0, DEFAULT_LEVEL).unwrap();
        let i = pr.interval.clone().expect("an interval from 9 refits");
        assert_eq!(i.resamples, 9);
        let end = *pr.mixing.last().unwrap();
        assert!(
            i.mixing_end.0 < end && end < i.mixing_end.1,
            "{i:?} vs {end}"
        );
        // a larger D mixes more: the interval is not a point
        assert!(i.mixing_end.1 - i.mixing_end.0 > 0.01, "{i:?}");
        assert!(mixed_words(&pr, 300.0).contains("9 bootstrap refits"));
    }

    /// The bug: seed 6's forecast gave 0.149 at 50 s beside "95 % interval
    /// 0.151 to 0.362" and said nothing of the point lying outside it.
    #[test]
    fn a_prediction_outside_its_own_interval_is_said_to_be() {
        let m = paper_model(9);
        let times = vec![0.0, 25.0, 50.0];
        let pr = predict_at(&m, times.clone(), 50.0, DEFAULT_LEVEL).unwrap();
        assert!(interval_warning(&pr).is_none(), "{:?}", pr.interval);
        // every refit with a larger D: the interval lies above the point
        let mut m = paper_model(9);
        let sel = m.selected;
        let c = m.candidates.iter_mut().find(|c| c.name == sel).unwrap();
        for v in c.bootstrap_values.iter_mut() {
            v[0] *= 1.5;
        }
        let pr = predict_at(&m, times, 50.0, DEFAULT_LEVEL).unwrap();
        let w = interval_warning(&pr).expect("a warning");
        assert!(
            w.contains("lies below its own 95 % bootstrap interval"),
            "{w}"
        );
        assert!(w.contains(&format!("{:.3}", pr.mixing[2])), "{w}");
    }

    #[test]
    fn too_few_refits_give_no_interval() {
        let m = paper_model(MIN_INTERVAL_REFITS - 1);
        let pr = predict_at(&m, vec![0.0, 50.0], 50.0, DEFAULT_LEVEL).unwrap();
        assert!(pr.interval.is_none());
    }

    /// `--level`: the time to a lower mixing index comes earlier, its
    /// interval with it, and the words name the level.
    #[test]
    fn a_lower_level_is_reached_earlier() {
        let m = paper_model(9);
        let times = vec![0.0, 25.0, 50.0, 300.0, 3000.0];
        let at = |level: f64| predict_at(&m, times.clone(), 3000.0, level).unwrap();
        // (this model arrests near 0.18: 0.95 is never reached)
        let (hi, lo) = (at(0.1), at(0.05));
        let (t_hi, t_lo) = (hi.t_mixed_s.unwrap(), lo.t_mixed_s.unwrap());
        assert!(t_lo < t_hi, "{t_lo} against {t_hi}");
        let i = lo.interval.as_ref().unwrap();
        let (a, b) = (i.t_mixed_s.0.unwrap(), i.t_mixed_s.1.unwrap());
        assert!(a <= t_lo && t_lo <= b, "{a} <= {t_lo} <= {b}");
        assert!(
            b < hi.interval.as_ref().unwrap().t_mixed_s.1.unwrap(),
            "{i:?}"
        );
        assert!(mixed_words(&lo, 3000.0).starts_with(&format!("{t_lo:.0} s (")));
        assert!(at(0.95).t_mixed_s.is_none());
        assert!(mixed_words(&at(0.95), 3000.0).contains("arrests"));
        // the mixing index itself does not depend on the level
        assert_eq!(lo.mixing, hi.mixing);
        for bad in [0.0, 1.0, -0.5, f64::NAN, 95.0] {
            let e = predict_at(&m, times.clone(), 3000.0, bad)
                .unwrap_err()
                .to_string();
            assert!(e.contains("--level") && e.contains("> 0 and < 1"), "{e}");
        }
    }
}

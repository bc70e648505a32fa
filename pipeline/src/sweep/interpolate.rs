//! The reduced model between the points of a collected sweep (`kiln
//! predict --at`).

use std::path::Path;

use super::file::SweepFile;
use super::trends_file::TrendsFile;
use crate::error::Result;
use crate::input;
use crate::model::{CandidateName, ReducedModel};
use crate::run_dir::file;

/// The reduced model between the points of a collected sweep: D and t0
/// linear between the two fitted points around `x` (an error outside them).
pub fn interpolate(dir: &Path, x: f64) -> Result<ReducedModel> {
    let sw = TrendsFile::read(dir)?;
    let param = sw.parameter;
    let mut pts: Vec<(f64, usize)> = sw
        .rows
        .iter()
        .enumerate()
        .map(|(k, r)| (r.value, k))
        .collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (lo, hi) = match (pts.first(), pts.last()) {
        (Some(a), Some(b)) => (a.0, b.0),
        _ => {
            return Err(input(format!(
                "{}: the sweep has no fitted point",
                dir.display()
            )))
        }
    };
    if !(x >= lo && x <= hi) {
        return Err(input(format!(
            "invalid `--at` = {x}: allowed {param} between the fitted points, {lo} to {hi}"
        )));
    }
    let models: Vec<ReducedModel> = sw
        .rows
        .iter()
        .map(|r| {
            let k = sw_values_index(dir, r.value)?;
            ReducedModel::read(&dir.join(format!("point_{k:03}")).join(file::MODEL))
        })
        .collect::<Result<_, _>>()?;
    let j = pts
        .windows(2)
        .position(|w| x >= w[0].0 && x <= w[1].0)
        .unwrap_or(0);
    let (a, b) = if pts.len() == 1 {
        (pts[0], pts[0])
    } else {
        (pts[j], pts[j + 1])
    };
    let w = if b.0 > a.0 {
        (x - a.0) / (b.0 - a.0)
    } else {
        0.0
    };
    let (ma, mb) = (&models[a.1], &models[b.1]);
    let mut m = ma.clone();
    let lerp = |p: f64, q: f64| (1.0 - w) * p + w * q;
    m.d_cm2_s.value = lerp(ma.d_cm2_s.value, mb.d_cm2_s.value);
    m.d_cm2_s.stderr = lerp(ma.d_cm2_s.stderr, mb.d_cm2_s.stderr);
    m.t0_s.value = lerp(ma.t0_s.value, mb.t0_s.value);
    m.t0_s.stderr = lerp(ma.t0_s.stderr, mb.t0_s.stderr);
    m.d_norm_cm2_s = None;
    // the interpolation is of the constant model's D and t0
    m.selected = CandidateName::Constant;
    m.selection = None;
    m.method = format!(
        "interpolated in {param} = {x} between the sweep's points {} and {}",
        a.0, b.0
    );
    Ok(m)
}

fn sw_values_index(dir: &Path, v: f64) -> Result<usize> {
    let text = std::fs::read_to_string(dir.join("sweep.toml"))
        .map_err(|e| input(format!("{}: {e}", dir.join("sweep.toml").display())))?;
    let sw: SweepFile = toml::from_str(&text)
        .map_err(|e| input(format!("{}: {e}", dir.join("sweep.toml").display())))?;
    sw.values
        .iter()
        .position(|&x| x == v)
        .ok_or_else(|| input(format!("{}: value {v} is not in sweep.toml", dir.display())))
}

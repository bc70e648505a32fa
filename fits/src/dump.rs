//! LAMMPS / LIGGGHTS custom dumps (`dump ... custom ... id type radius x y z`)
//! turned into axial profiles and particle trajectories, so that users of
//! those codes can fit their own runs.
//!
//! Each snapshot is the block `ITEM: TIMESTEP`, `ITEM: NUMBER OF ATOMS`,
//! `ITEM: BOX BOUNDS ...` and `ITEM: ATOMS <columns>`; the columns are found
//! by name (`id`, `type`, `radius` or `diameter`, and the axial coordinate).

use crate::error::{FitError, Result};

/// One snapshot of the particles.
#[derive(Debug, Clone)]
pub struct Snapshot {
    /// The timestep number.
    pub timestep: u64,
    /// Particle ids, sorted increasing.
    pub ids: Vec<u64>,
    /// Particle types.
    pub types: Vec<u32>,
    /// Radii in the dump's length unit.
    pub radius: Vec<f64>,
    /// Axial coordinates in the dump's length unit.
    pub z: Vec<f64>,
}

/// Parses a custom dump; `axis` names the column along the cylinder (`z`).
pub fn parse(text: &str, axis: &str) -> Result<Vec<Snapshot>> {
    let mut out: Vec<Snapshot> = vec![];
    let mut lines = text.lines().enumerate().peekable();
    let err = |ln: usize, m: String| FitError::Data(format!("dump line {}: {m}", ln + 1));
    // a dump cut short inside its last line would parse that line's last
    // number cut short too (a z of 0.01 for 0.01234; issue 21, item 4)
    if !text.is_empty() && !text.ends_with('\n') {
        return Err(err(
            text.lines().count().saturating_sub(1),
            "the dump ends inside a line (cut short while it was written?); remove the last, incomplete line".into(),
        ));
    }
    while let Some((ln, line)) = lines.next() {
        if line.trim().is_empty() {
            continue;
        }
        if !line.starts_with("ITEM: TIMESTEP") {
            return Err(err(
                ln,
                format!("expected `ITEM: TIMESTEP`, found `{line}`"),
            ));
        }
        let (ln, ts) = lines
            .next()
            .ok_or_else(|| err(ln, "missing timestep".into()))?;
        let timestep: u64 = ts
            .trim()
            .parse()
            .map_err(|_| err(ln, format!("timestep `{ts}` is not an integer")))?;
        let (ln, item) = lines
            .next()
            .ok_or_else(|| err(ln, "missing `ITEM: NUMBER OF ATOMS`".into()))?;
        if !item.starts_with("ITEM: NUMBER OF ATOMS") {
            return Err(err(
                ln,
                format!("expected `ITEM: NUMBER OF ATOMS`, found `{item}`"),
            ));
        }
        let (ln, na) = lines
            .next()
            .ok_or_else(|| err(ln, "missing atom count".into()))?;
        let n: usize = na
            .trim()
            .parse()
            .map_err(|_| err(ln, format!("atom count `{na}` is not an integer")))?;
        let (ln, bb) = lines
            .next()
            .ok_or_else(|| err(ln, "missing `ITEM: BOX BOUNDS`".into()))?;
        if !bb.starts_with("ITEM: BOX BOUNDS") {
            return Err(err(
                ln,
                format!("expected `ITEM: BOX BOUNDS`, found `{bb}`"),
            ));
        }
        for _ in 0..3 {
            lines.next();
        }
        let (ln, atoms) = lines
            .next()
            .ok_or_else(|| err(ln, "missing `ITEM: ATOMS`".into()))?;
        let cols: Vec<&str> = atoms
            .strip_prefix("ITEM: ATOMS")
            .ok_or_else(|| err(ln, format!("expected `ITEM: ATOMS`, found `{atoms}`")))?
            .split_whitespace()
            .collect();
        let find = |name: &str| cols.iter().position(|c| *c == name);
        let ci = find("id").ok_or_else(|| err(ln, "no `id` column".into()))?;
        let ct = find("type").ok_or_else(|| err(ln, "no `type` column".into()))?;
        let (cr, halve) = match (find("radius"), find("diameter")) {
            (Some(c), _) => (c, false),
            (None, Some(c)) => (c, true),
            _ => return Err(err(ln, "no `radius` or `diameter` column".into())),
        };
        let cz =
            find(axis).ok_or_else(|| err(ln, format!("no `{axis}` column (the cylinder axis)")))?;
        let mut rows: Vec<(u64, u32, f64, f64)> = Vec::with_capacity(n);
        for _ in 0..n {
            let (ln, l) = lines.next().ok_or_else(|| {
                err(
                    ln,
                    format!("snapshot at timestep {timestep} ends before its {n} atoms"),
                )
            })?;
            let f: Vec<&str> = l.split_whitespace().collect();
            let num = |c: usize| -> Result<f64> {
                let s = f
                    .get(c)
                    .ok_or_else(|| err(ln, format!("too few columns in `{l}`")))?;
                let v: f64 = s
                    .parse()
                    .map_err(|_| err(ln, format!("`{s}` is not a number")))?;
                if !v.is_finite() {
                    return Err(err(ln, format!("`{s}` is not finite")));
                }
                Ok(v)
            };
            let int = |c: usize, what: &str| -> Result<u64> {
                let s = f
                    .get(c)
                    .ok_or_else(|| err(ln, format!("too few columns in `{l}`")))?;
                s.parse()
                    .map_err(|_| err(ln, format!("{what} `{s}` is not an integer >= 0")))
            };
            if f.len() != cols.len() {
                return Err(err(
                    ln,
                    format!(
                        "{} columns where `ITEM: ATOMS` names {}",
                        f.len(),
                        cols.len()
                    ),
                ));
            }
            let r = num(cr)? * if halve { 0.5 } else { 1.0 };
            let ty =
                u32::try_from(int(ct, "type")?).map_err(|_| err(ln, "type too large".into()))?;
            rows.push((int(ci, "id")?, ty, r, num(cz)?));
        }
        rows.sort_by_key(|r| r.0);
        if let Some(w) = rows.windows(2).find(|w| w[0].0 == w[1].0) {
            return Err(FitError::Data(format!(
                "timestep {timestep}: particle id {} appears twice",
                w[0].0
            )));
        }
        if let Some(prev) = out.last() {
            if timestep <= prev.timestep {
                return Err(err(
                    ln,
                    format!(
                        "timestep {timestep} after timestep {}: snapshots must be in increasing time, each once",
                        prev.timestep
                    ),
                ));
            }
        }
        out.push(Snapshot {
            timestep,
            ids: rows.iter().map(|r| r.0).collect(),
            types: rows.iter().map(|r| r.1).collect(),
            radius: rows.iter().map(|r| r.2).collect(),
            z: rows.iter().map(|r| r.3).collect(),
        });
    }
    if out.is_empty() {
        return Err(FitError::Data("the dump holds no snapshot".into()));
    }
    Ok(out)
}

/// The cylinder and the slices, in the dump's length unit.
#[derive(Debug, Clone, Copy)]
pub struct Layout {
    /// Axial position of the left end cap.
    pub z_min: f64,
    /// Cylinder length.
    pub length: f64,
    /// Number of equal slices.
    pub slices: usize,
    /// Particles of this type are the small species.
    pub small_type: u32,
}

impl Layout {
    /// The slice holding axial position `z` (clamped to the cylinder).
    pub fn slice_of(&self, z: f64) -> usize {
        (((z - self.z_min) / self.length * self.slices as f64)
            .floor()
            .max(0.0) as usize)
            .min(self.slices - 1)
    }
}

/// Volume fraction of the small species per slice and snapshot (particles
/// counted in the slice of their centre, weighted by r^3).
pub fn profiles(snaps: &[Snapshot], lay: &Layout) -> Result<Vec<Vec<f64>>> {
    if lay.slices == 0 || !lay.length.is_finite() || lay.length <= 0.0 {
        return Err(FitError::Data(format!(
            "slices = {}, length = {}: allowed >= 1 and > 0",
            lay.slices, lay.length
        )));
    }
    if !snaps.iter().any(|s| s.types.contains(&lay.small_type)) {
        let mut types: Vec<u32> = snaps.iter().flat_map(|s| s.types.iter().copied()).collect();
        types.sort_unstable();
        types.dedup();
        let types: Vec<String> = types.iter().map(|t| t.to_string()).collect();
        return Err(FitError::Data(format!(
            "--small-type {}: no particle has this type (the dump's types: {})",
            lay.small_type,
            types.join(", ")
        )));
    }
    let (lo, hi) = (lay.z_min, lay.z_min + lay.length);
    let slack = 1e-9 * lay.length;
    snaps
        .iter()
        .map(|s| {
            let mut small = vec![0.0; lay.slices];
            let mut all = vec![0.0; lay.slices];
            for i in 0..s.z.len() {
                if !(lo - slack..=hi + slack).contains(&s.z[i]) {
                    return Err(FitError::Data(format!(
                        "timestep {}: particle id {} at {} lies outside the cylinder [z_min, z_min + length] = [{lo}, {hi}]; check --z-min, --length and --axis",
                        s.timestep, s.ids[i], s.z[i]
                    )));
                }
                let k = lay.slice_of(s.z[i]);
                let v = s.radius[i].powi(3);
                all[k] += v;
                if s.types[i] == lay.small_type {
                    small[k] += v;
                }
            }
            if let Some(k) = all.iter().position(|&a| a == 0.0) {
                let w = lay.length / lay.slices as f64;
                return Err(FitError::Data(format!(
                    "timestep {}: slice {k} ({} to {}) holds no particle; check --z-min, --length and --slices",
                    s.timestep,
                    lo + k as f64 * w,
                    lo + (k + 1) as f64 * w
                )));
            }
            Ok(small.iter().zip(&all).map(|(a, b)| a / b).collect())
        })
        .collect()
}

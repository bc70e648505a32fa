//! The small CSV files of a run folder (angles, energy, sections, q), read
//! by their header's column names.

use std::path::Path;

use crate::error::{Context, Result};

/// The named columns of a CSV file with a header, as strings.
pub fn rows(path: &Path, cols: &[&str]) -> Result<Vec<Vec<String>>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let idx: Vec<usize> = cols
        .iter()
        .map(|c| {
            head.iter()
                .position(|h| h == c)
                .ok_or_else(|| fail!("{}: no column `{c}`", path.display()))
        })
        .collect::<Result<_>>()?;
    Ok(lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            idx.iter()
                .map(|&i| f.get(i).unwrap_or(&"").to_string())
                .collect()
        })
        .collect())
}

/// A CSV field as a number (NaN when it is none).
pub fn num(s: &str) -> f64 {
    s.trim().parse().unwrap_or(f64::NAN)
}

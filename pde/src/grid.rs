//! The uniform cell-centred grid on `-L/2 <= z <= L/2` and slice averages.

use crate::error::{check_range, PdeError, Result};

/// A uniform cell-centred grid of `cells` cells on `[-L/2, L/2]` (SI: metres).
///
/// Cell `i` covers `[z_{i-1/2}, z_{i+1/2}]` with `z_{i-1/2} = -L/2 + i h`,
/// `h = L / N`; its centre is `z_i = -L/2 + (i + 1/2) h`. The unknowns are
/// cell averages, so `sum_i C_i h` is the amount of small particles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    /// Cylinder length L in metres.
    pub length_m: f64,
    /// Number of cells N (at least 1).
    pub cells: usize,
}

/// The most cells a grid may have: a solve holds about 15 vectors of this
/// length (120 MB at 1e6), and 1e9 asked for 8 GB before it aborted (issue
/// 21, item 11). The paper's drum needs 200 to 1,000.
pub const MAX_CELLS: usize = 1_000_000;

impl Grid {
    /// Builds a grid, checking `L > 0` and `1 <= N <=` [`MAX_CELLS`].
    pub fn new(length_m: f64, cells: usize) -> Result<Self> {
        check_range(
            "length",
            length_m,
            f64::MIN_POSITIVE,
            f64::MAX,
            "a finite length > 0",
        )?;
        if cells == 0 || cells > MAX_CELLS {
            return Err(PdeError::invalid(
                "cells",
                cells,
                &format!("an integer 1 <= cells <= {MAX_CELLS}"),
            ));
        }
        Ok(Grid { length_m, cells })
    }

    /// Cell width h = L / N.
    pub fn h(&self) -> f64 {
        self.length_m / self.cells as f64
    }

    /// Left end `-L/2`.
    pub fn z_min(&self) -> f64 {
        -0.5 * self.length_m
    }

    /// Centre of cell `i`.
    pub fn centre(&self, i: usize) -> f64 {
        self.z_min() + (i as f64 + 0.5) * self.h()
    }

    /// Position of face `i` (face 0 is the left end cap, face N the right).
    pub fn face(&self, i: usize) -> f64 {
        self.z_min() + i as f64 * self.h()
    }

    /// All cell centres.
    pub fn centres(&self) -> Vec<f64> {
        (0..self.cells).map(|i| self.centre(i)).collect()
    }

    /// Total amount `sum_i C_i h` of a cell-average field.
    pub fn amount(&self, c: &[f64]) -> f64 {
        // Kahan-compensated so that conservation can be checked to round-off.
        let mut s = 0.0f64;
        let mut comp = 0.0f64;
        for &x in c {
            let y = x - comp;
            let t = s + y;
            comp = (t - s) - y;
            s = t;
        }
        s * self.h()
    }
}

/// Averages a cell field over `slices` equal slices of the same cylinder
/// (what a DEM slice measures). Each slice average is the exact integral of
/// the piecewise-constant cell field over the slice, divided by its width, so
/// it is exact for any pair of `cells` and `slices`.
pub fn slice_average(grid: &Grid, c: &[f64], slices: usize) -> Result<Vec<f64>> {
    if slices == 0 {
        return Err(PdeError::invalid("slices", slices, "an integer >= 1"));
    }
    if c.len() != grid.cells {
        return Err(PdeError::invalid(
            "profile length",
            c.len(),
            &format!("exactly {} values (one per cell)", grid.cells),
        ));
    }
    let n = grid.cells as f64;
    let s = slices as f64;
    let mut out = vec![0.0; slices];
    // Work in units of cells: slice k covers [k N/S, (k+1) N/S].
    for (k, o) in out.iter_mut().enumerate() {
        let a = k as f64 * n / s;
        let b = (k + 1) as f64 * n / s;
        let i0 = a.floor() as usize;
        let i1 = (b.ceil() as usize).min(grid.cells);
        let mut acc = 0.0;
        for (i, &ci) in c.iter().enumerate().take(i1).skip(i0) {
            let lo = (i as f64).max(a);
            let hi = ((i + 1) as f64).min(b);
            if hi > lo {
                acc += ci * (hi - lo);
            }
        }
        *o = acc / (b - a);
    }
    Ok(out)
}

/// Centres of `slices` equal slices on `[-L/2, L/2]`.
pub fn slice_centres(length_m: f64, slices: usize) -> Vec<f64> {
    let w = length_m / slices as f64;
    (0..slices)
        .map(|k| -0.5 * length_m + (k as f64 + 0.5) * w)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slice_average_is_exact_for_non_dividing_counts() {
        let g = Grid::new(7.0, 10).unwrap();
        let c: Vec<f64> = (0..10).map(|i| i as f64).collect();
        let s = slice_average(&g, &c, 3).unwrap();
        let total: f64 = s.iter().sum::<f64>() * 7.0 / 3.0;
        assert!((total - g.amount(&c)).abs() < 1e-12);
        // first slice covers cells 0..3.333: (0+1+2+3*0.333)/3.333
        assert!((s[0] - (3.0 + 3.0 / 3.0) / (10.0 / 3.0)).abs() < 1e-12);
    }

    #[test]
    fn grid_rejects_bad_input() {
        assert!(Grid::new(-1.0, 10).is_err());
        assert!(Grid::new(f64::NAN, 10).is_err());
        assert!(Grid::new(1.0, 0).is_err());
    }
}

//! `kiln pde solve` and `kiln pde convergence`.

use std::path::Path;

use kiln_pde::file::{ModelFile, Profiles};
use kiln_pde::grid::{slice_average, slice_centres};
use kiln_pde::Solver;

use crate::error::{input, CmdResult};

/// Runs `kiln pde solve`.
pub fn solve(model: &Path, out: &Path, slices: Option<usize>) -> CmdResult {
    let mf = ModelFile::read(model)?;
    if slices == Some(0) {
        return Err(input(
            "invalid `--slices` = 0: allowed an integer >= 1".into(),
        ));
    }
    let t0 = std::time::Instant::now();
    let mut solver = Solver::new(&mf.model, mf.cells, mf.options)?;
    let amount0 = solver.grid().amount(solver.initial());
    let sol = solver.solve(&mf.times_s)?;
    let wall = t0.elapsed().as_secs_f64();
    let g = sol.grid;
    let (z_cm, c) = match slices {
        None => (
            g.centres().iter().map(|z| z * 100.0).collect(),
            sol.profiles.clone(),
        ),
        Some(k) => (
            slice_centres(g.length_m * 100.0, k),
            sol.profiles
                .iter()
                .map(|p| slice_average(&g, p, k))
                .collect::<Result<Vec<_>, _>>()?,
        ),
    };
    Profiles {
        times_s: mf.times_s.clone(),
        z_cm,
        c,
    }
    .write(out)?;
    let amount1 = g.amount(sol.profiles.last().unwrap());
    let s = sol.stats;
    eprintln!(
        "kiln pde solve: {} cells, {} -> {} in {:.3} ms: {} steps ({} rejected), {} Newton iterations, C in [{:.3e}, {:.6}], amount drift {:.1e}",
        mf.cells,
        mf.options.scheme.name(),
        out.display(),
        wall * 1e3,
        s.steps,
        s.rejected,
        s.newton_iterations,
        s.c_min,
        s.c_max,
        (amount1 - amount0) / amount0.abs().max(1e-300)
    );
    Ok(())
}

/// Runs `kiln pde convergence`: CSVs and SVGs in `out`.
pub fn convergence(out: &Path, quick: bool) -> CmdResult {
    let r = kiln_pipeline::convergence::convergence(out, quick)?;
    eprintln!("kiln pde convergence -> {}", out.display());
    for l in r.lines() {
        eprintln!("{l}");
    }
    Ok(())
}

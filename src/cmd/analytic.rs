//! `kiln analytic`: exact slice averages of the constant-D step problem.

use std::path::PathBuf;

use kiln_pde::exact::StepSolution;
use kiln_pde::file::Profiles;
use kiln_pde::grid::slice_centres;

use crate::error::{input, CmdResult};

/// Flags of `kiln analytic`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Diffusion coefficient D in cm^2/s (> 0).
    #[arg(long, allow_negative_numbers = true)]
    pub d_cm2_s: f64,
    /// Cylinder length L in cm (> 0).
    #[arg(long, default_value_t = 7.0, allow_negative_numbers = true)]
    pub length_cm: f64,
    /// Number of equal slices (>= 1).
    #[arg(long, default_value_t = 22)]
    pub slices: usize,
    /// Output times in s, comma-separated (>= 0, non-decreasing).
    #[arg(
        long,
        value_delimiter = ',',
        required = true,
        allow_negative_numbers = true
    )]
    pub times: Vec<f64>,
    /// Interface position z0 in cm (-L/2 <= z0 <= L/2; the paper: 0).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub interface_cm: f64,
    /// Absolute accuracy of every value (1e-15 <= tol <= 0.1).
    #[arg(long, default_value_t = 1e-14)]
    pub tol: f64,
    /// Output CSV (t_s,z_cm,c).
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs `kiln analytic`.
pub fn run(a: &Args) -> CmdResult {
    if !(a.tol.is_finite() && (1e-15..=0.1).contains(&a.tol)) {
        return Err(input(format!(
            "invalid `--tol` = {}: allowed 1e-15 <= tol <= 0.1",
            a.tol
        )));
    }
    if a.slices == 0 {
        return Err(input(
            "invalid `--slices` = 0: allowed an integer >= 1".into(),
        ));
    }
    kiln_pde::step::check_times(&a.times)?;
    let ex = StepSolution::new(a.length_cm * 1e-2, a.d_cm2_s * 1e-4, a.interface_cm * 1e-2)?;
    let mut c = vec![];
    for &t in &a.times {
        c.push(ex.slice_averages(a.slices, t, a.tol)?);
    }
    let z_cm = slice_centres(a.length_cm, a.slices);
    Profiles {
        times_s: a.times.clone(),
        z_cm,
        c,
    }
    .write(&a.out)?;
    eprintln!(
        "kiln analytic: {} slices x {} times -> {}",
        a.slices,
        a.times.len(),
        a.out.display()
    );
    Ok(())
}

//! The command line (clap).

use std::path::PathBuf;

use clap::{Parser, Subcommand};

use crate::error::CmdResult;

/// kiln: axial mixing in rotating cylinders.
#[derive(Debug, Parser)]
#[command(name = "kiln", version, about, long_about = None)]
pub struct Cli {
    /// The command.
    #[command(subcommand)]
    pub command: Command,
}

/// Commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// The main job: the paper's constant-D problem (exact solutions, the PDE
    /// solver, the paper's data) and the embedded DEM demo scene through the
    /// whole pipeline (DEM, reduced model, prediction); writes figures and
    /// index.html.
    ///
    /// Example: kiln demo --out figures
    Demo {
        /// Output folder.
        #[arg(long, default_value = "figures")]
        out: PathBuf,
        /// Skip the (slower) convergence ladders and run the DEM for 1 s only.
        #[arg(long)]
        quick: bool,
        /// Leave out the DEM demo (and its pipeline).
        #[arg(long)]
        no_dem: bool,
    },
    /// Exact slice averages of the step problem with constant D (tidy CSV t_s,z_cm,c).
    ///
    /// Example: kiln analytic --d-cm2-s 0.022 --length-cm 7 --slices 22 --times 1,10,50 --out exact.csv
    Analytic(crate::cmd::analytic::Args),
    /// A LAMMPS / LIGGGHTS custom dump into profiles and D_m / drift per slice.
    ///
    /// Example: kiln dump run.dump --dt-s 1e-5 --z-min 0 --length 0.07 --small-type 2 --out-profiles p.csv --out-micro m.csv
    Dump(crate::cmd::dump::Args),
    /// The DEM stage: a scene (TOML) or the embedded demo into a run folder
    /// (profiles.csv, run.json, angles, energy, tracks, VTK snapshots, checkpoints).
    ///
    /// Example: kiln dem scenes/paper.toml --out runs/paper   (or: kiln dem --demo --out runs/demo)
    Dem(crate::cmd::dem::Args),
    /// The whole pipeline: DEM, profiles, the fitted reduced model (model.json),
    /// its long-time prediction, the error against continued DEM, every figure
    /// and index.html, in one folder.
    ///
    /// Example: kiln run scenes/paper.toml --out runs/paper --until 600   (or: kiln run --demo --out runs/demo)
    Run(crate::cmd::run::RunArgs),
    /// Long-time mixing from a fitted model without DEM: profiles, interface
    /// position and width, the time to a mixing index of 0.95.
    ///
    /// Example: kiln predict runs/demo/model.json --until 600 --out runs/predict
    Predict(crate::cmd::predict::PredictArgs),
    /// Parameter sweeps (mu, Omega, rho/rho_l, fill, seed) as independent, resumable
    /// points run in parallel; --shard i/n splits them across machines (a
    /// Slurm job array: --shard $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT);
    /// --collect gathers the points and fits the trend.
    ///
    /// Example: kiln sweep sweeps/omega.toml --out runs/omega && kiln sweep --collect runs/omega
    Sweep(crate::cmd::sweep::Args),
    /// The paper-trend campaign against the paper: every criterion's verdict
    /// (met, failed, pending) from the collected trend folders, as a page
    /// with one table (criterion, paper, kiln, verdict) and criteria.json.
    ///
    /// Example: kiln criteria results/paper_trends --out docs/against_paper.md
    Criteria(crate::cmd::criteria::Args),
    /// Redraws every figure (and index.html) of a run folder from its files.
    ///
    /// Example: kiln figures runs/demo
    Figures {
        /// The run folder.
        dir: PathBuf,
        /// Predict up to this time (s).
        #[arg(long, default_value_t = 600.0)]
        until: f64,
    },
    /// Fits D, D(C), a drift and t0 to concentration profiles (the paper's norm method, the exact series, erf, finite volumes).
    ///
    /// Example: kiln fit profiles.csv --method norm --json
    Fit(crate::cmd::fit::Args),
    /// The 1-D diffusion-drift solver.
    Pde {
        /// The subcommand.
        #[command(subcommand)]
        command: PdeCommand,
    },
    /// Benchmarks.
    Bench {
        /// The subcommand.
        #[command(subcommand)]
        command: BenchCommand,
    },
}

/// `kiln pde ...`
#[derive(Debug, Subcommand)]
pub enum PdeCommand {
    /// Solves a model file and writes the profiles (tidy CSV t_s,z_cm,c).
    ///
    /// Example: kiln pde solve models/paper.toml --out profiles.csv
    Solve {
        /// The model file (TOML).
        model: PathBuf,
        /// Output CSV.
        #[arg(long)]
        out: PathBuf,
        /// Also average over this many slices (as a DEM measures) instead of writing cells.
        #[arg(long)]
        slices: Option<usize>,
    },
    /// Error against run time on the constant-D benchmark: CSVs and SVGs.
    ///
    /// Example: kiln pde convergence --out out/convergence
    Convergence {
        /// Output folder.
        #[arg(long, default_value = "out/convergence")]
        out: PathBuf,
        /// Fewer grids and tolerances (a smoke run).
        #[arg(long)]
        quick: bool,
    },
}

/// `kiln bench ...`
#[derive(Debug, Subcommand)]
pub enum BenchCommand {
    /// kiln-pde: time to a given accuracy and cell-steps per second.
    ///
    /// Example: kiln bench pde --json
    Pde(crate::cmd::bench::PdeArgs),
    /// kiln-dem: particle-steps per second on the drum benchmark (the LAMMPS peer's case).
    ///
    /// Example: kiln bench dem --threads 2 --json
    Dem(crate::cmd::bench::DemArgs),
}

/// Runs a parsed command line.
pub fn run(cli: Cli) -> CmdResult {
    match cli.command {
        Command::Demo { out, quick, no_dem } => crate::cmd::demo::run(&out, quick, !no_dem),
        Command::Analytic(a) => crate::cmd::analytic::run(&a),
        Command::Fit(a) => crate::cmd::fit::run(&a),
        Command::Dump(a) => crate::cmd::dump::run(&a),
        Command::Dem(a) => crate::cmd::dem::run(&a),
        Command::Run(a) => crate::cmd::run::run(&a),
        Command::Predict(a) => crate::cmd::predict::predict(&a),
        Command::Sweep(a) => crate::cmd::sweep::run(&a),
        Command::Criteria(a) => crate::cmd::criteria::run(&a),
        Command::Figures { dir, until } => crate::cmd::figures::figures(&dir, until),
        Command::Pde { command } => match command {
            PdeCommand::Solve { model, out, slices } => {
                crate::cmd::pde::solve(&model, &out, slices)
            }
            PdeCommand::Convergence { out, quick } => crate::cmd::pde::convergence(&out, quick),
        },
        Command::Bench { command } => match command {
            BenchCommand::Pde(a) => crate::cmd::bench::pde(&a),
            BenchCommand::Dem(a) => crate::cmd::bench::dem(&a),
        },
    }
}

//! `kiln dump`: a LAMMPS / LIGGGHTS custom dump into tidy profiles (for
//! `kiln fit`) and the microscopic D_m and drift per slice of origin.

use std::path::PathBuf;

use kiln_fits::dump::{self, Layout};
use kiln_fits::micro::{self, MicroMethod, Species};
use kiln_pde::file::{write_atomic, Profiles};

use crate::error::{input, CmdResult};

/// Flags of `kiln dump`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The dump (`dump ... custom N file id type radius x y z`).
    pub dump: PathBuf,
    /// Time per timestep in s.
    #[arg(long)]
    pub dt_s: f64,
    /// Axial position of the left end cap, in the dump's length unit.
    #[arg(long, allow_negative_numbers = true)]
    pub z_min: f64,
    /// Cylinder length, in the dump's length unit.
    #[arg(long)]
    pub length: f64,
    /// Metres per length unit of the dump (1 for SI, 1e-3 for mm).
    #[arg(long, default_value_t = 1.0)]
    pub unit_m: f64,
    /// Number of equal slices.
    #[arg(long, default_value_t = 14)]
    pub slices: usize,
    /// The particle type of the small species.
    #[arg(long)]
    pub small_type: u32,
    /// The column along the cylinder axis.
    #[arg(long, default_value = "z")]
    pub axis: String,
    /// Output profiles (tidy CSV t_s,z_cm,c; z relative to the cylinder's middle).
    #[arg(long)]
    pub out_profiles: PathBuf,
    /// Also write D_m and drift per slice of origin (CSV), for all, small and large.
    #[arg(long)]
    pub out_micro: Option<PathBuf>,
    /// The snapshot from which trajectories are measured (the paper: one eighth of a revolution).
    #[arg(long, default_value_t = 0)]
    pub micro_start: usize,
    /// How D_m and the drift are read off each slice's trajectories.
    #[arg(long, value_enum, default_value_t = MicroMethodArg::Confined)]
    pub micro_method: MicroMethodArg,
}

/// How `kiln dump` reads D_m and the drift off a group's trajectories.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum MicroMethodArg {
    /// Free diffusion between reflecting end caps, from the particles' own
    /// start positions (docs/fits.md): unbiased near the caps.
    Confined,
    /// The paper's straight lines through the variance and the mean: too
    /// small a D_m near the caps once a group reaches them.
    Line,
}

impl From<MicroMethodArg> for MicroMethod {
    fn from(m: MicroMethodArg) -> Self {
        match m {
            MicroMethodArg::Confined => MicroMethod::Confined,
            MicroMethodArg::Line => MicroMethod::Line,
        }
    }
}

/// Runs `kiln dump`.
pub fn run(a: &Args) -> CmdResult {
    for (name, v) in [
        ("--dt-s", a.dt_s),
        ("--length", a.length),
        ("--unit-m", a.unit_m),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(input(format!(
                "invalid `{name}` = {v}: allowed finite and > 0"
            )));
        }
    }
    if !a.z_min.is_finite() {
        return Err(input(format!(
            "invalid `--z-min` = {}: allowed finite",
            a.z_min
        )));
    }
    if a.slices == 0 {
        return Err(input(
            "invalid `--slices` = 0: allowed an integer >= 1".into(),
        ));
    }
    let text = std::fs::read_to_string(&a.dump)
        .map_err(|e| input(format!("{}: {e}", a.dump.display())))?;
    let snaps = dump::parse(&text, &a.axis)?;
    let lay = Layout {
        z_min: a.z_min,
        length: a.length,
        slices: a.slices,
        small_type: a.small_type,
    };
    let c = dump::profiles(&snaps, &lay)?;
    let cm = a.unit_m * 100.0;
    let z_cm: Vec<f64> = kiln_pde::grid::slice_centres(a.length, a.slices)
        .into_iter()
        .map(|z| z * cm)
        .collect();
    let t0 = snaps[0].timestep;
    let times_s: Vec<f64> = snaps
        .iter()
        .map(|s| (s.timestep - t0) as f64 * a.dt_s)
        .collect();
    let profiles = Profiles {
        times_s,
        z_cm: z_cm.clone(),
        c,
    };
    // both outputs are computed before either is written, so that a
    // trajectory error leaves no profiles behind (issue 21, item 4)
    let mut micro_out = None;
    if let Some(path) = &a.out_micro {
        let kinds = [
            ("all", Species::All),
            ("small", Species::Small),
            ("large", Species::Large),
        ];
        let (csv, per) = kiln_pipeline::micro::table(
            &snaps,
            &lay,
            a.micro_start,
            a.dt_s,
            &kinds,
            &z_cm,
            cm,
            a.micro_method.into(),
        )?;
        micro_out = Some((path, csv, micro::delta_dm(&per[2], &per[1]) * cm * cm));
    }
    profiles.write(&a.out_profiles)?;
    if let Some((path, csv, delta)) = micro_out {
        write_atomic(path, csv.as_bytes())?;
        eprintln!("kiln dump: Delta D_m (max large - max small) = {delta:.4e} cm^2/s");
    }
    eprintln!(
        "kiln dump: {} snapshots of {} particles -> {}",
        snaps.len(),
        snaps[0].ids.len(),
        a.out_profiles.display()
    );
    Ok(())
}

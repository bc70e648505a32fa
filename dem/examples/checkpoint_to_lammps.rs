//! A kiln checkpoint (e.g. the `settled.ckpt` of a `kiln dem` run) as a
//! LAMMPS data file (`atom_style sphere`: id, type, diameter, density,
//! x, y, z; SI units), so that LAMMPS or LIGGGHTS can start from the very
//! bed kiln settled. Types are kiln's species + 1; the box is the drum's
//! extent (x and y: the bed's largest distance from the z axis, both ways)
//! with a millimetre to spare.
//!
//! `cargo run --release -p kiln-dem --example checkpoint_to_lammps -- RUN/settled.ckpt bed.data`
use std::fmt::Write;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() != 3 {
        eprintln!("usage: checkpoint_to_lammps CHECKPOINT DATA_FILE");
        std::process::exit(2);
    }
    let c = match kiln_dem::checkpoint::Checkpoint::read(std::path::Path::new(&args[1])) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("checkpoint_to_lammps: {e}");
            std::process::exit(1);
        }
    };
    let p = &c.particles;
    // the drum's axis is z: x and y span the bed's largest radius both ways
    // (a turning bed reaches every angle), z the bed's own extent
    let mut reach = 0.0f64;
    let (mut zlo, mut zhi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (x, &r) in p.pos.iter().zip(&p.radius) {
        reach = reach.max(x[0].hypot(x[1]) + r + 1e-3);
        zlo = zlo.min(x[2] - r - 1e-3);
        zhi = zhi.max(x[2] + r + 1e-3);
    }
    let (lo, hi) = ([-reach, -reach, zlo], [reach, reach, zhi]);
    let types = p
        .species
        .iter()
        .copied()
        .max()
        .map_or(1, |s| s as usize + 1);
    let mut s = format!(
        "kiln checkpoint {} (step {})\n\n{} atoms\n{types} atom types\n\n",
        args[1],
        c.step,
        p.len()
    );
    for (k, axis) in ["x", "y", "z"].iter().enumerate() {
        let _ = writeln!(s, "{:e} {:e} {axis}lo {axis}hi", lo[k], hi[k]);
    }
    s += "\nAtoms # sphere\n\n";
    for i in 0..p.len() {
        let r = p.radius[i];
        let rho = p.mass(i) / (4.0 / 3.0 * std::f64::consts::PI * r * r * r);
        let x = p.pos[i];
        let _ = writeln!(
            s,
            "{} {} {:e} {:e} {:e} {:e} {:e}",
            i + 1,
            p.species[i] + 1,
            2.0 * r,
            rho,
            x[0],
            x[1],
            x[2]
        );
    }
    if let Err(e) = std::fs::write(&args[2], s) {
        eprintln!("checkpoint_to_lammps: {}: {e}", args[2]);
        std::process::exit(1);
    }
    println!("{} particles of {types} types -> {}", p.len(), args[2]);
}

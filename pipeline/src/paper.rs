//! The paper's digitized figure data, embedded in the binary (copied from the
//! study's reference set into `data/paper/`), for overlays.

/// Fig. sigma: (sqrt(t) in s^1/2, normalised norm).
pub const FIG_SIGMA: &str = include_str!("../../data/paper/fig_sigma_norm_decay.csv");
/// Fig. profile: (z in cm, C) at t = 10 s.
pub const FIG_PROFILE_T10: &str = include_str!("../../data/paper/fig_profile_t10.csv");

/// The paper's Fig. diff_omega points in the range where D grows linearly
/// with Omega (Hogg's D = b Omega, up to 15 rpm): Omega in rpm, D in cm^2/s.
pub fn fig_dep_omega_linear_range() -> (Vec<f64>, Vec<f64>) {
    columns(FIG_DEP_OMEGA, 0, 1)
        .into_iter()
        .filter(|p| p.0 <= 15.5)
        .unzip()
}

/// Parses the columns `x` and `y` (by index) of an embedded CSV whose first
/// line is a comment and second a header.
pub fn columns(csv: &str, x: usize, y: usize) -> Vec<(f64, f64)> {
    csv.lines()
        .skip_while(|l| l.starts_with('#'))
        .skip(1)
        .filter_map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            Some((
                f.get(x)?.trim().parse().ok()?,
                f.get(y)?.trim().parse().ok()?,
            ))
        })
        .collect()
}

/// The slope of the paper's own dotted fit in Fig. sigma, per sqrt(s)
/// (from the line it draws, [`FIG_SIGMA_LINE`]).
pub const FIG_SIGMA_SLOPE: f64 =
    (FIG_SIGMA_LINE[0].1 - FIG_SIGMA_LINE[1].1) / (FIG_SIGMA_LINE[1].0 - FIG_SIGMA_LINE[0].0);

/// The ends of the paper's dotted linear fit in Fig. sigma, (sqrt(t) in
/// s^1/2, normalised norm).
pub const FIG_SIGMA_LINE: [(f64, f64); 2] = [(0.377, 0.996), (7.497, 0.230)];

/// D stated in the paper's text, cm^2/s.
pub const PAPER_D_CM2_S: f64 = 0.022;
/// Its stated error, cm^2/s.
pub const PAPER_D_STDERR_CM2_S: f64 = 0.002;

/// Fig. dep_mu: (mu of the small particles, D in cm^2/s, lower, upper).
pub const FIG_DEP_MU: &str = include_str!("../../data/paper/fig_dep_mu.csv");
/// Fig. dep_rho(a): (rho/rho_l, D in cm^2/s, lower, upper).
pub const FIG_DEP_RHO: &str = include_str!("../../data/paper/fig_dep_rho_a.csv");
/// Fig. dep_rho(b): (rho/rho_l, q_inf, lower, upper).
pub const FIG_DEP_RHO_Q: &str = include_str!("../../data/paper/fig_dep_rho_q_inf.csv");
/// Fig. diff_omega: (Omega in rpm, D in cm^2/s).
pub const FIG_DEP_OMEGA: &str = include_str!("../../data/paper/fig_dep_omega.csv");
/// Hogg's line through the origin drawn in Fig. diff_omega, cm^2/s per rpm.
pub const FIG_DEP_OMEGA_SLOPE: f64 = 8.33e-4;
/// Fig. dep_rho(a) inset: (rho/rho_l, D in cm^2/s).
pub const FIG_DEP_RHO_INSET: &str = include_str!("../../data/paper/fig_dep_rho_inset.csv");
/// The inset's non-linear fit curve: (rho/rho_l, D in cm^2/s).
pub const FIG_DEP_RHO_INSET_FIT: &str = include_str!("../../data/paper/fig_dep_rho_inset_fit.csv");
/// Fig. delta_d: (rho/rho_l, Delta D_m in cm^2/s).
pub const FIG_DELTA_DM: &str = include_str!("../../data/paper/fig_delta_Dm.csv");
/// The least-squares line drawn in Fig. delta_d: from (0, -0.0363) to (4.49, 0.1606).
pub const FIG_DELTA_DM_LINE: (f64, f64) = (-0.0363, (0.1606 + 0.0363) / 4.49);
/// Fig. micro_1(a): D_m per slice for the unary mixture and rho/rho_l = 0.5, 1, 2, 4 (series, z_cm, Dm_cm2_s).
pub const FIG_MICRO_DM_A: &str = include_str!("../../data/paper/fig_micro_Dm_a.csv");
/// Fig. micro_3(a): drift velocity per slice for the same runs (series, z_cm, v_cm_s).
pub const FIG_MICRO_DRIFT_A: &str = include_str!("../../data/paper/fig_micro_drift_a.csv");

/// The rows of a digitized CSV whose first column is `series`, as (x, y) from columns 1 and 2.
pub fn series_of(csv: &str, series: &str) -> Vec<(f64, f64)> {
    csv.lines()
        .filter(|l| !l.starts_with('#'))
        .filter_map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f.len() >= 3 && f[0].trim() == series)
                .then(|| Some((f[1].trim().parse().ok()?, f[2].trim().parse().ok()?)))
                .flatten()
        })
        .collect()
}

/// Whether `scene` is the paper's drum and mixture (R = 3.5 cm, L = 7 cm,
/// 2 mm and 3 mm spheres), and its density ratio rho/rho_l if so: the
/// paper's micro figures compare runs of this drum at several ratios.
pub fn papers_drum(scene: &kiln_dem::scene::SceneFile) -> Option<f64> {
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-6 * b.abs().max(1.0);
    let d = &scene.drum;
    let sp = &scene.species;
    (close(d.radius_mm, 35.0)
        && close(d.length_mm, 70.0)
        && sp.len() == 2
        && close(sp[0].diameter_mm, 2.0)
        && close(sp[1].diameter_mm, 3.0))
    .then(|| sp[0].density_kg_m3 / sp[1].density_kg_m3)
}

/// Whether `scene` is the run of the paper's Figs. conc_t, profile and
/// sigma: its drum at 15 rpm, rho/rho_l = 0.82, mu = 0.2 for both species.
pub fn papers_run(scene: &kiln_dem::scene::SceneFile) -> bool {
    papers_drum(scene).is_some_and(|rho| (rho - 0.82).abs() < 0.005)
        && (scene.drum.omega_rpm - 15.0).abs() < 1e-9
        && scene.species.iter().all(|s| (s.mu - 0.2).abs() < 1e-9)
}

/// The two of the paper's Fig. micro_1(a)/micro_3(a) density ratios (0.5,
/// 1, 2, 4) nearest `rho`, as the series names of their CSVs.
pub fn micro_series_around(rho: f64) -> Vec<&'static str> {
    let all = [(0.5, "0.5"), (1.0, "1.0"), (2.0, "2.0"), (4.0, "4.0")];
    let mut by: Vec<(f64, &str)> = all.iter().map(|&(r, n)| ((r - rho).abs(), n)).collect();
    by.sort_by(|a, b| a.0.total_cmp(&b.0));
    by.into_iter().take(2).map(|p| p.1).collect()
}

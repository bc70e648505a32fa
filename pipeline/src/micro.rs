//! D_m and the drift v per slice of origin (Figs. micro_1, micro_3) from a
//! run's trajectories (kiln-fits micro), their table (micro.csv) and
//! figures, and Delta D_m = max D_m(large) - max D_m(small) (Fig. delta_d).

use std::fmt::Write as _;
use std::path::Path;

use kiln_fits::dump::{self, Layout};
use kiln_fits::micro::{self, MicroMethod, Species};
use kiln_fits::FitError;

use crate::error::{Context, Result};
use crate::run_dir::{RunDir, RunRecord};

/// D_m and v per slice of origin, one table per species (`all`, and for a
/// binary mixture `small` and `large`), with the slice centres in cm.
pub struct MicroTables {
    /// Kinds of particle (`all`, `small`, `large`).
    pub names: Vec<String>,
    /// Slice centres, cm from the middle.
    pub z_cm: Vec<f64>,
    /// Per kind, per slice.
    pub per: Vec<Vec<kiln_fits::micro::SliceMicro>>,
    /// How D_m and v were read off the trajectories.
    pub method: MicroMethod,
}

impl MicroTables {
    /// How D_m was read off the trajectories, for a caption.
    pub fn dm_words(&self) -> &'static str {
        match self.method {
            MicroMethod::Confined => "fitted as free diffusion between the end caps",
            MicroMethod::Line => {
                "by the paper's straight line through the variance (too small where a slice's particles reach a cap)"
            }
        }
    }

    /// How v was read off the trajectories, for a caption.
    pub fn v_words(&self) -> &'static str {
        match self.method {
            MicroMethod::Confined => "the mean's slope less what the end caps alone do to it",
            MicroMethod::Line => {
                "the paper's straight line through the mean (pointing away from a cap that a slice's particles reach)"
            }
        }
    }
}

/// D_m and drift per slice of origin from tracks.dump (kiln-fits micro):
/// micro.csv and the tables; None when too few snapshots.
pub fn from_tracks(dir: &RunDir, run: &RunRecord) -> Result<Option<(String, MicroTables)>> {
    let length_cm = run.length_cm;
    use kiln_fits::micro::Species;
    let text = std::fs::read_to_string(dir.tracks())?;
    let snaps = kiln_fits::dump::parse(&text, "z").map_err(|e| fail!("tracks.dump: {e}"))?;
    if snaps.len() < 3 {
        return Ok(None);
    }
    let (slices, dt) = (run.slices, run.dt_s);
    let lay = kiln_fits::dump::Layout {
        z_min: 0.0,
        length: length_cm * 1e-2,
        slices,
        small_type: small_type(&run.species),
    };
    let binary = run.species.len() > 1;
    let kinds: Vec<(&str, Species)> = if binary {
        vec![
            ("all", Species::All),
            ("small", Species::Small),
            ("large", Species::Large),
        ]
    } else {
        vec![("all", Species::All)]
    };
    let z_cm = kiln_pde::grid::slice_centres(length_cm, slices);
    let (csv, per) = table(
        &snaps,
        &lay,
        0,
        dt,
        &kinds,
        &z_cm,
        100.0,
        MicroMethod::Confined,
    )
    .map_err(|e| fail!("{e}"))?;
    let names = kinds.iter().map(|k| k.0.to_string()).collect();
    Ok(Some((
        csv,
        MicroTables {
            names,
            z_cm,
            per,
            method: MicroMethod::Confined,
        },
    )))
}

/// The dump type (species index + 1) of the smaller grains: micro.csv's
/// `small` and `large` go by diameter, whichever species the scene lists
/// first (the tracer of C); the first when the diameters are equal.
fn small_type(species: &[crate::run_dir::SpeciesRecord]) -> u32 {
    let mut k = 0;
    for (i, s) in species.iter().enumerate() {
        if s.diameter_mm < species[k].diameter_mm {
            k = i;
        }
    }
    k as u32 + 1
}

/// micro.csv's columns; files written before the `method` column are the
/// paper's line, the only estimator then.
const HEADER: &str = "species,z_cm,particles,dm_cm2_s,dm_stderr_cm2_s,v_cm_s,v_stderr_cm_s,method";

/// The tables back from a run's micro.csv (what `micro_from_tracks` wrote),
/// so that a run folder without its (large) tracks.dump keeps its figures.
pub fn from_csv(path: &Path) -> Result<MicroTables> {
    let text = std::fs::read_to_string(path).with_context(|| path.display().to_string())?;
    let mut lines = text.lines();
    let header = HEADER;
    let old = &HEADER[..HEADER.len() - ",method".len()];
    let first = lines.next().map(str::trim);
    let fields = if first == Some(header) {
        8
    } else if first == Some(old) {
        7
    } else {
        return Err(fail!("{}: the header must be {header}", path.display()));
    };
    let mut t = MicroTables {
        names: vec![],
        z_cm: vec![],
        per: vec![],
        method: MicroMethod::Line,
    };
    for (n, line) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let row = n + 2;
        let f: Vec<&str> = line.split(',').map(str::trim).collect();
        if f.len() != fields {
            return Err(fail!(
                "{} line {row}: {} fields, the header has {fields}",
                path.display(),
                f.len()
            ));
        }
        if fields == 8 {
            let m = MicroMethod::from_name(f[7]).ok_or_else(|| {
                fail!(
                    "{} line {row}: invalid `method` = {}: allowed confined or line",
                    path.display(),
                    f[7]
                )
            })?;
            if n > 0 && m != t.method {
                return Err(fail!(
                    "{} line {row}: `method` = {}, where the rows above have {}: one estimator per file",
                    path.display(),
                    f[7],
                    t.method.name()
                ));
            }
            t.method = m;
        }
        let num = |k: usize| -> Result<f64> {
            f[k].parse::<f64>().map_err(|_| {
                fail!(
                    "{} line {row}: invalid `{}` = {}: allowed a number",
                    path.display(),
                    header.split(',').nth(k).unwrap_or("?"),
                    f[k]
                )
            })
        };
        let z = num(1)?;
        let particles = f[2].parse::<usize>().map_err(|_| {
            fail!(
                "{} line {row}: invalid `particles` = {}: allowed a count >= 0",
                path.display(),
                f[2]
            )
        })?;
        if t.names.last().map(String::as_str) != Some(f[0]) {
            t.names.push(f[0].to_string());
            t.per.push(vec![]);
        }
        let k = t.names.len() - 1;
        if k == 0 {
            t.z_cm.push(z);
        } else if t.per[k].len() >= t.z_cm.len() || t.z_cm[t.per[k].len()] != z {
            return Err(fail!(
                "{} line {row}: species {} has other slices than {}",
                path.display(),
                f[0],
                t.names[0]
            ));
        }
        t.per[k].push(kiln_fits::micro::SliceMicro {
            z_centre: z * 1e-2,
            particles,
            dm: num(3)? * 1e-4,
            dm_stderr: num(4)? * 1e-4,
            v: num(5)? * 1e-2,
            v_stderr: num(6)? * 1e-2,
        });
    }
    if t.per.is_empty() || t.per.iter().any(|p| p.len() != t.z_cm.len()) {
        return Err(fail!(
            "{}: every species needs one row per slice",
            path.display()
        ));
    }
    Ok(t)
}

/// Figs. micro_1 (D_m) and micro_3 (v) per slice of origin, and Delta D_m
/// (Fig. delta_d) when the tables have `small` and `large`.
pub fn figures(
    t: &MicroTables,
    length_cm: f64,
    papers_rho: Option<f64>,
) -> Result<([String; 2], f64)> {
    use kiln_fits::micro;
    let (mut dm_series, mut v_series) = (vec![], vec![]);
    for (n, (name, m)) in t.names.iter().zip(&t.per).enumerate() {
        // (value, its standard error) per slice with particles
        let pts = |f: &dyn Fn(&micro::SliceMicro) -> (f64, f64)| -> (Vec<(f64, f64)>, Vec<f64>) {
            m.iter()
                .zip(&t.z_cm)
                .filter(|(s, _)| s.particles > 1)
                .map(|(s, &z)| (z, f(s)))
                .filter(|(_, (v, _))| v.is_finite())
                .map(|(z, (v, e))| ((z, v), e))
                .unzip()
        };
        let (dm, dm_err) = pts(&|s| (s.dm * 1e4, s.dm_stderr * 1e4));
        let (v, v_err) = pts(&|s| (s.v * 1e2, s.v_stderr * 1e2));
        dm_series.push(
            crate::figures::Series {
                label: format!("{name} particles"),
                points: dm,
                colour: n,
                markers: true,
                dashed: false,
                y_err: vec![],
            }
            .with_errors(dm_err),
        );
        v_series.push(
            crate::figures::Series {
                label: format!("{name} particles"),
                points: v,
                colour: n,
                markers: true,
                dashed: false,
                y_err: vec![],
            }
            .with_errors(v_err),
        );
    }
    // on the paper's drum, its all-particle curves at the two density
    // ratios nearest this run's (the paper has none at 0.82)
    if let Some(rho) = papers_rho {
        for (k, name) in crate::paper::micro_series_around(rho)
            .into_iter()
            .enumerate()
        {
            for (series, csv, fig) in [
                (&mut dm_series, crate::paper::FIG_MICRO_DM_A, "micro_1(a)"),
                (&mut v_series, crate::paper::FIG_MICRO_DRIFT_A, "micro_3(a)"),
            ] {
                series.push(crate::figures::Series {
                    label: format!(
                        "the paper, Fig. {fig}, rho/rho_l = {} (this run: {rho:.2})",
                        name.trim_end_matches(".0")
                    ),
                    points: crate::paper::series_of(csv, name),
                    colour: 4 + k,
                    markers: false,
                    dashed: true,
                    y_err: vec![],
                });
            }
        }
    }
    let of = |name: &str| t.names.iter().position(|n| n == name).map(|k| &t.per[k]);
    let ddm = match (of("large"), of("small")) {
        (Some(l), Some(s)) => micro::delta_dm(l, s) * 1e4,
        _ => f64::NAN,
    };
    let h = 0.5 * length_cm;
    let axes = |title: &str, y: &str, s: &[crate::figures::Series]| crate::figures::Axes {
        title: title.into(),
        x_label: "z of the slice of origin (cm), interface at 0".into(),
        y_label: y.into(),
        x: (-h, h),
        y: crate::figures::range(s.iter().flat_map(crate::figures::Series::y_extent), false),
        log_x: false,
        log_y: false,
        legend: plotters::prelude::SeriesLabelPosition::UpperRight,
    };
    let dm = crate::figures::chart_svg(
        &axes(
            "Microscopic D_m per slice (Fig. micro_1)",
            "D_m (cm^2/s)",
            &dm_series,
        ),
        &dm_series,
        None,
    )?;
    let v = crate::figures::chart_svg(
        &axes(
            "Drift velocity per slice (Fig. micro_3)",
            "v (cm/s)",
            &v_series,
        ),
        &v_series,
        None,
    )?;
    Ok(([dm, v], ddm))
}

/// D_m and drift per slice of origin for each kind of particle (kiln-fits
/// micro, by `method`), and the CSV `species,z_cm,particles,dm_cm2_s,dm_stderr_cm2_s,v_cm_s,v_stderr_cm_s,method`;
/// `z_cm` are the slice centres to print, `cm` centimetres per length unit.
#[allow(clippy::too_many_arguments)]
pub fn table(
    snaps: &[dump::Snapshot],
    lay: &Layout,
    start: usize,
    dt_s: f64,
    kinds: &[(&str, Species)],
    z_cm: &[f64],
    cm: f64,
    method: MicroMethod,
) -> Result<(String, Vec<Vec<micro::SliceMicro>>), FitError> {
    let mut csv = format!("{HEADER}\n");
    let mut per = vec![];
    for &(name, sp) in kinds {
        let m = micro::per_slice(snaps, lay, start, dt_s, sp, method)?;
        for (k, s) in m.iter().enumerate() {
            let _ = writeln!(
                csv,
                "{name},{},{},{:e},{:e},{:e},{:e},{}",
                z_cm[k],
                s.particles,
                s.dm * cm * cm,
                s.dm_stderr * cm * cm,
                s.v * cm,
                s.v_stderr * cm,
                method.name()
            );
        }
        per.push(m);
    }
    Ok((csv, per))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(name: &str, text: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("kiln-micro-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("micro.csv");
        std::fs::write(&p, text).unwrap();
        p
    }

    const ROWS: [&str; 2] = [
        "all,-0.25,10,1e-2,1e-4,1e-3,1e-4",
        "all,0.25,12,2e-2,1e-4,-1e-3,1e-4",
    ];

    /// The bug: micro.csv's `small` was the first species listed, so a
    /// scene that lists the large grains first (its tracer) swapped small
    /// and large, and the sign of Delta D_m.
    #[test]
    fn small_and_large_go_by_diameter_not_by_the_order_listed() {
        let sp = |name: &str, diameter_mm: f64| crate::run_dir::SpeciesRecord {
            name: name.into(),
            count: 10,
            diameter_mm,
            density_kg_m3: 2500.0,
            mass_kg: 1e-6,
            mu: 0.2,
        };
        assert_eq!(small_type(&[sp("a", 2.0), sp("b", 3.0)]), 1);
        assert_eq!(small_type(&[sp("steel", 3.0), sp("glass", 2.0)]), 2);
        // the label-only control: equal diameters, the first is `small`
        assert_eq!(small_type(&[sp("red", 2.0), sp("blue", 2.0)]), 1);
        assert_eq!(small_type(&[sp("one", 2.0)]), 1);
    }

    #[test]
    fn micro_csv_names_its_estimator_and_older_files_are_the_line() {
        let old = write(
            "old",
            &format!(
                "{}\n{}\n{}\n",
                &HEADER[..HEADER.len() - 7],
                ROWS[0],
                ROWS[1]
            ),
        );
        let t = from_csv(&old).unwrap();
        assert_eq!(t.method, MicroMethod::Line);
        assert!(t.dm_words().contains("straight line"));
        assert!((t.per[0][1].dm - 2e-6).abs() < 1e-18);
        let new = write(
            "new",
            &format!("{HEADER}\n{},confined\n{},confined\n", ROWS[0], ROWS[1]),
        );
        let t = from_csv(&new).unwrap();
        assert_eq!(t.method, MicroMethod::Confined);
        assert!(t.v_words().contains("end caps"));
        // an unknown estimator, and two in one file, are errors naming the line
        let bad = write(
            "bad",
            &format!("{HEADER}\n{},median\n{},line\n", ROWS[0], ROWS[1]),
        );
        let e = from_csv(&bad).err().unwrap().to_string();
        assert!(
            e.contains("line 2") && e.contains("`method` = median"),
            "{e}"
        );
        let mixed = write(
            "mixed",
            &format!("{HEADER}\n{},line\n{},confined\n", ROWS[0], ROWS[1]),
        );
        let e = from_csv(&mixed).err().unwrap().to_string();
        assert!(e.contains("line 3") && e.contains("one estimator"), "{e}");
        // a row without the column, under the new header
        let short = write("short", &format!("{HEADER}\n{}\n", ROWS[0]));
        let e = from_csv(&short).err().unwrap().to_string();
        assert!(e.contains("7 fields, the header has 8"), "{e}");
    }
}

//! The TOML model file of `kiln pde solve` and tidy profile CSV files.
//!
//! A model file (cm and s at the edge, SI inside):
//!
//! ```toml
//! length_cm = 7.0
//! cells = 200
//! times_s = [1.0, 10.0, 50.0]
//! scheme = "tr-bdf2"        # tr-bdf2 | bdf | ndf | sdirk4 | esdirk4 | rodas4p | crank-nicolson | backward-euler
//! rtol = 1e-6               # local error tolerances (adaptive steps)
//! atol = 1e-8
//! # dt_s = 0.1              # a fixed step instead of error control, then optionally
//! # dt_growth = 2.0         # a graded schedule: each step this factor longer,
//! # dt_max_s = 1.5          # up to this step (also caps adaptive steps)
//! # error_filter = true     # Shampine's filter on the error estimate (off for drift-dominated runs)
//! # damped_start_s = 0.01   # bdf: cover [0, this] by two backward-Euler steps first
//! face = "arithmetic"       # arithmetic | harmonic face diffusivity
//! [diffusion]
//! kind = "constant"         # constant | linear | power | exponential | table
//! d_cm2_s = 0.022           # linear: d0_cm2_s, d1_cm2_s; power: d0_cm2_s, d1_cm2_s, exponent
//!                           # exponential: d0_cm2_s, beta; table: c = [..], d_cm2_s = [..]
//! [drift]
//! kind = "none"             # none | advective | exchange | building-exchange
//! u_cm_s = 0.0              # building-exchange: the amplitude reached at long times
//! # tau_s = 20.0            # building-exchange: u(t) = u_cm_s (1 - exp(-t / tau_s))
//! profile = "uniform"       # uniform | gaussian (centre_cm, width_cm) | table (z_cm, value)
//! scheme = "upwind"         # upwind | scharfetter-gummel
//! [initial]
//! kind = "step"             # step (interface_cm) | uniform (c) | file (path, t_s)
//! interface_cm = 0.0
//! ```
//!
//! Profile CSV: the header `t_s,z_cm,c` and one row per time and cell or
//! slice centre, times in blocks, positions increasing within a block.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::error::{PdeError, Result};
use crate::model::{
    Diffusion, Drift, DriftProfile, DriftScheme, FaceAverage, Initial, Model, Units,
};
use crate::step::{check_times, Scheme, SolverOptions};

const CM: f64 = 1e-2;
const CM2: f64 = 1e-4;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawModel {
    length_cm: f64,
    cells: i64,
    times_s: Vec<f64>,
    scheme: Option<String>,
    rtol: Option<f64>,
    atol: Option<f64>,
    dt_s: Option<f64>,
    dt_max_s: Option<f64>,
    dt_growth: Option<f64>,
    damped_start_s: Option<f64>,
    error_filter: Option<bool>,
    face: Option<String>,
    diffusion: RawDiffusion,
    drift: Option<RawDrift>,
    initial: Option<RawInitial>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawDiffusion {
    kind: String,
    d_cm2_s: Option<toml::Value>,
    d0_cm2_s: Option<f64>,
    d1_cm2_s: Option<f64>,
    exponent: Option<f64>,
    beta: Option<f64>,
    c: Option<Vec<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawDrift {
    kind: String,
    u_cm_s: Option<f64>,
    profile: Option<String>,
    centre_cm: Option<f64>,
    width_cm: Option<f64>,
    z_cm: Option<Vec<f64>>,
    value: Option<Vec<f64>>,
    scheme: Option<String>,
    tau_s: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawInitial {
    kind: String,
    interface_cm: Option<f64>,
    c: Option<f64>,
    path: Option<String>,
    t_s: Option<f64>,
}

/// A parsed, validated model file: the model (SI), grid size, output times
/// and solver settings.
#[derive(Debug, Clone)]
pub struct ModelFile {
    /// The model, SI.
    pub model: Model,
    /// Number of cells.
    pub cells: usize,
    /// Output times in s.
    pub times_s: Vec<f64>,
    /// Solver settings.
    pub options: SolverOptions,
}

fn need<T>(x: Option<T>, field: &str, kind: &str) -> Result<T> {
    x.ok_or_else(|| {
        PdeError::invalid(
            field,
            "missing",
            &format!("required when kind = \"{kind}\""),
        )
    })
}

impl ModelFile {
    /// Reads and validates a model file. Relative paths inside it (an
    /// initial profile) are taken relative to the file's folder.
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| PdeError::Io {
            path: path.display().to_string(),
            error: e,
        })?;
        Self::parse(
            &text,
            path.parent().unwrap_or(Path::new(".")),
            &path.display().to_string(),
        )
    }

    /// Parses model-file text; `base` resolves relative paths, `name` labels errors.
    pub fn parse(text: &str, base: &Path, name: &str) -> Result<Self> {
        let raw: RawModel = toml::from_str(text).map_err(|e| PdeError::Parse {
            path: name.to_string(),
            message: e.to_string(),
        })?;
        if raw.cells < 1 || raw.cells > crate::grid::MAX_CELLS as i64 {
            return Err(PdeError::invalid(
                "cells",
                raw.cells,
                &format!("an integer 1 <= cells <= {}", crate::grid::MAX_CELLS),
            ));
        }
        check_times(&raw.times_s)?;
        let length_m = raw.length_cm * CM;
        let diffusion = parse_diffusion(&raw.diffusion)?;
        let (drift, drift_scheme) = match &raw.drift {
            None => (Drift::None, DriftScheme::Upwind),
            Some(d) => parse_drift(d)?,
        };
        let initial = match &raw.initial {
            None => Initial::Step { interface_m: 0.0 },
            Some(i) => parse_initial(i, base)?,
        };
        let face = match raw.face.as_deref() {
            None | Some("arithmetic") => FaceAverage::Arithmetic,
            Some("harmonic") => FaceAverage::Harmonic,
            Some(o) => return Err(PdeError::invalid("face", o, "arithmetic | harmonic")),
        };
        let model = Model {
            length_m,
            diffusion,
            drift,
            initial,
            face,
            drift_scheme,
        };
        model.validate(Units::Cgs)?;
        let mut options = SolverOptions::default();
        if let Some(s) = &raw.scheme {
            options.scheme = Scheme::parse(s)?;
        }
        if let Some(r) = raw.rtol {
            options.rtol = r;
        }
        if let Some(a) = raw.atol {
            options.atol = a;
        }
        options.dt_fixed_s = raw.dt_s;
        options.dt_max_s = raw.dt_max_s;
        if let Some(g) = raw.dt_growth {
            options.dt_growth = g;
        }
        options.damped_start_s = raw.damped_start_s;
        if let Some(f) = raw.error_filter {
            options.error_filter = f;
        }
        options.validate()?;
        Ok(ModelFile {
            model,
            cells: raw.cells as usize,
            times_s: raw.times_s,
            options,
        })
    }
}

fn parse_diffusion(d: &RawDiffusion) -> Result<Diffusion> {
    let k = d.kind.as_str();
    let scalar = |v: &Option<toml::Value>| -> Result<f64> {
        match v {
            Some(toml::Value::Float(x)) => Ok(*x),
            Some(toml::Value::Integer(x)) => Ok(*x as f64),
            Some(o) => Err(PdeError::invalid("diffusion.d_cm2_s", o, "a number")),
            None => Err(PdeError::invalid(
                "diffusion.d_cm2_s",
                "missing",
                &format!("required when kind = \"{k}\""),
            )),
        }
    };
    Ok(match k {
        "constant" => Diffusion::Constant {
            d: scalar(&d.d_cm2_s)? * CM2,
        },
        "linear" => Diffusion::Linear {
            d0: need(d.d0_cm2_s, "diffusion.d0_cm2_s", k)? * CM2,
            d1: need(d.d1_cm2_s, "diffusion.d1_cm2_s", k)? * CM2,
        },
        "power" => Diffusion::Power {
            d0: d.d0_cm2_s.unwrap_or(0.0) * CM2,
            d1: need(d.d1_cm2_s, "diffusion.d1_cm2_s", k)? * CM2,
            exponent: need(d.exponent, "diffusion.exponent", k)?,
        },
        "exponential" => Diffusion::Exponential {
            d0: need(d.d0_cm2_s, "diffusion.d0_cm2_s", k)? * CM2,
            beta: need(d.beta, "diffusion.beta", k)?,
        },
        "table" => {
            let c = need(d.c.clone(), "diffusion.c", k)?;
            let dv = match &d.d_cm2_s {
                Some(toml::Value::Array(a)) => a
                    .iter()
                    .map(|v| v.as_float().or_else(|| v.as_integer().map(|i| i as f64)))
                    .collect::<Option<Vec<f64>>>()
                    .ok_or_else(|| {
                        PdeError::invalid("diffusion.d_cm2_s", "a non-number", "a list of numbers")
                    })?,
                _ => {
                    return Err(PdeError::invalid(
                        "diffusion.d_cm2_s",
                        "missing or not a list",
                        "a list of numbers when kind = \"table\"",
                    ))
                }
            };
            Diffusion::Table {
                c,
                d: dv.iter().map(|x| x * CM2).collect(),
            }
        }
        o => {
            return Err(PdeError::invalid(
                "diffusion.kind",
                o,
                "constant | linear | power | exponential | table",
            ))
        }
    })
}

fn parse_drift(d: &RawDrift) -> Result<(Drift, DriftScheme)> {
    let profile = match d.profile.as_deref() {
        None | Some("uniform") => DriftProfile::Uniform,
        Some("gaussian") => DriftProfile::Gaussian {
            centre_m: d.centre_cm.unwrap_or(0.0) * CM,
            width_m: need(d.width_cm, "drift.width_cm", "gaussian")? * CM,
        },
        Some("table") => DriftProfile::Table {
            z_m: need(d.z_cm.clone(), "drift.z_cm", "table")?
                .iter()
                .map(|z| z * CM)
                .collect(),
            value: need(d.value.clone(), "drift.value", "table")?,
        },
        Some(o) => {
            return Err(PdeError::invalid(
                "drift.profile",
                o,
                "uniform | gaussian | table",
            ))
        }
    };
    let scheme = match d.scheme.as_deref() {
        None | Some("upwind") => DriftScheme::Upwind,
        Some("scharfetter-gummel") | Some("sg") => DriftScheme::ScharfetterGummel,
        Some(o) => {
            return Err(PdeError::invalid(
                "drift.scheme",
                o,
                "upwind | scharfetter-gummel",
            ))
        }
    };
    let u = d.u_cm_s.unwrap_or(0.0) * CM;
    let drift = match d.kind.as_str() {
        "none" => Drift::None,
        "advective" => Drift::Advective { v_m_s: u, profile },
        "exchange" => Drift::Exchange { u_m_s: u, profile },
        "building-exchange" => Drift::BuildingExchange {
            u_inf_m_s: u,
            tau_s: need(d.tau_s, "drift.tau_s", "building-exchange")?,
            profile,
        },
        o => {
            return Err(PdeError::invalid(
                "drift.kind",
                o,
                "none | advective | exchange | building-exchange",
            ))
        }
    };
    if d.tau_s.is_some() && d.kind != "building-exchange" {
        return Err(PdeError::invalid(
            "drift.tau_s",
            d.tau_s.unwrap_or(0.0),
            "absent unless kind = \"building-exchange\"",
        ));
    }
    Ok((drift, scheme))
}

fn parse_initial(i: &RawInitial, base: &Path) -> Result<Initial> {
    Ok(match i.kind.as_str() {
        "step" => Initial::Step {
            interface_m: i.interface_cm.unwrap_or(0.0) * CM,
        },
        "uniform" => Initial::Uniform {
            c: need(i.c, "initial.c", "uniform")?,
        },
        "file" => {
            let p = PathBuf::from(need(i.path.clone(), "initial.path", "file")?);
            let p = if p.is_relative() { base.join(p) } else { p };
            let prof = Profiles::read(&p)?;
            let k = match i.t_s {
                None => 0,
                Some(t) => prof
                    .times_s
                    .iter()
                    .position(|&x| (x - t).abs() <= 1e-9 * t.abs().max(1.0))
                    .ok_or_else(|| {
                        PdeError::invalid(
                            "initial.t_s",
                            t,
                            &format!("one of the times in {}", p.display()),
                        )
                    })?,
            };
            Initial::Profile {
                z_m: prof.z_cm.iter().map(|z| z * CM).collect(),
                c: prof.c[k].clone(),
            }
        }
        o => {
            return Err(PdeError::invalid(
                "initial.kind",
                o,
                "step | uniform | file",
            ))
        }
    })
}

/// How far outside [0, 1] a concentration in a profile file may lie
/// (measurement noise, a calibration's offset) before the file is refused.
pub const C_NOISE: f64 = 0.05;

/// Whether a header text (a commented one, without its `#`) names the
/// columns z (with a unit) and c, whatever its delimiter.
fn names_columns(text: &str) -> bool {
    let cols: Vec<&str> = text
        .split([',', '\t', ';', ' '])
        .map(|s| s.trim().trim_matches('"'))
        .collect();
    cols.contains(&"c") && cols.iter().any(|c| matches!(*c, "z_cm" | "z_mm" | "z_m"))
}

/// The column delimiter of a profile file, read off its header.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Delimiter {
    /// `,` (CSV).
    Comma,
    /// `\t` (a spreadsheet's or R's tab-separated text); a `,` in a value
    /// is a decimal comma.
    Tab,
    /// `;` (a spreadsheet's CSV where the decimal mark is a comma).
    Semicolon,
    /// Runs of spaces (numpy's `savetxt` default); a `,` is a decimal comma.
    Whitespace,
}

impl Delimiter {
    /// The delimiter of a header: a comma wherever one is, else a tab, a
    /// semicolon, or spaces.
    fn of(header: &str) -> Self {
        if header.contains(',') {
            Delimiter::Comma
        } else if header.contains('\t') {
            Delimiter::Tab
        } else if header.contains(';') {
            Delimiter::Semicolon
        } else {
            Delimiter::Whitespace
        }
    }

    /// `line` as comma-separated text with `.` as the decimal mark.
    fn to_csv(self, line: &str, out: &mut String) {
        match self {
            Delimiter::Comma => out.push_str(line),
            Delimiter::Tab | Delimiter::Semicolon => {
                let sep = if self == Delimiter::Tab { '\t' } else { ';' };
                for (i, field) in line.split(sep).enumerate() {
                    if i > 0 {
                        out.push(',');
                    }
                    out.push_str(&field.replace(',', "."));
                }
            }
            Delimiter::Whitespace => {
                for (i, field) in line.split_whitespace().enumerate() {
                    if i > 0 {
                        out.push(',');
                    }
                    out.push_str(&field.replace(',', "."));
                }
            }
        }
    }
}

/// Profiles on a fixed set of positions at several times (the tidy CSV
/// `t_s,z_cm,c`).
#[derive(Debug, Clone, PartialEq)]
pub struct Profiles {
    /// Times in s.
    pub times_s: Vec<f64>,
    /// Cell or slice centres in cm.
    pub z_cm: Vec<f64>,
    /// `c[k][i]`: concentration at time k, position i.
    pub c: Vec<Vec<f64>>,
}

impl Profiles {
    /// Reads a tidy CSV with the columns `t_s`, `z_cm`, `c` (in any order;
    /// other columns are ignored). Every time must have the same positions.
    pub fn read(path: &Path) -> Result<Self> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| PdeError::Io {
            path: name.clone(),
            error: e,
        })?;
        Self::parse(&text, &name)
    }

    /// Parses CSV text (see [`Profiles::read`]). A CSV reader, not a split
    /// on commas: quoted fields (R's `write.csv`), a UTF-8 byte-order mark,
    /// `#` comment lines and a commented header (numpy's `savetxt` writes
    /// `# t_s,z_cm,c`) are read; z may be given as `z_mm` or `z_m` instead of
    /// `z_cm`. Every error names the file's line. Times must be >= 0 and c
    /// a fraction in [0, 1], up to [`C_NOISE`] outside for measurement noise.
    pub fn parse(text: &str, name: &str) -> Result<Self> {
        let perr = |line: u64, m: String| PdeError::Parse {
            path: name.to_string(),
            message: format!("line {line}: {m}"),
        };
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        // comment lines are blanked (not removed) so that the reader's line
        // numbers stay the file's; the header may be the first of them. The
        // header's delimiter is the file's: other delimiters become commas
        // (and a decimal comma a point) before the CSV reader.
        let mut clean = String::with_capacity(text.len());
        let mut delimiter: Option<Delimiter> = None;
        for line in text.lines() {
            let t = line.trim_start();
            match t.strip_prefix('#') {
                Some(rest) if delimiter.is_none() && names_columns(rest) => {
                    let d = Delimiter::of(rest);
                    d.to_csv(rest.trim(), &mut clean);
                    delimiter = Some(d);
                }
                Some(_) => {}
                None => {
                    let d = match delimiter {
                        Some(d) => d,
                        None if t.trim().is_empty() => Delimiter::Comma,
                        None => *delimiter.insert(Delimiter::of(line)),
                    };
                    d.to_csv(line, &mut clean);
                }
            }
            clean.push('\n');
        }
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .trim(csv::Trim::All)
            .from_reader(clean.as_bytes());
        let mut records = reader.records();
        let record_line = |r: &csv::StringRecord| r.position().map_or(0, |p| p.line());
        let csv_err = |e: csv::Error| {
            let line = e.position().map_or(0, |p| p.line());
            perr(line, format!("not readable as CSV: {e}"))
        };
        let header = loop {
            match records.next() {
                None => return Err(perr(1, "empty file: expected the header t_s,z_cm,c".into())),
                Some(r) => {
                    let r = r.map_err(csv_err)?;
                    if r.iter().any(|f| !f.is_empty()) {
                        break r;
                    }
                }
            }
        };
        let hl = record_line(&header);
        let cols: Vec<&str> = header.iter().collect();
        let find = |n: &str| cols.iter().position(|c| *c == n);
        let z_col = [("z_cm", 1.0), ("z_mm", 0.1), ("z_m", 100.0)]
            .into_iter()
            .find_map(|(n, f)| find(n).map(|i| (i, f)));
        let (ct, (cz, z_factor), cc) = match (find("t_s"), z_col, find("c")) {
            (t, Some(z), Some(c)) => (t, z, c),
            _ => {
                let unitless = if find("z").is_some() {
                    " (the column `z` has no unit: name it z_cm, z_mm or z_m)"
                } else {
                    ""
                };
                return Err(perr(
                    hl,
                    format!(
                        "header `{}` must name the columns t_s, z_cm (or z_mm, z_m) and c{unitless}",
                        cols.join(",")
                    ),
                ));
            }
        };
        // per time: the time, its first line, and (z, c, line) per row
        type Block = (f64, u64, Vec<(f64, f64, u64)>);
        let mut blocks: BTreeMap<u64, Block> = BTreeMap::new();
        for rec in records {
            let rec = rec.map_err(csv_err)?;
            if rec.iter().all(|f| f.is_empty()) {
                continue;
            }
            let ln = record_line(&rec);
            let get = |i: usize, what: &str| -> Result<f64> {
                let s = rec
                    .get(i)
                    .filter(|s| !s.is_empty())
                    .ok_or_else(|| perr(ln, format!("missing column {what}")))?;
                let v: f64 = s
                    .parse()
                    .map_err(|_| perr(ln, format!("{what} = `{s}` is not a number")))?;
                if !v.is_finite() {
                    return Err(perr(ln, format!("{what} = {v} is not finite")));
                }
                Ok(v)
            };
            // + 0.0 makes -0 the same time as 0
            let t = match ct {
                Some(i) => get(i, "t_s")? + 0.0,
                None => 0.0,
            };
            let z = get(cz, cols[cz])? * z_factor;
            let c = get(cc, "c")?;
            if t < 0.0 {
                return Err(perr(
                    ln,
                    format!("t_s = {t}: allowed a time >= 0 s (the clock starts with the step)"),
                ));
            }
            if !(-C_NOISE..=1.0 + C_NOISE).contains(&c) {
                return Err(perr(
                    ln,
                    format!(
                        "c = {c} at t_s = {t}: allowed a fraction 0 <= c <= 1 (up to {C_NOISE} outside for noise){}",
                        if c > 1.0 && c <= 100.0 + C_NOISE { "; a percentage? divide it by 100" } else { "" }
                    ),
                ));
            }
            blocks
                .entry(t.to_bits())
                .or_insert((t, ln, vec![]))
                .2
                .push((z, c, ln));
        }
        if blocks.is_empty() {
            return Err(perr(hl, "no data rows".into()));
        }
        let mut sorted: Vec<Block> = blocks.into_values().collect();
        sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut z_ref: Option<(f64, u64, Vec<f64>)> = None;
        let mut times = Vec::with_capacity(sorted.len());
        let mut cs = Vec::with_capacity(sorted.len());
        for (t, first_line, mut rows) in sorted {
            rows.sort_by(|a, b| a.0.total_cmp(&b.0));
            for w in rows.windows(2) {
                if w[1].0 <= w[0].0 {
                    return Err(perr(
                        w[0].2.max(w[1].2),
                        format!(
                            "t_s = {t}: position z_cm = {} appears twice (lines {} and {})",
                            w[0].0,
                            w[0].2.min(w[1].2),
                            w[0].2.max(w[1].2)
                        ),
                    ));
                }
            }
            let z: Vec<f64> = rows.iter().map(|r| r.0).collect();
            match &z_ref {
                None => z_ref = Some((t, first_line, z)),
                Some((t_ref, line_ref, r)) => {
                    let same = |a: f64, b: f64| (a - b).abs() <= 1e-9 * (1.0 + a.abs());
                    let missing = r.iter().find(|a| !z.iter().any(|b| same(**a, *b)));
                    let extra = z.iter().find(|b| !r.iter().any(|a| same(*a, **b)));
                    if r.len() != z.len() || missing.is_some() || extra.is_some() {
                        let what = match (missing, extra) {
                            (Some(m), _) => format!("z_cm = {m} is missing"),
                            (None, Some(x)) => format!("z_cm = {x} is new"),
                            (None, None) => "positions differ".into(),
                        };
                        return Err(perr(
                            first_line,
                            format!(
                                "t_s = {t} has {} positions and t_s = {t_ref} (from line {line_ref}) has {}: {what}; every time needs the same slice positions",
                                z.len(),
                                r.len()
                            ),
                        ));
                    }
                }
            }
            times.push(t);
            cs.push(rows.iter().map(|r| r.1).collect());
        }
        Ok(Profiles {
            times_s: times,
            z_cm: z_ref.map(|r| r.2).unwrap_or_default(),
            c: cs,
        })
    }

    /// The tidy CSV text.
    pub fn to_csv(&self) -> String {
        let mut s = String::with_capacity(24 * self.z_cm.len() * self.times_s.len() + 16);
        s.push_str("t_s,z_cm,c\n");
        for (t, row) in self.times_s.iter().zip(&self.c) {
            for (z, c) in self.z_cm.iter().zip(row) {
                s.push_str(&format!("{t},{z},{c:.17e}\n"));
            }
        }
        s
    }

    /// Writes the CSV atomically (temporary file, then rename).
    pub fn write(&self, path: &Path) -> Result<()> {
        write_atomic(path, self.to_csv().as_bytes())
    }
}

/// Writes `bytes` to `path` through a temporary file in the same folder and
/// a rename, so that a reader never sees half a file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let io = |e| PdeError::Write {
        path: path.display().to_string(),
        error: e,
    };
    if let Some(dir) = path.parent() {
        if !dir.as_os_str().is_empty() {
            std::fs::create_dir_all(dir).map_err(io)?;
        }
    }
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(format!(".{}.tmp", std::process::id()));
    let tmp = PathBuf::from(tmp);
    // a failed write (a full disk) leaves no temporary file behind
    std::fs::write(&tmp, bytes)
        .and_then(|_| std::fs::rename(&tmp, path))
        .map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            io(e)
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    const EXAMPLE: &str = r#"
length_cm = 7.0
cells = 200
times_s = [1.0, 10.0, 50.0]
[diffusion]
kind = "constant"
d_cm2_s = 0.022
[drift]
kind = "none"
u_cm_s = 0.0
profile = "uniform"
[initial]
kind = "step"
"#;

    #[test]
    fn the_issue_example_parses() {
        let m = ModelFile::parse(EXAMPLE, Path::new("."), "example").unwrap();
        assert_eq!(m.cells, 200);
        assert!(
            matches!(m.model.diffusion, Diffusion::Constant { d } if (d - 2.2e-6).abs() < 1e-20)
        );
    }

    #[test]
    fn the_building_exchange_drift_parses_and_its_bad_values_are_named() {
        let text = EXAMPLE.replace(
            "kind = \"none\"\nu_cm_s = 0.0",
            "kind = \"building-exchange\"\nu_cm_s = -0.06\ntau_s = 20.0",
        );
        let m = ModelFile::parse(&text, Path::new("."), "b").unwrap();
        assert!(matches!(
            m.model.drift,
            Drift::BuildingExchange { u_inf_m_s, tau_s, .. }
                if (u_inf_m_s + 6e-4).abs() < 1e-15 && tau_s == 20.0
        ));
        for (bad, needle) in [
            (text.replace("tau_s = 20.0\n", ""), "drift.tau_s"),
            (text.replace("tau_s = 20.0", "tau_s = -1.0"), "tau_s"),
            (
                EXAMPLE.replace("u_cm_s = 0.0", "u_cm_s = 0.0\ntau_s = 5.0"),
                "drift.tau_s",
            ),
        ] {
            let e = ModelFile::parse(&bad, Path::new("."), "b")
                .unwrap_err()
                .to_string();
            assert!(e.contains(needle), "{e}");
        }
    }

    #[test]
    fn every_scheme_parses_from_a_model_file() {
        // regression: `sdirk4` and `bdf` were once rejected by the parser
        for name in [
            "backward-euler",
            "crank-nicolson",
            "tr-bdf2",
            "sdirk4",
            "esdirk4",
            "rodas4p",
            "bdf",
            "ndf",
        ] {
            let text = EXAMPLE.replace("cells = 200", &format!("cells = 200\nscheme = \"{name}\""));
            let m = ModelFile::parse(&text, Path::new("."), "m").unwrap();
            assert_eq!(m.options.scheme.name(), name);
        }
        for name in ["bdf", "ndf"] {
            let text = EXAMPLE.replace(
                "cells = 200",
                &format!("cells = 200\nscheme = \"{name}\"\ndt_s = 0.1"),
            );
            let e = ModelFile::parse(&text, Path::new("."), "m")
                .unwrap_err()
                .to_string();
            assert!(e.contains("dt_s") && e.contains(name), "{e}");
        }
    }

    #[test]
    fn bad_values_name_field_value_and_range() {
        let cases = [
            (
                EXAMPLE.replace("d_cm2_s = 0.022", "d_cm2_s = -0.5"),
                "d_cm2_s",
            ),
            (
                EXAMPLE.replace("length_cm = 7.0", "length_cm = 0.0"),
                "length_cm",
            ),
            (
                EXAMPLE.replace("times_s = [1.0, 10.0, 50.0]", "times_s = []"),
                "times_s",
            ),
            (EXAMPLE.replace("cells = 200", "cells = 0"), "cells"),
            (
                EXAMPLE.replace("kind = \"constant\"", "kind = \"quadratic\""),
                "diffusion.kind",
            ),
            (
                EXAMPLE.replace("d_cm2_s = 0.022", "d_cm2_s = nan"),
                "d_cm2_s",
            ),
            (EXAMPLE.replace("d_cm2_s = 0.022", "dd = 1"), "dd"),
        ];
        for (text, field) in cases {
            let e = ModelFile::parse(&text, Path::new("."), "m.toml")
                .unwrap_err()
                .to_string();
            assert!(e.contains(field), "`{e}` should name {field}");
        }
        let e = ModelFile::parse(
            &EXAMPLE.replace("d_cm2_s = 0.022", "d_cm2_s = -0.5"),
            Path::new("."),
            "m",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("-0.5") && e.contains(">= 0"), "{e}");
    }

    #[test]
    fn csv_round_trip_and_errors() {
        let p = Profiles {
            times_s: vec![0.0, 1.5],
            z_cm: vec![-1.0, 1.0],
            c: vec![vec![1.0, 0.0], vec![0.7, 0.3]],
        };
        let q = Profiles::parse(&p.to_csv(), "x").unwrap();
        assert_eq!(p, q);
        assert!(Profiles::parse("t_s,z_cm,c\n0,1,nan\n", "x")
            .unwrap_err()
            .to_string()
            .contains("not finite"));
        assert!(
            Profiles::parse("t_s,z_cm,c\n0,1,0.5\n0,2,0.5\n1,1,0.5\n", "x")
                .unwrap_err()
                .to_string()
                .contains("missing")
        );
        assert!(Profiles::parse("a,b\n", "x").is_err());
    }

    #[test]
    fn profiles_as_other_tools_write_them() {
        // issue 21, item 8: a byte-order mark, R's write.csv (quoted fields
        // and a row-name column), numpy's savetxt (a commented header), -0
        let want = Profiles::parse("t_s,z_cm,c\n0,-1,1\n0,1,0\n2,-1,0.6\n2,1,0.4\n", "x").unwrap();
        let bom = "\u{feff}t_s,z_cm,c\n0,-1,1\n0,1,0\n2,-1,0.6\n2,1,0.4\n";
        let r = "\"\",\"t_s\",\"z_cm\",\"c\"\n\"1\",0,-1,1\n\"2\",0,1,0\n\"3\",2,-1,0.6\n\"4\",2,1,0.4\n";
        let numpy =
            "# t_s,z_cm,c\n0.000000e+00,-1.000000e+00,1.000000e+00\n-0.0,1,0\n2,-1,0.6\n2,1,0.4\n";
        let mm = "t_s,z_mm,c\n0,-10,1\n0,10,0\n2,-10,0.6\n2,10,0.4\n";
        for (what, text) in [("bom", bom), ("R", r), ("numpy", numpy), ("mm", mm)] {
            assert_eq!(Profiles::parse(text, "x").unwrap(), want, "{what}");
        }
    }

    /// Regression: numpy's `savetxt` default (spaces), a tab-separated
    /// export and a spreadsheet's semicolon CSV with decimal commas were
    /// refused at their header, though the README says numpy's and a
    /// spreadsheet's files are read.
    #[test]
    fn profiles_with_spaces_tabs_or_semicolons_between_columns() {
        let want = Profiles::parse("t_s,z_cm,c\n0,-1,1\n0,1,0\n2,-1,0.6\n2,1,0.4\n", "x").unwrap();
        let numpy =
            "# t_s z_cm c\n0.000000e+00 -1.000000e+00 1.000000e+00\n0 1 0\n2  -1 0.6\n2 1 0.4\n";
        let tab = "t_s\tz_cm\tc\n0\t-1\t1\n0\t1\t0\n2\t-1\t0.6\n2\t1\t0.4\n";
        let tab_comma = "t_s\tz_cm\tc\n0\t-1\t1\n0\t1\t0\n2\t-1\t0,6\n2\t1\t0,4\n";
        let semicolon = "\"t_s\";\"z_cm\";\"c\"\n0;-1;1\n0;1;0\n2;-1;0,6\n2;1;0,4\n";
        for (what, text) in [
            ("numpy", numpy),
            ("tab", tab),
            ("tab, decimal comma", tab_comma),
            ("semicolon", semicolon),
        ] {
            assert_eq!(Profiles::parse(text, "x").unwrap(), want, "{what}");
        }
        // a header of none of them is still named
        let e = Profiles::parse("t_s|z_cm|c\n0|-1|1\n", "x")
            .unwrap_err()
            .to_string();
        assert!(e.contains("must name the columns"), "{e}");
    }

    #[test]
    fn profile_errors_name_the_line_and_the_range() {
        // issue 21, items 5 and 8: c outside [0, 1], negative times, errors on "line 0"
        let e = |t: &str| Profiles::parse(t, "x").unwrap_err().to_string();
        let m = e("t_s,z_cm,c\n0,-1,1\n0,1,0\n1,-1,2\n1,1,0\n");
        assert!(
            m.contains("line 4") && m.contains("c = 2") && m.contains("0 <= c <= 1"),
            "{m}"
        );
        let m = e("t_s,z_cm,c\n0,-1,1\n0,1,0\n1,-1,-5\n1,1,0\n");
        assert!(m.contains("line 4") && m.contains("c = -5"), "{m}");
        assert!(Profiles::parse("t_s,z_cm,c\n0,-1,1.03\n0,1,-0.02\n", "x").is_ok());
        let m = e("t_s,z_cm,c\n-1,-1,1\n-1,1,0\n");
        assert!(
            m.contains("line 2") && m.contains("t_s = -1") && m.contains(">= 0"),
            "{m}"
        );
        let m = e("t_s,z_cm,c\n0,-1,1\n0,1,0\n1,-1,0.6\n");
        assert!(
            m.contains("line 4") && m.contains("z_cm = 1 is missing") && !m.contains("line 0"),
            "{m}"
        );
        let m = e("t_s,z_cm,c\n0,-1,1\n0,1,0\n0,1,0.2\n");
        assert!(m.contains("appears twice (lines 3 and 4)"), "{m}");
        let m = e("t_s,z,c\n0,-1,1\n");
        assert!(m.contains("line 1") && m.contains("no unit"), "{m}");
        let m = e("t_s,z_cm,c\n0,-1,1\n0,\"1,0\n");
        assert!(m.contains("line"), "{m}");
    }
}

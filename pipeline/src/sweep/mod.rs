//! Parameter sweeps (`kiln sweep`) as independent, resumable points (each a
//! `kiln run` folder), run in parallel on the local cores and split across
//! machines with `--shard i/n`; `kiln sweep --collect DIR` gathers the
//! fitted D of every point and fits the trend (D(mu), D(Omega), D(rho)),
//! drawn beside the paper's digitized data.
//!
//! The sweep file (TOML):
//!
//! ```toml
//! scene = "demo"              # "demo" (embedded) or a scene file, relative to this file
//! parameter = "omega_rpm"     # mu | omega_rpm | density_ratio | fill_fraction | seed
//! values = [10.0, 15.0, 20.0]
//! duration_s = 4.0            # optional: override the scene's
//! # duration_revolutions = 5.0 # or: the same turns at every speed (60 n / omega_rpm s)
//! # steps_per_contact = 13.0   # optional: each point's dt = its t_c / 13 (dt_s dropped)
//! # [fixed]                    # optional: other parameters, for every point
//! # density_ratio = 1.0
//! until_s = 600.0             # optional: the prediction's horizon
//! point_savings = true        # optional: each point's savings.csv (the
//!                             # reduced model's error against the DEM time
//!                             # it saves; as long as the fit again)
//! ```
//!
//! `mu` is the first (small) species' friction, `density_ratio` its density
//! over the second species', `seed` the fill's random seed (an ensemble of
//! realisations of one scene: `--collect` reports the scatter of D between
//! them against the standard errors of one run). Points that vary mu, Omega
//! or the density start from one settled bed (`DIR/settled.ckpt`), so that
//! they differ in the parameter only.

//!
//! One file a job: [`mod@file`] (the sweep file and each point's scene),
//! [`mod@run`] (the points, in parallel and in shards), [`mod@collect`] (the
//! points' fitted values and the trends, as data), [`render`] (their
//! figures), [`trends_file`] (trends.json, typed) and [`interpolate`] (a
//! model between fitted points).

pub mod collect;
pub mod file;
pub mod interpolate;
pub mod render;
pub mod run;
pub mod trends_file;

pub use collect::{gather, Gathered, TrendRow};
pub use file::{Parameter, Shard, SweepFile};
pub use run::{run, PointDone, SweepRun};

/// What [`collect()`] gathered and drew.
#[derive(Debug, Clone)]
pub struct Collected {
    /// The sweep's parameter.
    pub parameter: Parameter,
    /// The points whose D is determined, in the sweep file's order.
    pub rows: Vec<TrendRow>,
    /// The trend figure's file (`dep_PARAMETER.svg`).
    pub trend_figure: String,
    /// The figures written (file, caption).
    pub figures: Vec<(String, String)>,
    /// The trends and the ensemble's scatter, in words (as index.html shows them).
    pub summary: Vec<String>,
}

/// `kiln sweep --collect DIR`: gathers the points and fits the trends
/// ([`gather`]), draws the figures ([`render::draw`]) and index.html.
pub fn collect(dir: &std::path::Path) -> crate::error::Result<Collected> {
    let g = gather(dir)?;
    let figures = render::draw(dir, &g)?;
    crate::report::index_html(
        dir,
        &format!("kiln sweep over {}", g.parameter),
        &g.summary,
        &figures,
    )?;
    Ok(Collected {
        parameter: g.parameter,
        rows: g.rows,
        trend_figure: figures[0].0.clone(),
        figures,
        summary: g.summary,
    })
}

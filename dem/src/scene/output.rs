//! `[output]`: what a run measures and how often.

use serde::{Deserialize, Serialize};

use super::check::{in_range, non_negative, positive};
use super::drum::DrumSpec;
use crate::error::Result;

/// The most axial slices a run measures (and a model.json predicts on).
pub const MAX_SLICES: usize = 10_000;

/// `[output]`: only what is listed is measured.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Axial slices of the concentration profile (the paper: 14 or 22).
    #[serde(default = "default_slices")]
    pub slices: usize,
    /// Interval of profiles.csv.
    #[serde(default = "default_profiles_every")]
    pub profiles_every_s: f64,
    /// energy.csv (kinetic, potential, dissipated) at this interval.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub energy_every_s: Option<f64>,
    /// Dynamic angle of repose per slice.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angle: Option<AngleSpec>,
    /// Radial segregation q over concentric rings.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radial: Option<RadialSpec>,
    /// Particle trajectories (a LAMMPS-style dump, tracks.dump).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tracks: Option<TracksSpec>,
    /// Particle snapshots as VTK (.vtp) at this interval.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vtk_every_s: Option<f64>,
    /// Cross-section snapshots (Fig. axial_08).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub section: Option<SectionSpec>,
    /// Checkpoint interval (simulated time).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub checkpoint_every_s: Option<f64>,
}

impl Default for OutputSpec {
    fn default() -> Self {
        OutputSpec {
            slices: default_slices(),
            profiles_every_s: default_profiles_every(),
            energy_every_s: None,
            angle: None,
            radial: None,
            tracks: None,
            vtk_every_s: None,
            section: None,
            checkpoint_every_s: None,
        }
    }
}

/// `[output.angle]`: the centre-of-mass method of Section "Dynamic Angle of Repose".
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AngleSpec {
    /// Slices (the paper: 22).
    #[serde(default = "default_angle_slices")]
    pub slices: usize,
    /// Sampling interval.
    #[serde(default = "default_angle_every")]
    pub every_s: f64,
    /// Start of the averaging window (after the first avalanches).
    #[serde(default = "default_angle_from")]
    pub average_from_s: f64,
    /// Length of the averaging window (the paper: 2 s).
    #[serde(default = "default_angle_window")]
    pub average_s: f64,
}

/// `[output.radial]`: radial segregation over concentric rings.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RadialSpec {
    /// Number of equal-area rings about the drum axis.
    #[serde(default = "default_rings")]
    pub rings: usize,
    /// Sampling interval.
    #[serde(default = "default_radial_every")]
    pub every_s: f64,
}

/// `[output.tracks]`: z_i(t) of every particle, tagged by species and slice of origin.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TracksSpec {
    /// Sampling interval.
    pub every_s: f64,
    /// Start, in drum revolutions (the paper: one eighth).
    #[serde(default = "default_tracks_from")]
    pub from_revolutions: f64,
}

/// `[output.section]`: particles in a thin axial slab, coloured by species.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SectionSpec {
    /// Times of the snapshots.
    pub times_s: Vec<f64>,
    /// Centre of the slab, from the left end cap (default: the interface).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub z_mm: Option<f64>,
    /// Thickness of the slab.
    #[serde(default = "default_section_thickness")]
    pub thickness_mm: f64,
}

impl OutputSpec {
    /// Checks every output against the drum and the run's `duration_s`:
    /// positive intervals, slice and ring counts in range, tracks that start
    /// within the run, section times within it and the slab inside the drum.
    pub fn validate(&self, drum: &DrumSpec, duration_s: f64) -> Result<()> {
        let o = self;
        let d = drum;
        in_range(
            "output.slices",
            o.slices as f64,
            1.0,
            MAX_SLICES as f64,
            &format!("1 to {MAX_SLICES}"),
        )?;
        positive("output.profiles_every_s", o.profiles_every_s)?;
        if let Some(e) = o.energy_every_s {
            positive("output.energy_every_s", e)?;
        }
        if let Some(a) = &o.angle {
            in_range(
                "output.angle.slices",
                a.slices as f64,
                1.0,
                10_000.0,
                "1 to 10000",
            )?;
            positive("output.angle.every_s", a.every_s)?;
            non_negative("output.angle.average_from_s", a.average_from_s)?;
            positive("output.angle.average_s", a.average_s)?;
        }
        if let Some(r) = &o.radial {
            in_range(
                "output.radial.rings",
                r.rings as f64,
                2.0,
                1000.0,
                "2 to 1000",
            )?;
            positive("output.radial.every_s", r.every_s)?;
        }
        let duration = duration_s;
        if let Some(tr) = &o.tracks {
            positive("output.tracks.every_s", tr.every_s)?;
            // tracks that start after the run's end wrote an empty file
            // reported as written (issue 21, item 13)
            let revolutions = d.revolutions(duration);
            in_range(
                "output.tracks.from_revolutions",
                tr.from_revolutions,
                0.0,
                revolutions,
                &format!(
                    "0 to the run's {revolutions} revolutions (time.duration_s = {duration} at drum.omega_rpm = {})",
                    d.omega_rpm
                ),
            )?;
        }
        if let Some(v) = o.vtk_every_s {
            positive("output.vtk_every_s", v)?;
        }
        if let Some(s) = &o.section {
            for (k, &t) in s.times_s.iter().enumerate() {
                in_range(
                    &format!("output.section.times_s[{k}]"),
                    t,
                    0.0,
                    duration,
                    &format!("0 to time.duration_s = {duration} (a section after the end is never taken)"),
                )?;
            }
            positive("output.section.thickness_mm", s.thickness_mm)?;
            if let Some(z) = s.z_mm {
                in_range(
                    "output.section.z_mm",
                    z,
                    0.0,
                    d.length_mm,
                    &format!("0 to drum.length_mm = {}", d.length_mm),
                )?;
            }
        }
        if let Some(c) = o.checkpoint_every_s {
            positive("output.checkpoint_every_s", c)?;
        }
        Ok(())
    }
}

fn default_slices() -> usize {
    14
}
fn default_profiles_every() -> f64 {
    0.5
}
fn default_angle_slices() -> usize {
    22
}
fn default_angle_every() -> f64 {
    0.05
}
fn default_angle_from() -> f64 {
    1.0
}
fn default_angle_window() -> f64 {
    2.0
}
fn default_rings() -> usize {
    8
}
fn default_radial_every() -> f64 {
    1.0
}
fn default_tracks_from() -> f64 {
    0.125
}
fn default_section_thickness() -> f64 {
    3.0
}

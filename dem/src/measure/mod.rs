//! Measurements: only what the scene's `[output]` asks for is computed and
//! written. Every output streams into `NAME.part` in the run folder and is
//! renamed to `NAME` when the run ends, so a reader never sees a partial
//! file under its final name; a checkpoint records the length of each
//! stream, and a resumed run cuts them back to it before appending.
//!
//! Files (z_cm is measured from the middle of the drum, t_s from the start
//! of the rotation):
//! - `profiles.csv`: `t_s,z_cm,c`, the tracer's volume fraction per slice;
//! - `angles.csv`: `t_s,z_cm,angle_deg`; `angles_mean.csv`:
//!   `z_cm,angle_deg,std_deg,c,samples` over the averaging window;
//! - `radial.csv`: `t_s,r_outer_mm,c` per ring; `segregation.csv`: `t_s,q`;
//! - `energy.csv`: `t_s,kinetic_j,rotational_j,potential_j,elastic_j,dissipated_j,wall_work_j,contacts_per_particle`;
//! - `tracks.dump`: a LAMMPS-style custom dump (`id type radius x y z slice0`,
//!   SI units, timestep = steps since the drum started) from one eighth of a
//!   revolution on, readable by `kiln dump` and kiln-fits;
//! - `section_NNN.csv`: `t_s,x_mm,y_mm,z_mm,radius_mm,species` of a thin slab;
//! - `snapshots/snap_NNNNNNNNN.vtp` and `snapshots.pvd` (ParaView).

pub mod energy;
pub mod slices;
pub mod vtk;

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{io, DemError, Result};
use crate::record::file;
use crate::sim::Simulation;

struct Stream {
    part: PathBuf,
    fin: PathBuf,
    w: BufWriter<File>,
    len: u64,
}

impl Stream {
    fn create(dir: &Path, name: &str, header: &str) -> Result<Stream> {
        let fin = dir.join(name);
        let part = dir.join(format!("{name}.part"));
        let f = File::create(&part).map_err(io(&part))?;
        let mut s = Stream {
            part,
            fin,
            w: BufWriter::with_capacity(1 << 16, f),
            len: 0,
        };
        s.write(header)?;
        Ok(s)
    }

    fn reopen(dir: &Path, name: &str, len: u64) -> Result<Stream> {
        let fin = dir.join(name);
        let part = dir.join(format!("{name}.part"));
        // killed while the finished run renamed its streams: the final file
        // holds everything to the end, the checkpoint's bytes first, and
        // becomes the stream again (issue 21, item 9)
        if !part.exists() && fin.exists() {
            std::fs::rename(&fin, &part).map_err(io(&part))?;
        }
        let mut f = OpenOptions::new()
            .read(true)
            .write(true)
            .open(&part)
            .map_err(io(&part))?;
        let have = f.metadata().map_err(io(&part))?.len();
        if have < len {
            return Err(DemError::Parse {
                path: part.display().to_string(),
                message: format!(
                    "holds {have} bytes, fewer than the {len} the checkpoint recorded"
                ),
            });
        }
        f.set_len(len).map_err(io(&part))?;
        f.seek(SeekFrom::End(0)).map_err(io(&part))?;
        Ok(Stream {
            part,
            fin,
            w: BufWriter::with_capacity(1 << 16, f),
            len,
        })
    }

    fn write(&mut self, s: &str) -> Result<()> {
        self.w.write_all(s.as_bytes()).map_err(io(&self.part))?;
        self.len += s.len() as u64;
        Ok(())
    }

    fn flush(&mut self) -> Result<()> {
        self.w.flush().map_err(io(&self.part))?;
        self.w.get_ref().sync_data().map_err(io(&self.part))
    }

    fn finish(mut self) -> Result<()> {
        self.flush()?;
        drop(self.w);
        std::fs::rename(&self.part, &self.fin).map_err(io(&self.fin))
    }
}

/// The recorder's state that a checkpoint carries.
#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
pub struct RecorderState {
    /// Bytes written to each stream.
    pub lengths: BTreeMap<String, u64>,
    /// Angle window accumulators per slice: sum, sum of squares, count, and
    /// the sum of the tracer concentration.
    pub angle_sum: Vec<f64>,
    /// Sum of squared angles.
    pub angle_sq: Vec<f64>,
    /// Samples per slice.
    pub angle_n: Vec<u64>,
    /// Sum of the slice concentration.
    pub angle_c: Vec<f64>,
    /// Slice of origin per particle tag (tracks), set at the first track sample.
    pub slice0: Vec<u16>,
    /// VTK snapshots written: (time, file relative to the run folder).
    pub vtk: Vec<(f64, String)>,
    /// Section files written.
    pub sections: Vec<String>,
    /// Wall time of the run's steps up to this checkpoint, summed over the
    /// processes that ran them (a resumed run adds its own), s. Work done
    /// after the last checkpoint of a killed process is not counted.
    #[serde(default)]
    pub wall_s: f64,
    /// Processes that ran the steps up to this checkpoint (1 before any resume).
    #[serde(default)]
    pub segments: u32,
    /// The run's `time.duration_s` when this checkpoint was written, s: a
    /// resume with another duration extends (or shortens) the same run.
    #[serde(default)]
    pub duration_s: Option<f64>,
}

/// t rounded to 1e-9 s, so that sample times print as written.
pub fn round_ns(t: f64) -> f64 {
    (t * 1e9).round() / 1e9
}

fn every(scene_dt: f64, every_s: f64) -> u64 {
    ((every_s / scene_dt).round() as u64).max(1)
}

/// Writes the measurements of a run.
pub struct Recorder {
    dir: PathBuf,
    streams: BTreeMap<&'static str, Stream>,
    /// Checkpointed state.
    pub state: RecorderState,
    profile_every: u64,
    energy_every: Option<u64>,
    angle: Option<(u64, u64, u64)>,
    radial: Option<u64>,
    tracks: Option<(u64, u64)>,
    vtk_every: Option<u64>,
    sections: Vec<u64>,
}

const HEADERS: [(&str, &str); 6] = [
    (file::PROFILES, "t_s,z_cm,c\n"),
    (file::ANGLES, "t_s,z_cm,angle_deg\n"),
    (file::RADIAL, "t_s,r_outer_mm,c\n"),
    (file::SEGREGATION, "t_s,q\n"),
    (
        file::ENERGY,
        "t_s,kinetic_j,rotational_j,potential_j,elastic_j,dissipated_j,wall_work_j,contacts_per_particle\n",
    ),
    (file::TRACKS, ""),
];

impl Recorder {
    fn wanted(sim: &Simulation) -> Vec<&'static str> {
        let o = &sim.scene.file.output;
        let mut v = vec![file::PROFILES];
        if o.angle.is_some() {
            v.push(file::ANGLES);
        }
        if o.radial.is_some() && sim.scene.species.len() > 1 {
            v.push(file::RADIAL);
            v.push(file::SEGREGATION);
        }
        if o.energy_every_s.is_some() {
            v.push(file::ENERGY);
        }
        if o.tracks.is_some() {
            v.push(file::TRACKS);
        }
        v
    }

    fn plan(sim: &Simulation, dir: &Path, state: RecorderState) -> Recorder {
        let sc = &sim.scene;
        let o = &sc.file.output;
        let dt = sc.dt_s;
        let angle = o.angle.as_ref().map(|a| {
            (
                every(dt, a.every_s),
                (a.average_from_s / dt).round() as u64,
                ((a.average_from_s + a.average_s) / dt).round() as u64,
            )
        });
        let tracks = o.tracks.as_ref().map(|t| {
            let from = if sc.omega_rad_s != 0.0 {
                t.from_revolutions * sc.revolution_s()
            } else {
                0.0
            };
            (every(dt, t.every_s), (from / dt).round() as u64)
        });
        let sections = o
            .section
            .as_ref()
            .map(|s| s.times_s.iter().map(|t| (t / dt).round() as u64).collect())
            .unwrap_or_default();
        Recorder {
            dir: dir.to_path_buf(),
            streams: BTreeMap::new(),
            state,
            profile_every: every(dt, o.profiles_every_s),
            energy_every: o.energy_every_s.map(|e| every(dt, e)),
            angle,
            radial: o.radial.as_ref().map(|r| every(dt, r.every_s)),
            tracks,
            vtk_every: o.vtk_every_s.map(|e| every(dt, e)),
            sections,
        }
    }

    /// A fresh recorder writing into `dir`.
    pub fn new(sim: &Simulation, dir: &Path) -> Result<Recorder> {
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        let mut r = Recorder::plan(sim, dir, RecorderState::default());
        for name in Recorder::wanted(sim) {
            let h = HEADERS.iter().find(|(n, _)| *n == name).unwrap().1;
            r.streams.insert(name, Stream::create(dir, name, h)?);
        }
        Ok(r)
    }

    /// A recorder resumed from a checkpoint's state.
    pub fn resume(sim: &Simulation, dir: &Path, state_json: &str) -> Result<Recorder> {
        let state: RecorderState =
            serde_json::from_str(state_json).map_err(|e| DemError::Parse {
                path: dir.join(file::CHECKPOINT).display().to_string(),
                message: format!("recorder state: {e}"),
            })?;
        let mut r = Recorder::plan(sim, dir, state);
        for name in Recorder::wanted(sim) {
            let len = *r.state.lengths.get(name).unwrap_or(&0);
            r.streams.insert(name, Stream::reopen(dir, name, len)?);
        }
        Ok(r)
    }

    /// The state to checkpoint (flushes every stream first).
    pub fn checkpoint_state(&mut self, duration_s: f64) -> Result<String> {
        self.state.duration_s = Some(duration_s);
        for (name, s) in self.streams.iter_mut() {
            s.flush()?;
            self.state.lengths.insert(name.to_string(), s.len);
        }
        Ok(serde_json::to_string(&self.state).expect("recorder state serialises"))
    }

    fn put(&mut self, name: &str, s: &str) -> Result<()> {
        if let Some(st) = self.streams.get_mut(name) {
            st.write(s)?;
        }
        Ok(())
    }

    /// The first drum step after `k` at which something is due.
    pub fn next_due(&self, k: u64) -> u64 {
        let next = |every: u64, from: u64| {
            if k < from {
                from
            } else {
                from + ((k - from) / every + 1) * every
            }
        };
        let mut m = next(self.profile_every, 0);
        for ev in [
            self.angle.map(|a| a.0),
            self.radial,
            self.energy_every,
            self.vtk_every,
        ]
        .into_iter()
        .flatten()
        {
            m = m.min(next(ev, 0));
        }
        if let Some((ev, from)) = self.tracks {
            m = m.min(next(ev, from));
        }
        for &s in &self.sections {
            if s > k {
                m = m.min(s);
            }
        }
        m
    }

    /// Records whatever is due at the simulation's current step.
    pub fn sample(&mut self, sim: &Simulation) -> Result<()> {
        let Some(k) = sim.drum_steps() else {
            return Ok(());
        };
        let sc = &sim.scene;
        let l = sc.length_m;
        // Times rounded to the nanosecond: k dt is 0.5000000000000001 s.
        let t = round_ns(k as f64 * sc.dt_s);
        let zc = |j: usize, n: usize| slices::centre_m(j, l, n) * 100.0;
        let mut buf = String::new();
        if k % self.profile_every == 0 {
            let n = sc.file.output.slices;
            for (j, c) in slices::concentration(&sim.p, l, n).iter().enumerate() {
                let _ = writeln!(buf, "{t},{},{c}", zc(j, n));
            }
            self.put(file::PROFILES, &buf)?;
        }
        if let Some((ev, from, to)) = self.angle {
            if k % ev == 0 {
                let n = sc.file.output.angle.as_ref().unwrap().slices;
                let a = slices::angle_deg(&sim.p, l, n, sc.omega_rad_s);
                buf.clear();
                for (j, v) in a.iter().enumerate() {
                    let _ = writeln!(buf, "{t},{},{v}", zc(j, n));
                }
                self.put(file::ANGLES, &buf)?;
                if k >= from && k <= to {
                    let c = slices::concentration(&sim.p, l, n);
                    let s = &mut self.state;
                    s.angle_sum.resize(n, 0.0);
                    s.angle_sq.resize(n, 0.0);
                    s.angle_n.resize(n, 0);
                    s.angle_c.resize(n, 0.0);
                    for j in 0..n {
                        if a[j].is_finite() {
                            s.angle_sum[j] += a[j];
                            s.angle_sq[j] += a[j] * a[j];
                            s.angle_n[j] += 1;
                            s.angle_c[j] += c[j];
                        }
                    }
                }
            }
        }
        if let Some(ev) = self.radial {
            if k % ev == 0 && self.streams.contains_key(file::RADIAL) {
                let rings = sc.file.output.radial.as_ref().unwrap().rings;
                let r = slices::radial(&sim.p, sc.radius_m, rings);
                buf.clear();
                for (ro, c) in r.r_outer_m.iter().zip(&r.c) {
                    let _ = writeln!(buf, "{t},{},{c}", ro * 1e3);
                }
                self.put(file::RADIAL, &buf)?;
                self.put(file::SEGREGATION, &format!("{t},{}\n", r.q))?;
            }
        }
        if let Some(ev) = self.energy_every {
            if k % ev == 0 {
                let e = energy::energies(&sim.p, &sim.nl, &sc.pairs, &sim.walls, sc.gravity_m_s2);
                let line = format!(
                    "{t},{},{},{},{},{},{},{}\n",
                    e.kinetic_j,
                    e.rotational_j,
                    e.potential_j,
                    e.elastic_j,
                    sim.energy.dissipated_j,
                    sim.energy.wall_work_j,
                    2.0 * e.contacts as f64 / sim.p.len().max(1) as f64
                );
                self.put(file::ENERGY, &line)?;
            }
        }
        if let Some((ev, from)) = self.tracks {
            if k >= from && (k - from) % ev == 0 {
                self.tracks(sim, k)?;
            }
        }
        if let Some(ev) = self.vtk_every {
            if k % ev == 0 {
                let name = format!("snapshots/snap_{k:09}.vtp");
                crate::checkpoint::write_atomic(
                    &self.dir.join(&name),
                    vtk::polydata(&sim.p, t).as_bytes(),
                )?;
                self.state.vtk.push((t, name));
            }
        }
        if self.sections.contains(&k) {
            self.section(sim, k)?;
        }
        Ok(())
    }

    fn tracks(&mut self, sim: &Simulation, k: u64) -> Result<()> {
        let p = &sim.p;
        let sc = &sim.scene;
        let n = p.len();
        let slices = sc.file.output.slices;
        let mut by_tag: Vec<usize> = (0..n).collect();
        by_tag.sort_by_key(|&i| p.tag[i]);
        if self.state.slice0.len() != n {
            self.state.slice0 = by_tag
                .iter()
                .map(|&i| {
                    ((p.pos[i][2] / sc.length_m * slices as f64).floor().max(0.0) as usize)
                        .min(slices - 1) as u16
                })
                .collect();
        }
        let r = sc.radius_m;
        let mut s = String::with_capacity(n * 90 + 300);
        let _ = write!(
            s,
            "ITEM: TIMESTEP\n{k}\nITEM: NUMBER OF ATOMS\n{n}\nITEM: BOX BOUNDS ff ff ff\n{} {r}\n{} {r}\n0 {}\nITEM: ATOMS id type radius x y z slice0\n",
            -r, -r, sc.length_m
        );
        for &i in &by_tag {
            let x = p.pos[i];
            let _ = writeln!(
                s,
                "{} {} {:e} {:e} {:e} {:e} {}",
                p.tag[i] + 1,
                p.species[i] + 1,
                p.radius[i],
                x[0],
                x[1],
                x[2],
                self.state.slice0[p.tag[i] as usize]
            );
        }
        self.put(file::TRACKS, &s)
    }

    fn section(&mut self, sim: &Simulation, k: u64) -> Result<()> {
        let sc = &sim.scene;
        let spec = sc.file.output.section.as_ref().unwrap();
        let zc = spec.z_mm.map(|z| z * 1e-3).unwrap_or(sc.interface_m);
        let half = 0.5e-3 * spec.thickness_mm;
        let t = round_ns(k as f64 * sc.dt_s);
        let mut s = String::from("t_s,x_mm,y_mm,z_mm,radius_mm,species\n");
        let p = &sim.p;
        for i in 0..p.len() {
            let x = p.pos[i];
            if (x[2] - zc).abs() <= half {
                let _ = writeln!(
                    s,
                    "{t},{},{},{},{},{}",
                    x[0] * 1e3,
                    x[1] * 1e3,
                    x[2] * 1e3,
                    p.radius[i] * 1e3,
                    sc.species[p.species[i] as usize].name
                );
            }
        }
        let name = format!("section_{:03}.csv", self.state.sections.len());
        crate::checkpoint::write_atomic(&self.dir.join(&name), s.as_bytes())?;
        self.state.sections.push(name);
        Ok(())
    }

    /// Ends the run: the averaged angles, the VTK collection, and every
    /// stream renamed to its final name.
    pub fn finish(mut self, sim: &Simulation) -> Result<Vec<String>> {
        let mut files: Vec<String> = self.streams.keys().map(|s| s.to_string()).collect();
        if let Some(a) = &sim.scene.file.output.angle {
            let n = a.slices;
            let l = sim.scene.length_m;
            let s = &self.state;
            let mut out = String::from("z_cm,angle_deg,std_deg,c,samples\n");
            for j in 0..n {
                let z = slices::centre_m(j, l, n) * 100.0;
                let cnt = s.angle_n.get(j).copied().unwrap_or(0);
                let (m, sd, c) = if cnt > 0 {
                    let m = s.angle_sum[j] / cnt as f64;
                    let var = (s.angle_sq[j] / cnt as f64 - m * m).max(0.0);
                    (m, var.sqrt(), s.angle_c[j] / cnt as f64)
                } else {
                    (f64::NAN, f64::NAN, f64::NAN)
                };
                let _ = writeln!(out, "{z},{m},{sd},{c},{cnt}");
            }
            crate::checkpoint::write_atomic(&self.dir.join(file::ANGLES_MEAN), out.as_bytes())?;
            files.push(file::ANGLES_MEAN.into());
        }
        if !self.state.vtk.is_empty() {
            crate::checkpoint::write_atomic(
                &self.dir.join(file::SNAPSHOTS),
                vtk::collection(&self.state.vtk).as_bytes(),
            )?;
            files.push(file::SNAPSHOTS.into());
        }
        files.extend(self.state.sections.iter().cloned());
        for (_, s) in std::mem::take(&mut self.streams) {
            s.finish()?;
        }
        Ok(files)
    }
}

#[cfg(test)]
mod tests {
    use super::RecorderState;

    /// Regression (issue 4): a checkpoint's recorder state goes through
    /// JSON, and serde_json's default float parser may land one ulp off
    /// (3.3978686799999998 came back as 3.39786868, the wall time of
    /// `a_killed_run_resumes_bit_for_bit` in CI), which would make a
    /// resumed run's angle means differ from an uninterrupted one's. The
    /// workspace enables serde_json's `float_roundtrip`, so every f64
    /// comes back bit for bit.
    #[test]
    fn the_recorder_state_round_trips_every_f64_bit_for_bit() {
        // the value CI caught, then a sweep of awkward ones: sums of many
        // small terms, long decimal expansions, extremes
        let mut v = vec![
            3.3978686799999998,
            0.1 + 0.2,
            1.0 / 3.0,
            1e150,
            f64::MIN_POSITIVE,
        ];
        let mut x = 0.0f64;
        for k in 1..2000 {
            x += 0.1 * (k as f64).sqrt();
            v.push(x);
            v.push(1.0 / k as f64);
            v.push(x * 1e-7);
        }
        let s = RecorderState {
            angle_sum: v.clone(),
            angle_sq: v.iter().map(|a| a * a).collect(),
            angle_c: v.iter().map(|a| a.sqrt()).collect(),
            wall_s: v[0],
            ..Default::default()
        };
        let back: RecorderState =
            serde_json::from_str(&serde_json::to_string(&s).unwrap()).unwrap();
        let off = |a: &[f64], b: &[f64]| {
            a.iter()
                .zip(b)
                .filter(|(x, y)| x.to_bits() != y.to_bits())
                .count()
        };
        let n = [
            off(&back.angle_sum, &s.angle_sum),
            off(&back.angle_sq, &s.angle_sq),
            off(&back.angle_c, &s.angle_c),
            off(&[back.wall_s], &[s.wall_s]),
        ];
        assert_eq!(n, [0; 4], "values that came back changed, of {}", v.len());
    }
}

//! Checkpoints: the complete state of a run (particles, their forces and
//! wall histories, the step, the energy book and the recorder's state) in a
//! small binary file, written atomically (temporary file, then rename).
//! A run resumed from a checkpoint continues bit for bit as the
//! uninterrupted run does: the neighbour list is rebuilt at every
//! checkpoint in both.

use std::io::{Read, Write};
use std::path::Path;

use crate::error::{io, DemError, Result};
use crate::sim::EnergyBook;
use crate::state::Particles;

const MAGIC: &[u8; 8] = b"KILNDEM1";

/// What a checkpoint holds.
#[derive(Debug, Clone, PartialEq)]
pub struct Checkpoint {
    /// Hash of the scene it belongs to ([`crate::Scene::hash`]).
    pub scene_hash: String,
    /// Steps since insertion.
    pub step: u64,
    /// The particles, forces and histories included.
    pub particles: Particles,
    /// Energy flows.
    pub energy: EnergyBook,
    /// The recorder's state (JSON), empty for a settled bed.
    pub recorder: String,
}

fn put_f64s(out: &mut Vec<u8>, v: impl Iterator<Item = f64>) {
    for x in v {
        out.extend_from_slice(&x.to_le_bytes());
    }
}

struct Reader<'a> {
    b: &'a [u8],
    path: &'a str,
}

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8]> {
        if self.b.len() < n {
            return Err(DemError::Parse {
                path: self.path.into(),
                message: "checkpoint is truncated".into(),
            });
        }
        let (a, r) = self.b.split_at(n);
        self.b = r;
        Ok(a)
    }
    fn u64(&mut self) -> Result<u64> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().unwrap()))
    }
    fn f64(&mut self) -> Result<f64> {
        Ok(f64::from_le_bytes(self.take(8)?.try_into().unwrap()))
    }
    fn arr<const K: usize>(&mut self, n: usize) -> Result<Vec<[f64; K]>> {
        (0..n)
            .map(|_| {
                let mut a = [0.0; K];
                for x in a.iter_mut() {
                    *x = self.f64()?;
                }
                Ok(a)
            })
            .collect()
    }
    fn vec(&mut self, n: usize) -> Result<Vec<f64>> {
        (0..n).map(|_| self.f64()).collect()
    }
}

impl Checkpoint {
    /// Serialises the checkpoint.
    pub fn to_bytes(&self) -> Vec<u8> {
        let p = &self.particles;
        let n = p.len();
        let mut out = Vec::with_capacity(64 + n * 8 * 40);
        out.extend_from_slice(MAGIC);
        let h = self.scene_hash.as_bytes();
        out.extend_from_slice(&(h.len() as u64).to_le_bytes());
        out.extend_from_slice(h);
        out.extend_from_slice(&self.step.to_le_bytes());
        out.extend_from_slice(&(n as u64).to_le_bytes());
        put_f64s(&mut out, p.pos.iter().flatten().copied());
        put_f64s(&mut out, p.vel.iter().flatten().copied());
        put_f64s(&mut out, p.omega.iter().flatten().copied());
        put_f64s(&mut out, p.ft.iter().flatten().copied());
        put_f64s(&mut out, p.radius.iter().copied());
        put_f64s(&mut out, p.inv_mass.iter().copied());
        put_f64s(&mut out, p.inv_inertia.iter().copied());
        put_f64s(&mut out, p.wall_xi.iter().flatten().copied());
        out.extend_from_slice(&p.species);
        for t in &p.tag {
            out.extend_from_slice(&t.to_le_bytes());
        }
        put_f64s(
            &mut out,
            [self.energy.dissipated_j, self.energy.wall_work_j].into_iter(),
        );
        let r = self.recorder.as_bytes();
        out.extend_from_slice(&(r.len() as u64).to_le_bytes());
        out.extend_from_slice(r);
        out
    }

    /// Parses a checkpoint; `path` names it in errors.
    pub fn from_bytes(b: &[u8], path: &str) -> Result<Checkpoint> {
        let mut r = Reader { b, path };
        if r.take(8)? != MAGIC {
            return Err(DemError::Parse {
                path: path.into(),
                message: "not a kiln-dem checkpoint (bad magic)".into(),
            });
        }
        let hl = r.u64()? as usize;
        let scene_hash = String::from_utf8_lossy(r.take(hl)?).into_owned();
        let step = r.u64()?;
        let n = r.u64()? as usize;
        if n > 100_000_000 {
            return Err(DemError::Parse {
                path: path.into(),
                message: format!("implausible particle count {n}"),
            });
        }
        let mut p = Particles {
            pos: r.arr::<3>(n)?,
            vel: r.arr::<3>(n)?,
            omega: r.arr::<3>(n)?,
            ft: r.arr::<6>(n)?,
            radius: r.vec(n)?,
            inv_mass: r.vec(n)?,
            inv_inertia: r.vec(n)?,
            wall_xi: r.arr::<9>(n)?,
            ..Default::default()
        };
        p.species = r.take(n)?.to_vec();
        p.tag = (0..n)
            .map(|_| Ok(u32::from_le_bytes(r.take(4)?.try_into().unwrap())))
            .collect::<Result<_>>()?;
        p.refresh_wall_flags();
        let energy = EnergyBook {
            dissipated_j: r.f64()?,
            wall_work_j: r.f64()?,
        };
        let rl = r.u64()? as usize;
        let recorder = String::from_utf8_lossy(r.take(rl)?).into_owned();
        Ok(Checkpoint {
            scene_hash,
            step,
            particles: p,
            energy,
            recorder,
        })
    }

    /// Writes the checkpoint atomically.
    pub fn write(&self, path: &Path) -> Result<()> {
        write_atomic(path, &self.to_bytes())
    }

    /// Reads a checkpoint.
    pub fn read(path: &Path) -> Result<Checkpoint> {
        let mut b = vec![];
        std::fs::File::open(path)
            .and_then(|mut f| f.read_to_end(&mut b))
            .map_err(crate::error::read_err(path))?;
        Checkpoint::from_bytes(&b, &path.display().to_string())
    }
}

/// Writes `bytes` to `path` through a temporary file in the same folder and
/// a rename, so that a reader never sees half a file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    if let Some(dir) = path.parent() {
        if !dir.as_os_str().is_empty() {
            std::fs::create_dir_all(dir).map_err(io(dir))?;
        }
    }
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(format!(".{}.tmp", std::process::id()));
    let tmp = std::path::PathBuf::from(tmp);
    let written = std::fs::File::create(&tmp)
        .and_then(|mut f| f.write_all(bytes).and_then(|_| f.sync_all()))
        .and_then(|_| std::fs::rename(&tmp, path));
    // a failed write (a full disk) leaves no temporary file behind
    written.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        io(path)(e)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_checkpoint_round_trips_bit_for_bit() {
        let mut p = Particles::default();
        p.push([0.1, -0.2, 0.3], 1e-3, 2e-5, 1);
        p.push([1.0 / 3.0, 0.0, 1e-300], 1.5e-3, 3e-5, 0);
        p.vel[1] = [f64::MIN_POSITIVE, -0.0, 7.0];
        p.wall_xi[0][4] = 1e-7;
        p.wall_on[0] = 2;
        let c = Checkpoint {
            scene_hash: "abc".into(),
            step: 42,
            particles: p,
            energy: EnergyBook {
                dissipated_j: 1.5,
                wall_work_j: 2.5,
            },
            recorder: "{\"x\":1}".into(),
        };
        let b = c.to_bytes();
        assert_eq!(Checkpoint::from_bytes(&b, "t").unwrap(), c);
        assert!(Checkpoint::from_bytes(&b[..b.len() - 3], "t").is_err());
    }
}

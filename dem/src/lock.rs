//! One writer per output folder: `DIR/.kiln.lock` names the process that
//! owns the folder (its PID, its start time and the host), so that a second
//! process writing into the same `--out` gets a clear error instead of
//! interleaving its files with the first's (issue 21, item 1). A lock whose
//! owner is gone (killed, or the machine restarted) is taken over, and the
//! temporary files the dead owner left (`NAME.PID.tmp`) are removed.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::{io, DemError, Result};

/// The lock file's name in an output folder.
pub const LOCK_FILE: &str = ".kiln.lock";

/// Ownership of an output folder for as long as it lives. Taking it again
/// in the process that holds it is allowed (`kiln run` holds its folder
/// through the DEM and the post-processing, which each take it too); only
/// the outermost guard removes the file.
#[derive(Debug)]
pub struct OutputLock {
    path: PathBuf,
    outermost: bool,
}

/// Who holds a lock: `pid start host`, one line.
fn me() -> String {
    format!(
        "{} {} {}",
        std::process::id(),
        start_time(std::process::id()).unwrap_or_default(),
        hostname()
    )
}

fn hostname() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .or_else(|_| std::fs::read_to_string("/etc/hostname"))
        .map(|s| s.trim().to_string())
        .ok()
        .filter(|s| !s.is_empty() && !s.contains(char::is_whitespace))
        .unwrap_or_else(|| "unknown-host".into())
}

/// A process's start time in clock ticks since boot (field 22 of
/// /proc/PID/stat), which tells a live owner from a later process that
/// reuses its PID. None where /proc cannot say.
fn start_time(pid: u32) -> Option<u64> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // the command name (field 2) may hold spaces; the fields after it do not
    let rest = &stat[stat.rfind(')')? + 1..];
    rest.split_whitespace().nth(19)?.parse().ok()
}

/// Whether the owner a lock file names is certainly gone: on this host,
/// with /proc readable, and no process with its PID and start time.
fn owner_is_gone(owner: &str) -> bool {
    let f: Vec<&str> = owner.split_whitespace().collect();
    let (Some(pid), Some(start), Some(host)) = (
        f.first().and_then(|p| p.parse::<u32>().ok()),
        f.get(1),
        f.get(2),
    ) else {
        // a lock file cut short by a crash while it was written
        return owner.trim().is_empty() || f.len() < 3;
    };
    if *host != hostname() || start_time(std::process::id()).is_none() {
        return false;
    }
    start_time(pid).map(|s| s.to_string()) != Some(start.to_string())
}

impl OutputLock {
    /// Takes `dir` (created if missing) for this process, or fails with
    /// [`DemError::Locked`] naming the owner.
    pub fn acquire(dir: &Path) -> Result<OutputLock> {
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        let path = dir.join(LOCK_FILE);
        let me = me();
        for _ in 0..2 {
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&path)
            {
                Ok(mut f) => {
                    f.write_all(format!("{me}\n").as_bytes())
                        .and_then(|_| f.sync_all())
                        .map_err(io(&path))?;
                    remove_orphans(dir);
                    return Ok(OutputLock {
                        path,
                        outermost: true,
                    });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let owner = std::fs::read_to_string(&path).unwrap_or_default();
                    if owner.trim() == me {
                        return Ok(OutputLock {
                            path,
                            outermost: false,
                        });
                    }
                    if !owner_is_gone(&owner) {
                        return Err(DemError::Locked {
                            dir: dir.display().to_string(),
                            owner: owner.trim().to_string(),
                        });
                    }
                    // a dead owner's lock: take it over (if another
                    // process does so first, the second create fails)
                    let _ = std::fs::remove_file(&path);
                }
                Err(e) => return Err(io(&path)(e)),
            }
        }
        Err(DemError::Locked {
            dir: dir.display().to_string(),
            owner: std::fs::read_to_string(&path)
                .unwrap_or_default()
                .trim()
                .to_string(),
        })
    }
}

impl Drop for OutputLock {
    fn drop(&mut self) {
        if self.outermost && std::fs::read_to_string(&self.path).is_ok_and(|s| s.trim() == me()) {
            let _ = std::fs::remove_file(&self.path);
        }
    }
}

/// Removes the temporary files of atomic writes (`NAME.PID.tmp`) that a
/// killed or failed writer left: once the folder is ours, none is live.
fn remove_orphans(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name();
        let name = name.to_string_lossy();
        let Some(stem) = name.strip_suffix(".tmp") else {
            continue;
        };
        let is_pid = stem
            .rsplit_once('.')
            .is_some_and(|(_, pid)| !pid.is_empty() && pid.bytes().all(|b| b.is_ascii_digit()));
        if is_pid && e.file_type().is_ok_and(|t| t.is_file()) {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("kiln-lock-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn a_live_owner_keeps_its_folder_and_a_dead_ones_lock_is_taken_over() {
        let d = tmp("owner");
        let a = OutputLock::acquire(&d).unwrap();
        // the same process again: allowed, and the inner guard keeps the file
        drop(OutputLock::acquire(&d).unwrap());
        assert!(d.join(LOCK_FILE).exists());
        // another live process (PID 1, this host): refused, naming it
        let init = format!("1 {} {}", start_time(1).unwrap_or(0), hostname());
        drop(a);
        assert!(!d.join(LOCK_FILE).exists());
        std::fs::write(d.join(LOCK_FILE), &init).unwrap();
        if start_time(1).is_some() {
            let e = OutputLock::acquire(&d).unwrap_err().to_string();
            assert!(e.contains("PID 1") && e.contains(".kiln.lock"), "{e}");
        }
        // a dead owner (PID 1 with another start time) and its orphans
        std::fs::write(d.join(LOCK_FILE), format!("1 999999999999 {}", hostname())).unwrap();
        std::fs::write(d.join("run.json.4242.tmp"), "x").unwrap();
        std::fs::write(d.join("keep.tmp"), "x").unwrap();
        let b = OutputLock::acquire(&d).unwrap();
        assert!(!d.join("run.json.4242.tmp").exists());
        assert!(d.join("keep.tmp").exists());
        drop(b);
        // a lock cut short by a crash while it was written
        std::fs::write(d.join(LOCK_FILE), "").unwrap();
        drop(OutputLock::acquire(&d).unwrap());
    }
}

//! Output folder handling: files are written into a staging folder inside the
//! target and renamed into place only once everything succeeded, so a failed
//! or interrupted run never leaves a half-written table, CSV or plot behind
//! under its final name. A run killed by a signal leaves its hidden
//! `.gic-partial-<pid>` folder behind; the next run in the same folder removes it.
//!
//! Each commit also lists the files it wrote in [`MANIFEST`]; the next
//! commit into the same folder removes the files of that list it did not
//! write again (only those: a file gic did not write is never touched), so
//! a folder never holds a stale table, CSV or plot of an earlier run of any
//! command beside fresh ones.

use std::fs;
use std::io;
use std::path::{Path, PathBuf};

use crate::failure::Failure;

/// The list of the files the last commit wrote into a folder, one name a line.
pub const MANIFEST: &str = ".gic-files";

/// A staging folder `DIR/.gic-partial-<pid>` for the files of one command.
#[derive(Debug)]
pub struct Staging {
    target: PathBuf,
    tmp: PathBuf,
    names: Vec<String>,
    committed: bool,
}

impl Staging {
    /// Creates `target` (if needed) and the staging folder in it; the error
    /// message is one line naming the folder.
    pub fn new(target: &Path) -> Result<Staging, String> {
        let shown = target.display();
        if target.exists() && !target.is_dir() {
            return Err(format!("output path {shown} exists and is not a folder"));
        }
        fs::create_dir_all(target)
            .map_err(|e| format!("cannot create output folder {shown}: {e}"))?;
        remove_stale(target);
        let tmp = target.join(format!(".gic-partial-{}", std::process::id()));
        if tmp.exists() {
            let _ = fs::remove_dir_all(&tmp);
        }
        fs::create_dir(&tmp)
            .map_err(|e| format!("cannot write into output folder {shown}: {e}"))?;
        // A directory can be creatable yet its files not writable (odd mounts).
        let probe = tmp.join(".probe");
        fs::write(&probe, b"")
            .map_err(|e| format!("cannot write into output folder {shown}: {e}"))?;
        let _ = fs::remove_file(probe);
        Ok(Staging {
            target: target.to_path_buf(),
            tmp,
            names: Vec::new(),
            committed: false,
        })
    }

    /// Path inside the staging folder for a file called `name`, registered for
    /// the final rename (for writers, like the SVG backend, that want a path).
    pub fn path(&mut self, name: &str) -> PathBuf {
        if !self.names.iter().any(|n| n == name) {
            self.names.push(name.to_string());
        }
        self.tmp.join(name)
    }

    /// Writes a whole file into the staging folder.
    pub fn write(&mut self, name: &str, contents: &[u8]) -> io::Result<()> {
        let p = self.path(name);
        fs::write(p, contents)
    }

    /// Final path of `name` once committed.
    pub fn final_path(&self, name: &str) -> PathBuf {
        self.target.join(name)
    }

    /// Moves every staged file into the target folder (replacing older
    /// versions), removes the files the folder's previous [`MANIFEST`] lists
    /// that this run did not write, writes the new manifest, and removes the
    /// staging folder.
    pub fn commit(mut self) -> Result<Vec<PathBuf>, String> {
        let manifest = self.target.join(MANIFEST);
        let previous = fs::read_to_string(&manifest).unwrap_or_default();
        let mut done = Vec::new();
        for name in &self.names {
            let from = self.tmp.join(name);
            let to = self.target.join(name);
            if let Err(e) = fs::rename(&from, &to) {
                return Err(format!(
                    "could not move {} into place ({e}); {} of {} files were updated, the rest remain in {}",
                    to.display(),
                    done.len(),
                    self.names.len(),
                    self.tmp.display()
                ));
            }
            done.push(to);
        }
        for stale in previous.lines() {
            let plain = !stale.is_empty()
                && !stale.contains(['/', '\\'])
                && !stale.starts_with('.')
                && !self.names.iter().any(|n| n == stale);
            if plain {
                let _ = fs::remove_file(self.target.join(stale));
            }
        }
        let mut list = self.names.join("\n");
        list.push('\n');
        fs::write(&manifest, list)
            .map_err(|e| format!("could not write {}: {e}", manifest.display()))?;
        self.committed = true;
        let _ = fs::remove_dir_all(&self.tmp);
        Ok(done)
    }
}

/// Removes staging folders left by runs that were killed (their process no
/// longer exists). Only where `/proc` shows processes; elsewhere a leftover
/// `.gic-partial-<pid>` folder stays (it never holds files under final names).
fn remove_stale(target: &Path) {
    if !Path::new("/proc/self").exists() {
        return;
    }
    let Ok(entries) = fs::read_dir(target) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name();
        let Some(pid) = name
            .to_str()
            .and_then(|n| n.strip_prefix(".gic-partial-"))
            .and_then(|p| p.parse::<u32>().ok())
        else {
            continue;
        };
        if pid != std::process::id() && !Path::new(&format!("/proc/{pid}")).exists() {
            let _ = fs::remove_dir_all(e.path());
        }
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        // On failure the staged files are incomplete by definition: discard them.
        if !self.committed {
            let _ = fs::remove_dir_all(&self.tmp);
        }
    }
}

/// Writes a staged file; on failure nothing under the final names changes.
pub fn write(out: &mut Staging, name: &str, contents: &[u8]) -> Result<(), Failure> {
    out.write(name, contents).map_err(|e| {
        Failure::Io(format!(
            "cannot write {}: {e}; no output files were replaced",
            out.final_path(name).display()
        ))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("gic-outdir-{tag}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn commit_moves_files_and_drop_discards() {
        let d = scratch("commit");
        let mut s = Staging::new(&d.join("nested")).unwrap();
        s.write("a.txt", b"one").unwrap();
        s.write("b.txt", b"two").unwrap();
        // Nothing is visible before the commit.
        assert!(!d.join("nested/a.txt").exists());
        let files = s.commit().unwrap();
        assert_eq!(files.len(), 2);
        assert_eq!(fs::read(d.join("nested/b.txt")).unwrap(), b"two");

        let mut s = Staging::new(&d.join("nested")).unwrap();
        s.write("a.txt", b"replaced?").unwrap();
        drop(s);
        assert_eq!(fs::read(d.join("nested/a.txt")).unwrap(), b"one");
        let left: Vec<_> = fs::read_dir(d.join("nested")).unwrap().collect();
        assert_eq!(
            left.len(),
            3,
            "staging folder removed (a.txt, b.txt, the manifest)"
        );
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_commit_removes_what_the_last_one_wrote_and_nothing_else() {
        let d = scratch("stale-files");
        fs::create_dir_all(&d).unwrap();
        fs::write(d.join("mine.txt"), b"the user's").unwrap();
        let mut s = Staging::new(&d).unwrap();
        s.write("table.md", b"1").unwrap();
        s.write("tracking_a.csv", b"1").unwrap();
        s.commit().unwrap();
        let mut s = Staging::new(&d).unwrap();
        s.write("table.md", b"2").unwrap();
        s.write("regulation_a.csv", b"2").unwrap();
        s.commit().unwrap();
        assert!(!d.join("tracking_a.csv").exists(), "stale file left");
        assert_eq!(fs::read(d.join("table.md")).unwrap(), b"2");
        assert!(d.join("regulation_a.csv").exists());
        assert_eq!(fs::read(d.join("mine.txt")).unwrap(), b"the user's");
        assert_eq!(
            fs::read_to_string(d.join(MANIFEST)).unwrap(),
            "table.md\nregulation_a.csv\n"
        );
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn stale_staging_of_dead_process_is_removed() {
        let d = scratch("stale");
        fs::create_dir_all(&d).unwrap();
        // PID 4_000_000_000 cannot exist (Linux caps PIDs at 2²²); PID 1 always does.
        let dead = d.join(".gic-partial-4000000000");
        let alive = d.join(".gic-partial-1");
        fs::create_dir(&dead).unwrap();
        fs::create_dir(&alive).unwrap();
        let s = Staging::new(&d).unwrap();
        if Path::new("/proc/self").exists() {
            assert!(!dead.exists());
        }
        assert!(alive.exists());
        drop(s);
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn file_in_the_way_is_an_error() {
        let d = scratch("file");
        fs::create_dir_all(&d).unwrap();
        fs::write(d.join("f"), b"").unwrap();
        let e = Staging::new(&d.join("f")).unwrap_err();
        assert!(e.contains("not a folder"), "{e}");
        let e = Staging::new(&d.join("f/sub")).unwrap_err();
        assert!(e.contains("cannot create output folder"), "{e}");
        fs::remove_dir_all(&d).unwrap();
    }
}

//! A run's output folder as one unit: the files are written into a staging folder beside it
//! and, when all are there, the staging folder takes the output folder's place in one atomic
//! exchange (Linux `renameat2` with `RENAME_EXCHANGE`). Whatever happens to the run (an
//! error, a full disk, SIGKILL mid-write), the output folder holds the previous run's set or
//! the new one, never a mix; a staging folder left by a killed run is removed by the next.
//!
//! The output folder is vbm's: a run refuses one that holds files no vbm run wrote (its
//! `summary.json` lists them), rather than replace them.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// The entries of an output folder that are vbm's besides the files its summary lists.
const ALWAYS_OURS: [&str; 2] = ["summary.json", "checkpoint"];

/// An output set in the making.
pub struct OutputSet {
    /// Where the set goes.
    dir: PathBuf,
    /// Where it is written meanwhile.
    staging: PathBuf,
    committed: bool,
}

impl OutputSet {
    /// Starts a set for the output folder `dir`: checks that a folder already there holds only
    /// a vbm run's outputs, and makes an empty staging folder beside it.
    pub fn begin(dir: &Path) -> Result<OutputSet> {
        let dir = resolve(dir)?;
        let parent = parent_of(&dir);
        std::fs::create_dir_all(parent).map_err(|e| Error::io(parent, e))?;
        if dir.exists() {
            check_ours(&dir)?;
        }
        let name = dir
            .file_name()
            .map_or("out".into(), |n| n.to_string_lossy());
        let staging = parent.join(format!(".{name}.vbm-new"));
        if staging.exists() {
            std::fs::remove_dir_all(&staging).map_err(|e| Error::io(&staging, e))?;
        }
        std::fs::create_dir(&staging).map_err(|e| Error::io(&staging, e))?;
        Ok(OutputSet {
            dir,
            staging,
            committed: false,
        })
    }

    /// The folder the files are written into until the commit.
    pub fn staging(&self) -> &Path {
        &self.staging
    }

    /// The output folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Where `staged` (a path in the staging folder) will be once the set is committed.
    pub fn final_path(&self, staged: &Path) -> PathBuf {
        staged
            .strip_prefix(&self.staging)
            .map_or_else(|_| staged.to_path_buf(), |rest| self.dir.join(rest))
    }

    /// Puts the staged set in the output folder's place, atomically, and removes the old set.
    pub fn commit(mut self) -> Result<()> {
        sync_folder(&self.staging)?;
        if self.dir.exists() {
            exchange(&self.staging, &self.dir)?;
            // The staging folder now holds the old set.
            std::fs::remove_dir_all(&self.staging).map_err(|e| Error::io(&self.staging, e))?;
        } else {
            std::fs::rename(&self.staging, &self.dir).map_err(|e| Error::io(&self.dir, e))?;
        }
        sync_folder(parent_of(&self.dir))?;
        self.committed = true;
        Ok(())
    }
}

impl Drop for OutputSet {
    /// A set given up (an error before the commit) leaves the output folder as it was.
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.staging);
        }
    }
}

/// The folder that holds `dir` (`.` for a bare name).
fn parent_of(dir: &Path) -> &Path {
    match dir.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// `dir` with a symbolic link at its end followed (the exchange moves the folder itself).
fn resolve(dir: &Path) -> Result<PathBuf> {
    match std::fs::symlink_metadata(dir) {
        Ok(m) if m.file_type().is_symlink() => dir.canonicalize().map_err(|e| Error::io(dir, e)),
        Ok(m) if !m.is_dir() => Err(Error::Case(format!(
            "the output folder {} is a file, not a folder: choose another (output.dir or -o)",
            dir.display()
        ))),
        _ => Ok(dir.to_path_buf()),
    }
}

/// An error unless every entry of the existing output folder `dir` is a vbm run's.
fn check_ours(dir: &Path) -> Result<()> {
    let listed = listed_files(dir);
    let entries = std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))?;
    let mut foreign = Vec::new();
    for entry in entries {
        let name = entry.map_err(|e| Error::io(dir, e))?.file_name();
        let name = name.to_string_lossy().to_string();
        if !(ALWAYS_OURS.contains(&name.as_str()) || listed.contains(&name)) {
            foreign.push(name);
        }
    }
    if foreign.is_empty() {
        return Ok(());
    }
    foreign.sort();
    let shown: Vec<&str> = foreign.iter().take(5).map(String::as_str).collect();
    let more = foreign.len().saturating_sub(5);
    let more = if more > 0 {
        format!(" and {more} more")
    } else {
        String::new()
    };
    Err(Error::Case(format!(
        "the output folder {} holds files that no vbm run wrote ({}{more}); a run replaces the whole folder, so it leaves them alone: choose an empty or new folder (output.dir or -o), or move them",
        dir.display(),
        shown.join(", ")
    )))
}

/// The file names an earlier run's `summary.json` in `dir` lists (none without one).
fn listed_files(dir: &Path) -> Vec<String> {
    let Ok(text) = std::fs::read_to_string(dir.join("summary.json")) else {
        return Vec::new();
    };
    let Ok(summary) = serde_json::from_str::<serde_json::Value>(&text) else {
        return Vec::new();
    };
    let files = summary["files"].as_array().cloned().unwrap_or_default();
    files
        .iter()
        .filter_map(|f| f.as_str())
        .filter_map(|f| Path::new(f).file_name())
        .map(|n| n.to_string_lossy().to_string())
        .collect()
}

/// Swaps the folders `a` and `b` in one step; where the file system cannot, two renames
/// (the folder is then briefly absent, never mixed).
fn exchange(a: &Path, b: &Path) -> Result<()> {
    use rustix::fs::{renameat_with, RenameFlags, CWD};
    match renameat_with(CWD, a, CWD, b, RenameFlags::EXCHANGE) {
        Ok(()) => Ok(()),
        Err(e) if e == rustix::io::Errno::INVAL || e == rustix::io::Errno::NOSYS => {
            let old = a.with_extension("vbm-old");
            std::fs::rename(b, &old).map_err(|e| Error::io(b, e))?;
            std::fs::rename(a, b).map_err(|e| Error::io(b, e))?;
            std::fs::rename(&old, a).map_err(|e| Error::io(a, e))
        }
        Err(e) => Err(Error::io(b, e.into())),
    }
}

/// Flushes a folder's entries to the disk (so that a committed set survives a power cut).
fn sync_folder(dir: &Path) -> Result<()> {
    std::fs::File::open(dir)
        .and_then(|f| f.sync_all())
        .map_err(|e| Error::io(dir, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("vbm-set-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn write_set(dir: &Path, files: &[(&str, &str)]) {
        let set = OutputSet::begin(dir).unwrap();
        let mut listed = Vec::new();
        for (name, text) in files {
            std::fs::write(set.staging().join(name), text).unwrap();
            listed.push(dir.join(name).display().to_string());
        }
        let summary = serde_json::json!({"files": listed});
        std::fs::write(set.staging().join("summary.json"), summary.to_string()).unwrap();
        set.commit().unwrap();
    }

    #[test]
    fn a_committed_set_replaces_the_old_one_whole_and_a_dropped_one_changes_nothing() {
        let root = scratch("replace");
        let dir = root.join("out");
        write_set(&dir, &[("a.csv", "old a"), ("b.csv", "old b")]);
        write_set(&dir, &[("a.csv", "new a")]);
        assert_eq!(std::fs::read_to_string(dir.join("a.csv")).unwrap(), "new a");
        assert!(
            !dir.join("b.csv").exists(),
            "a file of the old set survived"
        );
        {
            let set = OutputSet::begin(&dir).unwrap();
            std::fs::write(set.staging().join("a.csv"), "abandoned").unwrap();
        }
        assert_eq!(std::fs::read_to_string(dir.join("a.csv")).unwrap(), "new a");
        let names: Vec<_> = std::fs::read_dir(&root)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, ["out"], "a staging folder was left behind");
        std::fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn a_folder_with_files_no_run_wrote_is_refused_and_kept() {
        let root = scratch("foreign");
        let dir = root.join("out");
        write_set(&dir, &[("a.csv", "a")]);
        std::fs::write(dir.join("notes.txt"), "mine").unwrap();
        let e = OutputSet::begin(&dir).err().unwrap().to_string();
        assert!(
            e.contains("holds files that no vbm run wrote (notes.txt)"),
            "{e}"
        );
        assert_eq!(
            std::fs::read_to_string(dir.join("notes.txt")).unwrap(),
            "mine"
        );
        std::fs::remove_dir_all(&root).unwrap();
    }
}

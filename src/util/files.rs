//! Files written whole or not at all: into a temporary file beside the target, flushed to the
//! disk, then renamed over it (a rename within a folder is atomic). A reader, or a run killed
//! half-way, sees the old file or the new one, never a part. A target that is not a regular
//! file (a device such as `/dev/stdout`, a pipe) is written in place.

use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use super::error::{Error, Result};

/// Temporary files made by this process, for unique names.
static TEMPORARIES: AtomicU64 = AtomicU64::new(0);

/// Writes the file at `path` with `write`: whole, or (on any error, which names `path`)
/// not at all, leaving a file already there as it was.
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<()> {
    let in_place = std::fs::metadata(path).is_ok_and(|m| !m.is_file());
    if in_place {
        let file = OpenOptions::new()
            .write(true)
            .open(path)
            .map_err(|e| Error::io(path, e))?;
        return finish(file, write).map_err(|e| Error::io(path, e));
    }
    let temporary = temporary_beside(path);
    let written = File::create(&temporary)
        .and_then(|file| finish(file, write))
        .and_then(|()| std::fs::rename(&temporary, path));
    written.map_err(|e| {
        let _ = std::fs::remove_file(&temporary);
        Error::io(path, e)
    })
}

/// Writes `text` into the file at `path`, whole or not at all ([`write_atomically`]).
pub fn write_text(path: &Path, text: &str) -> Result<()> {
    write_atomically(path, |w| w.write_all(text.as_bytes()))
}

/// Runs `write` into `file` through a buffer, then flushes it to the disk.
fn finish(
    file: File,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let mut buffered = BufWriter::new(file);
    write(&mut buffered)?;
    let file = buffered.into_inner().map_err(|e| e.into_error())?;
    file.sync_all()
}

/// A name for a temporary file in `path`'s folder: hidden, and unique in this process.
fn temporary_beside(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map_or("file".into(), |n| n.to_string_lossy());
    let k = TEMPORARIES.fetch_add(1, Ordering::Relaxed);
    path.with_file_name(format!(".{name}.vbm-{}-{k}", std::process::id()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn folder(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("vbm-files-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    /// A write that fails half-way leaves the old file whole and no temporary behind.
    #[test]
    fn a_failed_write_leaves_the_old_file_and_nothing_else() {
        let dir = folder("failed");
        let path = dir.join("table.csv");
        write_text(&path, "old\n").unwrap();
        let e = write_atomically(&path, |w| {
            w.write_all(b"new, half")?;
            Err(std::io::Error::other("the disk is full"))
        })
        .unwrap_err();
        assert!(e.to_string().contains("table.csv"), "{e}");
        assert!(e.to_string().contains("the disk is full"), "{e}");
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "old\n");
        let entries: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
        assert_eq!(entries.len(), 1, "a temporary file was left behind");
        write_text(&path, "new\n").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "new\n");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// A full device is written in place, and its error names it.
    #[test]
    fn a_full_device_is_an_error_that_names_it() {
        let e = write_text(Path::new("/dev/full"), &"x".repeat(100_000)).unwrap_err();
        assert_eq!(e.kind(), crate::ErrorKind::Io);
        let text = e.to_string();
        assert!(
            text.contains("/dev/full") && text.contains("No space left"),
            "{text}"
        );
    }
}

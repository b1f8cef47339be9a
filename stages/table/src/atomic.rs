//! Atomic file replacement: write to a temporary file in the target's folder,
//! fsync it, rename it over the target, fsync the folder.
//!
//! Rename within one filesystem is atomic on POSIX, so any reader sees either
//! the old file or the complete new one. A process killed mid-write leaves at
//! most a temporary file whose name starts with `.` and contains
//! [`TEMP_MARKER`]; [`remove_stale_temporaries`] sweeps them (the orchestrator
//! does so before it reruns a task).
//!
//! The failpoint `STANCE_FAILPOINT=table-mid-write` makes the process SIGKILL
//! itself after writing half of a table's bytes. It exists so the end-to-end
//! tests can prove that an interrupted stage never leaves a valid-looking
//! output; it does nothing unless that variable is set.

use std::fs::{self, File};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use crate::TableError;

/// Every temporary file written here has this in its name.
pub const TEMP_MARKER: &str = ".stance-tmp.";

static COUNTER: AtomicU64 = AtomicU64::new(0);

fn temp_path_for(target: &Path) -> PathBuf {
    let dir = target.parent().unwrap_or_else(|| Path::new("."));
    let name = target.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    dir.join(format!(".{name}{TEMP_MARKER}{}.{n}", std::process::id()))
}

/// Atomically replace `target` with `bytes`. Creates the parent folder.
pub fn write_atomic(target: &Path, bytes: &[u8]) -> Result<(), TableError> {
    write_atomic_impl(target, bytes, false)
}

/// [`write_atomic`] for a table's bytes: the only write the
/// `table-mid-write` failpoint interrupts (so it kills stages, never the
/// orchestrator writing its own state).
pub(crate) fn write_table_bytes(target: &Path, bytes: &[u8]) -> Result<(), TableError> {
    write_atomic_impl(target, bytes, true)
}

fn write_atomic_impl(target: &Path, bytes: &[u8], table: bool) -> Result<(), TableError> {
    let dir = match target.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    fs::create_dir_all(&dir).map_err(|e| TableError::io(&dir, e))?;
    let tmp = temp_path_for(target);
    let result = (|| {
        let mut file = File::create(&tmp)?;
        if table && failpoint("table-mid-write") {
            file.write_all(&bytes[..bytes.len() / 2])?;
            file.sync_all()?;
            kill_self();
        }
        file.write_all(bytes)?;
        file.sync_all()?;
        drop(file);
        fs::rename(&tmp, target)?;
        // Make the rename itself durable.
        if let Ok(d) = File::open(&dir) {
            let _ = d.sync_all();
        }
        Ok(())
    })();
    result.map_err(|e: std::io::Error| {
        let _ = fs::remove_file(&tmp);
        TableError::io(target, e)
    })
}

/// A temporary path beside `target` (its folder created), for a file
/// written in pieces and then [`commit`]ted.
pub(crate) fn temp_for(target: &Path) -> Result<PathBuf, TableError> {
    let dir = match target.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    fs::create_dir_all(&dir).map_err(|e| TableError::io(&dir, e))?;
    Ok(temp_path_for(target))
}

/// Sync `file` (written at `tmp`) and rename it over `target`, then sync
/// the folder; on failure the temporary file is removed.
pub(crate) fn commit(file: File, tmp: &Path, target: &Path) -> Result<(), TableError> {
    let result = (|| {
        file.sync_all()?;
        drop(file);
        fs::rename(tmp, target)?;
        if let Some(d) = target.parent().filter(|d| !d.as_os_str().is_empty()).and_then(|d| File::open(d).ok()) {
            let _ = d.sync_all();
        }
        Ok(())
    })();
    result.map_err(|e: std::io::Error| {
        let _ = fs::remove_file(tmp);
        TableError::io(target, e)
    })
}

/// Remove temporary files that an interrupted [`write_atomic`] to `target`
/// may have left. Returns how many were removed.
pub fn remove_stale_temporaries(target: &Path) -> usize {
    let Some(name) = target.file_name().map(|n| n.to_string_lossy().into_owned()) else {
        return 0;
    };
    let dir = match target.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let prefix = format!(".{name}{TEMP_MARKER}");
    let Ok(entries) = fs::read_dir(dir) else {
        return 0;
    };
    entries.flatten().filter(|e| e.file_name().to_string_lossy().starts_with(&prefix)).filter(|e| fs::remove_file(e.path()).is_ok()).count()
}

fn failpoint(name: &str) -> bool {
    std::env::var("STANCE_FAILPOINT").is_ok_and(|v| v.split(',').any(|p| p == name))
}

fn kill_self() -> ! {
    // A real SIGKILL, not a panic or exit: nothing after this line runs,
    // no destructor, no cleanup — exactly what a power cut or `kill -9` does.
    let _ = std::process::Command::new("kill").args(["-KILL", &std::process::id().to_string()]).status();
    std::process::abort()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replaces_whole_file_and_leaves_no_temporaries() {
        let dir = std::env::temp_dir().join(format!("stance-atomic-{}", std::process::id()));
        let target = dir.join("sub/t.bin");
        write_atomic(&target, b"first").unwrap();
        write_atomic(&target, b"second version").unwrap();
        assert_eq!(fs::read(&target).unwrap(), b"second version");
        let leftovers: Vec<_> = fs::read_dir(target.parent().unwrap())
            .unwrap()
            .flatten()
            .filter(|e| e.file_name().to_string_lossy().contains(TEMP_MARKER))
            .collect();
        assert!(leftovers.is_empty());
        // A stale temporary is swept.
        fs::write(dir.join("sub/.t.bin.stance-tmp.1.0"), b"half").unwrap();
        assert_eq!(remove_stale_temporaries(&target), 1);
        fs::remove_dir_all(&dir).unwrap();
    }
}

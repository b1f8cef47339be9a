//! Run state beside the outputs, in `OUTPUT_DIR/.stance/`:
//!
//! * `tasks/<task>.json` — one record per task that **completed**: the
//!   command line, the content hashes of its executables, inputs and outputs,
//!   its parameters and manifest rows. Written (atomically) only after the
//!   task succeeded and its outputs were hashed; deleted before a task starts.
//!   So a task killed at any moment — or an orchestrator killed with it — has
//!   no record, and the next run redoes it.
//! * `hashes.json` — a cache of content hashes keyed by (size, mtime, ctime,
//!   inode), so a no-op rerun stats files instead of reading them. Like git's
//!   index it keys on the ctime too — a same-size rewrite restored to its old
//!   mtime (`cp -p`, `rsync -t --inplace`, `touch -r`) still changes the
//!   ctime, which no user can set — and distrusts entries whose mtime or
//!   ctime is too close to when they were hashed (a write in the same clock
//!   tick keeps both), and rehashes those.
//! * `logs/<task>.log` — each task's stdout and stderr.
//! * `params/<task>.toml` — the parameters, for stages that read `{params_file}`.
//! * `lock` — the pid of the `stance` process using this folder.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

use anyhow::{Context, Result, bail};
use serde::{Deserialize, Serialize};

use crate::graph::Task;
use crate::pipeline::Pipeline;

/// Sort every object's keys (serde_json's map is a BTreeMap): parameters
/// compare by value, never by how the file spelled or ordered them.
pub fn canonical_json(v: &serde_json::Value) -> serde_json::Value {
    stance_table::provenance::canonical(v.clone())
}

/// File-name-safe form of a task id (`filter/S01/T01` → `filter~S01~T01`).
pub fn task_file_stem(task_id: &str) -> String {
    task_id
        .chars()
        .map(|c| match c {
            '/' => '~',
            c if c.is_ascii_alphanumeric() || "-_.~".contains(c) => c,
            _ => '_',
        })
        .collect()
}

pub fn params_file_rel(pipeline: &Pipeline, task_id: &str) -> PathBuf {
    Path::new(&pipeline.output_dir).join(".stance/params").join(format!("{}.toml", task_file_stem(task_id)))
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FileHash {
    pub key: String,
    pub path: String,
    pub blake3: String,
}

/// What a completed task was run with and produced.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TaskRecord {
    pub task: String,
    pub command: Vec<String>,
    pub executables: Vec<FileHash>,
    pub params: serde_json::Value,
    pub rows: serde_json::Value,
    pub inputs: Vec<FileHash>,
    pub outputs: Vec<FileHash>,
    /// Seconds the task took (informational; not part of the fingerprint).
    #[serde(default)]
    pub seconds: f64,
}

/// Why a task must run.
#[derive(Debug, Clone, PartialEq)]
pub enum Reason {
    NeverRun,
    CommandChanged,
    ExecutableChanged(String),
    ParamChanged(String),
    /// What changed in the task's manifest rows, one line each.
    RowsChanged(Vec<String>),
    InputChanged {
        key: String,
        path: String,
    },
    InputsListChanged(String),
    InputMissing {
        key: String,
        path: String,
    },
    OutputMissing {
        key: String,
        path: String,
    },
    OutputAltered {
        key: String,
        path: String,
    },
    Upstream(String),
}

impl std::fmt::Display for Reason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Reason::NeverRun => write!(f, "never run (or interrupted)"),
            Reason::CommandChanged => write!(f, "command line changed"),
            Reason::ExecutableChanged(p) => write!(f, "executable {p} changed"),
            Reason::ParamChanged(p) => write!(f, "param `{p}` changed"),
            Reason::RowsChanged(what) if what.is_empty() => write!(f, "manifest row changed"),
            Reason::RowsChanged(what) => write!(f, "{}", what.join("; ")),
            Reason::InputChanged { key, path } => write!(f, "input `{key}` ({path}) changed"),
            Reason::InputsListChanged(key) => write!(f, "input `{key}` now lists other files"),
            Reason::InputMissing { key, path } => write!(f, "input `{key}` ({path}) is missing"),
            Reason::OutputMissing { key, path } => write!(f, "output `{key}` ({path}) is missing"),
            Reason::OutputAltered { key, path } => {
                write!(f, "output `{key}` ({path}) was altered since it was written")
            }
            Reason::Upstream(id) => write!(f, "upstream task {id} will rerun"),
        }
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
struct CacheEntry {
    len: u64,
    mtime_ns: i128,
    /// Entries written before the ctime was kept have none: never trusted.
    #[serde(default)]
    ctime_ns: Option<i128>,
    ino: u64,
    hashed_at_ns: i128,
    blake3: String,
}

/// Content hashes, cached by file metadata.
#[derive(Debug, Default, Serialize, Deserialize)]
pub struct HashCache {
    entries: BTreeMap<String, CacheEntry>,
    #[serde(skip)]
    dirty: bool,
}

/// An mtime within this much of the hashing time is not trusted.
const RACY_NS: i128 = 2_000_000_000;

fn now_ns() -> i128 {
    SystemTime::now().duration_since(UNIX_EPOCH).map(|d| d.as_nanos() as i128).unwrap_or(0)
}

impl HashCache {
    pub fn load(state_dir: &Path) -> HashCache {
        std::fs::read(state_dir.join("hashes.json")).ok().and_then(|b| serde_json::from_slice(&b).ok()).unwrap_or_default()
    }

    pub fn save(&self, state_dir: &Path) -> Result<()> {
        if !self.dirty {
            return Ok(());
        }
        let bytes = serde_json::to_vec(self)?;
        stance_table::atomic::write_atomic(&state_dir.join("hashes.json"), &bytes)?;
        Ok(())
    }

    /// Content hash of a file, or `None` if it does not exist. A directory
    /// (a stage's directory output) hashes as the sorted list of its files'
    /// relative paths and content hashes.
    pub fn hash(&mut self, path: &Path) -> Result<Option<String>> {
        use std::os::unix::fs::MetadataExt;
        let meta = match std::fs::metadata(path) {
            Ok(m) => m,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(e).with_context(|| format!("cannot stat {}", path.display())),
        };
        if meta.is_dir() {
            return self.hash_dir(path).map(Some);
        }
        let key = path.to_string_lossy().into_owned();
        let mtime_ns = meta.mtime() as i128 * 1_000_000_000 + meta.mtime_nsec() as i128;
        let ctime_ns = meta.ctime() as i128 * 1_000_000_000 + meta.ctime_nsec() as i128;
        if let Some(e) = self.entries.get(&key)
            && e.len == meta.len()
            && e.mtime_ns == mtime_ns
            && e.ctime_ns == Some(ctime_ns)
            && e.ino == meta.ino()
            && e.hashed_at_ns - mtime_ns.max(ctime_ns) > RACY_NS
        {
            return Ok(Some(e.blake3.clone()));
        }
        let blake3 = stance_table::hash_file(path)?;
        self.entries.insert(
            key,
            CacheEntry {
                len: meta.len(),
                mtime_ns,
                ctime_ns: Some(ctime_ns),
                ino: meta.ino(),
                hashed_at_ns: now_ns(),
                blake3: blake3.clone(),
            },
        );
        self.dirty = true;
        Ok(Some(blake3))
    }
}

impl HashCache {
    fn hash_dir(&mut self, dir: &Path) -> Result<String> {
        let mut files = Vec::new();
        let mut stack = vec![dir.to_path_buf()];
        while let Some(d) = stack.pop() {
            for entry in std::fs::read_dir(&d).with_context(|| format!("cannot list {}", d.display()))? {
                let entry = entry.with_context(|| format!("cannot list {}", d.display()))?;
                let p = entry.path();
                if entry.file_type().is_ok_and(|t| t.is_dir()) {
                    stack.push(p);
                } else {
                    files.push(p);
                }
            }
        }
        let mut lines: Vec<(String, String)> = Vec::new();
        for f in files {
            let rel = f
                .strip_prefix(dir)
                .unwrap_or(&f)
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect::<Vec<_>>()
                .join("/");
            let h = self.hash(&f)?.unwrap_or_default();
            lines.push((rel, h));
        }
        lines.sort();
        let listing: String = lines.iter().map(|(p, h)| format!("{p}\t{h}\n")).collect();
        Ok(stance_table::hash_bytes(listing.as_bytes()))
    }
}

/// Whether an output path template (or path) names a directory: it ends
/// with `/`.
pub fn is_dir_output(path: &Path) -> bool {
    path.as_os_str().to_string_lossy().ends_with('/')
}

pub struct StateDir {
    pub dir: PathBuf,
    pub root: PathBuf,
}

impl StateDir {
    pub fn new(pipeline: &Pipeline) -> StateDir {
        StateDir { dir: pipeline.state_dir(), root: pipeline.root.clone() }
    }

    pub fn record_path(&self, task_id: &str) -> PathBuf {
        self.dir.join("tasks").join(format!("{}.json", task_file_stem(task_id)))
    }

    pub fn log_path(&self, task_id: &str) -> PathBuf {
        self.dir.join("logs").join(format!("{}.log", task_file_stem(task_id)))
    }

    /// Same file as [`params_file_rel`], seen from here.
    pub fn params_path(&self, task_id: &str) -> PathBuf {
        self.dir.join("params").join(format!("{}.toml", task_file_stem(task_id)))
    }

    pub fn load_record(&self, task_id: &str) -> Option<TaskRecord> {
        let bytes = std::fs::read(self.record_path(task_id)).ok()?;
        serde_json::from_slice(&bytes).ok()
    }

    pub fn save_record(&self, record: &TaskRecord) -> Result<()> {
        let bytes = serde_json::to_vec_pretty(record)?;
        stance_table::atomic::write_atomic(&self.record_path(&record.task), &bytes)?;
        Ok(())
    }

    pub fn forget(&self, task_id: &str) -> Result<()> {
        let p = self.record_path(task_id);
        match std::fs::remove_file(&p) {
            Ok(()) => {
                // The deletion must be durable before the task starts writing.
                if let Ok(d) = std::fs::File::open(p.parent().unwrap()) {
                    let _ = d.sync_all();
                }
                Ok(())
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
            Err(e) => Err(e).with_context(|| format!("cannot remove {}", p.display())),
        }
    }

    fn hash_list(&self, cache: &mut HashCache, files: &[(String, PathBuf)]) -> Result<Vec<(FileHash, bool)>> {
        files
            .iter()
            .map(|(key, path)| {
                let h = cache.hash(&self.root.join(path))?;
                Ok((
                    FileHash { key: key.clone(), path: path.to_string_lossy().into_owned(), blake3: h.clone().unwrap_or_default() },
                    h.is_some(),
                ))
            })
            .collect()
    }

    /// The record this task would have if it ran now with its current
    /// inputs (outputs left empty), and whether every input exists.
    pub fn current(&self, cache: &mut HashCache, task: &Task) -> Result<(TaskRecord, Vec<Reason>)> {
        let mut missing = Vec::new();
        let inputs = self.hash_list(cache, &task.inputs)?;
        for (fh, exists) in &inputs {
            if !exists {
                missing.push(Reason::InputMissing { key: fh.key.clone(), path: fh.path.clone() });
            }
        }
        let executables: Vec<(String, PathBuf)> = task.executables.iter().map(|p| ("exe".to_string(), p.clone())).collect();
        let executables = self.hash_list(cache, &executables)?;
        Ok((
            TaskRecord {
                task: task.id.clone(),
                command: task.argv.clone(),
                executables: executables.into_iter().map(|(f, _)| f).collect(),
                params: task.params.clone(),
                rows: task.rows.clone(),
                inputs: inputs.into_iter().map(|(f, _)| f).collect(),
                outputs: Vec::new(),
                seconds: 0.0,
            },
            missing,
        ))
    }

    /// Every reason the task is stale compared with its record; empty when up
    /// to date.
    pub fn reasons(&self, cache: &mut HashCache, task: &Task, current: &TaskRecord) -> Result<Vec<Reason>> {
        let Some(old) = self.load_record(&task.id) else {
            return Ok(vec![Reason::NeverRun]);
        };
        let mut reasons = Vec::new();
        if old.command != current.command {
            reasons.push(Reason::CommandChanged);
        }
        if old.executables != current.executables {
            for e in &current.executables {
                if !old.executables.contains(e) {
                    reasons.push(Reason::ExecutableChanged(e.path.clone()));
                }
            }
            if reasons.is_empty() {
                reasons.push(Reason::CommandChanged);
            }
        }
        if old.params != current.params {
            let empty = serde_json::Map::new();
            let o = old.params.as_object().unwrap_or(&empty);
            let n = current.params.as_object().unwrap_or(&empty);
            let names: std::collections::BTreeSet<&String> = o.keys().chain(n.keys()).collect();
            for name in names {
                if o.get(name) != n.get(name) {
                    reasons.push(Reason::ParamChanged(name.clone()));
                }
            }
        }
        if old.rows != current.rows {
            reasons.push(Reason::RowsChanged(rows_diff(&old.rows, &current.rows)));
        }
        let keys: std::collections::BTreeSet<&String> = current.inputs.iter().map(|f| &f.key).collect();
        for key in keys {
            // A changed manifest is named by what changed in its rows, where
            // the rows say it; otherwise (a comment, say) as the file.
            if key == crate::graph::MANIFEST_INPUT && reasons.iter().any(|r| matches!(r, Reason::RowsChanged(_))) {
                continue;
            }
            let o: Vec<&FileHash> = old.inputs.iter().filter(|f| &f.key == key).collect();
            let n: Vec<&FileHash> = current.inputs.iter().filter(|f| &f.key == key).collect();
            let same_files = o.len() == n.len() && o.iter().zip(&n).all(|(a, b)| a.path == b.path);
            if !same_files {
                reasons.push(Reason::InputsListChanged(key.clone()));
                continue;
            }
            for (a, b) in o.iter().zip(&n) {
                if a.blake3 != b.blake3 {
                    reasons.push(Reason::InputChanged { key: key.clone(), path: b.path.clone() });
                }
            }
        }
        if old.inputs.iter().any(|f| !current.inputs.iter().any(|g| g.key == f.key)) {
            reasons.push(Reason::CommandChanged);
        }
        for (key, path) in &task.outputs {
            let path_s = path.to_string_lossy().into_owned();
            let recorded = old.outputs.iter().find(|f| f.key == *key && f.path == path_s);
            match (cache.hash(&self.root.join(path))?, recorded) {
                (None, _) => reasons.push(Reason::OutputMissing { key: key.clone(), path: path_s }),
                (Some(_), None) => reasons.push(Reason::CommandChanged),
                (Some(h), Some(r)) if h != r.blake3 => reasons.push(Reason::OutputAltered { key: key.clone(), path: path_s }),
                _ => {}
            }
        }
        reasons.dedup();
        Ok(reasons)
    }
}

/// What differs between two recordings of a task's manifest rows (a row,
/// or a list of them): "manifest column `group` changed for S03", a row
/// added or removed.
fn rows_diff(old: &serde_json::Value, new: &serde_json::Value) -> Vec<String> {
    let list = |v: &serde_json::Value| -> Vec<serde_json::Map<String, serde_json::Value>> {
        match v {
            serde_json::Value::Object(m) => vec![m.clone()],
            serde_json::Value::Array(a) => a.iter().filter_map(|r| r.as_object().cloned()).collect(),
            _ => Vec::new(),
        }
    };
    let id = |r: &serde_json::Map<String, serde_json::Value>| {
        let s = |k: &str| r.get(k).and_then(|v| v.as_str()).unwrap_or("").to_string();
        (s("subject"), s("trial"))
    };
    let (o, n) = (list(old), list(new));
    let mut out: Vec<String> = Vec::new();
    let mut push = |line: String| {
        if !out.contains(&line) {
            out.push(line);
        }
    };
    for r in &n {
        match o.iter().find(|x| id(x) == id(r)) {
            None => push(format!("manifest row {}/{} added", id(r).0, id(r).1)),
            Some(x) => {
                let columns: std::collections::BTreeSet<&String> = x.keys().chain(r.keys()).collect();
                for c in columns {
                    if x.get(c) != r.get(c) {
                        push(format!("manifest column `{c}` changed for {}", id(r).0));
                    }
                }
            }
        }
    }
    for x in &o {
        if !n.iter().any(|r| id(r) == id(x)) {
            push(format!("manifest row {}/{} removed", id(x).0, id(x).1));
        }
    }
    out
}

/// Exclusive use of a state folder by one `stance` process: an advisory
/// lock (`flock`) on `lock`, taken atomically and released by the kernel
/// when the process ends however it ends, so a lock left by a killed run
/// is never stale and two runs can never both take it. The file holds the
/// holder's pid, for the message.
pub struct Lock {
    _file: std::fs::File,
}

impl Lock {
    pub fn acquire(state_dir: &Path) -> Result<Lock> {
        std::fs::create_dir_all(state_dir).with_context(|| format!("cannot create {}", state_dir.display()))?;
        let path = state_dir.join("lock");
        let mut file = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .with_context(|| format!("cannot open {}", path.display()))?;
        match file.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                let pid = std::fs::read_to_string(&path).unwrap_or_default();
                bail!(
                    "another stance process{} is using {}; wait for it to finish",
                    if pid.trim().is_empty() { String::new() } else { format!(" (pid {})", pid.trim()) },
                    state_dir.display()
                );
            }
            Err(std::fs::TryLockError::Error(e)) => return Err(e).with_context(|| format!("cannot lock {}", path.display())),
        }
        use std::io::{Seek, Write};
        file.set_len(0)?;
        file.rewind()?;
        write!(file, "{}", std::process::id())?;
        file.flush()?;
        Ok(Lock { _file: file })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_same_size_rewrite_restored_to_the_old_mtime_is_rehashed() {
        let dir = std::env::temp_dir().join(format!("stance-cache-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("table.parquet");
        std::fs::write(&f, b"first content").unwrap();
        // An old mtime, so the entry is trusted (not racy) by mtime alone.
        let old = SystemTime::now() - std::time::Duration::from_secs(3600);
        std::fs::File::options().write(true).open(&f).unwrap().set_modified(old).unwrap();
        let mut cache = HashCache::default();
        let first = cache.hash(&f).unwrap().unwrap();
        assert_eq!(first, stance_table::hash_file(&f).unwrap());
        // `cp -p` / `touch -r`: the same size, other bytes, the old mtime back.
        std::fs::write(&f, b"other content").unwrap();
        std::fs::File::options().write(true).open(&f).unwrap().set_modified(old).unwrap();
        let second = cache.hash(&f).unwrap().unwrap();
        assert_ne!(second, first, "the cache was fooled by the restored mtime");
        assert_eq!(second, stance_table::hash_file(&f).unwrap());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn rows_diff_names_the_column_and_subject() {
        let row = |g: &str| serde_json::json!({"subject": "S03", "trial": "T01", "group": g});
        assert_eq!(rows_diff(&row("soft"), &row("stiff")), vec!["manifest column `group` changed for S03".to_string()]);
        let all = serde_json::json!([row("soft"), {"subject": "S04", "trial": "T01", "group": "soft"}]);
        let fewer = serde_json::json!([row("soft")]);
        assert_eq!(rows_diff(&all, &fewer), vec!["manifest row S04/T01 removed".to_string()]);
    }

    #[test]
    fn the_lock_is_exclusive_and_never_stale() {
        let dir = std::env::temp_dir().join(format!("stance-lock-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        // A pid left by a killed run does not hold the lock.
        std::fs::write(dir.join("lock"), "999999").unwrap();
        let held = Lock::acquire(&dir).unwrap();
        assert_eq!(std::fs::read_to_string(dir.join("lock")).unwrap(), std::process::id().to_string());
        // A second holder (another open file description) is refused while it is held.
        let e = Lock::acquire(&dir).err().unwrap().to_string();
        assert!(e.contains("another stance process") && e.contains(&std::process::id().to_string()), "{e}");
        drop(held);
        Lock::acquire(&dir).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

//! Support for stance's end-to-end tests: the built binaries, throw-away
//! projects, and running `stance` in them.
//!
//! The tests drive the real binaries, so they first make sure those are
//! built (one `cargo build` of the workspace's binaries, in the same target
//! folder and profile as the test itself).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

/// Folder holding the built binaries (`target/debug` or `target/release`).
pub fn bin_dir() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let exe = std::env::current_exe().expect("test executable path");
        // target/<profile>/deps/<test>-<hash>
        let profile_dir = exe.parent().and_then(Path::parent).expect("target/<profile>").to_path_buf();
        let target_dir = profile_dir.parent().expect("target").to_path_buf();
        let release = profile_dir.file_name().is_some_and(|n| n == "release");
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let mut cmd = Command::new(cargo);
        cmd.args(["build", "--quiet", "--bins", "--workspace", "--target-dir"]).arg(&target_dir).current_dir(env!("CARGO_MANIFEST_DIR"));
        if release {
            cmd.arg("--release");
        }
        let status = cmd.status().expect("run cargo build");
        assert!(status.success(), "cargo build of the stance binaries failed");
        profile_dir
    })
}

pub fn stance_bin() -> PathBuf {
    bin_dir().join("stance")
}

/// The repository root.
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap().to_path_buf()
}

/// A throw-away project folder.
pub struct Project {
    pub dir: PathBuf,
}

/// Result of one `stance` invocation.
#[derive(Debug)]
pub struct Run {
    pub code: Option<i32>,
    pub stdout: String,
    pub stderr: String,
}

impl Run {
    pub fn from_output(out: Output) -> Run {
        Run {
            code: out.status.code(),
            stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
            stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
        }
    }

    /// The last stdout line, which for `stance run` is the summary.
    pub fn summary(&self) -> &str {
        self.stdout.lines().last().unwrap_or("")
    }

    /// (run, up to date, failed) parsed from the summary line, which must
    /// have exactly the form `N run, M up to date, K failed`.
    pub fn counts(&self) -> (usize, usize, usize) {
        let line = self.summary();
        let parts: Vec<&str> = line.split(", ").collect();
        let num = |s: &str, suffix: &str| -> usize {
            s.strip_suffix(suffix)
                .and_then(|n| n.parse().ok())
                .unwrap_or_else(|| panic!("summary line `{line}` is not `N run, M up to date, K failed`\n{self:?}"))
        };
        assert_eq!(parts.len(), 3, "summary line `{line}`");
        (num(parts[0], " run"), num(parts[1], " up to date"), num(parts[2], " failed"))
    }

    /// Ids of the tasks that ran (from the progress lines on stderr).
    pub fn ran(&self) -> Vec<String> {
        let mut v: Vec<String> = self
            .stderr
            .lines()
            .filter_map(|l| l.split_once("] done ").map(|(_, rest)| rest))
            .filter_map(|rest| rest.rsplit_once(' ').map(|(_, id)| id.to_string()))
            .collect();
        v.sort();
        v
    }
}

impl Project {
    pub fn new(name: &str) -> Project {
        let dir = std::env::temp_dir().join(format!("stance-e2e-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Project { dir }
    }

    pub fn path(&self, rel: &str) -> PathBuf {
        self.dir.join(rel)
    }

    pub fn write(&self, rel: &str, text: &str) {
        let p = self.path(rel);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(&p, text).unwrap();
    }

    pub fn read(&self, rel: &str) -> String {
        std::fs::read_to_string(self.path(rel)).unwrap()
    }

    pub fn stance(&self, args: &[&str]) -> Run {
        self.stance_env(args, &[])
    }

    pub fn stance_env(&self, args: &[&str], env: &[(&str, &str)]) -> Run {
        let out = Command::new(stance_bin())
            .args(args)
            .current_dir(&self.dir)
            .env_remove("STANCE_FAILPOINT")
            .env_remove("RUST_BACKTRACE")
            .envs(env.iter().copied())
            .output()
            .expect("run stance");
        Run::from_output(out)
    }

    /// Every file under `rel`, relative path → bytes (sorted), skipping the
    /// run state.
    pub fn snapshot(&self, rel: &str) -> Vec<(String, Vec<u8>)> {
        let mut out = Vec::new();
        let base = self.path(rel);
        let mut stack = vec![base.clone()];
        while let Some(d) = stack.pop() {
            for e in std::fs::read_dir(&d).unwrap().flatten() {
                let p = e.path();
                if p.file_name().is_some_and(|n| n == ".stance") {
                    continue;
                }
                if p.is_dir() {
                    stack.push(p);
                } else {
                    out.push((p.strip_prefix(&base).unwrap().to_string_lossy().into_owned(), std::fs::read(&p).unwrap()));
                }
            }
        }
        out.sort();
        out
    }
}

impl Drop for Project {
    fn drop(&mut self) {
        if !std::thread::panicking() {
            let _ = std::fs::remove_dir_all(&self.dir);
        }
    }
}

/// The default pipeline over a generated synthetic cohort (`stance-sim
/// synth`, seed 1, no truth tables): per subject a static trial, an MVC
/// trial and `trials` landings.
pub fn demo_project(name: &str, subjects: usize, trials: usize) -> Project {
    let p = Project::new(name);
    let out = Command::new(bin_dir().join("stance-sim"))
        .args([
            "synth",
            "--scenario",
            "drop-landing",
            "--out",
            "data",
            "--seed",
            "1",
            "--no-truth",
            "--subjects",
            &subjects.to_string(),
            "--trials",
            &trials.to_string(),
        ])
        .current_dir(&p.dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let pipeline = std::fs::read_to_string(repo_root().join("pipeline.toml")).unwrap();
    p.write("pipeline.toml", &pipeline);
    // The marker sets are part of the bundled data the pipeline reads.
    let set = std::fs::read_to_string(repo_root().join("data/markersets/lasem.toml")).unwrap();
    p.write("data/markersets/lasem.toml", &set);
    p
}

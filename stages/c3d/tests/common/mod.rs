//! Shared by the corpus tests: where the public C3D corpus is, and its files.

use std::path::{Path, PathBuf};

/// `../shared/data/c3d`, or `None` (loudly) when it is absent — except under
/// `CI=true`, where its absence is a failure.
pub fn corpus() -> Option<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/c3d");
    if dir.is_dir() {
        return Some(dir.canonicalize().unwrap());
    }
    if std::env::var("CI").as_deref() == Ok("true") {
        panic!("CI=true but the shared corpus {} is missing", dir.display());
    }
    eprintln!("\n*** SKIPPED: the public C3D corpus {} is absent ***\n", dir.display());
    None
}

/// Every `.c3d` file under a folder, sorted.
#[allow(dead_code)]
pub fn c3d_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x.eq_ignore_ascii_case("c3d")) {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

//! Every file of the public corpus in `../shared/data/c3d` is read or
//! rejected with a clear error — never a panic.

use std::path::{Path, PathBuf};

fn corpus() -> Option<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/c3d");
    if dir.is_dir() {
        return Some(dir);
    }
    if std::env::var("CI").as_deref() == Ok("true") {
        panic!("CI=true but the shared corpus {} is missing", dir.display());
    }
    eprintln!("\n*** SKIPPED: the public C3D corpus {} is absent ***\n", dir.display());
    None
}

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

#[test]
fn every_corpus_file_is_read_or_rejected_without_panic() {
    let Some(dir) = corpus() else { return };
    let files = c3d_files(&dir);
    assert!(files.len() >= 110, "{} files", files.len());
    let mut rejected = Vec::new();
    for f in &files {
        let rel = f.strip_prefix(&dir).unwrap().display().to_string();
        let result = std::panic::catch_unwind(|| {
            stance_c3d::read_file(f).map(|c| {
                let plates = c.force_platforms().map(|ps| {
                    ps.iter().map(|p| c.wrenches(p, &Default::default()).map(|w| w.len())).collect::<Vec<_>>()
                });
                (c.points.count, c.points.frames, c.analogs.channels, c.warnings.len(), format!("{plates:?}"))
            })
        });
        match result {
            Err(_) => panic!("{rel}: the reader panicked"),
            Ok(Ok(summary)) => eprintln!("read     {rel}: {summary:?}"),
            Ok(Err(e)) => {
                let msg = e.to_string();
                assert!(msg.contains(&*f.to_string_lossy()), "error does not name the file: {msg}");
                eprintln!("rejected {rel}: {msg}");
                rejected.push(rel);
            }
        }
    }
    eprintln!("{} read, {} rejected", files.len() - rejected.len(), rejected.len());
}

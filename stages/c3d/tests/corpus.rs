//! Every file of the public corpus in `../shared/data/c3d` is read or
//! rejected with a clear error — never a panic.

mod common;
use common::*;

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
                let plates = c
                    .force_platforms()
                    .map(|ps| ps.iter().map(|p| c.wrenches(p, &Default::default()).map(|w| w.len())).collect::<Vec<_>>());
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

/// Deterministic mutations of real files (truncations, byte flips, header
/// and parameter-section damage): the reader returns or errors, never panics.
/// (`cargo fuzz run read` in stages/c3d/fuzz explores further.)
#[test]
fn damaged_files_never_panic() {
    let Some(dir) = corpus() else { return };
    let files = c3d_files(&dir);
    let mut state = 0x2545_F491_4F6C_DD1Du64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let mut cases = 0;
    for f in files.iter().step_by(9) {
        let original = std::fs::read(f).unwrap();
        if original.is_empty() {
            continue;
        }
        for k in 0..60 {
            let mut bytes = original.clone();
            match k % 4 {
                0 => bytes.truncate((next() as usize) % bytes.len()),
                1 => {
                    for _ in 0..8 {
                        let i = (next() as usize) % bytes.len();
                        bytes[i] = next() as u8;
                    }
                }
                2 => {
                    // Damage the header and the first parameter block.
                    for _ in 0..4 {
                        let i = (next() as usize) % bytes.len().min(1100);
                        bytes[i] = next() as u8;
                    }
                }
                _ => {
                    let i = (next() as usize) % bytes.len();
                    bytes[i..].iter_mut().for_each(|b| *b = 0xff);
                }
            }
            let result = std::panic::catch_unwind(|| {
                if let Ok(c) = stance_c3d::C3d::from_bytes(&bytes)
                    && let Ok(plates) = c.force_platforms()
                {
                    for p in &plates {
                        let _ = c.wrenches(p, &Default::default());
                    }
                }
            });
            assert!(result.is_ok(), "{} mutation {k} panicked", f.display());
            cases += 1;
        }
    }
    eprintln!("{cases} damaged files, no panic");
}

//! Where the tests find the public data in `../shared/data` beside the
//! repository. Absent on a newcomer's fresh clone: the tests that need it say
//! so loudly and skip — except under `CI=true`, where its absence fails.

use std::path::{Path, PathBuf};

/// `../shared/data/<relative>` if it exists; `None` (after a loud message)
/// if not; a panic when `CI=true`.
pub fn shared_data(relative: &str) -> Option<PathBuf> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data").join(relative);
    if path.exists() {
        return Some(path);
    }
    if std::env::var("CI").as_deref() == Ok("true") {
        panic!("CI=true but {} is missing", path.display());
    }
    eprintln!("\n*** SKIPPED: {} is absent ***\n", path.display());
    None
}

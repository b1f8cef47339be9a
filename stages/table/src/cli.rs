//! How a stage binary ends. A user's mistake (a missing file, a foreign
//! table, a NaN) is reported as one line on standard error, `NAME: error:
//! cause: cause…`, and exit status 1 — never a backtrace, whatever
//! `RUST_BACKTRACE` says: returning `anyhow::Result` from `main` would print
//! the error's `Debug` form, several lines and, with that variable set, a
//! stack trace. A bug (a panic) still prints Rust's panic message.

use std::process::ExitCode;

/// The one line an error becomes: the binary's name, `error:`, and the
/// cause chain joined by `: ` (newlines inside a message become spaces).
pub fn error_line(name: &str, error: &anyhow::Error) -> String {
    let chain = format!("{error:#}");
    let flat: Vec<&str> = chain.lines().map(str::trim).filter(|l| !l.is_empty()).collect();
    format!("{name}: error: {}", flat.join(" "))
}

/// `main`'s end: success, or the error's one line on standard error and
/// status 1.
pub fn exit(name: &str, result: anyhow::Result<()>) -> ExitCode {
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{}", error_line(name, &e));
            ExitCode::from(1)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_line_with_the_chain() {
        let e = anyhow::anyhow!("field `fz` is NaN\nat frame 3").context("reading forces.parquet");
        assert_eq!(error_line("stance-id", &e), "stance-id: error: reading forces.parquet: field `fz` is NaN at frame 3");
    }
}

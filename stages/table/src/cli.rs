//! How a stage binary ends. A user's mistake (a missing file, a foreign
//! table, a NaN) is reported as one line on standard error, `NAME: error:
//! cause: cause…`, and exit status 1 — never a backtrace, whatever
//! `RUST_BACKTRACE` says: returning `anyhow::Result` from `main` would print
//! the error's `Debug` form, several lines and, with that variable set, a
//! stack trace. A bug (a panic) still prints Rust's panic message.

use std::process::ExitCode;

/// The one line an error becomes: the binary's name, `error:`, and the
/// cause chain joined by `: ` (newlines inside a message become spaces; a
/// cause that its context already quotes is not repeated).
pub fn error_line(name: &str, error: &anyhow::Error) -> String {
    let mut parts: Vec<String> = Vec::new();
    for cause in error.chain() {
        let text: Vec<String> = cause.to_string().lines().map(str::trim).filter(|l| !l.is_empty()).map(String::from).collect();
        let text = text.join(" ");
        if !text.is_empty() && !parts.last().is_some_and(|p| p.contains(&text)) {
            parts.push(text);
        }
    }
    format!("{name}: error: {}", parts.join(": "))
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

    #[test]
    fn a_quoted_cause_is_not_repeated() {
        let io = std::io::Error::new(std::io::ErrorKind::NotFound, "No such file or directory");
        let e = anyhow::Error::new(io).context("/data/x.c3d: No such file or directory");
        assert_eq!(error_line("stance-import", &e), "stance-import: error: /data/x.c3d: No such file or directory");
    }
}

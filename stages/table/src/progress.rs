//! Progress of long work: a bar with ETA on a terminal, a line per tenth
//! otherwise (a pipeline's log), for every stage that works for minutes
//! (calibration, diagnosis, Monte Carlo).

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Show `done` of `total` `what` (e.g. "evaluations") until `finished`,
/// lines prefixed by `name` (the command).
pub fn watch(name: &str, what: &str, done: &AtomicUsize, finished: &AtomicBool, total: usize) {
    use std::io::IsTerminal;
    let tick = std::time::Duration::from_millis(200);
    if std::io::stderr().is_terminal() {
        let bar = indicatif::ProgressBar::new(total as u64);
        let template = format!("{{elapsed_precise}} [{{bar:30.cyan/blue}}] {{pos}}/{{len}} {what} ETA {{eta}}");
        bar.set_style(indicatif::ProgressStyle::with_template(&template).expect("valid template").progress_chars("=> "));
        while !finished.load(Ordering::Relaxed) {
            bar.set_position(done.load(Ordering::Relaxed).min(total) as u64);
            std::thread::sleep(tick);
        }
        bar.finish_and_clear();
    } else {
        let mut shown = 0;
        while !finished.load(Ordering::Relaxed) {
            let tenth = done.load(Ordering::Relaxed).min(total) * 10 / total.max(1);
            if tenth > shown {
                shown = tenth;
                eprintln!("{name}: {tenth}0 % of {total} {what}");
            }
            std::thread::sleep(tick);
        }
    }
}

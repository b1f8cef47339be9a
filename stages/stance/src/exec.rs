//! Running the stale part of a task graph, make-style.
//!
//! One thread schedules: it walks the graph in topological order, decides
//! each task's staleness only once its upstream tasks have finished (so a
//! rerun upstream task that wrote byte-identical output does not force its
//! dependents to run — early cut-off), and keeps up to `jobs` child processes
//! running, polling them. Protocol for each task that runs:
//!
//! 1. delete its record, its outputs and stale temporaries (durably);
//! 2. spawn the command in the pipeline root, stdout+stderr to its log;
//! 3. on success check every declared output exists, hash them, then write
//!    the record (atomically). On failure or interruption remove the
//!    outputs, so no half-written file survives.
//!
//! Because the record is written last and removed first, a task killed at
//! any point (even with the orchestrator, by `kill -9` or power loss) is
//! stale on the next run.

use std::collections::{BTreeSet, HashMap};
use std::fs::File;
use std::io::{IsTerminal, Write};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use anyhow::{Context, Result};

use crate::graph::{Graph, Task};
use crate::state::{HashCache, Reason, StateDir};

#[derive(Debug, Clone)]
pub struct RunOptions {
    pub jobs: usize,
    pub keep_going: bool,
    pub dry_run: bool,
    pub verbose: bool,
    /// Only these task indices (and what they need) are considered; `None` = all.
    pub selected: Option<BTreeSet<usize>>,
}

#[derive(Debug, Default, Clone, PartialEq, Eq)]
pub struct Summary {
    pub run: usize,
    pub up_to_date: usize,
    pub failed: usize,
    /// Not run because an upstream task failed or the run stopped.
    pub not_run: usize,
    pub interrupted: bool,
}

impl Summary {
    pub fn line(&self) -> String {
        format!("{} run, {} up to date, {} failed", self.run, self.up_to_date, self.failed)
    }
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Status {
    Waiting,
    Running,
    Ran,
    UpToDate,
    Failed,
    NotRun,
}

struct Running {
    child: Child,
    started: Instant,
    record: crate::state::TaskRecord,
}

/// Staleness of every selected task, as `stance status` and `--dry-run`
/// report it: a task is stale for its own reasons, or because an upstream
/// task is.
pub fn plan(
    graph: &Graph,
    state: &StateDir,
    cache: &mut HashCache,
    selected: &Option<BTreeSet<usize>>,
) -> Result<Vec<(usize, Vec<Reason>)>> {
    let mut stale: HashMap<usize, bool> = HashMap::new();
    let mut out = Vec::new();
    for &i in &graph.order {
        if selected.as_ref().is_some_and(|s| !s.contains(&i)) {
            continue;
        }
        let task = &graph.tasks[i];
        let (current, missing) = state.current(cache, task)?;
        let mut reasons = Vec::new();
        for &d in &task.deps {
            if stale.get(&d).copied().unwrap_or(false) {
                reasons.push(Reason::Upstream(graph.tasks[d].id.clone()));
            }
        }
        if reasons.is_empty() {
            reasons.extend(missing);
            reasons.extend(state.reasons(cache, task, &current)?);
        }
        stale.insert(i, !reasons.is_empty());
        out.push((i, reasons));
    }
    Ok(out)
}

/// Tasks needed for the selected ones: the selection and everything upstream.
pub fn with_upstream(graph: &Graph, roots: impl IntoIterator<Item = usize>) -> BTreeSet<usize> {
    let mut set = BTreeSet::new();
    let mut stack: Vec<usize> = roots.into_iter().collect();
    while let Some(i) = stack.pop() {
        if set.insert(i) {
            stack.extend(&graph.tasks[i].deps);
        }
    }
    set
}

enum Progress {
    Bar(indicatif::ProgressBar),
    Lines { total: usize, done: usize },
}

impl Progress {
    fn new(total: usize) -> Progress {
        if std::io::stderr().is_terminal() {
            let bar = indicatif::ProgressBar::new(total as u64);
            bar.set_style(
                indicatif::ProgressStyle::with_template("{elapsed_precise} [{bar:30.cyan/blue}] {pos}/{len} ETA {eta} {wide_msg}")
                    .expect("valid template")
                    .progress_chars("=> "),
            );
            bar.enable_steady_tick(Duration::from_millis(200));
            Progress::Bar(bar)
        } else {
            Progress::Lines { total, done: 0 }
        }
    }

    fn started(&mut self, id: &str) {
        match self {
            Progress::Bar(b) => b.set_message(format!("running {id}")),
            Progress::Lines { total, done } => eprintln!("[{:>width$}/{total}] run    {id}", *done, width = total.to_string().len()),
        }
    }

    fn finished(&mut self, id: &str, what: &str, verbose: bool) {
        match self {
            Progress::Bar(b) => {
                b.inc(1);
                if what != "up to date" || verbose {
                    b.println(format!("{what:<10} {id}"));
                }
            }
            Progress::Lines { total, done } => {
                *done += 1;
                if what != "up to date" || verbose {
                    eprintln!("[{:>width$}/{total}] {what:<6} {id}", *done, width = total.to_string().len());
                }
            }
        }
    }

    fn message(&self, text: &str) {
        match self {
            Progress::Bar(b) => b.println(text),
            Progress::Lines { .. } => eprintln!("{text}"),
        }
    }

    fn finish(self) {
        if let Progress::Bar(b) = self {
            b.finish_and_clear();
        }
    }
}

fn remove_outputs(root: &Path, task: &Task) {
    for (_, p) in &task.outputs {
        remove_output(&root.join(p));
    }
}

/// Remove an output file (and its stale temporaries) or a directory output
/// with everything in it; true when something was there.
pub fn remove_output(p: &Path) -> bool {
    let removed = if p.is_dir() { std::fs::remove_dir_all(p).is_ok() } else { std::fs::remove_file(p).is_ok() };
    stance_table::atomic::remove_stale_temporaries(p);
    removed
}

/// The part of a log worth showing: from the last line that starts an error
/// report (so a backtrace does not hide the message), else the last lines.
fn excerpt(path: &Path, lines: usize) -> String {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    let all: Vec<&str> = text.lines().collect();
    let start = all
        .iter()
        .rposition(|l| l.starts_with("Error") || l.starts_with("error") || l.contains(": error: ") || l.contains("panicked at"))
        .unwrap_or(all.len().saturating_sub(lines));
    all[start..(start + lines).min(all.len())].join("\n")
}

/// Run the stale tasks of the graph. Returns the summary; the caller prints
/// its line and sets the exit code.
pub fn run(graph: &Graph, state: &StateDir, cache: &mut HashCache, options: &RunOptions, interrupted: Arc<AtomicBool>) -> Result<Summary> {
    let root = &graph.root;
    let n = graph.tasks.len();
    let selected: Vec<usize> = graph.order.iter().copied().filter(|i| options.selected.as_ref().is_none_or(|s| s.contains(i))).collect();
    let mut status = vec![Status::Waiting; n];
    let mut summary = Summary::default();
    let mut running: HashMap<usize, Running> = HashMap::new();
    let mut stop = false;

    if options.dry_run {
        let plan = plan(graph, state, cache, &options.selected)?;
        let mut would = 0;
        for (i, reasons) in &plan {
            if reasons.is_empty() {
                summary.up_to_date += 1;
            } else {
                would += 1;
                let why: Vec<String> = reasons.iter().map(ToString::to_string).collect();
                println!("would run {}: {}", graph.tasks[*i].id, why.join("; "));
            }
        }
        println!("{would} would run, {} up to date", summary.up_to_date);
        return Ok(summary);
    }
    let mut progress = Progress::new(selected.len());

    for dir in ["tasks", "logs", "params"] {
        std::fs::create_dir_all(state.dir.join(dir)).with_context(|| format!("cannot create {}", state.dir.join(dir).display()))?;
    }

    let mut first_waiting = 0; // tasks before this index in `selected` are decided
    loop {
        if interrupted.load(Ordering::SeqCst) {
            summary.interrupted = true;
            for (i, mut r) in running.drain() {
                kill_task(&mut r.child);
                let _ = r.child.wait();
                remove_outputs(root, &graph.tasks[i]);
                progress.message(&format!("interrupted {}", graph.tasks[i].id));
                status[i] = Status::NotRun;
                summary.not_run += 1;
            }
            break;
        }

        // Reap finished children.
        let done: Vec<usize> = running
            .iter_mut()
            .filter_map(|(&i, r)| match r.child.try_wait() {
                Ok(Some(_)) | Err(_) => Some(i),
                Ok(None) => None,
            })
            .collect();
        for i in done {
            let mut r = running.remove(&i).expect("listed");
            let task = &graph.tasks[i];
            let exit = r.child.wait();
            let log = state.log_path(&task.id);
            let outcome: Result<()> = (|| {
                let exit = exit.context("cannot wait for the task")?;
                if !exit.success() {
                    anyhow::bail!("{exit}");
                }
                let mut outputs = Vec::new();
                for (key, path) in &task.outputs {
                    let Some(h) = cache.hash(&root.join(path))? else {
                        anyhow::bail!("exited 0 but did not write output `{key}` ({})", path.display());
                    };
                    outputs.push(crate::state::FileHash { key: key.clone(), path: path.to_string_lossy().into_owned(), blake3: h });
                }
                r.record.outputs = outputs;
                r.record.seconds = r.started.elapsed().as_secs_f64();
                state.save_record(&r.record)?;
                Ok(())
            })();
            match outcome {
                Ok(()) => {
                    status[i] = Status::Ran;
                    summary.run += 1;
                    progress.finished(&task.id, &format!("done ({:.2} s)", r.started.elapsed().as_secs_f64()), true);
                }
                Err(e) => {
                    remove_outputs(root, task);
                    status[i] = Status::Failed;
                    summary.failed += 1;
                    progress.finished(&task.id, "FAILED", true);
                    progress.message(&format!(
                        "task {} failed: {e:#}\n  command: {}\n  log: {}\n{}",
                        task.id,
                        task.argv.join(" "),
                        log.display(),
                        excerpt(&log, 12).lines().map(|l| format!("  | {l}")).collect::<Vec<_>>().join("\n")
                    ));
                    if !options.keep_going {
                        stop = true;
                    }
                }
            }
        }

        // Decide every waiting task whose dependencies are settled, in
        // topological order, starting tasks up to the job limit.
        let mut progressed = false;
        let mut changed = true;
        while changed && !stop {
            changed = false;
            while first_waiting < selected.len() && status[selected[first_waiting]] != Status::Waiting {
                first_waiting += 1;
            }
            for &i in &selected[first_waiting..] {
                if status[i] != Status::Waiting {
                    continue;
                }
                let deps = &graph.tasks[i].deps;
                if deps.iter().any(|&d| matches!(status[d], Status::Failed | Status::NotRun)) {
                    status[i] = Status::NotRun;
                    summary.not_run += 1;
                    changed = true;
                    continue;
                }
                if !deps.iter().all(|&d| matches!(status[d], Status::Ran | Status::UpToDate)) {
                    continue;
                }
                if running.len() >= options.jobs.max(1) {
                    break;
                }
                start_or_skip(i, graph, state, cache, &mut status, &mut summary, &mut running, &mut progress, options)?;
                changed = true;
                if status[i] == Status::Failed && !options.keep_going {
                    stop = true;
                    break;
                }
            }
            progressed |= changed;
        }

        if running.is_empty() && (stop || !progressed) {
            break;
        }
        if !progressed {
            std::thread::sleep(Duration::from_millis(5));
        }
    }

    for &i in &selected {
        if status[i] == Status::Waiting {
            summary.not_run += 1;
        }
    }
    progress.finish();
    Ok(summary)
}

/// Decide a ready task: mark it up to date, or start it. Returns true when
/// it was started.
#[allow(clippy::too_many_arguments)]
fn start_or_skip(
    i: usize,
    graph: &Graph,
    state: &StateDir,
    cache: &mut HashCache,
    status: &mut [Status],
    summary: &mut Summary,
    running: &mut HashMap<usize, Running>,
    progress: &mut Progress,
    options: &RunOptions,
) -> Result<bool> {
    let task = &graph.tasks[i];
    let (record, missing) = state.current(cache, task)?;
    let mut reasons = missing.clone();
    if missing.is_empty() {
        reasons = state.reasons(cache, task, &record)?;
    }
    if reasons.is_empty() {
        status[i] = Status::UpToDate;
        summary.up_to_date += 1;
        progress.finished(&task.id, "up to date", options.verbose);
        return Ok(false);
    }
    if !missing.is_empty() {
        status[i] = Status::Failed;
        summary.failed += 1;
        progress.finished(&task.id, "FAILED", true);
        let why: Vec<String> = missing.iter().map(ToString::to_string).collect();
        progress.message(&format!("task {} cannot run: {}", task.id, why.join("; ")));
        return Ok(false);
    }
    if options.verbose {
        let why: Vec<String> = reasons.iter().map(ToString::to_string).collect();
        progress.message(&format!("{}: {}", task.id, why.join("; ")));
    }
    state.forget(&task.id)?;
    remove_outputs(&graph.root, task);
    for (_, p) in &task.outputs {
        let full = graph.root.join(p);
        // A directory output is created for the stage; a file's folder too.
        let dir = if crate::state::is_dir_output(p) { Some(full.as_path()) } else { full.parent() };
        if let Some(dir) = dir {
            std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
        }
    }
    stance_table::atomic::write_atomic(&state.params_path(&task.id), task.params_toml.as_bytes())?;
    let log_path = state.log_path(&task.id);
    let mut log = File::create(&log_path).with_context(|| format!("cannot create {}", log_path.display()))?;
    writeln!(log, "$ {}", task.argv.join(" "))?;
    let err = log.try_clone()?;
    let mut command = Command::new(&task.argv[0]);
    command
        .args(&task.argv[1..])
        .current_dir(&graph.root)
        .envs(task.env.iter().cloned())
        .stdin(Stdio::null())
        .stdout(Stdio::from(log))
        .stderr(Stdio::from(err));
    die_with_the_orchestrator(&mut command);
    let child = command.spawn();
    match child {
        Ok(child) => {
            progress.started(&task.id);
            status[i] = Status::Running;
            running.insert(i, Running { child, started: Instant::now(), record });
            Ok(true)
        }
        Err(e) => {
            status[i] = Status::Failed;
            summary.failed += 1;
            progress.finished(&task.id, "FAILED", true);
            progress.message(&format!("task {} could not start {}: {e}", task.id, task.argv[0]));
            Ok(false)
        }
    }
}

/// Each task in its own process group, killed when the orchestrator dies:
/// the kernel sends the task SIGKILL when the thread that started it (the
/// scheduler's, the main thread) ends, however it ends — `kill -9` of
/// `stance run` included — so no stage outlives the run that started it.
/// A task whose parent died before the signal was armed exits at once.
fn die_with_the_orchestrator(command: &mut Command) {
    use std::os::unix::process::CommandExt;
    command.process_group(0);
    let parent = std::process::id() as libc::pid_t;
    // SAFETY: between fork and exec only async-signal-safe calls: prctl,
    // getppid and _exit.
    unsafe {
        command.pre_exec(move || {
            if libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            if libc::getppid() != parent {
                libc::_exit(137);
            }
            Ok(())
        });
    }
}

/// Kill a task and everything it started (its process group).
fn kill_task(child: &mut std::process::Child) {
    // SAFETY: kill(2) on the task's own process group (its pid, by
    // `process_group(0)`).
    unsafe {
        libc::kill(-(child.id() as libc::pid_t), libc::SIGKILL);
    }
    let _ = child.kill();
}

//! Expanding a pipeline over a cohort into a graph of tasks.
//!
//! Each stage becomes one task per trial, per subject or one for the cohort
//! (its `for_each`). Inputs are path templates or references `@stage.key` to
//! another stage's outputs; references and path matches (an input path that
//! is some task's output) make the edges. Checks, each naming the stage and
//! key: unknown placeholders, unknown stages or output keys in references,
//! duplicate outputs, inputs that neither exist nor are produced, cycles.
//!
//! How references fan in (consumer ← producer):
//!
//! | consumer \ producer | trial            | subject        | cohort |
//! |---------------------|------------------|----------------|--------|
//! | trial               | the same trial   | its subject    | the one |
//! | subject             | all its trials   | the same one   | the one |
//! | cohort              | all trials       | all subjects   | the one |
//!
//! A path template in a subject or cohort stage that uses per-trial
//! placeholders (`{trial}`, `{file}`, ...) is expanded over every trial in
//! scope, giving a list: that is how a gather reads raw files.

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, anyhow, bail};

use crate::cohort::{Cohort, Row};
use crate::pipeline::{ForEach, Pipeline, StageSpec};
use crate::template;

/// One runnable unit: a stage applied to one trial, subject or the cohort.
#[derive(Debug, Clone)]
pub struct Task {
    /// `stage`, `stage/S01` or `stage/S01/T01`.
    pub id: String,
    pub stage: String,
    pub for_each: ForEach,
    pub subject: Option<String>,
    pub trial: Option<String>,
    /// Program (resolved path) and arguments.
    pub argv: Vec<String>,
    /// Files whose content defines the stage's code: the program and any
    /// literal command argument naming a file in the project (a script).
    pub executables: Vec<PathBuf>,
    /// (key, path relative to the pipeline root).
    pub inputs: Vec<(String, PathBuf)>,
    pub outputs: Vec<(String, PathBuf)>,
    /// Parameters as parsed (canonical JSON: sorted keys, comments gone).
    pub params: serde_json::Value,
    pub params_toml: String,
    /// Manifest rows in scope (trial: its row; subject: its rows; cohort: none).
    pub rows: serde_json::Value,
    /// Environment passed to the stage.
    pub env: Vec<(String, String)>,
    /// Indices of tasks this one waits for.
    pub deps: Vec<usize>,
}

#[derive(Debug)]
pub struct Graph {
    pub root: PathBuf,
    pub tasks: Vec<Task>,
    /// Task indices in a deterministic topological order.
    pub order: Vec<usize>,
}

/// The scope one task of a stage covers.
enum Scope<'a> {
    Trial(&'a Row),
    Subject(&'a str, Vec<&'a Row>),
    Cohort(Vec<&'a Row>),
}

impl Scope<'_> {
    fn rows(&self) -> Vec<&Row> {
        match self {
            Scope::Trial(r) => vec![*r],
            Scope::Subject(_, rows) | Scope::Cohort(rows) => rows.clone(),
        }
    }
    fn subject(&self) -> Option<&str> {
        match self {
            Scope::Trial(r) => Some(r.subject()),
            Scope::Subject(s, _) => Some(s),
            Scope::Cohort(_) => None,
        }
    }
    fn trial(&self) -> Option<&str> {
        match self {
            Scope::Trial(r) => Some(r.trial()),
            _ => None,
        }
    }
    fn id(&self, stage: &str) -> String {
        match self {
            Scope::Trial(r) => format!("{stage}/{}/{}", r.subject(), r.trial()),
            Scope::Subject(s, _) => format!("{stage}/{s}"),
            Scope::Cohort(_) => stage.to_string(),
        }
    }
}

/// Values of the plain placeholders (`{subject}`, `{mass_kg}`, `{out_dir}`, ...).
struct Vars<'a> {
    pipeline: &'a Pipeline,
    stage: &'a str,
    cohort_columns: &'a [String],
}

impl Vars<'_> {
    /// Value of a plain placeholder for the given rows. `Ok(None)` when the
    /// name is a row column whose value differs between the rows (so it must
    /// be expanded per row).
    fn lookup(&self, name: &str, scope_rows: &[&Row], scope: &Scope) -> Result<Option<String>> {
        match name {
            "out_dir" => return Ok(Some(self.pipeline.output_dir.clone())),
            "stage" => return Ok(Some(self.stage.to_string())),
            "manifest" => return Ok(Some(self.pipeline.manifest.clone())),
            "subject" if scope.subject().is_some() => {
                return Ok(scope.subject().map(str::to_string));
            }
            _ => {}
        }
        if self.cohort_columns.iter().any(|c| c == name) {
            let first = scope_rows[0].get(name).unwrap_or("").to_string();
            if scope_rows.iter().all(|r| r.get(name) == Some(first.as_str())) {
                return Ok(Some(first));
            }
            return Ok(None);
        }
        Err(anyhow!(
            "unknown placeholder `{{{name}}}`; known: {{out_dir}}, {{stage}}, {{manifest}}, {{in.KEY}}, {{out.KEY}}, {{param.NAME}}, {{params_file}}, {{task}} and the manifest columns {}",
            self.cohort_columns.iter().map(|c| format!("{{{c}}}")).collect::<Vec<_>>().join(", ")
        ))
    }

    /// Render a path template for a scope: once if all its placeholders have
    /// one value in scope, otherwise once per row (a gather over trials).
    fn render_paths(&self, tpl: &str, scope: &Scope, allow_per_row: bool) -> Result<Vec<String>> {
        let rows = scope.rows();
        let all = |rows: &[&Row]| -> Result<Option<String>> {
            let mut varies = false;
            let s = template::render(tpl, |name| {
                Ok(self.lookup(name, rows, scope)?.unwrap_or_else(|| {
                    varies = true;
                    String::new()
                }))
            })?;
            Ok((!varies).then_some(s))
        };
        if let Some(s) = all(&rows)? {
            return Ok(vec![s]);
        }
        if !allow_per_row {
            let varying: Vec<String> =
                template::placeholders(tpl)?.into_iter().filter(|n| matches!(self.lookup(n, &rows, scope), Ok(None))).collect();
            bail!(
                "`{tpl}` uses {} which differ between the trials of this {} task; outputs need one path per task",
                varying.iter().map(|n| format!("{{{n}}}")).collect::<Vec<_>>().join(", "),
                match scope {
                    Scope::Subject(..) => "subject",
                    _ => "cohort",
                }
            );
        }
        let mut out: Vec<String> = Vec::new();
        for r in rows {
            let s = all(&[r])?.expect("one row has one value per column");
            if !out.contains(&s) {
                out.push(s);
            }
        }
        Ok(out)
    }
}

/// Render a TOML parameter as command-line arguments.
fn param_args(value: &toml::Value) -> Result<Vec<String>> {
    Ok(match value {
        toml::Value::String(s) => vec![s.clone()],
        toml::Value::Integer(i) => vec![i.to_string()],
        // `{}` prints the shortest text that parses back to the same f64.
        toml::Value::Float(f) => vec![format!("{f}")],
        toml::Value::Boolean(b) => vec![b.to_string()],
        toml::Value::Datetime(d) => vec![d.to_string()],
        toml::Value::Array(items) => {
            let mut out = Vec::new();
            for item in items {
                if item.is_array() || item.is_table() {
                    bail!("nested arrays and tables cannot become arguments");
                }
                out.extend(param_args(item)?);
            }
            out
        }
        toml::Value::Table(_) => bail!("a table cannot become an argument"),
    })
}

pub fn toml_to_json(value: &toml::Value) -> serde_json::Value {
    match value {
        toml::Value::String(s) => serde_json::Value::String(s.clone()),
        toml::Value::Integer(i) => serde_json::json!(i),
        toml::Value::Float(f) => serde_json::json!(f),
        toml::Value::Boolean(b) => serde_json::json!(b),
        toml::Value::Datetime(d) => serde_json::Value::String(d.to_string()),
        toml::Value::Array(a) => serde_json::Value::Array(a.iter().map(toml_to_json).collect()),
        toml::Value::Table(t) => serde_json::Value::Object(t.iter().map(|(k, v)| (k.clone(), toml_to_json(v))).collect()),
    }
}

/// Find the program of a stage: a path (anything with a `/`) relative to
/// the pipeline root; otherwise the folder of the running `stance` binary
/// (so `stance-filter` is the one built beside it), then `PATH`.
pub fn resolve_program(name: &str, root: &Path) -> Result<PathBuf> {
    if name.contains('/') {
        let p = root.join(name);
        if p.is_file() {
            return Ok(p);
        }
        bail!("program `{name}` not found at {}", p.display());
    }
    let mut searched = Vec::new();
    let mut dirs: Vec<PathBuf> = Vec::new();
    if let Some(d) = std::env::var_os("STANCE_BIN_DIR") {
        dirs.push(PathBuf::from(d));
    }
    if let Some(d) = std::env::current_exe().ok().and_then(|e| e.parent().map(Path::to_path_buf)) {
        dirs.push(d);
    }
    if let Some(path) = std::env::var_os("PATH") {
        dirs.extend(std::env::split_paths(&path));
    }
    for d in dirs {
        let p = d.join(name);
        if p.is_file() {
            return Ok(p);
        }
        searched.push(d.display().to_string());
    }
    bail!("program `{name}` not found (searched {}); build it with `cargo build --release` or give a path", searched.join(", "))
}

/// Build the task graph of a pipeline over a cohort.
pub fn build(pipeline: &Pipeline, cohort: &Cohort) -> Result<Graph> {
    let root = pipeline.root.clone();
    // Pass 1: create tasks with their outputs, so references can be resolved.
    let mut tasks: Vec<Task> = Vec::new();
    let mut by_stage: BTreeMap<&str, Vec<usize>> = BTreeMap::new();
    for (name, stage) in &pipeline.stages {
        let vars = Vars { pipeline, stage: name, cohort_columns: &cohort.columns };
        for scope in scopes(stage, cohort) {
            let mut outputs = Vec::new();
            for (key, spec) in &stage.outputs {
                for tpl in spec.templates() {
                    let paths = vars.render_paths(tpl, &scope, false).with_context(|| format!("stage `{name}`: outputs.{key}"))?;
                    outputs.extend(paths.into_iter().map(|p| (key.clone(), PathBuf::from(p))));
                }
            }
            // A stage that reads the manifest itself (`{manifest}` in its
            // command or inputs) depends on all of it: its cohort task
            // records every row (and its inputs the file, below).
            let rows_json = match &scope {
                Scope::Trial(r) => r.to_json(),
                Scope::Subject(_, rows) => serde_json::Value::Array(rows.iter().map(|r| r.to_json()).collect()),
                Scope::Cohort(_) if reads_manifest(stage) => serde_json::Value::Array(cohort.rows.iter().map(|r| r.to_json()).collect()),
                Scope::Cohort(_) => serde_json::Value::Null,
            };
            by_stage.entry(name).or_default().push(tasks.len());
            tasks.push(Task {
                id: scope.id(name),
                stage: name.clone(),
                for_each: stage.for_each,
                subject: scope.subject().map(str::to_string),
                trial: scope.trial().map(str::to_string),
                argv: Vec::new(),
                executables: Vec::new(),
                inputs: Vec::new(),
                outputs,
                params: serde_json::Value::Null,
                params_toml: String::new(),
                rows: rows_json,
                env: Vec::new(),
                deps: Vec::new(),
            });
        }
    }

    // Duplicate outputs.
    let mut producer: HashMap<PathBuf, (usize, String)> = HashMap::new();
    for (i, t) in tasks.iter().enumerate() {
        for (key, path) in &t.outputs {
            let norm = normalise(path);
            if let Some((j, other_key)) = producer.insert(norm, (i, key.clone())) {
                let other = &tasks[j];
                bail!(
                    "stage `{}`: outputs.{key}: {} is also an output of stage `{}` (outputs.{other_key}, task {}); every output must have one producer",
                    t.stage,
                    path.display(),
                    other.stage,
                    other.id
                );
            }
        }
    }

    // Pass 2: inputs, dependencies, command lines.
    let mut t_index = 0;
    for (name, stage) in &pipeline.stages {
        let vars = Vars { pipeline, stage: name, cohort_columns: &cohort.columns };
        for scope in scopes(stage, cohort) {
            let i = t_index;
            t_index += 1;
            let mut inputs: Vec<(String, PathBuf)> = Vec::new();
            let mut deps: BTreeSet<usize> = BTreeSet::new();
            for (key, spec) in &stage.inputs {
                for tpl in spec.templates() {
                    let ctx = || format!("stage `{name}`: inputs.{key}");
                    if let Some(reference) = tpl.strip_prefix('@') {
                        let producers = resolve_reference(reference, &scope, pipeline, &by_stage, &tasks).with_context(ctx)?;
                        let (_, out_key) = reference.split_once('.').expect("checked");
                        for p in producers {
                            deps.insert(p);
                            for (k, path) in &tasks[p].outputs {
                                if k == out_key {
                                    inputs.push((key.clone(), path.clone()));
                                }
                            }
                        }
                    } else {
                        for p in vars.render_paths(tpl, &scope, true).with_context(ctx)? {
                            inputs.push((key.clone(), PathBuf::from(p)));
                        }
                    }
                }
            }
            // The manifest, for a stage that reads it: its content (comments
            // too, e.g. a SYNTHETIC marker) is an input like any file.
            if reads_manifest(stage) {
                inputs.push((MANIFEST_INPUT.to_string(), PathBuf::from(&pipeline.manifest)));
            }
            // Path-matched dependencies and missing inputs.
            for (key, path) in &inputs {
                match producer.get(&normalise(path)) {
                    Some((p, _)) => {
                        deps.insert(*p);
                    }
                    None if !root.join(path).exists() => bail!(
                        "stage `{name}`: inputs.{key}: {} does not exist and no stage writes it (task {})",
                        path.display(),
                        tasks[i].id
                    ),
                    None => {}
                }
            }
            let params_json = crate::state::canonical_json(&toml_to_json(&toml::Value::Table(stage.params.clone())));
            let params_toml = toml::to_string(&stage.params).context("serialising params")?;
            let task = &tasks[i];
            let (argv, executables) = command_line(stage, &scope, &vars, &inputs, &task.outputs, &root, &task.id)
                .with_context(|| format!("stage `{name}`: command"))?;
            let mut env = vec![
                ("STANCE_TASK".to_string(), task.id.clone()),
                ("STANCE_STAGE".to_string(), name.clone()),
                ("STANCE_PARAMS".to_string(), params_toml.clone()),
                ("STANCE_OUT_DIR".to_string(), pipeline.output_dir.clone()),
                ("STANCE_MANIFEST".to_string(), pipeline.manifest.clone()),
            ];
            if let Some(s) = &task.subject {
                env.push(("STANCE_SUBJECT".into(), s.clone()));
            }
            if let Some(t) = &task.trial {
                env.push(("STANCE_TRIAL".into(), t.clone()));
            }
            if !task.rows.is_null() {
                env.push(("STANCE_ROW".into(), task.rows.to_string()));
            }
            let task = &mut tasks[i];
            if deps.remove(&i) {
                bail!("cycle: stage `{name}` reads its own output (task {})", task.id);
            }
            task.inputs = inputs;
            task.deps = deps.into_iter().collect();
            task.argv = argv;
            task.executables = executables;
            task.params = params_json;
            task.params_toml = params_toml;
            task.env = env;
        }
    }

    let order = topological_order(&tasks)?;
    Ok(Graph { root, tasks, order })
}

/// The input key under which a task that reads the manifest records it.
pub const MANIFEST_INPUT: &str = "{manifest}";

/// Whether a stage reads the manifest itself: `{manifest}` in its command
/// or in an input template.
fn reads_manifest(stage: &StageSpec) -> bool {
    let mentions = |t: &str| t.contains("{manifest}");
    stage.command.iter().any(|c| mentions(c)) || stage.inputs.values().flat_map(|spec| spec.templates()).any(mentions)
}

fn scopes<'a>(stage: &StageSpec, cohort: &'a Cohort) -> Vec<Scope<'a>> {
    let rows: Vec<&Row> = cohort.rows.iter().filter(|r| stage.includes(r)).collect();
    match stage.for_each {
        ForEach::Trial => rows.into_iter().map(Scope::Trial).collect(),
        ForEach::Subject => cohort
            .subjects()
            .into_iter()
            .map(|s| (s, rows.iter().copied().filter(|r| r.subject() == s).collect::<Vec<_>>()))
            .filter(|(_, rows)| !rows.is_empty())
            .map(|(s, rows)| Scope::Subject(s, rows))
            .collect(),
        ForEach::Cohort if rows.is_empty() => Vec::new(),
        ForEach::Cohort => vec![Scope::Cohort(rows)],
    }
}

fn resolve_reference(
    reference: &str,
    scope: &Scope,
    pipeline: &Pipeline,
    by_stage: &BTreeMap<&str, Vec<usize>>,
    tasks: &[Task],
) -> Result<Vec<usize>> {
    let Some((stage, key)) = reference.split_once('.') else {
        bail!("reference `@{reference}` must be `@STAGE.OUTPUT_KEY`");
    };
    let Some(spec) = pipeline.stages.get(stage) else {
        bail!(
            "reference `@{reference}`: there is no stage `{stage}` (stages: {})",
            pipeline.stages.keys().cloned().collect::<Vec<_>>().join(", ")
        );
    };
    if !spec.outputs.contains_key(key) {
        bail!(
            "reference `@{reference}`: stage `{stage}` has no output `{key}` (outputs: {})",
            spec.outputs.keys().cloned().collect::<Vec<_>>().join(", ")
        );
    }
    let candidates = &by_stage[stage];
    Ok(candidates
        .iter()
        .copied()
        .filter(|&p| {
            let t = &tasks[p];
            match (scope, t.for_each) {
                (_, ForEach::Cohort) | (Scope::Cohort(_), _) => true,
                (Scope::Trial(r), ForEach::Trial) => t.subject.as_deref() == Some(r.subject()) && t.trial.as_deref() == Some(r.trial()),
                (Scope::Trial(r), ForEach::Subject) => t.subject.as_deref() == Some(r.subject()),
                (Scope::Subject(s, _), _) => t.subject.as_deref() == Some(*s),
            }
        })
        .collect())
}

fn command_line(
    stage: &StageSpec,
    scope: &Scope,
    vars: &Vars,
    inputs: &[(String, PathBuf)],
    outputs: &[(String, PathBuf)],
    root: &Path,
    task_id: &str,
) -> Result<(Vec<String>, Vec<PathBuf>)> {
    let rows = scope.rows();
    let list = |kind: &str, name: &str| -> Result<Option<Vec<String>>> {
        Ok(Some(match kind {
            "in" => {
                let v: Vec<String> = inputs.iter().filter(|(k, _)| k == name).map(|(_, p)| p.to_string_lossy().into_owned()).collect();
                if v.is_empty() && !stage.inputs.contains_key(name) {
                    bail!(
                        "`{{in.{name}}}`: the stage has no input `{name}` (inputs: {})",
                        stage.inputs.keys().cloned().collect::<Vec<_>>().join(", ")
                    );
                }
                v
            }
            "out" => {
                if !stage.outputs.contains_key(name) {
                    bail!(
                        "`{{out.{name}}}`: the stage has no output `{name}` (outputs: {})",
                        stage.outputs.keys().cloned().collect::<Vec<_>>().join(", ")
                    );
                }
                outputs.iter().filter(|(k, _)| k == name).map(|(_, p)| p.to_string_lossy().into_owned()).collect()
            }
            "param" => {
                let Some(v) = stage.params.get(name) else {
                    bail!(
                        "`{{param.{name}}}`: the stage has no param `{name}` (params: {})",
                        stage.params.keys().cloned().collect::<Vec<_>>().join(", ")
                    );
                };
                param_args(v).with_context(|| format!("param `{name}`"))?
            }
            _ => return Ok(None),
        }))
    };
    let single = |name: &str| -> Result<String> {
        if let Some((kind, key)) = name.split_once('.') {
            match list(kind, key)? {
                Some(v) if v.len() == 1 => return Ok(v.into_iter().next().unwrap()),
                Some(v) => bail!("`{{{name}}}` has {} values; a placeholder with several values must stand alone as an argument", v.len()),
                None => bail!("unknown placeholder `{{{name}}}`"),
            }
        }
        match name {
            "task" => Ok(task_id.to_string()),
            "params_file" => Ok(crate::state::params_file_rel(vars.pipeline, task_id).to_string_lossy().into_owned()),
            _ => vars
                .lookup(name, &rows, scope)?
                .ok_or_else(|| anyhow!("`{{{name}}}` differs between the trials of this task; it cannot be one argument")),
        }
    };
    let mut argv = Vec::new();
    let mut executables = Vec::new();
    for (pos, token) in stage.command.iter().enumerate() {
        let pieces = template::parse(token)?;
        let expanded = match pieces.as_slice() {
            [template::Piece::Placeholder(name)] if name.contains('.') => {
                let (kind, key) = name.split_once('.').unwrap();
                list(kind, key)?.ok_or_else(|| anyhow!("unknown placeholder `{{{name}}}`"))?
            }
            _ => vec![template::render(token, single)?],
        };
        if pos == 0 {
            let [program] = expanded.as_slice() else {
                bail!("the program (first word) must be one value");
            };
            let resolved = resolve_program(program, root)?;
            executables.push(resolved.clone());
            argv.push(resolved.to_string_lossy().into_owned());
            continue;
        }
        let literal = pieces.iter().all(|p| matches!(p, template::Piece::Literal(_)));
        if literal && !token.starts_with('-') && root.join(token).is_file() {
            executables.push(root.join(token));
        }
        argv.extend(expanded);
    }
    Ok((argv, executables))
}

/// Lexically normalise a relative path (`a/./b/../c` → `a/c`) so that two
/// spellings of one output are recognised as the same file.
pub fn normalise(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            std::path::Component::CurDir => {}
            std::path::Component::ParentDir => {
                if !out.pop() {
                    out.push("..");
                }
            }
            other => out.push(other),
        }
    }
    out
}

/// Kahn's algorithm, always taking the lowest ready index: deterministic.
/// On a cycle, names the stages on it.
fn topological_order(tasks: &[Task]) -> Result<Vec<usize>> {
    let n = tasks.len();
    let mut indegree = vec![0usize; n];
    let mut dependents: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (i, t) in tasks.iter().enumerate() {
        indegree[i] = t.deps.len();
        for &d in &t.deps {
            dependents[d].push(i);
        }
    }
    let mut ready: BTreeSet<usize> = (0..n).filter(|&i| indegree[i] == 0).collect();
    let mut order = Vec::with_capacity(n);
    while let Some(i) = ready.pop_first() {
        order.push(i);
        for &j in &dependents[i] {
            indegree[j] -= 1;
            if indegree[j] == 0 {
                ready.insert(j);
            }
        }
    }
    if order.len() < n {
        // Walk back along unfinished dependencies until a task repeats.
        let mut at = (0..n).find(|&i| indegree[i] > 0).expect("some task is left");
        let mut path = vec![at];
        loop {
            at = *tasks[at].deps.iter().find(|&&d| indegree[d] > 0).expect("a task on a cycle waits for another on it");
            if let Some(pos) = path.iter().position(|&p| p == at) {
                let mut cycle: Vec<String> = path[pos..].iter().rev().map(|&i| format!("`{}` ({})", tasks[i].stage, tasks[i].id)).collect();
                cycle.push(cycle[0].clone());
                bail!("cycle between stages: {}", cycle.join(" → "));
            }
            path.push(at);
        }
    }
    Ok(order)
}

//! End-to-end tests of `stance run` / `status` / `dag` / `clean`: the
//! make-style incremental behaviour, interruption safety, failures and graph
//! errors, on the real stage binaries and on script stages.

use stance_e2e::{Project, demo_project};

fn trial_tasks(stage: &str, subjects: usize, trials: usize) -> Vec<String> {
    let mut v = Vec::new();
    for s in 1..=subjects {
        for t in 1..=trials {
            v.push(format!("{stage}/S{s:02}/T{t:02}"));
        }
    }
    v
}

fn sorted(mut v: Vec<String>) -> Vec<String> {
    v.sort();
    v
}

#[test]
fn first_run_runs_everything_second_run_nothing() {
    let p = demo_project("first", 2, 2);
    let r = p.stance(&["run"]);
    assert_eq!(r.code, Some(0), "{r:?}");
    // 8 imports (2 static, 2 MVC, 4 landings), 8 marker and 4 force
    // filters, 4 EMG, 2 subject models, 4 kinematics, 4 inverse dynamics,
    // 4 ACL, 2 subject summaries, 1 cohort summary, 5 cohort statistics
    // (normality, correlations, comparison, two risk tables), 2 exports and
    // the report.
    assert_eq!(r.counts(), (53, 0, 0));
    let r = p.stance(&["run"]);
    assert_eq!(r.summary(), "0 run, 53 up to date, 0 failed");
    let s = p.stance(&["status"]);
    assert!(s.stdout.contains("0 stale, 53 up to date"), "{s:?}");
    // The outputs are real tables with provenance naming their inputs.
    let t = stance_table::read_table(&p.path("out/describe_cohort.parquet")).unwrap();
    assert_eq!(t.table_name.as_deref(), Some("describe"));
    // 4 force tables, 8 marker tables (static and MVC trials included), 4 EMG.
    assert_eq!(t.provenance.as_ref().unwrap().inputs.len(), 16);
    assert!(t.provenance.unwrap().synthetic);
}

#[test]
fn comments_and_reordering_in_pipeline_toml_change_nothing() {
    let p = demo_project("comment", 1, 2);
    assert_eq!(p.stance(&["run"]).counts().2, 0);
    let text = p.read("pipeline.toml");
    // A comment, different whitespace, params spelled in another order, and
    // the stages in reverse order.
    let mut blocks: Vec<&str> = text.split("\n[stages.").collect();
    let head = blocks.remove(0);
    blocks.reverse();
    let mut edited = format!("# an edited comment\n{head}");
    for b in blocks {
        edited.push_str("\n\n# another comment\n[stages.");
        edited.push_str(b);
    }
    let edited = edited.replace("params = { cutoff_hz = 20.0, order = 2 }", "params = {   order = 2,cutoff_hz = 20.0 }  # reordered");
    assert_ne!(edited, text);
    p.write("pipeline.toml", &edited);
    let r = p.stance(&["run"]);
    assert_eq!(r.counts(), (0, 31, 0), "{r:?}");
}

#[test]
fn changing_a_param_reruns_that_stage_and_its_dependents_only() {
    let p = demo_project("param", 2, 2);
    p.stance(&["run"]);
    let text = p
        .read("pipeline.toml")
        .replace("params = { cutoff_hz = 10.0, order = 2, fill_gaps = 10 }", "params = { cutoff_hz = 8.0, order = 2, fill_gaps = 10 }");
    p.write("pipeline.toml", &text);
    let s = p.stance(&["status"]);
    assert!(s.stdout.contains("filter_kinematics/S01/T01") && s.stdout.contains("param `cutoff_hz` changed"), "{s:?}");
    assert!(s.stdout.contains("up to date  filter_kinetics/S01/T01"), "{s:?}");
    let r = p.stance(&["run"]);
    let mut expected = trial_tasks("filter_kinematics", 2, 2);
    expected.extend(trial_tasks("kinematics", 2, 2));
    expected.extend(trial_tasks("id", 2, 2));
    expected.extend(trial_tasks("acl", 2, 2));
    expected.extend(trial_tasks("model_coordinates", 2, 2));
    expected.extend([
        "compare".to_string(),
        "correlate".into(),
        "describe_cohort".into(),
        "describe_subject/S01".into(),
        "describe_subject/S02".into(),
        "export_correlations".into(),
        "export_metrics".into(),
        "filter_kinematics/S01/MVC".into(),
        "filter_kinematics/S01/static".into(),
        "filter_kinematics/S02/MVC".into(),
        "filter_kinematics/S02/static".into(),
        "normality".into(),
        "report".into(),
        "risk".into(),
        "risk_arom".into(),
        "subject_model/S01/static".into(),
        "subject_model/S02/static".into(),
    ]);
    assert_eq!(r.ran(), sorted(expected), "{r:?}");
    assert_eq!(r.counts(), (37, 16, 0));
    // The new cutoff is in the output's provenance.
    let t = stance_table::read_table(&p.path("out/filtered/S01_T01_markers.parquet")).unwrap();
    assert_eq!(t.provenance.unwrap().params["cutoff_hz"], serde_json::json!([8.0]));
}

#[test]
fn changing_one_trials_input_reruns_that_trials_chain_and_the_gathers() {
    let p = demo_project("input", 2, 2);
    p.stance(&["run"]);
    // Same content, new mtime: nothing runs.
    let f = p.path("data/trials/S02_T01.c3d");
    let bytes = std::fs::read(&f).unwrap();
    std::thread::sleep(std::time::Duration::from_millis(20));
    std::fs::write(&f, &bytes).unwrap();
    assert_eq!(p.stance(&["run"]).counts(), (0, 53, 0));
    // New content (another synthetic trial in its place): its chain reruns.
    std::fs::copy(p.path("data/trials/S01_T01.c3d"), &f).unwrap();
    let s = p.stance(&["status"]);
    assert!(s.stdout.contains("input `c3d` (data/trials/S02_T01.c3d) changed"), "{s:?}");
    let r = p.stance(&["run"]);
    assert_eq!(
        r.ran(),
        sorted(vec![
            "acl/S02/T01".into(),
            "compare".into(),
            "correlate".into(),
            "describe_cohort".into(),
            "describe_subject/S02".into(),
            "emg/S02/T01".into(),
            "export_correlations".into(),
            "export_metrics".into(),
            "filter_kinematics/S02/T01".into(),
            "filter_kinetics/S02/T01".into(),
            "id/S02/T01".into(),
            "import/S02/T01".into(),
            "kinematics/S02/T01".into(),
            "model_coordinates/S02/T01".into(),
            "normality".into(),
            "report".into(),
            "risk".into(),
            "risk_arom".into(),
        ]),
        "{r:?}"
    );
    assert_eq!(r.counts(), (18, 35, 0));
}

#[test]
fn deleting_or_altering_an_output_reruns_its_task() {
    let p = demo_project("delete", 1, 2);
    p.stance(&["run"]);
    std::fs::remove_file(p.path("out/filtered/S01_T02_forces.parquet")).unwrap();
    let s = p.stance(&["status"]);
    assert!(s.stdout.contains("output `forces` (out/filtered/S01_T02_forces.parquet) is missing"), "{s:?}");
    let r = p.stance(&["run"]);
    // The rerun writes identical bytes, so its dependents stay up to date.
    assert_eq!(r.ran(), vec!["filter_kinetics/S01/T02".to_string()], "{r:?}");
    assert_eq!(r.counts(), (1, 30, 0));
    // Altering an output by hand is detected too.
    let f = p.path("out/describe/S01.parquet");
    let mut bytes = std::fs::read(&f).unwrap();
    bytes[10] ^= 0xff;
    std::fs::write(&f, &bytes).unwrap();
    let s = p.stance(&["status"]);
    assert!(s.stdout.contains("was altered since it was written"), "{s:?}");
    let r = p.stance(&["run"]);
    assert_eq!(r.ran(), vec!["describe_subject/S01".to_string()], "{r:?}");
    // A directory output (the report's figures): a figure edited or deleted
    // by hand is noticed, and the report redone.
    let figures = p.path("out/reports/figures");
    let svg = std::fs::read_dir(&figures).unwrap().flatten().map(|e| e.path()).find(|f| f.extension().is_some_and(|x| x == "svg")).unwrap();
    std::fs::write(&svg, "<svg/>").unwrap();
    let s = p.stance(&["status"]);
    assert!(s.stdout.contains("output `figures` (out/reports/figures/) was altered since it was written"), "{s:?}");
    assert_eq!(p.stance(&["run"]).ran(), vec!["report".to_string()]);
    std::fs::remove_file(&svg).unwrap();
    assert!(p.stance(&["status"]).stdout.contains("output `figures` (out/reports/figures/) was altered"));
    assert_eq!(p.stance(&["run"]).ran(), vec!["report".to_string()]);
    assert!(svg.exists());
}

#[test]
fn a_stage_killed_mid_write_leaves_nothing_valid_and_the_rerun_matches_a_clean_run() {
    let clean = demo_project("kill-clean", 1, 2);
    assert_eq!(clean.stance(&["run"]).code, Some(0));

    let p = demo_project("kill", 1, 2);
    // Every stage SIGKILLs itself halfway through writing its first table.
    let r = p.stance_env(&["run", "-j", "1"], &[("STANCE_FAILPOINT", "table-mid-write")]);
    assert_ne!(r.code, Some(0), "{r:?}");
    assert_eq!(r.counts(), (0, 0, 1), "{r:?}");
    assert!(r.stderr.contains("signal: 9"), "{r:?}");
    // Nothing that looks like an output: no table, no temporary, no record.
    let leftovers = p.snapshot("out");
    assert!(leftovers.is_empty(), "left behind: {:?}", leftovers.iter().map(|f| &f.0).collect::<Vec<_>>());
    let s = p.stance(&["status"]);
    assert!(s.stdout.contains("never run (or interrupted)"), "{s:?}");
    // The next run completes and matches the clean run byte for byte.
    let r = p.stance(&["run"]);
    assert_eq!(r.counts(), (31, 0, 0), "{r:?}");
    assert_eq!(p.snapshot("out"), clean.snapshot("out"));
}

/// A stage script that writes half its output, then waits to be killed.
/// It writes its pid beside the output, and starts `sleep` as a child of its
/// own (a grandchild of the orchestrator).
const SLOW_WRITER: &str = "#!/bin/sh\nprintf 'partial' > \"$1\"\necho $$ > \"$1.pid\"\necho started > \"$1.started\"\nsleep 30\nprintf ' and the rest' >> \"$1\"\n";

/// Whether a process is alive (a zombie counts as gone).
fn alive(pid: &str) -> bool {
    std::fs::read_to_string(format!("/proc/{}/stat", pid.trim()))
        .is_ok_and(|s| !s.split(") ").nth(1).is_some_and(|rest| rest.starts_with('Z')))
}

fn script_project(name: &str) -> Project {
    let p = Project::new(name);
    p.write(
        "cohort.csv",
        "subject,trial,file,sex,mass_kg,height_m,age_y\nS1,T1,in/a.txt,F,60,1.70,25\nS1,T2,in/b.txt,F,60,1.70,25\nS2,T1,in/c.txt,M,80,1.80,30\n",
    );
    for f in ["a", "b", "c"] {
        p.write(&format!("in/{f}.txt"), &format!("raw {f}\n"));
    }
    p.write("copy.sh", "#!/bin/sh\nset -e\n[ \"$(cat \"$1\")\" != 'raw b' ] || { echo 'cannot process trial b' >&2; exit 3; }\ncat \"$1\" > \"$2\"\necho \"$STANCE_PARAMS\" >> \"$2\"\n");
    p.write("gather.sh", "#!/bin/sh\nset -e\nout=\"$1\"; shift\ncat \"$@\" > \"$out\"\n");
    p.write("slow.sh", SLOW_WRITER);
    for s in ["copy.sh", "gather.sh", "slow.sh"] {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(p.path(s), std::fs::Permissions::from_mode(0o755)).unwrap();
    }
    p
}

const SCRIPT_PIPELINE: &str = r#"
[pipeline]
output_dir = "build"
[cohort]
manifest = "cohort.csv"
[stages.copy]
for_each = "trial"
command = ["./copy.sh", "{in.raw}", "{out.copy}"]
inputs = { raw = "{file}" }
outputs = { copy = "{out_dir}/copy/{subject}_{trial}.txt" }
params = { level = 1 }
[stages.per_subject]
for_each = "subject"
command = ["./gather.sh", "{out.all}", "{in.copies}"]
inputs = { copies = "@copy.copy" }
outputs = { all = "{out_dir}/subject/{subject}.txt" }
[stages.everything]
for_each = "cohort"
command = ["./gather.sh", "{out.all}", "{in.subjects}"]
inputs = { subjects = "@per_subject.all" }
outputs = { all = "{out_dir}/all.txt" }
"#;

#[test]
fn keep_going_finishes_independent_tasks_and_exits_non_zero() {
    let p = script_project("keepgoing");
    p.write("pipeline.toml", SCRIPT_PIPELINE);
    // Without --keep-going: stops at the first failure (with -j1, in order).
    let r = p.stance(&["run", "-j", "1"]);
    assert_eq!(r.code, Some(1), "{r:?}");
    assert!(r.stderr.contains("cannot process trial b"), "the log excerpt is shown: {r:?}");
    assert_eq!(r.counts(), (1, 0, 1), "{r:?}");
    assert!(!p.path("build/copy/S1_T2.txt").exists());
    // With it: S2's chain completes; S1's gather and the cohort gather cannot.
    let r = p.stance(&["run", "--keep-going", "-j", "1"]);
    assert_eq!(r.code, Some(1), "{r:?}");
    assert_eq!(r.counts(), (2, 1, 1), "{r:?}");
    assert!(r.stdout.contains("2 not run"), "{r:?}");
    assert!(p.path("build/subject/S2.txt").exists());
    assert!(!p.path("build/all.txt").exists());
    // Fix the input: exactly the failed task and what waited on it run.
    p.write("in/b.txt", "raw b fixed\n");
    let r = p.stance(&["run"]);
    assert_eq!(r.code, Some(0), "{r:?}");
    assert_eq!(r.ran(), sorted(vec!["copy/S1/T2".into(), "everything".into(), "per_subject/S1".into()]));
    assert_eq!(p.read("build/all.txt").matches("raw").count(), 3);
}

#[test]
fn changing_a_stage_script_reruns_its_tasks() {
    let p = script_project("script");
    p.write("pipeline.toml", SCRIPT_PIPELINE);
    p.write("in/b.txt", "raw b ok\n");
    assert_eq!(p.stance(&["run"]).counts(), (6, 0, 0));
    let gather = p.read("gather.sh").replace("cat \"$@\"", "cat \"$@\" /dev/null");
    p.write("gather.sh", &gather);
    let s = p.stance(&["status"]);
    assert!(s.stdout.contains("executable") && s.stdout.contains("gather.sh changed"), "{s:?}");
    let r = p.stance(&["run"]);
    assert_eq!(r.counts(), (3, 3, 0), "{r:?}");
}

/// The script pipeline with its cohort gather replaced by the slow writer,
/// run by `stance run -j 1` in the background until that stage has written
/// half its output.
fn run_until_the_slow_stage_writes(name: &str) -> (Project, std::process::Child) {
    let p = script_project(name);
    p.write("in/b.txt", "raw b ok\n");
    p.write(
        "pipeline.toml",
        &SCRIPT_PIPELINE.replace(
            "[stages.everything]\nfor_each = \"cohort\"\ncommand = [\"./gather.sh\"",
            "[stages.everything]\nfor_each = \"cohort\"\ncommand = [\"./slow.sh\"",
        ),
    );
    let child = std::process::Command::new(stance_e2e::stance_bin())
        .args(["run", "-j", "1"])
        .current_dir(&p.dir)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let started = p.path("build/all.txt.started");
    let t0 = std::time::Instant::now();
    while !started.exists() {
        assert!(t0.elapsed().as_secs() < 60, "the slow stage never started");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    (p, child)
}

#[test]
fn an_orchestrator_killed_mid_task_redoes_exactly_that_task() {
    let (p, mut child) = run_until_the_slow_stage_writes("sigkill");
    // kill -9 the orchestrator: no cleanup runs; the stage's partial output
    // stays, and the stage dies with it (nobody cleans up after it here).
    let stage_pid = p.read("build/all.txt.pid");
    assert!(alive(&stage_pid));
    child.kill().unwrap();
    child.wait().unwrap();
    let t0 = std::time::Instant::now();
    while alive(&stage_pid) {
        assert!(t0.elapsed().as_secs() < 10, "the stage (pid {}) outlived the orchestrator", stage_pid.trim());
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    assert_eq!(p.read("build/all.txt"), "partial");
    let s = p.stance(&["status"]);
    assert!(s.stdout.contains("stale       everything") && s.stdout.contains("never run (or interrupted)"), "{s:?}");
    assert!(s.stdout.contains("1 stale, 5 up to date"), "{s:?}");
    // Finish it with the real gather: exactly the interrupted task runs.
    p.write("pipeline.toml", SCRIPT_PIPELINE);
    let r = p.stance(&["run"]);
    assert_eq!(r.ran(), vec!["everything".to_string()], "{r:?}");
    assert_eq!(p.read("build/all.txt").matches("raw").count(), 3);
}

#[test]
fn graph_errors_name_the_stage_and_key() {
    let p = script_project("errors");
    let cases: Vec<(String, &str)> = vec![
        (
            SCRIPT_PIPELINE
                .replace("inputs = { copies = \"@copy.copy\" }", "inputs = { copies = \"@copy.copy\", back = \"@everything.all\" }"),
            "cycle between stages",
        ),
        (
            SCRIPT_PIPELINE.replace("inputs = { raw = \"{file}\" }", "inputs = { raw = \"in/{trial}.missing\" }"),
            "stage `copy`: inputs.raw: in/T1.missing does not exist and no stage writes it",
        ),
        (SCRIPT_PIPELINE.replace("{out_dir}/subject/{subject}.txt", "{out_dir}/all.txt"), "every output must have one producer"),
        (
            SCRIPT_PIPELINE.replace("{out_dir}/copy/{subject}_{trial}.txt", "{out_dir}/copy/{subjct}_{trial}.txt"),
            "stage `copy`: outputs.copy",
        ),
        (SCRIPT_PIPELINE.replace("{out_dir}/subject/{subject}.txt", "{out_dir}/subject/{trial}.txt"), "stage `per_subject`: outputs.all"),
        (SCRIPT_PIPELINE.replace("\"@copy.copy\"", "\"@copy.nope\""), "stage `copy` has no output `nope`"),
        (SCRIPT_PIPELINE.replace("\"@copy.copy\"", "\"@cpy.copy\""), "there is no stage `cpy`"),
        (SCRIPT_PIPELINE.replace("\"{in.raw}\"", "\"{param.levle}\""), "stage `copy`: command"),
    ];
    for (text, expected) in cases {
        p.write("pipeline.toml", &text);
        let r = p.stance(&["run"]);
        assert_eq!(r.code, Some(2), "{r:?}");
        assert!(r.stderr.contains(expected), "expected `{expected}` in: {}", r.stderr);
        assert!(!p.path("build/copy").exists(), "nothing runs on an invalid graph");
    }
    // The unknown-placeholder message names the placeholder and the choices.
    p.write("pipeline.toml", &SCRIPT_PIPELINE.replace("{out_dir}/copy/{subject}_{trial}.txt", "{out_dir}/copy/{subjct}_{trial}.txt"));
    let r = p.stance(&["run"]);
    assert!(r.stderr.contains("unknown placeholder `{subjct}`") && r.stderr.contains("{mass_kg}"), "{}", r.stderr);
}

#[test]
fn dry_run_dag_and_clean() {
    let p = script_project("dag");
    p.write("in/b.txt", "raw b ok\n");
    p.write("pipeline.toml", SCRIPT_PIPELINE);
    let r = p.stance(&["run", "--dry-run"]);
    assert!(r.stdout.contains("would run copy/S1/T1: never run"), "{r:?}");
    assert!(r.stdout.contains("6 would run, 0 up to date"), "{r:?}");
    assert!(!p.path("build/copy").exists(), "a dry run runs nothing");
    let d = p.stance(&["dag"]);
    assert!(d.stdout.starts_with("digraph stance {"), "{d:?}");
    assert!(d.stdout.contains("\"copy/S1/T2\" -> \"per_subject/S1\";"), "{d:?}");
    assert!(d.stdout.contains("\"per_subject/S2\" -> \"everything\";"), "{d:?}");
    let d = p.stance(&["dag", "--stages"]);
    assert!(d.stdout.contains("\"copy\" -> \"per_subject\";") && d.stdout.contains("for each subject"), "{d:?}");
    // A single target runs it and what it needs, nothing else.
    let r = p.stance(&["run", "per_subject"]);
    assert_eq!(r.counts(), (5, 0, 0), "{r:?}");
    assert!(!p.path("build/all.txt").exists());
    assert_eq!(p.stance(&["run"]).counts(), (1, 5, 0));
    // The params reach the stage in STANCE_PARAMS.
    assert!(p.read("build/copy/S1_T1.txt").contains("level = 1"));
    let c = p.stance(&["clean"]);
    assert!(c.stdout.contains("removed 6 output files"), "{c:?}");
    assert!(!p.path("build/all.txt").exists() && !p.path("build/.stance").exists());
    assert_eq!(p.stance(&["run"]).counts(), (6, 0, 0));
}

#[test]
fn parallel_and_serial_runs_give_identical_outputs() {
    let a = demo_project("serial", 2, 2);
    let b = demo_project("parallel", 2, 2);
    assert_eq!(a.stance(&["run", "-j", "1"]).code, Some(0));
    assert_eq!(b.stance(&["run", "-j", "8"]).code, Some(0));
    assert_eq!(a.snapshot("out"), b.snapshot("out"));
}

#[test]
fn ctrl_c_stops_the_run_removes_partial_outputs_and_exits_130() {
    let (p, child) = run_until_the_slow_stage_writes("sigint");
    let status = std::process::Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(status.success());
    let r = stance_e2e::Run::from_output(child.wait_with_output().unwrap());
    assert_eq!(r.code, Some(130), "{r:?}");
    assert!(r.stderr.contains("interrupted everything"), "{r:?}");
    assert_eq!(r.counts(), (5, 0, 0), "{r:?}");
    assert!(!p.path("build/all.txt").exists(), "the interrupted task's partial output is removed");
    let s = p.stance(&["status"]);
    assert!(s.stdout.contains("1 stale, 5 up to date"), "{s:?}");
}

#[test]
fn the_bundled_cohort_is_what_stance_sim_synth_generates() {
    // Subjects and trials draw from their own streams, so the first subject
    // of a one-subject cohort is the bundled S01 byte for byte.
    let p = Project::new("bundled");
    let out = std::process::Command::new(stance_e2e::bin_dir().join("stance-sim"))
        .args(["synth", "--scenario", "drop-landing", "--subjects", "1", "--trials", "3", "--seed", "1", "--no-truth", "--out", "data"])
        .current_dir(&p.dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let repo = stance_e2e::repo_root();
    let fresh = p.snapshot("data");
    assert_eq!(fresh.len(), 6, "cohort.csv and 5 recordings");
    for (name, bytes) in &fresh {
        if name == "cohort.csv" {
            continue;
        }
        let bundled = std::fs::read(repo.join("data").join(name)).unwrap_or_default();
        assert!(
            *bytes == bundled,
            "data/{name} differs from `stance-sim synth --scenario drop-landing --subjects 12 --trials 3 --seed 1 --no-truth --out data`; regenerate it"
        );
    }
    let manifest = std::fs::read_to_string(repo.join("data/cohort.csv")).unwrap();
    assert!(
        manifest.starts_with(
            "# SYNTHETIC cohort generated by `stance-sim synth --scenario drop-landing --subjects 12 --trials 3 --seed 1 --no-truth`"
        ),
        "{manifest}"
    );
    for line in p.read("data/cohort.csv").lines().skip(1) {
        assert!(manifest.lines().any(|l| l == line), "data/cohort.csv lacks `{line}`");
    }
    assert_eq!(manifest.lines().filter(|l| l.contains(",dynamic,")).count(), 36);
}

#[test]
fn the_docs_hold_the_current_schema_reference() {
    let readme = std::fs::read_to_string(stance_e2e::repo_root().join("docs/schemas.md")).unwrap();
    let begin = "<!-- schemas:begin (generated by `stance schemas`) -->\n";
    let end = "<!-- schemas:end -->";
    let start = readme.find(begin).expect("docs/schemas.md has the schema markers") + begin.len();
    let stop = readme.find(end).expect("docs/schemas.md has the end marker");
    assert!(
        readme[start..stop] == stance_table::schema::reference_markdown(),
        "docs/schemas.md is stale: regenerate its schema section with `stance schemas`"
    );
}

#[test]
fn a_manifest_edit_reaches_the_tasks_that_read_the_manifest() {
    let p = demo_project("manifest", 3, 1);
    assert_eq!(p.stance(&["run"]).counts().2, 0);
    let groups = |p: &Project| -> Vec<(String, i64)> {
        let t = stance_table::read_table(&p.path("out/stats/compare_group.parquet")).unwrap();
        let (var, group, n) = (t.str("variable").unwrap(), t.str("group").unwrap(), t.i64("n").unwrap());
        (0..t.num_rows()).filter(|&i| var.value(i) == "pvgrf_n_kg").map(|i| (group.value(i).to_string(), n.value(i))).collect()
    };
    let before = groups(&p);
    // Move S01 to the other group (every one of its rows).
    let manifest = p.read("data/cohort.csv");
    let s01_group = manifest.lines().find(|l| l.starts_with("S01,")).unwrap().split(',').nth(7).unwrap().to_string();
    let other = if s01_group == "soft" { "stiff" } else { "soft" };
    let edited: String = manifest
        .lines()
        .map(|l| if l.starts_with("S01,") { l.replace(&format!(",{s01_group},"), &format!(",{other},")) } else { l.to_string() })
        .collect::<Vec<_>>()
        .join("\n")
        + "\n";
    assert_ne!(edited, manifest);
    p.write("data/cohort.csv", &edited);
    let s = p.stance(&["status"]);
    assert!(s.stdout.contains("stale       compare") && s.stdout.contains("manifest column `group` changed for S01"), "{s:?}");
    assert!(s.stdout.contains("stale       report"), "{s:?}");
    let r = p.stance(&["run"]);
    assert_eq!(r.code, Some(0), "{r:?}");
    assert!(r.ran().contains(&"compare".to_string()) && r.ran().contains(&"report".to_string()), "{r:?}");
    let after = groups(&p);
    let n = |g: &[(String, i64)], name: &str| g.iter().find(|x| x.0 == name).map_or(0, |x| x.1);
    assert_eq!(n(&after, &s01_group), n(&before, &s01_group) - 1, "{before:?} → {after:?}");
    assert_eq!(n(&after, other), n(&before, other) + 1, "{before:?} → {after:?}");
    // A comment changes the file the report reads (its SYNTHETIC marker), not the rows.
    p.write("data/cohort.csv", &format!("# a new comment\n{edited}"));
    let s = p.stance(&["status"]);
    assert!(s.stdout.contains("stale       report") && s.stdout.contains("input `{manifest}` (data/cohort.csv) changed"), "{s:?}");
    assert!(s.stdout.contains("up to date  describe_cohort"), "a stage that does not read the manifest stays: {s:?}");
}

#[test]
fn two_runs_against_a_stale_lock_never_both_run() {
    let p = script_project("lock");
    p.write("in/b.txt", "raw b ok\n");
    p.write(
        "pipeline.toml",
        &SCRIPT_PIPELINE
            .replace("[\"./gather.sh\", \"{out.all}\", \"{in.subjects}\"]", "[\"./slow.sh\", \"{out.all}\", \"{in.subjects}\"]"),
    );
    // A lock left by a run that was killed (its pid long gone).
    p.write("build/.stance/lock", "999999");
    let start = || {
        std::process::Command::new(stance_e2e::stance_bin())
            .args(["run", "-j", "1"])
            .current_dir(&p.dir)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap()
    };
    let (mut a, mut b) = (start(), start());
    // The one that got the lock reaches the slow stage; the other gives up at once.
    let started = p.path("build/all.txt.started");
    let t0 = std::time::Instant::now();
    while !started.exists() {
        assert!(t0.elapsed().as_secs() < 60, "neither run reached the slow stage");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let finished: Vec<(bool, String)> = [&mut a, &mut b]
        .into_iter()
        .map(|c| {
            let t0 = std::time::Instant::now();
            loop {
                if let Some(status) = c.try_wait().unwrap() {
                    let mut err = String::new();
                    use std::io::Read;
                    c.stderr.take().unwrap().read_to_string(&mut err).unwrap();
                    return (status.success(), err);
                }
                if t0.elapsed().as_secs() >= 2 {
                    return (true, "still running".to_string());
                }
                std::thread::sleep(std::time::Duration::from_millis(20));
            }
        })
        .collect();
    let refused: Vec<&(bool, String)> = finished.iter().filter(|(ok, err)| !ok && err.contains("another stance process")).collect();
    assert_eq!(refused.len(), 1, "exactly one run is refused the lock: {finished:?}");
    assert_eq!(finished.iter().filter(|(_, e)| e == "still running").count(), 1, "{finished:?}");
    for c in [&mut a, &mut b] {
        let _ = c.kill();
        let _ = c.wait();
    }
}

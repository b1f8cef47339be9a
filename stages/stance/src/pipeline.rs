//! `pipeline.toml`: the declarative description of a pipeline.
//!
//! ```toml
//! [pipeline]
//! output_dir = "out"                 # outputs and the run state (.stance/) live here
//!
//! [cohort]
//! manifest = "data/cohort.csv"       # subject, trial, file, sex, mass_kg, height_m, age_y, ...
//!
//! [stages.filter_kinetics]
//! for_each = "trial"                 # "trial" | "subject" | "cohort"
//! command  = ["stance-filter", "{in.forces}", "--out", "{out.forces}", "--lowpass", "{param.cutoff_hz}"]
//! inputs   = { forces = "data/{file}" }
//! outputs  = { forces = "{out_dir}/filtered/{subject}_{trial}_forces.parquet" }
//! params   = { cutoff_hz = 20.0 }
//!
//! [stages.describe]
//! for_each = "cohort"
//! command  = ["stance-stats", "describe", "{in.tables}", "--out", "{out.table}"]
//! inputs   = { tables = "@filter_kinetics.forces" }   # every trial's output: a gather
//! outputs  = { table = "{out_dir}/describe.parquet" }
//! ```
//!
//! This module only parses and checks the file's shape; [`crate::graph`]
//! expands stages into tasks and checks placeholders, references and paths.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use serde::Deserialize;

/// How a stage fans out over the cohort.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ForEach {
    /// One task per manifest row.
    Trial,
    /// One task per subject, over that subject's trials.
    Subject,
    /// One task over the whole cohort (a gather).
    Cohort,
}

impl ForEach {
    pub fn name(self) -> &'static str {
        match self {
            ForEach::Trial => "trial",
            ForEach::Subject => "subject",
            ForEach::Cohort => "cohort",
        }
    }
}

/// One input or output entry: a single path template or a list of them.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
pub enum PathSpec {
    One(String),
    Many(Vec<String>),
}

impl PathSpec {
    pub fn templates(&self) -> Vec<&str> {
        match self {
            PathSpec::One(s) => vec![s.as_str()],
            PathSpec::Many(v) => v.iter().map(String::as_str).collect(),
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StageSpec {
    /// What the stage does, shown by `stance status` and in `stance dag`.
    #[serde(default)]
    pub description: Option<String>,
    pub for_each: ForEach,
    /// Program and arguments, no shell: `["stance-filter", "{in.x}", ...]`.
    pub command: Vec<String>,
    #[serde(default)]
    pub inputs: BTreeMap<String, PathSpec>,
    pub outputs: BTreeMap<String, PathSpec>,
    #[serde(default)]
    pub params: toml::Table,
    /// Only the manifest rows whose columns have these values (a value or a
    /// list of values), e.g. `only = { kind = "dynamic" }`.
    #[serde(default)]
    pub only: BTreeMap<String, PathSpec>,
}

impl StageSpec {
    /// Whether a manifest row takes part in this stage.
    pub fn includes(&self, row: &crate::cohort::Row) -> bool {
        self.only.iter().all(|(column, allowed)| row.get(column).is_some_and(|v| allowed.templates().contains(&v)))
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PipelineSection {
    #[serde(default)]
    pub name: Option<String>,
    #[serde(default = "default_output_dir")]
    pub output_dir: String,
}

fn default_output_dir() -> String {
    "out".into()
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CohortSection {
    pub manifest: String,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPipeline {
    #[serde(default)]
    pipeline: Option<PipelineSection>,
    cohort: CohortSection,
    #[serde(default)]
    stages: BTreeMap<String, StageSpec>,
}

/// A parsed pipeline. Stage order is by name (a `BTreeMap`): declaration
/// order in the file has no meaning, so reordering the file changes nothing.
#[derive(Debug, Clone)]
pub struct Pipeline {
    /// The file it was read from.
    pub path: PathBuf,
    /// Folder holding pipeline.toml; relative paths are relative to it and
    /// tasks run with it as their working directory.
    pub root: PathBuf,
    pub name: String,
    pub output_dir: String,
    pub manifest: String,
    pub stages: BTreeMap<String, StageSpec>,
}

impl Pipeline {
    pub fn load(path: &Path) -> Result<Pipeline> {
        let text = std::fs::read_to_string(path).with_context(|| format!("cannot read pipeline file {}", path.display()))?;
        Self::parse(&text, path)
    }

    pub fn parse(text: &str, path: &Path) -> Result<Pipeline> {
        let raw: RawPipeline = toml::from_str(text).with_context(|| format!("{}: invalid pipeline", path.display()))?;
        let root = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let section = raw.pipeline.unwrap_or(PipelineSection { name: None, output_dir: default_output_dir() });
        for (name, stage) in &raw.stages {
            if !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-') {
                bail!("{}: stage `{name}`: names may hold only letters, digits, `_` and `-`", path.display());
            }
            if stage.command.is_empty() {
                bail!("{}: stage `{name}`: key `command` is empty", path.display());
            }
            if stage.outputs.is_empty() {
                bail!("{}: stage `{name}`: key `outputs` is empty; a stage must declare what it writes", path.display());
            }
            for (key, value) in &stage.params {
                if value.is_table() {
                    bail!("{}: stage `{name}`: param `{key}` is a table; params are scalars or arrays", path.display());
                }
            }
        }
        Ok(Pipeline {
            path: path.to_path_buf(),
            root,
            name: section.name.unwrap_or_else(|| "pipeline".into()),
            output_dir: section.output_dir,
            manifest: raw.cohort.manifest,
            stages: raw.stages,
        })
    }

    pub fn output_dir_path(&self) -> PathBuf {
        self.root.join(&self.output_dir)
    }

    /// Where run state (task records, logs, hash cache) lives: beside the outputs.
    pub fn state_dir(&self) -> PathBuf {
        self.output_dir_path().join(".stance")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_unknown_keys_and_empty_commands() {
        let p = Path::new("pipeline.toml");
        let e = Pipeline::parse("[cohort]\nmanifest='m.csv'\n[stages.a]\nfor_each='trial'\ncommand=['x']\noutputs={o='a'}\nbogus=1\n", p)
            .unwrap_err();
        assert!(format!("{e:#}").contains("bogus"), "{e:#}");
        let e = Pipeline::parse("[cohort]\nmanifest='m.csv'\n[stages.a]\nfor_each='trial'\ncommand=[]\noutputs={o='a'}\n", p).unwrap_err();
        assert!(format!("{e:#}").contains("stage `a`: key `command`"), "{e:#}");
        let e = Pipeline::parse("[cohort]\nmanifest='m.csv'\n[stages.a]\nfor_each='sometimes'\ncommand=['x']\noutputs={o='a'}\n", p)
            .unwrap_err();
        assert!(format!("{e:#}").contains("for_each"), "{e:#}");
    }
}

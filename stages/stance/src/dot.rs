//! The task graph (or the stage graph) as Graphviz DOT.

use std::collections::BTreeSet;
use std::fmt::Write;

use crate::graph::Graph;
use crate::pipeline::Pipeline;

fn quote(s: &str) -> String {
    format!("\"{}\"", s.replace('\\', "\\\\").replace('"', "\\\""))
}

/// Every task as a node, every dependency as an edge; tasks of one stage
/// share a cluster.
pub fn tasks(graph: &Graph) -> String {
    let mut out = String::from("digraph stance {\n  rankdir=LR;\n  node [shape=box, fontname=\"Helvetica\"];\n");
    let stages: BTreeSet<&str> = graph.tasks.iter().map(|t| t.stage.as_str()).collect();
    for (k, stage) in stages.iter().enumerate() {
        let _ = writeln!(out, "  subgraph cluster_{k} {{\n    label={};", quote(stage));
        for t in graph.tasks.iter().filter(|t| t.stage == *stage) {
            let _ = writeln!(out, "    {};", quote(&t.id));
        }
        out.push_str("  }\n");
    }
    for &i in &graph.order {
        let t = &graph.tasks[i];
        for &d in &t.deps {
            let _ = writeln!(out, "  {} -> {};", quote(&graph.tasks[d].id), quote(&t.id));
        }
    }
    out.push_str("}\n");
    out
}

/// One node per stage (labelled with its fan-out), one edge per stage pair.
pub fn stages(pipeline: &Pipeline, graph: &Graph) -> String {
    let mut out = String::from("digraph stance {\n  rankdir=LR;\n  node [shape=box, fontname=\"Helvetica\"];\n");
    for (name, spec) in &pipeline.stages {
        let label = format!("{name}\\nfor each {}", spec.for_each.name());
        let _ = writeln!(out, "  {} [label=\"{}\"];", quote(name), label);
    }
    let mut edges = BTreeSet::new();
    for t in &graph.tasks {
        for &d in &t.deps {
            edges.insert((graph.tasks[d].stage.clone(), t.stage.clone()));
        }
    }
    for (a, b) in edges {
        let _ = writeln!(out, "  {} -> {};", quote(&a), quote(&b));
    }
    out.push_str("}\n");
    out
}

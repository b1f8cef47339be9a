//! ARCHITECTURE.md's code map matches the tree: every crate under `stages/`
//! has a section (`### \`stages/NAME\``) and appears in the map's tree, every
//! module file of its `src/` is named in its section, and every module a
//! section names exists — so a crate or module added, moved or removed
//! without the map fails here.

use std::collections::BTreeSet;

fn sections(text: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    for part in text.split("\n### ").skip(1) {
        let (head, body) = part.split_once('\n').unwrap_or((part, ""));
        if let Some(rest) = head.strip_prefix("`stages/") {
            let names: Vec<&str> = rest.split("`, `stages/").collect();
            for name in names {
                let name = name.split('`').next().unwrap_or_default();
                out.push((name.to_string(), format!("{head}\n{body}")));
            }
        }
    }
    out
}

#[test]
fn the_code_map_names_every_crate_and_module() {
    let root = stance_e2e::repo_root();
    let map = std::fs::read_to_string(root.join("ARCHITECTURE.md")).unwrap();
    let tree_end = map.find("\n### ").unwrap_or(map.len());
    let tree = &map[..tree_end];
    let sections = sections(&map);
    let mut crates = BTreeSet::new();
    let mut problems = Vec::new();
    for entry in std::fs::read_dir(root.join("stages")).unwrap() {
        let dir = entry.unwrap().path();
        if !dir.join("Cargo.toml").exists() {
            continue;
        }
        let name = dir.file_name().unwrap().to_string_lossy().to_string();
        crates.insert(name.clone());
        if !tree.contains(&format!("  {name}/")) {
            problems.push(format!("stages/{name}: not in the code map's tree"));
        }
        let Some((_, body)) = sections.iter().find(|(n, _)| *n == name) else {
            problems.push(format!("stages/{name}: no `### \\`stages/{name}\\`` section"));
            continue;
        };
        for file in std::fs::read_dir(dir.join("src")).unwrap() {
            let file = file.unwrap().file_name().to_string_lossy().to_string();
            if file.ends_with(".rs") && file != "lib.rs" && file != "main.rs" && !body.contains(&format!("`{file}`")) {
                problems.push(format!("stages/{name}/src/{file}: not named in its section"));
            }
        }
        // Modules the section names must exist.
        for word in body.split('`').skip(1).step_by(2) {
            if word.ends_with(".rs")
                && !word.contains('/')
                && !dir.join("src").join(word).exists()
                && !dir.join("benches").join(word).exists()
                && !dir.join("tests").join(word).exists()
            {
                problems.push(format!("stages/{name}: its section names `{word}`, which is not in the crate"));
            }
        }
    }
    for (name, _) in &sections {
        if !crates.contains(name) {
            problems.push(format!("ARCHITECTURE.md has a section for stages/{name}, which does not exist"));
        }
    }
    assert!(problems.is_empty(), "ARCHITECTURE.md's code map is out of date:\n  {}", problems.join("\n  "));
}

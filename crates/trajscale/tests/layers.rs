//! The core's layers look only down: every `crate::…` path in a source file names a module of
//! its own layer or of one below (never a root re-export, which would hide where a name lives).
//! Layers, bottom up: algorithm → models → controllers → reference sources → simulation → presets.

use std::path::{Path, PathBuf};

/// Top-level modules of `src/` by layer, bottom up.
const LAYERS: &[(&str, &[&str])] = &[
    (
        "algorithm",
        &[
            "error",
            "governor",
            "metric",
            "nearest",
            "path",
            "rate_profile",
            "speed_aware",
            "time_scaler",
            "tracking",
            "whole",
        ],
    ),
    ("models", &["robot"]),
    ("controllers", &["controller"]),
    ("reference sources", &["source"]),
    ("simulation", &["sim"]),
    ("presets", &["presets"]),
];

fn layer_of(module: &str) -> Option<usize> {
    LAYERS.iter().position(|(_, modules)| modules.contains(&module))
}

/// The identifiers right after each `crate::` in the code (comments skipped), with grouped
/// imports `crate::{a, b::c}` giving `a` and `b`.
fn crate_paths(source: &str) -> Vec<String> {
    let mut out = Vec::new();
    for line in source.lines() {
        let code = line.split("//").next().unwrap_or("");
        let mut rest = code;
        while let Some(at) = rest.find("crate::") {
            let preceded_by_ident =
                rest[..at].chars().next_back().is_some_and(|c| c.is_alphanumeric() || c == '_' || c == '$');
            rest = &rest[at + "crate::".len()..];
            if preceded_by_ident {
                continue;
            }
            if let Some(group) = rest.strip_prefix('{') {
                out.extend(group_heads(group));
            } else {
                out.push(ident(rest));
            }
        }
    }
    out
}

/// The first identifier of each top-level item of a `{…}` group (the text after the `{`).
fn group_heads(group: &str) -> Vec<String> {
    let (mut depth, mut heads, mut start) = (0usize, Vec::new(), true);
    for (i, c) in group.char_indices() {
        match c {
            '{' => depth += 1,
            '}' if depth == 0 => break,
            '}' => depth -= 1,
            ',' if depth == 0 => start = true,
            c if start && (c.is_alphanumeric() || c == '_') => {
                heads.push(ident(&group[i..]));
                start = false;
            }
            _ => {}
        }
    }
    heads
}

fn ident(text: &str) -> String {
    text.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect()
}

/// Every violation in one file of `module`'s layer.
fn violations(file: &str, module: &str, source: &str) -> Vec<String> {
    let Some(own) = layer_of(module) else {
        return vec![format!("{file}: module `{module}` is in no layer (add it to LAYERS)")];
    };
    crate_paths(source)
        .into_iter()
        .filter_map(|target| match layer_of(&target) {
            Some(layer) if layer <= own => None,
            Some(layer) => Some(format!(
                "{file}: the {} layer uses `crate::{target}` of the {} layer above it",
                LAYERS[own].0, LAYERS[layer].0
            )),
            None => Some(format!("{file}: `crate::{target}` is not a module path (name the module it lives in)")),
        })
        .collect()
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("read src") {
        let path = entry.expect("dir entry").path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn no_module_imports_a_layer_above_it() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    let mut found = Vec::new();
    let mut checked = 0;
    for path in &files {
        let relative = path.strip_prefix(&src).expect("under src");
        if relative == Path::new("lib.rs") {
            continue; // The root declares the modules and re-exports them flat.
        }
        let first = relative.components().next().expect("a component").as_os_str().to_string_lossy();
        let module = first.trim_end_matches(".rs");
        let source = std::fs::read_to_string(path).expect("read a source file");
        found.extend(violations(&relative.display().to_string(), module, &source));
        checked += 1;
    }
    assert!(checked >= 20, "only {checked} source files found under {}", src.display());
    assert!(found.is_empty(), "layering violations:\n{}", found.join("\n"));
}

#[test]
fn the_check_sees_upward_imports_and_root_paths() {
    let bad =
        "use crate::sim::Trace;\nuse crate::{error::Result, presets::PaperTask};\nlet x = crate::Trace::default();";
    let found = violations("source/x.rs", "source", bad);
    assert_eq!(found.len(), 3, "{found:?}");
    assert!(
        found[0].contains("crate::sim") && found[1].contains("crate::presets") && found[2].contains("crate::Trace")
    );
    let fine = "use crate::robot::Dynamics;\nuse crate::{error::{Error, Result}, path::Path};\n/// [`crate::sim::Trace`]\n// crate::presets in a comment";
    assert_eq!(violations("source/x.rs", "source", fine), Vec::<String>::new());
    assert_eq!(violations("new/x.rs", "new", "").len(), 1, "an unknown module is reported");
}

/// The top-level modules of the crate at `crates/<name>/src` and, for each, the top-level modules
/// its files name through `crate::` (the root file, which declares them all, left out).
fn module_graph(name: &str) -> std::collections::BTreeMap<String, std::collections::BTreeSet<String>> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(name).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut graph = std::collections::BTreeMap::<String, std::collections::BTreeSet<String>>::new();
    for path in &files {
        let relative = path.strip_prefix(&src).expect("under src");
        if relative == Path::new("lib.rs") {
            continue;
        }
        let first = relative.components().next().expect("a component").as_os_str().to_string_lossy();
        let module = first.trim_end_matches(".rs").to_string();
        let source = std::fs::read_to_string(path).expect("read a source file");
        let uses = graph.entry(module.clone()).or_default();
        uses.extend(crate_paths(&source).into_iter().filter(|target| *target != module));
    }
    graph
}

/// A cycle of `graph` (`a → b → … → a`), if it has one.
fn cycle(graph: &std::collections::BTreeMap<String, std::collections::BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        node: &str,
        graph: &std::collections::BTreeMap<String, std::collections::BTreeSet<String>>,
        stack: &mut Vec<String>,
        done: &mut std::collections::BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(at) = stack.iter().position(|n| n == node) {
            let mut found = stack[at..].to_vec();
            found.push(node.to_string());
            return Some(found);
        }
        if done.contains(node) {
            return None;
        }
        stack.push(node.to_string());
        for next in graph.get(node).into_iter().flatten() {
            if let Some(found) = visit(next, graph, stack, done) {
                return Some(found);
            }
        }
        stack.pop();
        done.insert(node.to_string());
        None
    }
    let mut done = std::collections::BTreeSet::new();
    graph.keys().find_map(|node| visit(node, graph, &mut Vec::new(), &mut done))
}

/// Fails naming the first cycle among the top-level modules of crate `name`.
fn assert_no_module_cycle(name: &str) {
    let graph = module_graph(name);
    assert!(graph.len() >= 4, "{name}: only {} modules found", graph.len());
    if let Some(found) = cycle(&graph) {
        panic!("{name}: the modules import each other in a cycle: {}", found.join(" → "));
    }
}

#[test]
fn the_core_the_scenario_crate_and_the_python_bindings_have_no_module_import_cycles() {
    for name in ["trajscale", "trajscale-scenario", "trajscale-py"] {
        assert_no_module_cycle(name);
    }
}

#[test]
fn the_c_bindings_have_no_module_import_cycles() {
    assert_no_module_cycle("trajscale-c");
}

#[test]
fn the_cycle_check_finds_a_cycle() {
    let edges = [("scaler", "governor"), ("governor", "tracking"), ("tracking", "scaler"), ("tracking", "errors")];
    let mut graph = std::collections::BTreeMap::<String, std::collections::BTreeSet<String>>::new();
    for (a, b) in edges {
        graph.entry(a.into()).or_default().insert(b.into());
    }
    let found = cycle(&graph).expect("a cycle");
    assert_eq!(found.first(), found.last());
    assert_eq!(found.len(), 4, "{found:?}");
    graph.get_mut("tracking").map(|uses| uses.remove("scaler"));
    assert_eq!(cycle(&graph), None);
}

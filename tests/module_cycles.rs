//! The module graph of each crate has no cycle (issue 30): an edge runs from a top-level module
//! to every top-level module it names through `crate::` paths, a name the crate root re-exports
//! (`pub use m::{A, B}` in lib.rs) counting as its module, so that a cycle hidden behind the
//! facade's re-exports is found too. Modules are a crate's `src/x.rs` or `src/x/`; the crate root
//! and a binary's main.rs are not modules of the graph, and unit tests are left out.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

/// Every `.rs` file under `dir`.
fn sources(dir: &Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    for entry in fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            files.extend(sources(&path));
        } else if path.extension().is_some_and(|e| e == "rs") {
            files.push(path);
        }
    }
    files
}

/// The top-level module a file of `src` belongs to; `None` for the crate root and main.rs.
fn module_of(src: &Path, file: &Path) -> Option<String> {
    let relative = file.strip_prefix(src).unwrap();
    let first = relative
        .components()
        .next()?
        .as_os_str()
        .to_str()?
        .to_owned();
    let name = first.strip_suffix(".rs").unwrap_or(&first).to_owned();
    (name != "lib" && name != "main").then_some(name)
}

/// The code of `text` without comments (line comments, doc comments, block comments) and without
/// its unit tests (from `#[cfg(test)]` on: the project keeps them at the end of the file), which may
/// use any module of the crate.
fn code(text: &str) -> String {
    let text = text.split("#[cfg(test)]").next().unwrap_or_default();
    let mut out = String::new();
    let mut rest = text;
    while let Some(start) = rest.find("//").into_iter().chain(rest.find("/*")).min() {
        out.push_str(&rest[..start]);
        rest = if rest[start..].starts_with("//") {
            &rest[start + rest[start..].find('\n').unwrap_or(rest.len() - start)..]
        } else {
            &rest[start
                + rest[start..]
                    .find("*/")
                    .map_or(rest.len() - start, |e| e + 2)..]
        };
    }
    out.push_str(rest);
    out
}

/// The first path segments after each `crate::` in `code`, braces expanded one level
/// (`crate::{a, b::c}` gives a and b).
fn crate_paths(code: &str) -> Vec<String> {
    let ident = |s: &str| -> String {
        s.chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect()
    };
    let mut names = Vec::new();
    for (i, _) in code.match_indices("crate::") {
        let before = code[..i].chars().last();
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == '$') {
            continue;
        }
        let after = &code[i + "crate::".len()..];
        if let Some(group) = after.strip_prefix('{') {
            let end = group.find('}').unwrap_or(group.len());
            names.extend(group[..end].split(',').map(|s| ident(s.trim())));
        } else {
            names.push(ident(after));
        }
    }
    names.retain(|n| !n.is_empty() && n != "self");
    names
}

/// The crate root's re-exports: name -> the top-level module it comes from.
fn re_exports(root: &str) -> BTreeMap<String, String> {
    let mut map = BTreeMap::new();
    for statement in code(root).split(';') {
        let Some(path) = statement.trim().strip_prefix("pub use ") else {
            continue;
        };
        let Some((module, rest)) = path.split_once("::") else {
            continue;
        };
        let rest = rest.trim().trim_start_matches('{').trim_end_matches('}');
        for name in rest.split(',') {
            let name = name.rsplit("::").next().unwrap().trim();
            let name = name.rsplit(" as ").next().unwrap().trim();
            map.insert(name.to_owned(), module.trim().to_owned());
        }
    }
    map
}

/// The cycles of a crate's module graph, each as its strongly connected set of modules.
fn cycles(src: &Path) -> Vec<BTreeSet<String>> {
    let root = ["lib.rs", "main.rs"]
        .iter()
        .map(|f| src.join(f))
        .find(|p| p.exists())
        .unwrap();
    let exports = re_exports(&fs::read_to_string(&root).unwrap());
    let mut edges: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let files = sources(src);
    let modules: BTreeSet<String> = files.iter().filter_map(|f| module_of(src, f)).collect();
    for file in &files {
        let Some(from) = module_of(src, file) else {
            continue;
        };
        for name in crate_paths(&code(&fs::read_to_string(file).unwrap())) {
            let to = if modules.contains(&name) {
                Some(name)
            } else {
                exports.get(&name).cloned()
            };
            if let Some(to) = to.filter(|to| *to != from) {
                edges.entry(from.clone()).or_default().insert(to);
            }
        }
    }
    // Strongly connected components by reachability (the graphs have a few dozen nodes).
    let reach = |start: &String| -> BTreeSet<String> {
        let mut seen = BTreeSet::new();
        let mut stack = vec![start.clone()];
        while let Some(node) = stack.pop() {
            for next in edges.get(&node).into_iter().flatten() {
                if seen.insert(next.clone()) {
                    stack.push(next.clone());
                }
            }
        }
        seen
    };
    let reachable: BTreeMap<&String, BTreeSet<String>> =
        modules.iter().map(|m| (m, reach(m))).collect();
    let mut components: Vec<BTreeSet<String>> = Vec::new();
    for m in &modules {
        if !reachable[m].contains(m) || components.iter().any(|c| c.contains(m)) {
            continue;
        }
        let component = modules
            .iter()
            .filter(|n| reachable[m].contains(*n) && reachable[n].contains(m))
            .cloned()
            .collect();
        components.push(component);
    }
    components
}

#[test]
fn no_crate_has_a_cycle_among_its_modules() {
    let crates = Path::new(env!("CARGO_MANIFEST_DIR")).join("crates");
    let mut found = Vec::new();
    for entry in fs::read_dir(&crates).unwrap() {
        let src = entry.unwrap().path().join("src");
        if src.is_dir() {
            for cycle in cycles(&src) {
                found.push(format!("{}: {cycle:?}", src.display()));
            }
        }
    }
    assert!(found.is_empty(), "module cycles:\n{}", found.join("\n"));
}

/// The scan finds a cycle, one hidden behind a re-export, and none in a layered crate.
#[test]
fn the_scan_finds_cycles_through_re_exports() {
    let dir = std::env::temp_dir().join(format!("siloflow-cycles-{}", std::process::id()));
    let src = dir.join("src");
    fs::create_dir_all(src.join("b")).unwrap();
    fs::write(
        src.join("lib.rs"),
        "mod a;\nmod b;\nmod c;\npub use b::{Thing, other::Other};\n",
    )
    .unwrap();
    fs::write(
        src.join("a.rs"),
        "use crate::Thing; // crate::c in a comment\n",
    )
    .unwrap();
    fs::write(
        src.join("b").join("mod.rs"),
        "pub struct Thing;\nfn f() { crate::c::g(); }\n",
    )
    .unwrap();
    fs::write(
        src.join("c.rs"),
        "pub fn g() {}\n#[cfg(test)]\nmod tests { use crate::a; }\n",
    )
    .unwrap();
    assert!(cycles(&src).is_empty());
    fs::write(src.join("c.rs"), "pub fn g() { let _ = crate::a::X; }\n").unwrap();
    fs::write(
        src.join("a.rs"),
        "use crate::Thing;\npub const X: u8 = 0;\n",
    )
    .unwrap();
    let found = cycles(&src);
    let expected: BTreeSet<String> = ["a", "b", "c"].iter().map(|s| s.to_string()).collect();
    assert_eq!(found, vec![expected]);
    fs::remove_dir_all(&dir).unwrap();
}

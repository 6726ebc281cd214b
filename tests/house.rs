//! The house rules of the workspace's source, read from the files themselves:
//!
//! - No import cycle: at every level of each crate's module tree, the sibling modules (each
//!   with all it holds) use one another in one direction only, directly or through others. A module and its own
//!   submodules are one unit (a folder's `mod.rs` and its files); two siblings that use each
//!   other (`ensemble.rs` and `slurm.rs` once did) are a cycle. Crates themselves cannot form
//!   one: Cargo refuses it.
//! - No function longer than [`LONGEST`] lines outside the pair kernel, whose stages share
//!   one loop's registers ([`ALLOWED`] names each exception and why); test code aside.
//!
//! The reading is textual (paths written `crate::`, `super::`, `self::` or a child module's
//! name), so a rule can only fail on what the text says: there is no tolerance to state.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The longest a function may be, in lines from its signature to its closing brace.
const LONGEST: usize = 60;

/// Functions allowed to be longer, with the reason.
const ALLOWED: &[(&str, &str, &str)] = &[
    (
        "crates/dem/src/world/pairs.rs",
        "compute_batch",
        "the pair kernel: gathers, geometry, law and scatter of one lane vector in one loop body, so that its values stay in registers",
    ),
    (
        "crates/dem/src/world/pairs.rs",
        "compute_in",
        "the pair kernel's block loop around compute_batch, with the remainder lanes",
    ),
];

/// The workspace's root.
fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Every `.rs` file below `dir`.
fn sources(dir: &Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                files.push(path);
            }
        }
    }
    files.sort();
    files
}

/// A module path, the crate's root being empty.
type Module = Vec<String>;

/// The module trees of a crate's `src`: each root file (`lib.rs`, `main.rs`, `bin/*.rs`) with
/// the files it reaches through `mod` declarations, as module path → file.
fn module_trees(src: &Path) -> Vec<BTreeMap<Module, PathBuf>> {
    let mut roots: Vec<PathBuf> = ["lib.rs", "main.rs"].iter().map(|f| src.join(f)).collect();
    if let Ok(bins) = std::fs::read_dir(src.join("bin")) {
        roots.extend(bins.map(|e| e.unwrap().path()));
    }
    roots
        .into_iter()
        .filter(|r| r.is_file())
        .map(|root| {
            let mut tree = BTreeMap::new();
            let mut stack = vec![(Vec::new(), root)];
            while let Some((module, file)) = stack.pop() {
                let dir = if module.is_empty() || file.ends_with("mod.rs") {
                    file.parent().unwrap().to_path_buf()
                } else {
                    file.with_extension("")
                };
                for child in declared_modules(&std::fs::read_to_string(&file).unwrap()) {
                    let candidates = [dir.join(format!("{child}.rs")), dir.join(&child).join("mod.rs")];
                    if let Some(path) = candidates.into_iter().find(|p| p.is_file()) {
                        let mut m = module.clone();
                        m.push(child);
                        stack.push((m, path));
                    }
                }
                tree.insert(module, file);
            }
            tree
        })
        .collect()
}

/// The modules a file declares in files of their own (`mod x;`, `pub mod x;`).
fn declared_modules(text: &str) -> Vec<String> {
    text.lines()
        .filter_map(|l| {
            let l = l.trim();
            let rest = l.strip_prefix("pub ").unwrap_or(l);
            let rest = rest.strip_prefix("pub(crate) ").unwrap_or(rest);
            let name = rest.strip_prefix("mod ")?.strip_suffix(';')?;
            Some(name.trim().to_string())
        })
        .collect()
}

/// `text` without its `#[cfg(test)]` modules (a test module's `use super::*` is no import of
/// the program's).
fn without_tests(text: &str) -> String {
    let mut kept = String::new();
    let mut lines = text.lines();
    while let Some(line) = lines.next() {
        if line.trim() == "#[cfg(test)]" {
            let Some(next) = lines.next() else { break };
            if next.trim_start().starts_with("mod ") && next.trim_end().ends_with('{') {
                let indent = next.len() - next.trim_start().len();
                let close = format!("{}}}", " ".repeat(indent));
                for l in lines.by_ref() {
                    if l == close {
                        break;
                    }
                }
                continue;
            }
            kept.push_str(code_of(next));
            kept.push('\n');
            continue;
        }
        kept.push_str(code_of(line));
        kept.push('\n');
    }
    kept
}

/// A line without its comment (a doc link names a path, it does not use it).
fn code_of(line: &str) -> &str {
    match line.find("//") {
        Some(at) if !line[..at].contains('"') => &line[..at],
        _ => line,
    }
}

/// The paths a file's code names: each `use` item expanded (`a::{b, c::d}` gives `a::b` and
/// `a::c::d`), and each `crate::`, `super::` or `self::` path written in the code.
fn named_paths(text: &str) -> Vec<Vec<String>> {
    let mut paths = Vec::new();
    let mut lines = text.lines();
    while let Some(line) = lines.next() {
        let l = line.trim();
        let l = l.strip_prefix("pub ").unwrap_or(l);
        let l = l.strip_prefix("pub(crate) ").unwrap_or(l);
        let Some(tree) = l.strip_prefix("use ") else {
            continue;
        };
        let mut statement = tree.to_string();
        while !statement.trim_end().ends_with(';') {
            let Some(more) = lines.next() else { break };
            statement.push_str(more);
        }
        expand(statement.trim_end().trim_end_matches(';'), &mut Vec::new(), &mut paths);
    }
    let bytes = text.as_bytes();
    for start in ["crate::", "super::", "self::"] {
        for (at, _) in text.match_indices(start) {
            if at > 0 && (bytes[at - 1].is_ascii_alphanumeric() || bytes[at - 1] == b'_' || bytes[at - 1] == b':') {
                continue;
            }
            let path: String = text[at..]
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_' || *c == ':')
                .collect();
            paths.push(path.split("::").filter(|p| !p.is_empty()).map(String::from).collect());
        }
    }
    paths
}

/// Expands one `use` tree into its paths, each after `prefix`.
fn expand(tree: &str, prefix: &mut Vec<String>, out: &mut Vec<Vec<String>>) {
    let tree = tree.trim();
    if let Some(open) = tree.find('{') {
        let head: Vec<String> = tree[..open]
            .split("::")
            .map(str::trim)
            .filter(|p| !p.is_empty())
            .map(String::from)
            .collect();
        let inner = &tree[open + 1..tree.rfind('}').unwrap_or(tree.len())];
        let depth = prefix.len();
        prefix.extend(head);
        let (mut level, mut from) = (0, 0);
        for (i, c) in inner.char_indices() {
            match c {
                '{' => level += 1,
                '}' => level -= 1,
                ',' if level == 0 => {
                    expand(&inner[from..i], prefix, out);
                    from = i + 1;
                }
                _ => {}
            }
        }
        expand(&inner[from..], prefix, out);
        prefix.truncate(depth);
    } else if !tree.is_empty() {
        let item = tree.split(" as ").next().unwrap();
        let mut path = prefix.clone();
        path.extend(
            item.split("::")
                .map(str::trim)
                .filter(|p| !p.is_empty())
                .map(String::from),
        );
        out.push(path);
    }
}

/// The deepest module of `tree` that `path`, named in module `from`, reaches; none for a path
/// into another crate.
fn resolve(tree: &BTreeMap<Module, PathBuf>, from: &Module, path: &[String]) -> Option<Module> {
    let (mut at, rest): (Module, &[String]) = match path.first().map(String::as_str) {
        Some("crate") => (Vec::new(), &path[1..]),
        Some("self") => (from.clone(), &path[1..]),
        Some("super") => {
            let mut m = from.clone();
            let mut rest = path;
            while rest.first().is_some_and(|p| p == "super") {
                m.pop();
                rest = &rest[1..];
            }
            (m, rest)
        }
        Some(first) => {
            let mut child = from.clone();
            child.push(first.to_string());
            if !tree.contains_key(&child) {
                return None;
            }
            (from.clone(), path)
        }
        None => return None,
    };
    for segment in rest {
        let mut next = at.clone();
        next.push(segment.clone());
        if !tree.contains_key(&next) {
            break;
        }
        at = next;
    }
    Some(at)
}

/// The cycles among siblings of `tree`: for each use of module B by module A, the children of
/// their deepest common ancestor that hold A and B, where they differ.
fn sibling_cycles(tree: &BTreeMap<Module, PathBuf>) -> Vec<String> {
    let mut edges: BTreeMap<Module, BTreeSet<(String, String)>> = BTreeMap::new();
    for (module, file) in tree {
        let text = without_tests(&std::fs::read_to_string(file).unwrap());
        for path in named_paths(&text) {
            let Some(target) = resolve(tree, module, &path) else {
                continue;
            };
            let common = module.iter().zip(&target).take_while(|(a, b)| a == b).count();
            if common < module.len() && common < target.len() {
                edges
                    .entry(module[..common].to_vec())
                    .or_default()
                    .insert((module[common].clone(), target[common].clone()));
            }
        }
    }
    let mut cycles = Vec::new();
    for (parent, level) in &edges {
        for (a, b) in level {
            if reaches(level, b, a) {
                cycles.push(format!(
                    "in {}: {a} uses {b}, which leads back to {a}",
                    tree[parent].display()
                ));
            }
        }
    }
    cycles
}

/// Whether `to` is reachable from `from` along `edges`.
fn reaches(edges: &BTreeSet<(String, String)>, from: &str, to: &str) -> bool {
    let mut seen = BTreeSet::new();
    let mut stack = vec![from.to_string()];
    while let Some(m) = stack.pop() {
        if m == to {
            return true;
        }
        if seen.insert(m.clone()) {
            stack.extend(edges.iter().filter(|(a, _)| *a == m).map(|(_, b)| b.clone()));
        }
    }
    false
}

#[test]
fn no_two_sibling_modules_use_each_other() {
    let mut cycles = Vec::new();
    let mut modules = 0;
    for krate in ["dem", "column", "coupling", "workflow"] {
        for tree in module_trees(&root().join("crates").join(krate).join("src")) {
            modules += tree.len();
            cycles.extend(sibling_cycles(&tree));
        }
    }
    assert!(
        modules > 80,
        "only {modules} modules found: the reading of the tree is broken"
    );
    assert!(cycles.is_empty(), "import cycles:\n{}", cycles.join("\n"));
}

/// The control of the cycle rule: two constructed sibling modules that use each other are
/// found, and a parent with its child is not a cycle.
#[test]
fn a_constructed_cycle_is_found() {
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path();
    std::fs::write(src.join("lib.rs"), "pub mod a;\npub mod b;\npub mod c;\n").unwrap();
    std::fs::write(src.join("a.rs"), "use crate::b::Thing;\n").unwrap();
    std::fs::write(src.join("b.rs"), "pub struct Thing;\nfn f() { crate::a::g(); }\n").unwrap();
    std::fs::create_dir(src.join("c")).unwrap();
    std::fs::write(src.join("c/mod.rs"), "pub mod d;\nuse d::{e, f::{g, h}};\n").unwrap();
    std::fs::write(src.join("c/d.rs"), "use super::Both;\n").unwrap();
    let trees = module_trees(src);
    let cycles = sibling_cycles(&trees[0]);
    assert_eq!(cycles.len(), 2, "{cycles:?}");
    assert!(
        cycles.iter().all(|c| c.contains("a uses b") || c.contains("b uses a")),
        "{cycles:?}"
    );
}

/// The files below `src` that are test modules of their own (declared `#[cfg(test)] mod x;`).
fn test_modules(src: &Path) -> BTreeSet<PathBuf> {
    let mut found = BTreeSet::new();
    for file in sources(src) {
        let text = std::fs::read_to_string(&file).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        let dir = if file.ends_with("mod.rs") || file.ends_with("lib.rs") || file.ends_with("main.rs") {
            file.parent().unwrap().to_path_buf()
        } else {
            file.with_extension("")
        };
        for pair in lines.windows(2) {
            if pair[0].trim() == "#[cfg(test)]" {
                for name in declared_modules(pair[1]) {
                    found.insert(dir.join(format!("{name}.rs")));
                    found.insert(dir.join(&name).join("mod.rs"));
                }
            }
        }
    }
    found
}

/// Each function of `text` with its length in lines.
fn function_lengths(text: &str) -> Vec<(String, usize)> {
    let lines: Vec<&str> = text.lines().collect();
    let mut found = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        let trimmed = line.trim_start();
        let signature = trimmed
            .trim_start_matches("pub(crate) ")
            .trim_start_matches("pub(super) ")
            .trim_start_matches("pub ")
            .trim_start_matches("const ")
            .trim_start_matches("unsafe ");
        let Some(rest) = signature.strip_prefix("fn ") else {
            continue;
        };
        let name: String = rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
        let indent = line.len() - trimmed.len();
        let Some(open) =
            (i..lines.len()).find(|&j| lines[j].trim_end().ends_with('{') || lines[j].trim_end().ends_with(';'))
        else {
            continue;
        };
        if lines[open].trim_end().ends_with(';') {
            continue;
        }
        let close = format!("{}}}", " ".repeat(indent));
        if let Some(end) = (open + 1..lines.len()).find(|&j| lines[j] == close) {
            found.push((name, end - i + 1));
        }
    }
    found
}

#[test]
fn no_function_outside_the_pair_kernel_is_longer_than_sixty_lines() {
    let mut long = Vec::new();
    let mut functions = 0;
    for krate in ["dem", "column", "coupling", "workflow"] {
        let src = root().join("crates").join(krate).join("src");
        let tests_only = test_modules(&src);
        for file in sources(&src).into_iter().filter(|f| !tests_only.contains(f)) {
            let text = without_tests(&std::fs::read_to_string(&file).unwrap());
            let rel = file
                .strip_prefix(root())
                .unwrap()
                .to_string_lossy()
                .replace("/../../", "");
            let rel = rel.trim_start_matches("./").to_string();
            for (name, length) in function_lengths(&text) {
                functions += 1;
                let allowed = ALLOWED.iter().any(|(f, n, _)| rel.ends_with(f) && *n == name);
                if length > LONGEST && !allowed {
                    long.push(format!("{rel}: fn {name} is {length} lines"));
                }
            }
        }
    }
    assert!(
        functions > 1000,
        "only {functions} functions found: the reading is broken"
    );
    assert!(
        long.is_empty(),
        "functions over {LONGEST} lines (split them into named stages, or name one in ALLOWED with why):\n{}",
        long.join("\n")
    );
}

/// The control of the length rule: a constructed function of 61 lines is counted as such, a
/// declaration without a body is not a function, and test modules are left out.
#[test]
fn a_constructed_long_function_is_measured() {
    let body: String = (0..59).map(|i| format!("    let x{i} = {i};\n")).collect();
    let text = format!(
        "pub fn long() {{\n{body}}}\nfn short();\n#[cfg(test)]\nmod tests {{\n    fn hidden() {{\n{body}    }}\n}}\n"
    );
    let lengths = function_lengths(&without_tests(&text));
    assert_eq!(lengths, vec![("long".to_string(), 61)]);
}

//! The shape of the house, checked on the source: which file of `src/` imports which, with no
//! circle, and the command line named only where it belongs.
//!
//! A file imports another when it names a path that resolves into it: `use` trees, inline
//! paths (`crate::sim::audit::verdict(..)`, `super::x`, a child module's `x::y`) and, from
//! `main.rs`, `fivebar::…`. A path resolves to the deepest module on it that is a file
//! (`src/a/b.rs` or `src/a/b/mod.rs`); a re-export in a `mod.rs` is an import of the file it
//! re-exports from. Comments, strings and the `#[cfg(test)] mod tests` blocks at the bottom of
//! files are not read: test code may reach into the module it tests from below.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

/// Every `.rs` file under `src/`, by its path relative to `src/`.
fn sources() -> BTreeMap<String, String> {
    fn walk(dir: &Path, root: &Path, out: &mut BTreeMap<String, String>) {
        for e in fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, root, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                let rel = p.strip_prefix(root).unwrap().to_string_lossy().into_owned();
                out.insert(rel, fs::read_to_string(&p).unwrap());
            }
        }
    }
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut out = BTreeMap::new();
    walk(&root, &root, &mut out);
    out
}

/// The module path of a file (`sim/mod.rs` → `[sim]`, `sim/audit.rs` → `[sim, audit]`).
fn module_of(file: &str) -> Vec<String> {
    let mut segs: Vec<String> = file
        .trim_end_matches(".rs")
        .split('/')
        .map(str::to_string)
        .collect();
    if matches!(
        segs.last().map(String::as_str),
        Some("mod" | "lib" | "main")
    ) {
        segs.pop();
    }
    segs
}

/// The file a module path lives in, if it is a file of its own.
fn file_of(module: &[String], files: &BTreeMap<String, String>) -> Option<String> {
    if module.is_empty() {
        return Some("lib.rs".into());
    }
    let base = module.join("/");
    [format!("{base}.rs"), format!("{base}/mod.rs")]
        .into_iter()
        .find(|f| files.contains_key(f))
}

/// The text without comments, string and char literals (replaced by spaces or `""`).
fn strip(text: &str) -> String {
    let c: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    while i < c.len() {
        if c[i] == '/' && c.get(i + 1) == Some(&'/') {
            while i < c.len() && c[i] != '\n' {
                i += 1;
            }
        } else if c[i] == '/' && c.get(i + 1) == Some(&'*') {
            let mut depth = 0;
            while i < c.len() {
                if c[i] == '/' && c.get(i + 1) == Some(&'*') {
                    depth += 1;
                    i += 2;
                } else if c[i] == '*' && c.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
            out.push(' ');
        } else if c[i] == 'r'
            && (c.get(i + 1) == Some(&'"') || c.get(i + 1) == Some(&'#'))
            && (i == 0 || !(c[i - 1].is_alphanumeric() || c[i - 1] == '_'))
        {
            // Raw string r"…" or r#"…"#.
            let mut j = i + 1;
            let mut hashes = 0;
            while c.get(j) == Some(&'#') {
                hashes += 1;
                j += 1;
            }
            if c.get(j) != Some(&'"') {
                out.push(c[i]);
                i += 1;
                continue;
            }
            j += 1;
            loop {
                if j >= c.len() {
                    break;
                }
                if c[j] == '"' && (0..hashes).all(|h| c.get(j + 1 + h) == Some(&'#')) {
                    j += 1 + hashes;
                    break;
                }
                j += 1;
            }
            out.push_str("\"\"");
            i = j;
        } else if c[i] == '"' {
            i += 1;
            while i < c.len() && c[i] != '"' {
                if c[i] == '\\' {
                    i += 1;
                }
                i += 1;
            }
            i += 1;
            out.push_str("\"\"");
        } else if c[i] == '\'' {
            // A char literal ('x', '\n', '\''), or a lifetime ('a).
            if c.get(i + 1) == Some(&'\\') {
                let mut j = i + 2;
                while j < c.len() && c[j] != '\'' {
                    j += 1;
                }
                i = j + 1;
                out.push_str("' '");
            } else if c.get(i + 2) == Some(&'\'') {
                i += 3;
                out.push_str("' '");
            } else {
                out.push('\'');
                i += 1;
            }
        } else {
            out.push(c[i]);
            i += 1;
        }
    }
    out
}

/// The text with `#[cfg(test)] mod NAME { … }` blocks removed.
fn without_test_modules(text: &str) -> String {
    let mut out = text.to_string();
    while let Some(at) = out.find("#[cfg(test)]") {
        let rest = &out[at + "#[cfg(test)]".len()..];
        let trimmed = rest.trim_start();
        let Some(after_mod) = trimmed.strip_prefix("mod ") else {
            // Not a module block (an attribute on an item): drop just the attribute.
            out.replace_range(at..at + "#[cfg(test)]".len(), "");
            continue;
        };
        let start_of_block = out.len() - after_mod.len();
        let Some(open) = out[start_of_block..].find(['{', ';']) else {
            break;
        };
        let open = start_of_block + open;
        if out.as_bytes()[open] == b';' {
            out.replace_range(at..=open, "");
            continue;
        }
        let mut depth = 0;
        let mut end = open;
        for (k, ch) in out[open..].char_indices() {
            match ch {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        end = open + k;
                        break;
                    }
                }
                _ => {}
            }
        }
        out.replace_range(at..=end, "");
    }
    out
}

/// Expand a `use` tree (`a::{b, c::{d, e}}`) into its paths.
fn expand_use(tree: &str) -> Vec<Vec<String>> {
    let tree: String = tree.chars().filter(|c| !c.is_whitespace()).collect();
    fn go(prefix: &[String], t: &str, out: &mut Vec<Vec<String>>) {
        // Split the top level on commas.
        let mut parts = Vec::new();
        let (mut depth, mut start) = (0, 0);
        for (k, ch) in t.char_indices() {
            match ch {
                '{' => depth += 1,
                '}' => depth -= 1,
                ',' if depth == 0 => {
                    parts.push(&t[start..k]);
                    start = k + 1;
                }
                _ => {}
            }
        }
        parts.push(&t[start..]);
        for p in parts.into_iter().filter(|p| !p.is_empty()) {
            if let Some(open) = p.find('{') {
                let head = p[..open].trim_end_matches("::");
                let mut pre = prefix.to_vec();
                pre.extend(
                    head.split("::")
                        .filter(|s| !s.is_empty())
                        .map(str::to_string),
                );
                go(&pre, &p[open + 1..p.len() - 1], out);
            } else {
                let p = p.split(" as ").next().unwrap().split("as").next().unwrap();
                let mut path = prefix.to_vec();
                path.extend(p.split("::").filter(|s| !s.is_empty()).map(str::to_string));
                out.push(path);
            }
        }
    }
    let mut out = Vec::new();
    go(&[], &tree, &mut out);
    out
}

/// The files each file imports.
fn import_graph() -> BTreeMap<String, BTreeSet<String>> {
    let files = sources();
    let mut graph = BTreeMap::new();
    for (file, text) in &files {
        let here = module_of(file);
        let is_main = file == "main.rs";
        let code = without_test_modules(&strip(text));
        let mut paths: Vec<Vec<String>> = Vec::new();
        // `use` statements (their trees), then every inline path.
        let mut rest = code.as_str();
        while let Some(k) = rest.find("use ") {
            let before = rest[..k].chars().last();
            let tail = &rest[k + 4..];
            rest = tail;
            if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
                continue;
            }
            if let Some(end) = tail.find(';') {
                paths.extend(expand_use(&tail[..end]));
            }
        }
        let chars: Vec<char> = code.chars().collect();
        let mut i = 0;
        while i < chars.len() {
            if chars[i].is_alphabetic() || chars[i] == '_' {
                let start = i;
                while i < chars.len() && (chars[i].is_alphanumeric() || chars[i] == '_') {
                    i += 1;
                }
                let prev = if start > 0 { chars[start - 1] } else { ' ' };
                if prev == ':' {
                    continue;
                }
                let mut path = vec![chars[start..i].iter().collect::<String>()];
                while i + 1 < chars.len() && chars[i] == ':' && chars[i + 1] == ':' {
                    let s = i + 2;
                    let mut j = s;
                    while j < chars.len() && (chars[j].is_alphanumeric() || chars[j] == '_') {
                        j += 1;
                    }
                    if j == s {
                        break;
                    }
                    path.push(chars[s..j].iter().collect());
                    i = j;
                }
                if path.len() > 1 {
                    paths.push(path);
                }
            } else {
                i += 1;
            }
        }
        let mut deps = BTreeSet::new();
        for p in paths {
            // The path as a module path from the crate root.
            let abs: Vec<String> = match p[0].as_str() {
                "crate" => p[1..].to_vec(),
                "fivebar" if is_main => p[1..].to_vec(),
                "self" => here.iter().chain(&p[1..]).cloned().collect(),
                "super" => {
                    let mut m = here.clone();
                    let mut k = 0;
                    while p.get(k).map(String::as_str) == Some("super") {
                        m.pop();
                        k += 1;
                    }
                    m.into_iter().chain(p[k..].iter().cloned()).collect()
                }
                first => {
                    // A child module of this one (`audit::verdict` in sim/mod.rs).
                    let mut child = here.clone();
                    child.push(first.to_string());
                    if !is_main && file_of(&child, &files).is_some() && here.len() + 1 > 0 {
                        here.iter().chain(&p).cloned().collect()
                    } else {
                        continue;
                    }
                }
            };
            let mut best = None;
            for n in 0..=abs.len() {
                if let Some(f) = file_of(&abs[..n], &files) {
                    best = Some(f);
                }
            }
            if let Some(f) = best {
                if &f != file && !(is_main && f == "lib.rs") {
                    deps.insert(f);
                }
            }
        }
        graph.insert(file.clone(), deps);
    }
    graph
}

/// The circles of the graph: each strongly connected set of two or more files.
fn circles(graph: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    // Tarjan's algorithm, written out for a small graph.
    struct T<'g> {
        g: &'g BTreeMap<String, BTreeSet<String>>,
        index: BTreeMap<&'g str, usize>,
        low: BTreeMap<&'g str, usize>,
        stack: Vec<&'g str>,
        on: BTreeSet<&'g str>,
        next: usize,
        out: Vec<Vec<String>>,
    }
    fn visit<'g>(t: &mut T<'g>, v: &'g str) {
        t.index.insert(v, t.next);
        t.low.insert(v, t.next);
        t.next += 1;
        t.stack.push(v);
        t.on.insert(v);
        for w in t.g.get(v).into_iter().flatten() {
            let w = w.as_str();
            if !t.index.contains_key(w) {
                visit(t, w);
                let lw = t.low[w];
                let lv = t.low.get_mut(v).unwrap();
                *lv = (*lv).min(lw);
            } else if t.on.contains(w) {
                let iw = t.index[w];
                let lv = t.low.get_mut(v).unwrap();
                *lv = (*lv).min(iw);
            }
        }
        if t.low[v] == t.index[v] {
            let mut comp = Vec::new();
            while let Some(w) = t.stack.pop() {
                t.on.remove(w);
                comp.push(w.to_string());
                if w == v {
                    break;
                }
            }
            if comp.len() > 1 {
                comp.sort();
                t.out.push(comp);
            }
        }
    }
    let mut t = T {
        g: graph,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on: BTreeSet::new(),
        next: 0,
        out: Vec::new(),
    };
    for v in graph.keys() {
        if !t.index.contains_key(v.as_str()) {
            visit(&mut t, v);
        }
    }
    t.out
}

#[test]
fn no_file_of_src_imports_a_file_that_imports_it() {
    let graph = import_graph();
    let found = circles(&graph);
    let text: Vec<String> = found
        .iter()
        .map(|c| {
            let edges: Vec<String> = c
                .iter()
                .flat_map(|a| {
                    graph[a]
                        .iter()
                        .filter(|b| c.contains(b))
                        .map(move |b| format!("{a} -> {b}"))
                })
                .collect();
            format!("[{}]: {}", c.join(", "), edges.join("; "))
        })
        .collect();
    assert!(found.is_empty(), "import circles:\n{}", text.join("\n"));
}

#[test]
fn the_command_line_is_named_only_by_main() {
    let graph = import_graph();
    let importers: Vec<&String> = graph
        .iter()
        .filter(|(_, deps)| deps.contains("cli.rs"))
        .map(|(f, _)| f)
        .collect();
    assert_eq!(importers, ["main.rs"], "files that import cli.rs");
    // Below the command layer nothing names it.
    for (f, deps) in &graph {
        if f.starts_with("commands/") || f == "main.rs" || f == "cli.rs" {
            continue;
        }
        let up: Vec<&String> = deps.iter().filter(|d| d.starts_with("commands/")).collect();
        assert!(up.is_empty(), "{f} imports {up:?}");
    }
}

/// The checker itself, on made-up sources.
#[test]
fn the_checker_reads_use_trees_inline_paths_and_skips_comments_and_tests() {
    let paths = expand_use("crate::a::{b, c::{d, e as f}, self}");
    assert_eq!(
        paths,
        vec![
            vec!["crate", "a", "b"],
            vec!["crate", "a", "c", "d"],
            vec!["crate", "a", "c", "e"],
            vec!["crate", "a", "self"],
        ]
    );
    let s = strip("let x = \"crate::no\"; // crate::no\n/* crate::no */ crate::yes::z; 'c'; '\\''");
    assert!(!s.contains("no") && s.contains("crate::yes::z"), "{s}");
    let t = without_test_modules("fn a() {}\n#[cfg(test)]\nmod tests {\n use crate::x; { }\n}\n");
    assert!(!t.contains("crate::x") && t.contains("fn a"), "{t}");
    let mut g = BTreeMap::new();
    let set = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<BTreeSet<_>>();
    g.insert("a.rs".to_string(), set(&["b.rs"]));
    g.insert("b.rs".to_string(), set(&["c.rs"]));
    g.insert("c.rs".to_string(), set(&["a.rs"]));
    g.insert("d.rs".to_string(), set(&["a.rs"]));
    assert_eq!(circles(&g), vec![vec!["a.rs", "b.rs", "c.rs"]]);
}

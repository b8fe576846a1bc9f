//! The shape of the house, checked on the source: which file of `src/` imports which, with no
//! circle; the command line named only where it belongs, and only it writing fivebar's flags or
//! finding its own executable (the library is given its command lines, [`fivebar::run::Reproduce`],
//! and a sweep's launcher); no file of `src/` over 1 000 lines, none of the search (`cmaes/`,
//! `moo/`) over 800, and no function over 120; and no two files sharing a stem unless they play
//! one role ([`SHARED_STEMS`]).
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

/// The text without comments, string and char literals (replaced by spaces or `""`). The lines
/// stay where they are: a comment or literal over several lines leaves its line breaks.
fn strip(text: &str) -> String {
    strip_but(text, false)
}

/// The text without comments, and without string and char literals unless `keep_strings`
/// (then with the literals' braces made parentheses).
fn strip_but(text: &str, keep_strings: bool) -> String {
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
                if c[i] == '\n' {
                    out.push('\n');
                }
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
            literal(&c[i..j.min(c.len())], keep_strings, &mut out);
            i = j;
        } else if c[i] == '"' {
            let start = i;
            i += 1;
            while i < c.len() && c[i] != '"' {
                if c[i] == '\\' {
                    i += 1;
                }
                i += 1;
            }
            i += 1;
            literal(&c[start..i.min(c.len())], keep_strings, &mut out);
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

/// A string literal as `strip_but` leaves it: itself with its braces made parentheses (so that
/// they do not count as the code's), or `""` and its line breaks.
fn literal(s: &[char], keep: bool, out: &mut String) {
    if keep {
        out.extend(s.iter().map(|&ch| match ch {
            '{' => '(',
            '}' => ')',
            ch => ch,
        }));
    } else {
        out.push_str("\"\"");
        out.extend(s.iter().filter(|&&ch| ch == '\n'));
    }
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
        let in_binary = is_command_line(file);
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
                // The binary's files (main.rs, cli.rs, commands/) name the library as `fivebar`.
                "fivebar" if is_command_line(file) => p[1..].to_vec(),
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
                    if file_of(&child, &files).is_some() {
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
                if &f != file && !(in_binary && f == "lib.rs") {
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

/// The files of the command line: the binary's entry, its arguments and its commands. They
/// alone write fivebar's flags and find its executable.
fn is_command_line(file: &str) -> bool {
    file == "main.rs" || file == "cli.rs" || file.starts_with("commands/")
}

/// The files of `src/` that are test code only: declared `#[cfg(test)] mod NAME;` by their
/// parent.
fn test_files(files: &BTreeMap<String, String>) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for (file, text) in files {
        let code = strip(text);
        let mut rest = code.as_str();
        while let Some(at) = rest.find("#[cfg(test)]") {
            rest = &rest[at + "#[cfg(test)]".len()..];
            let decl = rest.trim_start();
            if let Some(name) = decl.strip_prefix("mod ").and_then(|d| d.split_once(';')) {
                let name = name.0.trim();
                if name.chars().all(|c| c.is_alphanumeric() || c == '_') {
                    let mut module = module_of(file);
                    module.push(name.to_string());
                    out.extend(file_of(&module, files));
                }
            }
        }
    }
    out
}

/// Every long flag of the command line (`optimize --max-evals` gives `--max-evals`), read from
/// the binary's help: the command line is the binary's own, not the library's.
fn flags() -> BTreeSet<String> {
    fn help(path: &[String]) -> String {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_fivebar"))
            .args(path)
            .arg("--help")
            .output()
            .expect("run fivebar --help");
        assert!(out.status.success(), "fivebar {path:?} --help failed");
        String::from_utf8(out.stdout).expect("UTF-8 help")
    }
    fn walk(path: &mut Vec<String>, out: &mut BTreeSet<String>) {
        let text = help(path);
        let mut in_commands = false;
        let mut subcommands = Vec::new();
        for line in text.lines() {
            let trimmed = line.trim_start();
            if line.ends_with(':') && !line.starts_with(' ') {
                in_commands = line == "Commands:";
                continue;
            }
            if in_commands && line.starts_with("  ") && !line.starts_with("   ") {
                let name = trimmed.split_whitespace().next().unwrap_or("");
                if !name.is_empty() && name != "help" {
                    subcommands.push(name.to_string());
                }
            }
            // An option's line: `  -s, --long <V>` or `      --long <V>` (a description's lines
            // are indented further).
            let indent = line.len() - trimmed.len();
            let option = match trimmed.strip_prefix('-') {
                Some(short) if !short.starts_with('-') => {
                    trimmed.split_once(", ").map_or(trimmed, |(_, rest)| rest)
                }
                _ => trimmed,
            };
            if let Some(rest) = option.strip_prefix("--") {
                let name: String = rest
                    .chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '-')
                    .collect();
                if !name.is_empty() && (indent == 2 || indent == 6) {
                    out.insert(format!("--{name}"));
                }
            }
        }
        for sub in subcommands {
            path.push(sub);
            walk(path, out);
            path.pop();
        }
    }
    let mut out = BTreeSet::new();
    walk(&mut Vec::new(), &mut out);
    out
}

/// The flags of `flags` that `code` names: `--name` not followed by more of a flag's name. An
/// option of an `#SBATCH` line is Slurm's (a job script's), not the command line's, even where
/// `sweep run` spells its own the same.
fn flags_named(code: &str, flags: &BTreeSet<String>) -> Vec<String> {
    let mut found = Vec::new();
    for (at, _) in code.match_indices("--") {
        if code[..at].ends_with("#SBATCH ") {
            continue;
        }
        let name: String = code[at + 2..]
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '-')
            .collect();
        let flag = format!("--{name}");
        if !name.is_empty() && flags.contains(&flag) && !found.contains(&flag) {
            found.push(flag);
        }
    }
    found
}

/// The functions of `code` (comments and literals stripped, lines kept) longer than `max` lines,
/// as `name (lines)`: from the line of `fn` to the line of its closing brace.
fn long_functions(code: &str, max: usize) -> Vec<String> {
    let c: Vec<char> = code.chars().collect();
    let ident = |ch: char| ch.is_alphanumeric() || ch == '_';
    let mut found = Vec::new();
    let mut i = 0;
    while i + 3 < c.len() {
        let keyword = c[i] == 'f'
            && c[i + 1] == 'n'
            && c[i + 2].is_whitespace()
            && (i == 0 || !ident(c[i - 1]));
        if !keyword {
            i += 1;
            continue;
        }
        let mut j = i + 2;
        while j < c.len() && c[j].is_whitespace() {
            j += 1;
        }
        let name: String = c[j..].iter().take_while(|&&ch| ident(ch)).collect();
        // The body, or `;` for a declaration without one.
        let Some(open) = (j..c.len()).find(|&k| c[k] == '{' || c[k] == ';') else {
            break;
        };
        if name.is_empty() || c[open] == ';' {
            i = open + 1;
            continue;
        }
        let mut depth = 0;
        let mut end = open;
        for (k, &ch) in c.iter().enumerate().skip(open) {
            match ch {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        end = k;
                        break;
                    }
                }
                _ => {}
            }
        }
        let lines = c[i..=end].iter().filter(|&&ch| ch == '\n').count() + 1;
        if lines > max {
            found.push(format!("{name} ({lines} lines)"));
        }
        // Nested functions are inside; go on after the keyword to see them too.
        i += 2;
    }
    found
}

#[test]
fn no_file_of_src_is_over_1000_lines_and_no_file_of_the_search_over_800() {
    let mut over = Vec::new();
    for (file, text) in sources() {
        let search = file.starts_with("cmaes/") || file.starts_with("moo/");
        let max = if search { 800 } else { 1000 };
        let n = text.lines().count();
        if n > max {
            over.push(format!("{file}: {n} lines (at most {max})"));
        }
    }
    assert!(over.is_empty(), "files too long:\n{}", over.join("\n"));
}

#[test]
fn no_function_is_over_120_lines() {
    let mut files = sources();
    let python = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("python/src");
    for e in fs::read_dir(&python).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "rs") {
            let name = format!("python/src/{}", p.file_name().unwrap().to_string_lossy());
            files.insert(name, fs::read_to_string(&p).unwrap());
        }
    }
    let over: Vec<String> = files
        .iter()
        .flat_map(|(f, text)| {
            long_functions(&strip(text), 120)
                .into_iter()
                .map(move |x| format!("{f}: {x}"))
        })
        .collect();
    assert!(over.is_empty(), "functions too long:\n{}", over.join("\n"));
}

#[test]
fn only_the_command_line_writes_flags_or_finds_its_own_executable() {
    let files = sources();
    let tests = test_files(&files);
    let flags = flags();
    // Flags of a command, of a subcommand's subcommand, and the short-and-long `-h, --help`.
    for known in [
        "--max-evals",
        "--resume",
        "--index",
        "--cpus-per-task",
        "--help",
    ] {
        assert!(flags.contains(known), "{known} not in {flags:?}");
    }
    let mut found = Vec::new();
    for (file, text) in &files {
        if is_command_line(file) || tests.contains(file) {
            continue;
        }
        let code = without_test_modules(&strip_but(text, true));
        let named = flags_named(&code, &flags);
        if !named.is_empty() {
            found.push(format!("{file} names {}", named.join(", ")));
        }
        if code.contains("current_exe") {
            found.push(format!("{file} finds its own executable (current_exe)"));
        }
    }
    assert!(
        found.is_empty(),
        "below the command line:\n{}",
        found.join("\n")
    );
}

/// The new rules' checkers, on made-up sources.
#[test]
fn the_rules_measure_functions_and_find_flags() {
    let body = |n: usize| "    x();\n".repeat(n);
    let code = format!(
        "trait T {{ fn decl(&self); }}\nfn short() {{\n{}}}\nfn long() {{\n{}    let f: fn(u8) = g;\n}}\n",
        body(118),
        body(119)
    );
    assert_eq!(long_functions(&code, 120), ["long (122 lines)"]);
    // A multi-line string keeps its lines when stripped.
    let s = strip("fn a() {\n    let s = \"x\n\n\";\n}\n");
    assert_eq!(s.lines().count(), 5, "{s}");
    let flags: BTreeSet<String> = ["--out", "--max-evals"].map(String::from).into();
    assert_eq!(
        flags_named("run --max-evals 3 --outdoor --out x --max-evals-2", &flags),
        ["--max-evals", "--out"]
    );
    assert!(strip_but("// --out\nlet a = \"--out\";", true).contains("\"--out\""));
    assert!(!strip_but("// --out\nlet a = 1;", true).contains("--out"));
    assert!(flags_named("\"#SBATCH --out=x\"", &flags).is_empty());
}

/// The stems that several files of `src/` share, each for one role it plays in every module
/// that has it. Any other stem names one file (the command line's `commands/` names each file
/// after its command, and is not counted).
const SHARED_STEMS: &[(&str, &str)] = &[
    ("mod", "a module's root"),
    ("error", "a module's error type"),
    (
        "config",
        "a run kind's configuration (and the run layer's config.toml)",
    ),
    (
        "checkpoint",
        "a run kind's checkpoint (and the run layer's)",
    ),
    ("outputs", "the files a run kind writes"),
    ("outcome", "how a search run ended"),
    ("run", "a search's steps on the run layer's one driver"),
    (
        "report",
        "the comparison of several runs of one kind (and the dispatch over kinds)",
    ),
    (
        "problem",
        "what a solver solves: the trait, and the co-design's",
    ),
    ("api", "the trait a module's extensions implement"),
    (
        "registry",
        "the list of an extension point's implementations",
    ),
    ("testfns", "a solver's test functions"),
    (
        "study",
        "measurements behind a module's defaults, as ignored tests",
    ),
];

#[test]
fn no_two_files_share_a_stem_unless_they_play_the_same_role() {
    let mut by_stem: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for file in sources().into_keys() {
        if is_command_line(&file) {
            continue;
        }
        let stem = file.rsplit('/').next().unwrap().trim_end_matches(".rs");
        by_stem
            .entry(stem.to_string())
            .or_default()
            .push(file.clone());
    }
    let shared: Vec<String> = by_stem
        .iter()
        .filter(|(stem, files)| files.len() > 1 && !SHARED_STEMS.iter().any(|(s, _)| s == stem))
        .map(|(stem, files)| format!("{stem}: {}", files.join(", ")))
        .collect();
    assert!(
        shared.is_empty(),
        "files that share a stem without a shared role:\n{}",
        shared.join("\n")
    );
}

/// The command line is the binary's: `main.rs` declares `cli` and `commands`, the library
/// (`lib.rs`) neither, so that no library file and no user of the library (the Python module,
/// the tests) can reach it.
#[test]
fn the_command_line_is_the_binarys_own() {
    let files = sources();
    let declares = |file: &str, module: &str| {
        let code = strip(&files[file]);
        code.lines().any(|l| {
            let l = l.trim();
            l == format!("mod {module};") || l == format!("pub mod {module};")
        })
    };
    for module in ["cli", "commands"] {
        assert!(
            declares("main.rs", module),
            "main.rs does not declare {module}"
        );
        assert!(!declares("lib.rs", module), "lib.rs declares {module}");
    }
}

/// The library's public modules are a decision, written here and in `src/lib.rs`: a module
/// that only serves the others is the crate's own (`pub(crate) mod`), so that it is not part
/// of what users build on.
#[test]
fn the_public_modules_are_the_chosen_ones() {
    let files = sources();
    let code = strip(&files["lib.rs"]);
    let declared = |prefix: &str| -> Vec<String> {
        code.lines()
            .filter_map(|l| l.trim().strip_prefix(prefix))
            .filter_map(|rest| rest.strip_suffix(';'))
            .map(String::from)
            .collect()
    };
    assert_eq!(
        declared("pub mod "),
        [
            "actuators",
            "batch",
            "cmaes",
            "codesign",
            "controller",
            "design",
            "error",
            "front",
            "fsutil",
            "moo",
            "motors",
            "mujoco",
            "observer",
            "optimize",
            "parallel",
            "plot",
            "report",
            "robustness",
            "run",
            "search_space",
            "sim",
            "sweep",
            "throughput",
        ]
    );
    assert_eq!(
        declared("pub(crate) mod "),
        ["config_keys", "linkmass", "markdown", "mjcf", "stats"]
    );
}

//! The documentation against the code and against itself.
//!
//! - (The tables of defaults in docs/reference.md are written with the command line's flag names,
//!   so their test is the binary's own: `src/commands/common.rs`.)
//! - Every relative link of README.md and docs/ (files, and `#anchors` as GitHub makes them
//!   from headings) leads somewhere that exists.
//! - Every file of the repository the docs name in code (`src/sim/episode.rs`), and every file
//!   of docs/layout.md's tree, exists: a renamed file is renamed in the docs too.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

fn repository() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The Markdown files whose links are checked: README.md and every `.md` under docs/.
fn documents() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for entry in std::fs::read_dir(dir).expect("read docs/") {
            let path = entry.expect("a directory entry").path();
            if path.is_dir() {
                walk(&path, out);
            } else if path.extension().is_some_and(|e| e == "md") {
                out.push(path);
            }
        }
    }
    let mut docs = vec![repository().join("README.md")];
    walk(&repository().join("docs"), &mut docs);
    docs.sort();
    docs
}

/// The lines of a Markdown text outside fenced code blocks, with their numbers (1-based).
fn prose_lines(md: &str) -> Vec<(usize, &str)> {
    let mut fenced = false;
    let mut out = Vec::new();
    for (k, line) in md.lines().enumerate() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
        } else if !fenced {
            out.push((k + 1, line));
        }
    }
    out
}

/// A line without its inline code spans (`…`), whose brackets are not links.
fn without_code(line: &str) -> String {
    let mut out = String::new();
    let mut in_code = false;
    for c in line.chars() {
        if c == '`' {
            in_code = !in_code;
        } else if !in_code {
            out.push(c);
        }
    }
    out
}

/// GitHub's anchor of a heading: its text in lower case, without the characters that are not
/// letters, digits, `_`, `-` or spaces (code spans keep their text, without the backticks),
/// each space a `-`.
fn slug(heading: &str) -> String {
    heading
        .chars()
        .filter(|c| c.is_alphanumeric() || matches!(c, '_' | '-' | ' '))
        .flat_map(char::to_lowercase)
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

/// The anchors of a Markdown text's headings (ATX headings outside code blocks); the n-th
/// repeat of an anchor gets `-n`.
fn anchors(md: &str) -> Vec<String> {
    let mut seen: HashMap<String, usize> = HashMap::new();
    let mut out = Vec::new();
    for (_, line) in prose_lines(md) {
        let hashes = line.chars().take_while(|&c| c == '#').count();
        if !(1..=6).contains(&hashes) || !line[hashes..].starts_with(' ') {
            continue;
        }
        let base = slug(line[hashes..].trim().trim_end_matches('#').trim());
        let n = seen.entry(base.clone()).or_insert(0);
        out.push(if *n == 0 {
            base.clone()
        } else {
            format!("{base}-{n}")
        });
        *n += 1;
    }
    out
}

/// The link targets of a line of prose: the `(…)` after each `](`, up to its first space.
fn link_targets(line: &str) -> Vec<String> {
    let line = without_code(line);
    let mut out = Vec::new();
    let mut rest = line.as_str();
    while let Some(k) = rest.find("](") {
        rest = &rest[k + 2..];
        let end = rest.find(')').unwrap_or(rest.len());
        let target = rest[..end].split_whitespace().next().unwrap_or("");
        out.push(target.trim_matches(|c| c == '<' || c == '>').to_string());
        rest = &rest[end..];
    }
    out
}

#[test]
fn slugs_are_githubs() {
    assert_eq!(
        slug("The distance–energy front"),
        "the-distanceenergy-front"
    );
    assert_eq!(
        slug("What it found in the paper's pipeline"),
        "what-it-found-in-the-papers-pipeline"
    );
    assert_eq!(
        slug("Rotors and gears: reflected inertia"),
        "rotors-and-gears-reflected-inertia"
    );
    assert_eq!(
        anchors("# A\n```\n# not a heading\n```\n## A\n"),
        ["a", "a-1"]
    );
    assert_eq!(
        anchors("## `fivebar bench`, before and after\n"),
        ["fivebar-bench-before-and-after"]
    );
    assert_eq!(
        link_targets("see [a](b.md#c) and `[x](y)` or ![p](d/e.png \"t\")"),
        ["b.md#c", "d/e.png"]
    );
}

#[test]
fn every_relative_link_of_the_docs_resolves() {
    let docs = documents();
    assert!(docs.len() > 10, "{docs:?}");
    let mut anchors_of: HashMap<PathBuf, Vec<String>> = HashMap::new();
    let mut broken = Vec::new();
    let mut checked = 0;
    for doc in &docs {
        let text = std::fs::read_to_string(doc).expect("a Markdown file");
        let name = doc
            .strip_prefix(repository())
            .unwrap_or(doc)
            .display()
            .to_string();
        for (line, prose) in prose_lines(&text) {
            for target in link_targets(prose) {
                if target.contains("://") || target.starts_with("mailto:") {
                    continue;
                }
                checked += 1;
                let (file, anchor) = match target.split_once('#') {
                    Some((f, a)) => (f, Some(a)),
                    None => (target.as_str(), None),
                };
                let dir = doc.parent().expect("a file has a directory");
                let path = if file.is_empty() {
                    doc.clone()
                } else {
                    dir.join(file)
                };
                if !path.exists() {
                    broken.push(format!("{name}:{line}: {target}: no such file"));
                    continue;
                }
                let Some(anchor) = anchor else { continue };
                let Ok(path) = path.canonicalize() else {
                    broken.push(format!("{name}:{line}: {target}: cannot resolve"));
                    continue;
                };
                let known = anchors_of.entry(path.clone()).or_insert_with(|| {
                    anchors(&std::fs::read_to_string(&path).unwrap_or_default())
                });
                if !known.iter().any(|a| a == anchor) {
                    broken.push(format!("{name}:{line}: {target}: no heading #{anchor}"));
                }
            }
        }
    }
    assert!(checked > 50, "only {checked} links found");
    assert!(broken.is_empty(), "broken links:\n{}", broken.join("\n"));
}

/// The top folders whose paths the docs name in code spans.
const TOP: [&str; 9] = [
    "src/",
    "tests/",
    "scripts/",
    "python/",
    "bench/",
    "models/",
    "docs/",
    "vendor-headers/",
    ".ci/",
];

/// The repository paths a line of prose names as a whole code span (`src/sim/episode.rs`; not
/// `src/actuators/<type>.rs` or `models/designs/*.toml`, which are patterns).
fn named_paths(line: &str) -> Vec<String> {
    line.split('`')
        .skip(1)
        .step_by(2)
        .filter(|span| TOP.iter().any(|t| span.starts_with(t)))
        .filter(|span| {
            span.chars()
                .all(|c| c.is_ascii_alphanumeric() || matches!(c, '/' | '.' | '_' | '-'))
        })
        .map(str::to_string)
        .collect()
}

/// The paths of docs/layout.md's source tree: each line's first column (up to two spaces),
/// where a name without a `/` is a file beside the line's first path (`src/error.rs fsutil.rs`).
fn tree_paths(layout: &str) -> Vec<String> {
    let mut fenced = false;
    let mut out = Vec::new();
    for line in layout.lines() {
        if line.starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if !fenced || line.starts_with(' ') || line.is_empty() {
            continue;
        }
        let names = line.split("  ").next().unwrap_or("");
        let mut dir = String::new();
        for (k, name) in names.split_whitespace().enumerate() {
            if k == 0 || name.contains('/') {
                dir = match name.rfind('/') {
                    Some(i) if !name.ends_with('/') => name[..=i].to_string(),
                    _ => String::new(),
                };
                out.push(name.to_string());
            } else {
                out.push(format!("{dir}{name}"));
            }
        }
    }
    out
}

#[test]
fn paths_are_read_as_named() {
    assert_eq!(
        named_paths("see `src/sim/episode.rs`, `src/actuators/<type>.rs` and `fivebar x`"),
        ["src/sim/episode.rs"]
    );
    assert_eq!(
        tree_paths("```\nsrc/error.rs fsutil.rs   errors\n                 more\nsrc/cli.rs src/commands/  cli\n```\n"),
        ["src/error.rs", "src/fsutil.rs", "src/cli.rs", "src/commands/"]
    );
}

#[test]
fn every_file_the_docs_name_exists() {
    let mut missing = Vec::new();
    let mut checked = 0;
    for doc in documents() {
        let text = std::fs::read_to_string(&doc).expect("a Markdown file");
        let name = doc
            .strip_prefix(repository())
            .unwrap_or(&doc)
            .display()
            .to_string();
        let mut paths: Vec<(usize, String)> = prose_lines(&text)
            .into_iter()
            .flat_map(|(n, line)| named_paths(line).into_iter().map(move |p| (n, p)))
            .collect();
        if name == "docs/layout.md" {
            paths.extend(tree_paths(&text).into_iter().map(|p| (0, p)));
        }
        for (line, path) in paths {
            checked += 1;
            if !repository().join(&path).exists() {
                missing.push(format!("{name}:{line}: {path}"));
            }
        }
    }
    assert!(checked > 100, "only {checked} paths found");
    assert!(
        missing.is_empty(),
        "the docs name files that do not exist:\n{}",
        missing.join("\n")
    );
}

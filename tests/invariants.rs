//! Library code states why it cannot fail where it does not handle a failure: no bare
//! `.unwrap()`, and every `.expect("…")` carries a message of at least 20 characters that names
//! the invariant it relies on.
//!
//! The library is every `.rs` file under `src/` and `python/src/`, read as tokens: comments
//! (doc examples included) and the contents of string literals are not code, and an item under
//! `#[cfg(test)]` (a `mod tests { … }` block, or a `mod x;` whose file is then skipped as a
//! whole) is test code. A message is the string literal that opens the `expect(` call, on the
//! same line or the next.

use std::collections::BTreeSet;
use std::fs;
use std::path::{Path, PathBuf};

/// The shortest message an `expect` may carry, in characters.
const MIN_MESSAGE: usize = 20;

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Ident(String),
    Punct(char),
    /// A string literal's contents (escapes kept as written).
    Str(String),
    /// A char or byte literal, a number or a lifetime: nothing the scan looks at.
    Other,
}

/// The tokens of a Rust source text, each with its 1-based line.
fn lex(text: &str) -> Vec<(Tok, usize)> {
    let c: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let mut line = 1;
    let mut i = 0;
    // Advance over c[from..to], counting lines.
    let count = |from: usize, to: usize, line: &mut usize| {
        *line += c[from..to.min(c.len())]
            .iter()
            .filter(|&&x| x == '\n')
            .count();
    };
    while i < c.len() {
        let ch = c[i];
        let next = c.get(i + 1).copied();
        if ch == '\n' {
            line += 1;
            i += 1;
        } else if ch.is_whitespace() {
            i += 1;
        } else if ch == '/' && next == Some('/') {
            while i < c.len() && c[i] != '\n' {
                i += 1;
            }
        } else if ch == '/' && next == Some('*') {
            let start = i;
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
            count(start, i, &mut line);
        } else if ch.is_alphabetic() || ch == '_' {
            let start = i;
            while i < c.len() && (c[i].is_alphanumeric() || c[i] == '_') {
                i += 1;
            }
            let word: String = c[start..i].iter().collect();
            // A raw or byte string prefix: r"…", r#"…"#, b"…", br"…", c"…".
            let raw = matches!(word.as_str(), "r" | "br" | "cr");
            let plain = matches!(word.as_str(), "b" | "c");
            if (raw && matches!(c.get(i), Some('"' | '#'))) || (plain && c.get(i) == Some(&'"')) {
                let tok_line = line;
                let (body, end) = if raw {
                    raw_string(&c, i)
                } else {
                    string(&c, i)
                };
                if let Some(end) = end {
                    count(i, end, &mut line);
                    out.push((Tok::Str(body), tok_line));
                    i = end;
                    continue;
                }
            }
            if plain && c.get(i) == Some(&'\'') {
                // A byte literal b'x'.
                i = char_literal_end(&c, i);
                out.push((Tok::Other, line));
                continue;
            }
            out.push((Tok::Ident(word), line));
        } else if ch.is_ascii_digit() {
            while i < c.len() && (c[i].is_alphanumeric() || c[i] == '_') {
                i += 1;
            }
            out.push((Tok::Other, line));
        } else if ch == '"' {
            let tok_line = line;
            let (body, end) = string(&c, i);
            let end = end.unwrap_or(c.len());
            count(i, end, &mut line);
            out.push((Tok::Str(body), tok_line));
            i = end;
        } else if ch == '\'' {
            // A char literal ('x', '\n', '\'', '\u{1F600}') or a lifetime ('a).
            if next == Some('\\') || c.get(i + 2) == Some(&'\'') {
                i = char_literal_end(&c, i);
            } else {
                i += 1;
                while i < c.len() && (c[i].is_alphanumeric() || c[i] == '_') {
                    i += 1;
                }
            }
            out.push((Tok::Other, line));
        } else {
            out.push((Tok::Punct(ch), line));
            i += 1;
        }
    }
    out
}

/// The body of the string literal whose opening quote is at `c[at]`, and the index after it.
fn string(c: &[char], at: usize) -> (String, Option<usize>) {
    let mut body = String::new();
    let mut i = at + 1;
    while i < c.len() {
        match c[i] {
            '"' => return (body, Some(i + 1)),
            '\\' => {
                body.push('\\');
                if let Some(&e) = c.get(i + 1) {
                    body.push(e);
                }
                i += 2;
            }
            x => {
                body.push(x);
                i += 1;
            }
        }
    }
    (body, None)
}

/// The body of the raw string whose `#`s or opening quote start at `c[at]`.
fn raw_string(c: &[char], at: usize) -> (String, Option<usize>) {
    let mut i = at;
    let mut hashes = 0;
    while c.get(i) == Some(&'#') {
        hashes += 1;
        i += 1;
    }
    if c.get(i) != Some(&'"') {
        return (String::new(), None);
    }
    let start = i + 1;
    let mut j = start;
    while j < c.len() {
        if c[j] == '"' && (0..hashes).all(|h| c.get(j + 1 + h) == Some(&'#')) {
            return (c[start..j].iter().collect(), Some(j + 1 + hashes));
        }
        j += 1;
    }
    (String::new(), None)
}

/// The index after the char literal whose opening quote is at `c[at]`.
fn char_literal_end(c: &[char], at: usize) -> usize {
    let mut i = at + 1;
    if c.get(i) == Some(&'\\') {
        i += 2;
    } else {
        i += 1;
    }
    while i < c.len() && c[i] != '\'' && c[i] != '\n' {
        i += 1;
    }
    i + 1
}

/// The index just past the attribute `#[…]` or `#![…]` that starts at `toks[at]`, and whether it
/// is a `cfg(…)` that holds only in tests (`cfg(test)`, `cfg(all(test, …))`, not `cfg(not(test))`).
fn attribute(toks: &[(Tok, usize)], at: usize) -> Option<(usize, bool)> {
    let mut i = at + 1;
    if toks.get(i).map(|t| &t.0) == Some(&Tok::Punct('!')) {
        i += 1;
    }
    if toks.get(i).map(|t| &t.0) != Some(&Tok::Punct('[')) {
        return None;
    }
    let open = i;
    let mut depth = 0;
    while i < toks.len() {
        match toks[i].0 {
            Tok::Punct('[' | '(' | '{') => depth += 1,
            Tok::Punct(']' | ')' | '}') => {
                depth -= 1;
                if depth == 0 {
                    break;
                }
            }
            _ => {}
        }
        i += 1;
    }
    let inner = &toks[open + 1..i.min(toks.len())];
    let ident = |t: &(Tok, usize), s: &str| matches!(&t.0, Tok::Ident(w) if w == s);
    let is_cfg = inner.first().is_some_and(|t| ident(t, "cfg"));
    let names_test = inner.iter().any(|t| ident(t, "test"));
    let negated = inner.iter().any(|t| ident(t, "not"));
    Some((i + 1, is_cfg && names_test && !negated))
}

/// The index just past the item that starts at `toks[at]`: up to a `;` or `,` at its own level,
/// through a `{ … }` block, or up to (not through) a bracket that closes its enclosing one.
/// Outside brackets, `<…>` are generics (`fn f<A, B>`), so their commas do not end the item.
fn item_end(toks: &[(Tok, usize)], at: usize) -> usize {
    let mut depth = 0i32;
    let mut angle = 0i32;
    let mut i = at;
    while i < toks.len() {
        match toks[i].0 {
            Tok::Punct('(' | '[' | '{') => depth += 1,
            Tok::Punct(')' | ']') => {
                if depth == 0 {
                    return i;
                }
                depth -= 1;
            }
            Tok::Punct('}') => {
                if depth == 0 {
                    return i;
                }
                depth -= 1;
                if depth == 0 {
                    return i + 1;
                }
            }
            Tok::Punct('<') if depth == 0 => angle += 1,
            Tok::Punct('>') if depth == 0 && angle > 0 && toks[i - 1].0 != Tok::Punct('-') => {
                angle -= 1
            }
            Tok::Punct(';') if depth == 0 => return i + 1,
            // A `where` clause's bounds are separated by commas too.
            Tok::Ident(ref w) if depth == 0 && w == "where" => angle = i32::MAX / 2,
            Tok::Punct(',') if depth == 0 && angle == 0 => return i + 1,
            _ => {}
        }
        i += 1;
    }
    i
}

/// Tokens, each with its line.
type Lexed = Vec<(Tok, usize)>;

/// The library tokens of a file (its `#[cfg(test)]` items removed), and the names of the
/// `#[cfg(test)] mod NAME;` files it declares. `None` when the whole file is `#![cfg(test)]`.
fn library_tokens(text: &str) -> Option<(Lexed, Vec<String>)> {
    let toks = lex(text);
    let mut kept = Vec::new();
    let mut test_mods = Vec::new();
    let mut i = 0;
    while i < toks.len() {
        if toks[i].0 == Tok::Punct('#') {
            if let Some((after, test_only)) = attribute(&toks, i) {
                if test_only {
                    if toks.get(i + 1).map(|t| &t.0) == Some(&Tok::Punct('!')) {
                        return None;
                    }
                    // Further attributes of the same item, then the item.
                    let mut j = after;
                    while toks.get(j).map(|t| &t.0) == Some(&Tok::Punct('#')) {
                        match attribute(&toks, j) {
                            Some((a, _)) => j = a,
                            None => break,
                        }
                    }
                    let end = item_end(&toks, j);
                    let words: Vec<&Tok> = toks[j..end].iter().map(|t| &t.0).collect();
                    let k = usize::from(words.first() == Some(&&Tok::Ident("pub".into())));
                    if let (Some(Tok::Ident(m)), Some(Tok::Ident(name)), Some(Tok::Punct(';'))) =
                        (words.get(k), words.get(k + 1), words.get(k + 2))
                    {
                        if m == "mod" {
                            test_mods.push(name.clone());
                        }
                    }
                    i = end;
                    continue;
                }
                kept.extend_from_slice(&toks[i..after]);
                i = after;
                continue;
            }
        }
        kept.push(toks[i].clone());
        i += 1;
    }
    Some((kept, test_mods))
}

/// What a library file does that it should not: `(line, what)`.
fn findings(toks: &[(Tok, usize)]) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    let is = |i: usize, t: &Tok| toks.get(i).map(|x| &x.0) == Some(t);
    for i in 0..toks.len() {
        if toks[i].0 != Tok::Punct('.') {
            continue;
        }
        let Some((Tok::Ident(method), line)) = toks.get(i + 1) else {
            continue;
        };
        if !is(i + 2, &Tok::Punct('(')) {
            continue;
        }
        match method.as_str() {
            "unwrap" if is(i + 3, &Tok::Punct(')')) => {
                out.push((*line, "a bare .unwrap()".to_string()));
            }
            "expect" => match toks.get(i + 3) {
                Some((Tok::Str(msg), _))
                    if is(i + 4, &Tok::Punct(')'))
                        || (is(i + 4, &Tok::Punct(',')) && is(i + 5, &Tok::Punct(')'))) =>
                {
                    let n = msg.chars().count();
                    if n < MIN_MESSAGE {
                        out.push((
                            *line,
                            format!(
                                ".expect({msg:?}): {n} characters, fewer than {MIN_MESSAGE} to \
                                 state an invariant"
                            ),
                        ));
                    }
                }
                _ => out.push((
                    *line,
                    ".expect(…) without a string literal that states its invariant".to_string(),
                )),
            },
            _ => {}
        }
    }
    out
}

/// The findings of every library file under the given roots (paths relative to the crate),
/// as `file:line: what`, and the files skipped as test code.
fn scan(roots: &[&str]) -> (Vec<String>, BTreeSet<PathBuf>) {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        let mut entries: Vec<PathBuf> = fs::read_dir(dir)
            .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
            .map(|e| e.expect("a directory entry of the source tree").path())
            .collect();
        entries.sort();
        for p in entries {
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    let crate_dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    for root in roots {
        walk(&crate_dir.join(root), &mut files);
    }
    assert!(!files.is_empty(), "no source files under {roots:?}");

    // Read every file first: a `#[cfg(test)] mod m;` in directory D makes D/m.rs and every
    // file under D/m/ test code.
    let mut parsed = Vec::new();
    let mut test_mods: Vec<(PathBuf, PathBuf)> = Vec::new();
    let mut test_files = BTreeSet::new();
    for p in &files {
        let text = fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        match library_tokens(&text) {
            None => {
                test_files.insert(p.clone());
            }
            Some((toks, mods)) => {
                let stem = p.file_stem().and_then(|s| s.to_str()).unwrap_or_default();
                let dir = p.parent().expect("a source file lives in a directory");
                let dir = if matches!(stem, "mod" | "lib" | "main") {
                    dir.to_path_buf()
                } else {
                    dir.join(stem)
                };
                for m in mods {
                    test_mods.push((dir.join(format!("{m}.rs")), dir.join(&m)));
                }
                parsed.push((p.clone(), toks));
            }
        }
    }
    let mut out = Vec::new();
    for (p, toks) in parsed {
        if test_mods
            .iter()
            .any(|(file, dir)| p == *file || p.starts_with(dir))
        {
            test_files.insert(p);
            continue;
        }
        let rel = p
            .strip_prefix(&crate_dir)
            .unwrap_or(&p)
            .display()
            .to_string();
        for (line, what) in findings(&toks) {
            out.push(format!("{rel}:{line}: {what}"));
        }
    }
    (out, test_files)
}

#[test]
fn library_code_states_its_invariants() {
    let (found, test_files) = scan(&["src", "python/src"]);
    // The scan sees the test-only files as such (a scan that skipped nothing, or everything,
    // would prove nothing).
    let crate_dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    for f in ["src/test_support.rs", "src/cmaes/test_runs.rs"] {
        assert!(
            test_files.contains(&crate_dir.join(f)),
            "{f} is declared #[cfg(test)] but was read as library code"
        );
    }
    assert!(
        found.is_empty(),
        "{} sites in library code neither handle a failure nor state why it cannot happen \
         (use `?` with an error naming the input, or .expect(\"<the invariant that holds>\")):\n{}",
        found.len(),
        found.join("\n")
    );
}

#[test]
fn the_scan_finds_what_it_should_and_nothing_else() {
    let text = r##"
//! let x = y.unwrap(); // in a doc example
fn f(a: Option<u8>) -> u8 {
    let s = ".unwrap() in a string";
    let r = r#"a.expect("x")"#;
    let c = '"';
    let ok = a.expect("an argument is always given here");
    let multi = a
        .expect(
            "a message on the next line, long enough",
        );
    let short = a.expect("short");
    let split = a.expect(
        "tiny",
    );
    let fmt = a.expect(&format!("{s}"));
    let u = a.unwrap();
    let v = a.unwrap_or(0);
    /* a.unwrap() in a block comment */
    a.unwrap ( )
}
#[cfg(test)]
mod tests {
    fn g() { Some(1).unwrap(); }
}
#[cfg(not(test))]
fn h() { Some(1).unwrap(); }
#[cfg(test)]
#[allow(dead_code)]
pub(crate) fn k<A, B>(a: Option<A>) -> A where B: Copy, { a.unwrap() }
#[cfg(test)]
mod fixtures;
"##;
    let (toks, test_mods) = library_tokens(text).expect("the text is not #![cfg(test)]");
    let lines: Vec<usize> = findings(&toks).iter().map(|f| f.0).collect();
    assert_eq!(lines, vec![12, 13, 16, 17, 20, 27]);
    assert_eq!(test_mods, vec!["fixtures".to_string()]);
    assert!(library_tokens("#![cfg(test)]\nfn f() { Some(1).unwrap(); }").is_none());
}

//! The guide runs as written: every ```sh block of docs/guide.md, in order, each with bash
//! (`set -euo pipefail`) in one fresh directory that the blocks share, as a reader's shell at
//! the repository root would. The directory of this build's `fivebar` comes first on `PATH`.
//!
//! The binary embeds its data (motors, gearboxes, link masses); what a reader's commands read
//! from the repository root is the published designs under `models/`, and what they write goes
//! under `results/` and `tutorial/`. So the fresh directory holds a link `models` to the
//! repository's `models/` and stands for the root: the guide's commands find what they would
//! find there, and the test leaves nothing in the repository.
//!
//! A block that cannot run here (a real Slurm submission, a build of the Python module) is
//! marked ```sh no-run; the guide says why, and there may be at most [`MAX_NO_RUN`] of them.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// The most blocks the guide may leave out of this test.
const MAX_NO_RUN: usize = 3;

/// A fenced code block: its info string, its first line's number (1-based) and its text.
struct Block {
    info: String,
    line: usize,
    text: String,
}

/// The fenced code blocks (```) of a Markdown text, in order.
fn fenced_blocks(md: &str) -> Vec<Block> {
    let mut blocks = Vec::new();
    let mut open: Option<Block> = None;
    for (k, line) in md.lines().enumerate() {
        let fence = line.starts_with("```");
        match open.as_mut() {
            None if fence => {
                open = Some(Block {
                    info: line.trim_start_matches('`').trim().to_string(),
                    line: k + 2,
                    text: String::new(),
                })
            }
            Some(_) if fence && line.trim() == "```" => blocks.extend(open.take()),
            Some(b) => {
                b.text.push_str(line);
                b.text.push('\n');
            }
            None => {}
        }
    }
    assert!(open.is_none(), "an unclosed code block");
    blocks
}

/// The shell blocks to run and the number marked `no-run`. An `sh` block's info string is `sh`
/// or `sh no-run`; anything else after `sh` is an error naming the block's line, so that a
/// misspelt mark cannot drop a block unnoticed.
fn shell_blocks(md: &str) -> Result<(Vec<Block>, usize), String> {
    let mut run = Vec::new();
    let mut skipped = 0;
    for b in fenced_blocks(md) {
        let mut words = b.info.split_whitespace();
        if words.next() != Some("sh") {
            continue;
        }
        match words.collect::<Vec<_>>().as_slice() {
            [] => run.push(b),
            ["no-run"] => skipped += 1,
            other => {
                return Err(format!(
                    "line {}: a shell block's info string is `sh` or `sh no-run`, not `sh {}`",
                    b.line - 1,
                    other.join(" ")
                ))
            }
        }
    }
    Ok((run, skipped))
}

fn repository() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// `PATH` with the directory of this build's binary first.
fn path_with_fivebar() -> String {
    let bin = PathBuf::from(env!("CARGO_BIN_EXE_fivebar"));
    let dir = bin.parent().expect("the binary's path has a directory");
    match std::env::var("PATH") {
        Ok(p) if !p.is_empty() => format!("{}:{p}", dir.display()),
        _ => dir.display().to_string(),
    }
}

#[test]
fn the_shell_blocks_of_the_guide_parse_as_marked() {
    let md =
        "intro\n```sh\nfivebar --version\n```\n```toml\na = 1\n```\n```sh no-run\nsbatch x\n```\n";
    let (run, skipped) = shell_blocks(md).expect("well-formed blocks");
    assert_eq!(run.len(), 1);
    assert_eq!(run[0].text, "fivebar --version\n");
    assert_eq!(run[0].line, 3);
    assert_eq!(skipped, 1);
    assert_eq!(
        shell_blocks("text\n```sh norun\nx\n```\n").err().as_deref(),
        Some("line 2: a shell block's info string is `sh` or `sh no-run`, not `sh norun`")
    );
}

#[test]
fn every_shell_block_of_the_guide_runs_as_written() {
    let guide = repository().join("docs/guide.md");
    let md = std::fs::read_to_string(&guide).expect("docs/guide.md");
    let (blocks, skipped) = shell_blocks(&md).unwrap_or_else(|e| panic!("docs/guide.md: {e}"));
    assert!(
        blocks.len() >= 10,
        "docs/guide.md has only {} shell blocks to run",
        blocks.len()
    );
    assert!(
        skipped <= MAX_NO_RUN,
        "docs/guide.md marks {skipped} shell blocks no-run (at most {MAX_NO_RUN})"
    );

    let dir = tempfile::tempdir().expect("a temporary directory");
    std::os::unix::fs::symlink(repository().join("models"), dir.path().join("models"))
        .expect("link models/ into the temporary directory");
    let path = path_with_fivebar();
    let all = Instant::now();
    for b in &blocks {
        let start = Instant::now();
        let out = Command::new("bash")
            .arg("-c")
            .arg(format!("set -euo pipefail\n{}", b.text))
            .current_dir(dir.path())
            .env("PATH", &path)
            .output()
            .expect("run bash");
        eprintln!(
            "docs/guide.md:{}: {:.1} s",
            b.line,
            start.elapsed().as_secs_f64()
        );
        assert!(
            out.status.success(),
            "docs/guide.md:{}: the block failed ({}):\n{}\n--- stderr ---\n{}\n--- stdout ---\n{}",
            b.line,
            out.status,
            b.text,
            String::from_utf8_lossy(&out.stderr),
            String::from_utf8_lossy(&out.stdout),
        );
    }
    eprintln!(
        "docs/guide.md: {} blocks in {:.1} s",
        blocks.len(),
        all.elapsed().as_secs_f64()
    );
    // The blocks did what the guide says they do: the runs it goes on to use exist.
    for file in [
        "tutorial/c/best.toml",
        "tutorial/front/front.csv",
        "tutorial/robustness/summary.md",
        "results/sweeps/seeds/sweep.json",
        "results/sweeps/seeds-slurm/sweep.sbatch",
    ] {
        assert!(dir.path().join(file).is_file(), "{file} was not written");
    }
}

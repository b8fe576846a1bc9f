//! The progress bar of a run: one line on stderr, hidden with `--quiet`.

use indicatif::{ProgressBar, ProgressStyle};

/// A bar counting `unit` (`gen`, `evals`) up to `len`, at `done`, labelled `prefix`; hidden when
/// `quiet`.
pub fn bar(prefix: String, unit: &str, len: u64, done: u64, quiet: bool) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(len);
    bar.set_style(
        ProgressStyle::with_template(&format!(
            "{{prefix}} [{{bar:25}}] {unit} {{pos}}/{{len}} {{msg}} [{{elapsed_precise}} < {{eta}}]"
        ))
        .expect("the progress template is a fixed, valid indicatif template")
        .progress_chars("=> "),
    );
    bar.set_prefix(prefix);
    bar.set_position(done);
    bar
}

/// A bar of `len` work items (`samples`, `designs`) without a label; hidden when `quiet`.
pub fn items(unit: &str, len: u64, quiet: bool) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let b = ProgressBar::new(len);
    b.set_style(
        ProgressStyle::with_template(&format!(
            "{{bar:40}} {{pos}}/{{len}} {unit} [{{elapsed_precise}} < {{eta}}]"
        ))
        .expect("the progress template is a fixed, valid indicatif template"),
    );
    b
}

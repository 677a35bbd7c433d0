//! The progress bar of long commands, on standard error; hidden with `--quiet`.

use indicatif::{ProgressBar, ProgressStyle};

/// A bar over `n` items of work, labelled `what` ("fitting", "simulating").
pub fn bar(n: usize, what: &str, quiet: bool) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(n as u64);
    bar.set_style(
        ProgressStyle::with_template(&format!(
            "{{spinner}} {what} [{{bar:30}}] {{pos}}/{{len}} {{msg}} ({{elapsed}})"
        ))
        .expect("valid template")
        .progress_chars("=> "),
    );
    bar
}

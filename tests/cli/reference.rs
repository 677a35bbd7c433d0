//! docs/reference/cli.md is the program's own help, every subcommand's, as
//! clap renders it: the defaults and value ranges live in the argument
//! definitions alone, and this test fails when the committed page no longer
//! says what the binary does. `FSID_BLESS=1` rewrites the page instead.

use std::path::{Path, PathBuf};

use crate::common::fsid;

const REGENERATE: &str = "FSID_BLESS=1 cargo test --test cli reference::";

#[test]
fn the_cli_reference_is_the_programs_own_help() {
    let page = render();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/reference/cli.md");
    if std::env::var_os("FSID_BLESS").is_some_and(|v| v == "1") {
        std::fs::write(&path, &page).expect("docs/reference/cli.md is writable");
        return;
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == page,
        "docs/reference/cli.md is stale: run `{REGENERATE}` to regenerate"
    );
}

/// The page: a section per command, depth first in the order `fsid help` lists them.
fn render() -> String {
    let mut page = format!(
        "# The fsid command line\n\n\
         Every command's `--help`, as the program prints it (generated from its clap \
         definitions by `tests/cli/reference.rs`, which CI runs; regenerate with \
         `{REGENERATE}`). The guides in [../guide/](../guide/) explain the commands; \
         this page is where their defaults are written down.\n"
    );
    let mut stack = vec![Vec::<String>::new()];
    while let Some(path) = stack.pop() {
        let text = help(&path);
        page.push_str(&section(&path, &text));
        for sub in subcommands(&text).into_iter().rev() {
            let mut child = path.clone();
            child.push(sub);
            stack.push(child);
        }
    }
    page
}

fn help(path: &[String]) -> String {
    let mut args = vec!["help"];
    args.extend(path.iter().map(String::as_str));
    let out = fsid(&args, &PathBuf::from(env!("CARGO_MANIFEST_DIR")));
    assert!(out.status.success(), "fsid {} failed", args.join(" "));
    String::from_utf8(out.stdout).expect("help is UTF-8")
}

fn section(path: &[String], text: &str) -> String {
    let name = std::iter::once("fsid")
        .chain(path.iter().map(String::as_str))
        .collect::<Vec<_>>()
        .join(" ");
    format!("\n## `{name}`\n\n```text\n{}\n```\n", text.trim_end())
}

/// The names listed under `Commands:` (clap's layout: two spaces, the name,
/// then its description), `help` itself left out.
fn subcommands(help: &str) -> Vec<String> {
    help.lines()
        .skip_while(|l| l.trim_end() != "Commands:")
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter(|l| !l.starts_with("   "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|name| *name != "help")
        .map(str::to_string)
        .collect()
}

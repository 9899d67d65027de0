//! Every command of the README's ```sh blocks runs as written from the repository root (issue
//! 16, item 15). The commands run in order through `sh`, in a temporary copy of `scenarios/` and
//! `examples/`, with `maglev` on the PATH being the binary under test and `cargo run --release --`
//! standing for it. A block is left out only when an HTML comment
//! `<!-- not run by tests/readme.rs: REASON -->` precedes it (Slurm, nightly Rust, installing).

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;

mod common;

const MARK: &str = "<!-- not run by tests/readme.rs:";

fn repo() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

/// A ```sh block: whether it is run, and its commands (continuation lines joined, comments and
/// blank lines dropped).
struct Block {
    line: usize,
    run: bool,
    commands: Vec<String>,
}

fn blocks(readme: &str) -> Vec<Block> {
    let mut out = Vec::new();
    let lines: Vec<&str> = readme.lines().collect();
    let mut i = 0;
    while i < lines.len() {
        if lines[i].trim_end() != "```sh" {
            i += 1;
            continue;
        }
        let marked = i > 0 && lines[i - 1].starts_with(MARK);
        let start = i + 1;
        let mut commands = Vec::new();
        let mut current = String::new();
        i += 1;
        while i < lines.len() && lines[i].trim_end() != "```" {
            let l = lines[i].trim();
            i += 1;
            if current.is_empty() && (l.is_empty() || l.starts_with('#')) {
                continue;
            }
            match l.strip_suffix('\\') {
                Some(part) => current.push_str(part),
                None => {
                    current.push_str(l);
                    commands.push(std::mem::take(&mut current));
                }
            }
        }
        assert!(current.is_empty(), "README line {start}: unfinished continuation");
        out.push(Block {
            line: start,
            run: !marked,
            commands,
        });
        i += 1;
    }
    out
}

/// The command with `cargo run --release --` written as the `maglev` it runs.
fn as_maglev(command: &str) -> String {
    match command.strip_prefix("cargo run --release --") {
        Some(rest) => format!("maglev{rest}"),
        None => command.to_string(),
    }
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &to.join(e.file_name()));
        } else {
            std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
        }
    }
}

fn readme() -> String {
    std::fs::read_to_string(repo().join("README.md")).unwrap()
}

#[test]
fn every_readme_command_runs_as_written() {
    let readme = readme();
    let blocks = blocks(&readme);
    let root = common::tmp("readme", "root");
    for folder in ["scenarios", "examples"] {
        copy_dir(&repo().join(folder), &root.join(folder));
    }
    let bin = root.join("bin");
    std::fs::create_dir_all(&bin).unwrap();
    std::os::unix::fs::symlink(env!("CARGO_BIN_EXE_maglev"), bin.join("maglev")).unwrap();
    let path = format!("{}:{}", bin.display(), std::env::var("PATH").unwrap_or_default());
    let mut ran = 0;
    for b in blocks.iter().filter(|b| b.run) {
        for c in &b.commands {
            let c = as_maglev(c);
            assert!(
                c.starts_with("maglev "),
                "README block at line {}: `{c}` is not a maglev command (mark the block if it cannot run here)",
                b.line
            );
            let o = Command::new("sh")
                .args(["-c", &c])
                .current_dir(&root)
                .env("PATH", &path)
                .env_remove("RAYON_NUM_THREADS")
                .output()
                .expect("run sh");
            assert_eq!(
                o.status.code(),
                Some(0),
                "README block at line {}: `{c}` failed:\n{}",
                b.line,
                common::stderr(&o)
            );
            ran += 1;
        }
    }
    // Every documented command kind is among them, and they wrote what the README says.
    for kind in ["modes", "run", "ride", "sweep", "check"] {
        assert!(
            blocks
                .iter()
                .filter(|b| b.run)
                .flat_map(|b| &b.commands)
                .any(|c| as_maglev(c).starts_with(&format!("maglev {kind} "))
                    || as_maglev(c) == format!("maglev {kind}")),
            "no README example of maglev {kind}"
        );
    }
    assert!(ran >= 10, "only {ran} commands ran");
    for written in [
        "odu/report.html",
        "out/odu/timeseries.parquet",
        "out/daf/sweep.csv",
    ] {
        assert!(root.join(written).exists(), "{written} not written");
    }
}

/// The output folder of a `maglev run` or `maglev sweep` command: its `--out`, or the default
/// (named after the scenario: the built-in one is `odu`).
fn output_folder(command: &str) -> Option<String> {
    let words: Vec<&str> = command.split_whitespace().collect();
    let kind = *words.get(1)?;
    if kind != "run" && kind != "sweep" || words.get(2) == Some(&"merge") {
        return None;
    }
    let after = |flag: &str| {
        words
            .iter()
            .position(|w| *w == flag)
            .map(|i| words[i + 1].to_string())
    };
    Some(after("--out").unwrap_or_else(|| {
        let stem = after("--scenario").map_or("odu".to_string(), |s| {
            Path::new(&s).file_stem().unwrap().to_string_lossy().into_owned()
        });
        if kind == "sweep" {
            format!("{stem}-sweep")
        } else {
            stem
        }
    }))
}

#[test]
fn readme_examples_do_not_overwrite_each_other() {
    let mut seen: HashMap<String, String> = HashMap::new();
    for b in blocks(&readme()).iter().filter(|b| b.run) {
        for c in &b.commands {
            let c = as_maglev(c);
            if let Some(out) = output_folder(&c) {
                if let Some(first) = seen.insert(out.clone(), c.clone()) {
                    panic!("`{c}` writes into {out}, as `{first}` did: give it its own --out");
                }
            }
        }
    }
    assert!(seen.len() >= 8, "{seen:?}");
    // The default folders the examples write into the repository are ignored by git.
    let ignore = std::fs::read_to_string(repo().join(".gitignore")).unwrap();
    for out in seen.keys() {
        let top = out.split('/').next().unwrap();
        assert!(
            ignore.lines().any(|l| l.trim_matches('/') == top),
            "{top}/ (from the README examples) is not in .gitignore"
        );
    }
}

#[test]
fn skipped_blocks_say_why_and_the_install_step_comes_first() {
    let readme = readme();
    let blocks = blocks(&readme);
    let skipped: Vec<&Block> = blocks.iter().filter(|b| !b.run).collect();
    assert!(!skipped.is_empty());
    for b in &skipped {
        let mark = readme.lines().nth(b.line - 2).unwrap();
        let reason = mark
            .strip_prefix(MARK)
            .and_then(|r| r.strip_suffix("-->"))
            .unwrap();
        assert!(reason.trim().len() > 5, "line {}: no reason given", b.line - 1);
    }
    // `cargo install --path P` names the crate of the `maglev` binary, and comes before the
    // first block that uses the bare command.
    let install = blocks
        .iter()
        .find(|b| b.commands.iter().any(|c| c.starts_with("cargo install --path")))
        .expect("an install step");
    let crate_path = install.commands[0]
        .trim_start_matches("cargo install --path ")
        .trim();
    let manifest = std::fs::read_to_string(repo().join(crate_path).join("Cargo.toml")).unwrap();
    assert!(
        manifest.contains("name = \"maglev\""),
        "{crate_path} has no maglev binary"
    );
    let first_bare = blocks
        .iter()
        .find(|b| b.commands.iter().any(|c| c.starts_with("maglev ")))
        .expect("a bare maglev command");
    assert!(
        install.line < first_bare.line,
        "install step after the first bare `maglev`"
    );
}

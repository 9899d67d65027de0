//! Helpers shared by the integration tests of the real `maglev` binary.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;
use std::collections::HashMap;

/// Runs the `maglev` binary with `args` in `dir`. `RAYON_NUM_THREADS` is removed so that a
/// value in the caller's environment cannot change a sweep's default thread count (only
/// `maglev sweep` uses rayon).
pub fn maglev(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_maglev"))
        .args(args)
        .current_dir(dir)
        .env_remove("RAYON_NUM_THREADS")
        .output()
        .expect("run maglev")
}

/// Path of a file in the repository's `scenarios/` folder.
pub fn scenario_path(name: &str) -> String {
    format!("{}/../../scenarios/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// A fresh, empty temporary folder `maglev-{prefix}-test-{pid}-{name}`; `prefix` keeps the
/// folders of different test files apart.
pub fn tmp(prefix: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("maglev-{prefix}-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// `o` is a refusal of bad input: exit 2, no panic, and stderr names `key: ...reason`.
pub fn assert_refused(o: &Output, key: &str, reason: &str) {
    assert_eq!(
        o.status.code(),
        Some(2),
        "stdout:\n{}\nstderr:\n{}",
        stdout(o),
        stderr(o)
    );
    let e = stderr(o);
    assert!(!e.contains("panicked"), "{e}");
    assert!(
        e.contains(&format!("{key}: ")) && e.contains(reason),
        "expected `{key}: ...{reason}` in:\n{e}"
    );
}

/// A JSON file, parsed.
pub fn read_json(p: &Path) -> Value {
    let text = std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// No staging folder (a name containing `partial`) left in `dir`.
pub fn assert_no_staging_folder(dir: &Path) {
    for e in std::fs::read_dir(dir).unwrap() {
        let n = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!n.contains("partial"), "staging folder {n} left behind");
    }
}

/// No staging folder and no `target` left in `dir`.
pub fn assert_nothing_written(dir: &Path, target: &str) {
    assert!(!dir.join(target).exists(), "{target} was written");
    assert_no_staging_folder(dir);
}

/// A CSV file (the csv crate reads it; quoted fields allowed): its header, and one map from
/// column to cell per row.
pub fn csv_rows(path: &Path) -> (Vec<String>, Vec<HashMap<String, String>>) {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|rec| {
            header
                .iter()
                .cloned()
                .zip(rec.unwrap().iter().map(String::from))
                .collect()
        })
        .collect();
    (header, rows)
}

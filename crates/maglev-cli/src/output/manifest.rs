//! The manifest that marks a folder as a maglev result, and the test that tells a folder this
//! program may replace from one it must not touch.
//!
//! Every result folder (`maglev run`, `maglev sweep`, a shard, a merge) gets
//! [`MANIFEST`] as its last file: the software's name and version and every file written, with
//! its size. A folder is a previous result when its manifest is valid and it holds no file the
//! manifest does not list. Folders written before the manifest existed are recognised by their
//! content: a `summary.json` that is a maglev run summary (or a `sweep.json` that is a maglev
//! sweep description) and no file that such a result does not have.

use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// File name of the manifest.
pub const MANIFEST: &str = "maglev-manifest.json";
/// Identifies the manifest's layout.
const FORMAT: &str = "maglev-output/1";
/// The `software` field of every manifest.
const SOFTWARE: &str = "maglev";

/// What a result folder holds.
#[derive(Serialize, Deserialize, Debug, Clone, PartialEq, Eq)]
pub struct Manifest {
    /// Always `"maglev"`.
    pub software: String,
    /// Layout of this file, `"maglev-output/1"`.
    pub format: String,
    /// Version of the program that wrote the folder.
    pub software_version: String,
    /// Every file of the folder but the manifest, sorted by path.
    pub files: Vec<FileEntry>,
}

/// One file of a result folder.
#[derive(Serialize, Deserialize, Debug, Clone, PartialEq, Eq)]
pub struct FileEntry {
    /// Path relative to the folder, `/`-separated.
    pub path: String,
    /// Size in bytes.
    pub bytes: u64,
}

/// An entry found in a folder, relative to it.
struct Found {
    path: String,
    is_dir: bool,
    bytes: u64,
}

/// Every file and folder under `dir` (symbolic links are entries, not followed), sorted by path.
fn walk(dir: &Path) -> std::io::Result<Vec<Found>> {
    fn inner(root: &Path, rel: &str, out: &mut Vec<Found>) -> std::io::Result<()> {
        let here = if rel.is_empty() {
            root.to_path_buf()
        } else {
            root.join(rel)
        };
        let mut entries: Vec<_> = std::fs::read_dir(&here)?.collect::<std::io::Result<_>>()?;
        entries.sort_by_key(|e| e.file_name());
        for e in entries {
            let name = e.file_name().to_string_lossy().into_owned();
            let path = if rel.is_empty() {
                name
            } else {
                format!("{rel}/{name}")
            };
            let meta = std::fs::symlink_metadata(e.path())?;
            if meta.is_dir() {
                out.push(Found {
                    path: path.clone(),
                    is_dir: true,
                    bytes: 0,
                });
                inner(root, &path, out)?;
            } else {
                out.push(Found {
                    path,
                    is_dir: false,
                    bytes: meta.len(),
                });
            }
        }
        Ok(())
    }
    let mut out = Vec::new();
    inner(dir, "", &mut out)?;
    Ok(out)
}

/// Write the manifest of `dir`, listing every file in it; the last file written.
pub fn write(dir: &Path) -> Result<()> {
    let files = walk(dir)
        .with_context(|| format!("cannot list {}", dir.display()))?
        .into_iter()
        .filter(|f| !f.is_dir && f.path != MANIFEST)
        .map(|f| FileEntry {
            path: f.path,
            bytes: f.bytes,
        })
        .collect();
    let m = Manifest {
        software: SOFTWARE.into(),
        format: FORMAT.into(),
        software_version: env!("CARGO_PKG_VERSION").into(),
        files,
    };
    let path = dir.join(MANIFEST);
    let mut text = serde_json::to_string_pretty(&m)?;
    text.push('\n');
    std::fs::write(&path, text).with_context(|| format!("cannot write {}", path.display()))
}

/// The manifest of `dir`: `None` when there is none, `Some(Err(why))` when the file is not a
/// maglev manifest.
pub fn read(dir: &Path) -> Option<std::result::Result<Manifest, String>> {
    let path = dir.join(MANIFEST);
    if std::fs::symlink_metadata(&path).is_err() {
        return None;
    }
    let parsed = std::fs::read_to_string(&path)
        .map_err(|e| e.to_string())
        .and_then(|t| serde_json::from_str::<Manifest>(&t).map_err(|e| e.to_string()))
        .and_then(|m| {
            if m.software == SOFTWARE && m.format == FORMAT {
                Ok(m)
            } else {
                Err(format!("written by `{}` as `{}`", m.software, m.format))
            }
        });
    Some(parsed)
}

/// What an existing folder is, for the question "may it be replaced?".
#[derive(Debug, PartialEq, Eq)]
pub enum Verdict {
    /// Nothing in it.
    Empty,
    /// A previous maglev result and nothing else.
    Result,
    /// Not (only) a maglev result: the files and folders in the way, each possibly with why.
    Foreign(Vec<String>),
}

/// Which paths (relative, and whether a folder) a result may hold.
type Allowed = Box<dyn Fn(&str, bool) -> bool>;

/// Is `dir` (an existing folder) empty, a previous result, or something else?
pub fn judge(dir: &Path) -> std::io::Result<Verdict> {
    let found = walk(dir)?;
    if found.is_empty() {
        return Ok(Verdict::Empty);
    }
    let mut way = Vec::new();
    let allowed: Allowed = match read(dir) {
        Some(Ok(m)) => {
            let files: std::collections::HashSet<String> = m.files.into_iter().map(|f| f.path).collect();
            let dirs: std::collections::HashSet<String> = files
                .iter()
                .flat_map(|f| {
                    let parts: Vec<&str> = f.split('/').collect();
                    (1..parts.len()).map(|k| parts[..k].join("/")).collect::<Vec<_>>()
                })
                .collect();
            Box::new(move |p: &str, is_dir: bool| {
                if is_dir {
                    dirs.contains(p)
                } else {
                    p == MANIFEST || files.contains(p)
                }
            })
        }
        Some(Err(why)) => {
            way.push(format!("{MANIFEST} (not a maglev manifest: {why})"));
            legacy(dir, &mut way)
        }
        None => legacy(dir, &mut way),
    };
    // A folder that is in the way is named once, not with everything inside it.
    let mut skip: Option<String> = None;
    for f in &found {
        if skip
            .as_ref()
            .is_some_and(|s| f.path.starts_with(&format!("{s}/")))
        {
            continue;
        }
        if !allowed(&f.path, f.is_dir) {
            if f.is_dir {
                way.push(format!("{}/", f.path));
                skip = Some(f.path.clone());
            } else if way.iter().all(|w| !w.starts_with(&format!("{} (", f.path))) {
                way.push(f.path.clone());
            }
        }
    }
    Ok(if way.is_empty() {
        Verdict::Result
    } else {
        Verdict::Foreign(way)
    })
}

/// The files of a run's figures before the manifest existed.
const LEGACY_FIGURES: [&str; 5] = [
    "fig11_gaps",
    "fig12_body_accel",
    "fig13_deflection",
    "fig14_psd",
    "position",
];

/// The test for a folder without manifest: which paths a result written before the manifest
/// existed may hold. A `summary.json` or `sweep.json` that is not this program's is noted in
/// `way` with the reason.
fn legacy(dir: &Path, way: &mut Vec<String>) -> Allowed {
    let json = |name: &str| -> Option<serde_json::Value> {
        let path = dir.join(name);
        std::fs::symlink_metadata(&path).ok()?;
        std::fs::read_to_string(&path)
            .ok()
            .and_then(|t| serde_json::from_str(&t).ok())
            .or(Some(serde_json::Value::Null))
    };
    if let Some(v) = json("summary.json") {
        if is_run_summary(&v) {
            return Box::new(|p: &str, is_dir: bool| !is_dir && is_legacy_run_file(p));
        }
        way.push("summary.json (not a maglev run summary)".into());
    }
    if let Some(v) = json("sweep.json") {
        if v.get("format").and_then(serde_json::Value::as_str) == Some(crate::sweep::FORMAT) {
            return Box::new(is_legacy_sweep_path);
        }
        way.push("sweep.json (not a maglev sweep description)".into());
    }
    Box::new(|_: &str, _: bool| false)
}

/// A `summary.json` as `maglev run` writes it: an object with its status, software version,
/// simulated time and spans.
fn is_run_summary(v: &serde_json::Value) -> bool {
    matches!(
        v.get("status").and_then(serde_json::Value::as_str),
        Some("ok" | "failed")
    ) && v
        .get("software_version")
        .is_some_and(serde_json::Value::is_string)
        && v.get("simulated_time").is_some_and(serde_json::Value::is_number)
        && v.get("spans").is_some_and(serde_json::Value::is_array)
}

fn is_legacy_run_file(p: &str) -> bool {
    matches!(
        p,
        "summary.json" | "timeseries.csv" | "timeseries.parquet" | "psd.csv" | "spans.csv" | "report.html"
    ) || LEGACY_FIGURES
        .iter()
        .any(|f| p == format!("{f}.svg") || p == format!("{f}.png"))
}

fn is_legacy_sweep_path(p: &str, is_dir: bool) -> bool {
    let parts: Vec<&str> = p.split('/').collect();
    let run = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    match (parts.as_slice(), is_dir) {
        (["sweep.csv" | "sweep.parquet" | "sweep.json" | "sweep.html"], false) => true,
        (["plots" | "runs"], true) => true,
        (["plots", f], false) => f.ends_with(".svg"),
        (["runs", r], true) => run(r),
        (["runs", r, "timeseries.csv" | "summary.json"], false) => run(r),
        _ => false,
    }
}

/// Does `dir` hold every file its manifest lists, with the listed size? (A result moved into
/// place by a later run after an interruption must be whole.)
pub fn is_complete(dir: &Path) -> bool {
    match read(dir) {
        Some(Ok(m)) => m.files.iter().all(|f| {
            std::fs::symlink_metadata(dir.join(&f.path)).is_ok_and(|md| !md.is_dir() && md.len() == f.bytes)
        }),
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(name: &str) -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("maglev-manifest-unit-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn a_manifest_lists_every_file_and_its_size() {
        let d = tmp("list");
        std::fs::create_dir_all(d.join("runs/3")).unwrap();
        std::fs::write(d.join("runs/3/summary.json"), "{}").unwrap();
        std::fs::write(d.join("sweep.csv"), "run\n0\n").unwrap();
        write(&d).unwrap();
        let m = read(&d).unwrap().unwrap();
        assert_eq!(
            m.files,
            vec![
                FileEntry {
                    path: "runs/3/summary.json".into(),
                    bytes: 2
                },
                FileEntry {
                    path: "sweep.csv".into(),
                    bytes: 6
                },
            ]
        );
        assert_eq!(judge(&d).unwrap(), Verdict::Result);
        assert!(is_complete(&d));
        // A file that is not listed is in the way; a listed file of another size is incomplete.
        std::fs::write(d.join("runs/notes.txt"), "mine").unwrap();
        assert_eq!(
            judge(&d).unwrap(),
            Verdict::Foreign(vec!["runs/notes.txt".into()])
        );
        std::fs::write(d.join("sweep.csv"), "run\n").unwrap();
        assert!(!is_complete(&d));
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_summary_json_of_any_content_does_not_make_a_result() {
        let d = tmp("foreign");
        std::fs::write(d.join("summary.json"), "{}").unwrap();
        std::fs::write(d.join("thesis.tex"), "x").unwrap();
        assert_eq!(
            judge(&d).unwrap(),
            Verdict::Foreign(vec![
                "summary.json (not a maglev run summary)".into(),
                "thesis.tex".into()
            ])
        );
        // A manifest of another program does not either.
        std::fs::write(
            d.join(MANIFEST),
            r#"{"software":"other","format":"x","software_version":"1","files":[]}"#,
        )
        .unwrap();
        let Verdict::Foreign(way) = judge(&d).unwrap() else {
            panic!("taken for a result")
        };
        assert!(
            way[0].starts_with("maglev-manifest.json (not a maglev manifest"),
            "{way:?}"
        );
        assert!(way.contains(&"thesis.tex".to_string()), "{way:?}");
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn results_written_before_the_manifest_are_recognised_by_their_content() {
        let d = tmp("legacy");
        let summary = r#"{"status":"ok","software_version":"0.1.0","simulated_time":1.0,"spans":[]}"#;
        std::fs::write(d.join("summary.json"), summary).unwrap();
        std::fs::write(d.join("timeseries.csv"), "time\n").unwrap();
        std::fs::write(d.join("fig11_gaps.svg"), "<svg/>").unwrap();
        assert_eq!(judge(&d).unwrap(), Verdict::Result);
        std::fs::create_dir(d.join("mine")).unwrap();
        std::fs::write(d.join("mine/a.txt"), "x").unwrap();
        assert_eq!(judge(&d).unwrap(), Verdict::Foreign(vec!["mine/".into()]));
        let s = tmp("legacy-sweep");
        std::fs::write(s.join("sweep.json"), r#"{"format":"maglev-sweep/1"}"#).unwrap();
        std::fs::create_dir_all(s.join("runs/12")).unwrap();
        std::fs::write(s.join("runs/12/summary.json"), summary).unwrap();
        std::fs::create_dir_all(s.join("plots")).unwrap();
        std::fs::write(s.join("plots/x.svg"), "<svg/>").unwrap();
        assert_eq!(judge(&s).unwrap(), Verdict::Result);
        std::fs::write(s.join("runs/12/thesis.tex"), "x").unwrap();
        assert_eq!(
            judge(&s).unwrap(),
            Verdict::Foreign(vec!["runs/12/thesis.tex".into()])
        );
        std::fs::remove_dir_all(&d).unwrap();
        std::fs::remove_dir_all(&s).unwrap();
    }
}

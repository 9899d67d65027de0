//! Data safety of output folders through the real binary (issue 16): a folder is replaced only
//! when its content is a previous result, replacing survives a kill at any point, signals and
//! dead processes leave nothing behind, racing processes both keep their results, `sweep merge`
//! never overwrites or trusts an edited shard, and `--jobs` is capped.

use serde_json::Value;
use std::collections::BTreeMap;
use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

mod common;

use common::{maglev, read_json, scenario_path, stderr, stdout, tmp};

const MANIFEST: &str = "maglev-manifest.json";

fn code(o: &Output) -> Option<i32> {
    o.status.code()
}

fn assert_ok(o: &Output) {
    assert_eq!(code(o), Some(0), "stderr: {}", stderr(o));
}

/// `maglev` with extra environment variables.
fn maglev_env(args: &[&str], dir: &Path, env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_maglev"));
    c.args(args).current_dir(dir).env_remove("RAYON_NUM_THREADS");
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().expect("run maglev")
}

/// `maglev` started in the background, its output captured.
fn spawn(args: &[&str], dir: &Path) -> Child {
    Command::new(env!("CARGO_BIN_EXE_maglev"))
        .args(args)
        .current_dir(dir)
        .env_remove("RAYON_NUM_THREADS")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start maglev")
}

/// A short moving-force run of `duration` seconds into `out` (the duration tells results apart).
fn mf_run(dir: &Path, out: &str, duration: &str, env: &[(&str, &str)]) -> Output {
    let sc = scenario_path("moving_force.toml");
    let set = format!("run.duration={duration}");
    maglev_env(
        &["run", "--quiet", "--scenario", &sc, "--set", &set, "--out", out],
        dir,
        env,
    )
}

/// Every file under `dir` but the manifest, with its size.
fn files_of(dir: &Path) -> BTreeMap<String, u64> {
    fn walk(root: &Path, rel: &str, out: &mut BTreeMap<String, u64>) {
        for e in std::fs::read_dir(root.join(rel)).unwrap() {
            let e = e.unwrap();
            let name = e.file_name().to_string_lossy().into_owned();
            let path = if rel.is_empty() {
                name
            } else {
                format!("{rel}/{name}")
            };
            let m = std::fs::symlink_metadata(e.path()).unwrap();
            if m.is_dir() {
                walk(root, &path, out);
            } else if path != MANIFEST {
                out.insert(path, m.len());
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, "", &mut out);
    out
}

/// `dir` is a whole result: its manifest (from this software) lists exactly the files there,
/// with their sizes. Returns the manifest.
fn assert_complete(dir: &Path) -> Value {
    let m = read_json(&dir.join(MANIFEST));
    assert_eq!(m["software"], "maglev", "{}", dir.display());
    let listed: BTreeMap<String, u64> = m["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| {
            (
                f["path"].as_str().unwrap().to_string(),
                f["bytes"].as_u64().unwrap(),
            )
        })
        .collect();
    assert_eq!(
        listed,
        files_of(dir),
        "{} is not the result its manifest lists",
        dir.display()
    );
    m
}

/// The simulated time of the complete run result in `dir`.
fn simulated(dir: &Path) -> f64 {
    assert_complete(dir);
    read_json(&dir.join("summary.json"))["simulated_time"]
        .as_f64()
        .unwrap()
}

/// Staging (`.partial-`) and set-aside (`.old-`) folders in `dir`.
fn leftovers(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".partial-") || n.contains(".old-"))
        .collect();
    v.sort();
    v
}

/// Wait until a staging folder for `out` appears in `dir` (and, when `inside` is given, holds
/// that path), or panic after a minute.
fn wait_for_staging(dir: &Path, out: &str, inside: Option<&str>, child: &mut Child) -> PathBuf {
    let start = Instant::now();
    loop {
        let found = std::fs::read_dir(dir).unwrap().find_map(|e| {
            let e = e.unwrap();
            let n = e.file_name().to_string_lossy().into_owned();
            let ready = n.starts_with(&format!(".{out}.partial-"))
                && inside.is_none_or(|p| e.path().join(p).exists());
            ready.then(|| e.path())
        });
        if let Some(p) = found {
            return p;
        }
        if let Some(s) = child.try_wait().unwrap() {
            panic!("maglev ended ({s}) before its staging folder appeared");
        }
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "no staging folder for {out}"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}

fn send(child: &Child, signal: &str) {
    let ok = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .unwrap()
        .success();
    assert!(ok, "kill -{signal}");
}

// ---------------------------------------------------------------------------------------
// 1. A result is recognised by its content.

#[test]
fn a_summary_json_of_any_content_does_not_make_a_folder_replaceable() {
    let d = tmp("safety", "foreign");
    // The reported case: `{}` as summary.json beside a thesis.
    std::fs::create_dir(d.join("proj")).unwrap();
    std::fs::write(d.join("proj/summary.json"), "{}\n").unwrap();
    std::fs::write(d.join("proj/thesis.tex"), "x\n").unwrap();
    let o = mf_run(&d, "proj", "0.2", &[]);
    assert_eq!(code(&o), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("output folder proj exists and does not hold a previous maglev result")
            && e.contains("in the way: summary.json (not a maglev run summary), thesis.tex")
            && e.contains("--force"),
        "{e}"
    );
    assert_eq!(std::fs::read_to_string(d.join("proj/thesis.tex")).unwrap(), "x\n");
    assert_eq!(
        std::fs::read_to_string(d.join("proj/summary.json")).unwrap(),
        "{}\n"
    );
    assert_eq!(files_of(&d.join("proj")).len(), 2);
    assert!(leftovers(&d).is_empty());
    // The same for a sweep and a `sweep.json` that is not one.
    std::fs::create_dir(d.join("sw")).unwrap();
    std::fs::write(d.join("sw/sweep.json"), "{\"format\": \"mine\"}").unwrap();
    std::fs::write(d.join("sw/data.csv"), "1,2\n").unwrap();
    let sc = scenario_path("moving_force.toml");
    let o = maglev(
        &[
            "sweep",
            "--quiet",
            "--scenario",
            &sc,
            "--set",
            "run.duration=0.2",
            "--vary",
            "motion.speed=50",
            "--out",
            "sw",
        ],
        &d,
    );
    assert_eq!(code(&o), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("in the way: sweep.json (not a maglev sweep description), data.csv"),
        "{}",
        stderr(&o)
    );
    assert_eq!(files_of(&d.join("sw")).len(), 2);
    // --force keeps its meaning.
    let sc = scenario_path("moving_force.toml");
    assert_ok(&maglev(
        &[
            "run",
            "--quiet",
            "--force",
            "--scenario",
            &sc,
            "--set",
            "run.duration=0.2",
            "--out",
            "proj",
        ],
        &d,
    ));
    assert!(!d.join("proj/thesis.tex").exists());
    assert_eq!(simulated(&d.join("proj")), 0.2);
}

#[test]
fn a_previous_result_is_replaced_only_while_it_holds_nothing_else() {
    let d = tmp("safety", "previous");
    assert_ok(&mf_run(&d, "r", "0.2", &[]));
    // The manifest lists exactly what the run wrote.
    let m = assert_complete(&d.join("r"));
    let listed: Vec<&str> = m["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["path"].as_str().unwrap())
        .collect();
    for f in ["summary.json", "timeseries.csv", "report.html"] {
        assert!(listed.contains(&f), "{f} not listed: {listed:?}");
    }
    assert_ok(&mf_run(&d, "r", "0.3", &[]));
    assert_eq!(simulated(&d.join("r")), 0.3);
    // A file the result does not have is in the way, even deep inside.
    std::fs::create_dir(d.join("r/mine")).unwrap();
    std::fs::write(d.join("r/mine/notes.txt"), "keep").unwrap();
    let o = mf_run(&d, "r", "0.2", &[]);
    assert_eq!(code(&o), Some(2));
    assert!(stderr(&o).contains("in the way: mine/."), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(d.join("r/mine/notes.txt")).unwrap(),
        "keep"
    );
    std::fs::remove_dir_all(d.join("r/mine")).unwrap();
    assert_eq!(simulated(&d.join("r")), 0.3, "the refused run changed the result");
    // A result written before the manifest existed is recognised by its summary and files...
    std::fs::remove_file(d.join("r").join(MANIFEST)).unwrap();
    std::fs::write(d.join("r/thesis.tex"), "x").unwrap();
    let o = mf_run(&d, "r", "0.2", &[]);
    assert_eq!(code(&o), Some(2));
    assert!(stderr(&o).contains("in the way: thesis.tex."), "{}", stderr(&o));
    std::fs::remove_file(d.join("r/thesis.tex")).unwrap();
    assert_ok(&mf_run(&d, "r", "0.2", &[]));
    assert_eq!(simulated(&d.join("r")), 0.2);
    // ... and so is a sweep's, with kept series.
    let sc = scenario_path("moving_force.toml");
    let sweep = |out: &str| {
        maglev(
            &[
                "sweep",
                "--quiet",
                "--scenario",
                &sc,
                "--set",
                "run.duration=0.2",
                "--vary",
                "motion.speed=50,60",
                "--keep-series",
                "--out",
                out,
            ],
            &d,
        )
    };
    assert_ok(&sweep("s"));
    assert_complete(&d.join("s"));
    std::fs::remove_file(d.join("s").join(MANIFEST)).unwrap();
    std::fs::write(d.join("s/runs/1/plot.py"), "x").unwrap();
    let o = sweep("s");
    assert_eq!(code(&o), Some(2));
    assert!(
        stderr(&o).contains("in the way: runs/1/plot.py."),
        "{}",
        stderr(&o)
    );
    std::fs::remove_file(d.join("s/runs/1/plot.py")).unwrap();
    assert_ok(&sweep("s"));
    assert_complete(&d.join("s"));
    assert!(leftovers(&d).is_empty());
}

// ---------------------------------------------------------------------------------------
// 2. Replacing survives a kill at any point.

/// For each point of the replace a kill can hit, on both ways of replacing: right after the
/// kill a complete result is in place (or, between the two renames of the fallback, both are
/// complete beside it), and the next run into the folder finishes or undoes what was left.
#[test]
fn a_kill_at_any_point_of_a_replace_leaves_a_complete_result() {
    // (rename mode, kill point, what is at the target right after the kill)
    let cases = [
        ("exchange", "staged", Some(0.2)),
        ("exchange", "swapped", Some(0.3)),
        ("fallback", "staged", Some(0.2)),
        ("fallback", "aside", None),
        ("fallback", "swapped", Some(0.3)),
    ];
    for (mode, point, after_kill) in cases {
        let d = tmp("safety", &format!("kill-{mode}-{point}"));
        assert_ok(&mf_run(&d, "out", "0.2", &[]));
        let o = mf_run(
            &d,
            "out",
            "0.3",
            &[("MAGLEV_TEST_RENAME", mode), ("MAGLEV_TEST_KILL_AT", point)],
        );
        assert_eq!(
            o.status.signal(),
            Some(9),
            "{mode}/{point}: {:?} {}",
            o.status,
            stderr(&o)
        );
        let left = leftovers(&d);
        match after_kill {
            Some(t) => {
                assert_eq!(simulated(&d.join("out")), t, "{mode}/{point}");
                assert_eq!(left.len(), 1, "{mode}/{point}: {left:?}");
            }
            None => {
                // Between the renames: the old result set aside, the new one staged, both whole.
                assert!(!d.join("out").exists());
                assert_eq!(left.len(), 2, "{left:?}");
                let times: Vec<f64> = left.iter().map(|l| simulated(&d.join(l))).collect();
                assert!(
                    left[0].starts_with(".out.old-") && times[0] == 0.2,
                    "{left:?} {times:?}"
                );
                assert!(
                    left[1].starts_with(".out.partial-") && times[1] == 0.3,
                    "{left:?} {times:?}"
                );
                // The next run into the folder first finishes that replacement (a kill right
                // after it prepared its own folder shows what it found).
                let o = mf_run(&d, "out", "0.4", &[("MAGLEV_TEST_KILL_AT", "staged")]);
                assert_eq!(o.status.signal(), Some(9), "{}", stderr(&o));
                assert!(
                    stderr(&o).contains("moved in the complete result it had written"),
                    "{}",
                    stderr(&o)
                );
                assert_eq!(simulated(&d.join("out")), 0.3);
            }
        }
        // A later run cleans up and replaces as usual.
        let o = mf_run(&d, "out", "0.4", &[]);
        assert_ok(&o);
        assert!(
            stderr(&o).contains("note: removed what stopped maglev processes left"),
            "{}",
            stderr(&o)
        );
        assert_eq!(simulated(&d.join("out")), 0.4, "{mode}/{point}");
        assert!(leftovers(&d).is_empty(), "{mode}/{point}: {:?}", leftovers(&d));
    }
}

#[test]
fn both_ways_of_replacing_replace_whole() {
    for mode in ["exchange", "fallback"] {
        let d = tmp("safety", &format!("replace-{mode}"));
        assert_ok(&mf_run(&d, "out", "0.2", &[]));
        assert_ok(&mf_run(&d, "out", "0.3", &[("MAGLEV_TEST_RENAME", mode)]));
        assert_eq!(simulated(&d.join("out")), 0.3);
        assert!(leftovers(&d).is_empty(), "{mode}: {:?}", leftovers(&d));
    }
}

// ---------------------------------------------------------------------------------------
// 3. Signals and dead processes' leftovers.

#[test]
fn sigterm_during_a_run_removes_its_staging_folder_and_keeps_the_previous_result() {
    let d = tmp("safety", "sigterm");
    assert_ok(&maglev(
        &["run", "--quiet", "--set", "run.duration=0.5", "--out", "odu"],
        &d,
    ));
    let before = std::fs::read(d.join("odu/summary.json")).unwrap();
    let mut child = spawn(
        &[
            "run",
            "--quiet",
            "--set",
            "run.duration=2000",
            "--set",
            "run.output_interval=0.1",
            "--out",
            "odu",
        ],
        &d,
    );
    wait_for_staging(&d, "odu", None, &mut child);
    std::thread::sleep(Duration::from_millis(100));
    send(&child, "TERM");
    let o = child.wait_with_output().unwrap();
    assert_eq!(code(&o), Some(143), "{:?} {}", o.status, stderr(&o));
    assert!(stderr(&o).contains("stopped by SIGTERM"), "{}", stderr(&o));
    assert!(leftovers(&d).is_empty(), "{:?}", leftovers(&d));
    assert_eq!(std::fs::read(d.join("odu/summary.json")).unwrap(), before);
    assert_eq!(simulated(&d.join("odu")), 0.5);
}

#[test]
fn sigint_during_a_sweep_with_kept_series_leaves_nothing() {
    let d = tmp("safety", "sigint");
    let sc = scenario_path("moving_force.toml");
    let mut child = spawn(
        &[
            "sweep",
            "--quiet",
            "--scenario",
            &sc,
            "--set",
            "run.duration=0.4",
            "--vary",
            "motion.speed=20:300:1",
            "--keep-series",
            "--out",
            "big",
        ],
        &d,
    );
    // Runs are being written into the staging folder by the worker threads.
    wait_for_staging(&d, "big", Some("runs/1/summary.json"), &mut child);
    send(&child, "INT");
    let o = child.wait_with_output().unwrap();
    assert_eq!(code(&o), Some(130), "{:?} {}", o.status, stderr(&o));
    assert!(stderr(&o).contains("stopped by SIGINT"), "{}", stderr(&o));
    // Nothing left that looks like a result, and no staging folder.
    let names: Vec<String> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.is_empty(), "{names:?}");
}

/// Staging folders are removed only for processes of this host that are no longer running.
#[test]
fn leftovers_of_live_processes_and_other_hosts_are_left_alone() {
    let d = tmp("safety", "stale");
    assert_ok(&mf_run(&d, "out", "0.3", &[]));
    let mut c = Command::new("true").spawn().unwrap();
    let dead = c.id();
    c.wait().unwrap();
    let live = std::process::id();
    let dead_here = format!(".out.partial-{dead}");
    let dead_old = format!(".out.old-{dead}");
    let live_here = format!(".out.partial-{live}");
    let dead_elsewhere = format!(".out.partial-{dead}@some-other-host");
    let other_target = format!(".out2.partial-{dead}");
    for f in [&dead_here, &dead_old, &live_here, &dead_elsewhere, &other_target] {
        std::fs::create_dir(d.join(f)).unwrap();
        std::fs::write(d.join(f).join("timeseries.csv"), "time\n").unwrap();
    }
    let o = mf_run(&d, "out", "0.2", &[]);
    assert_ok(&o);
    assert!(
        stderr(&o).contains(&dead_here) && stderr(&o).contains(&dead_old),
        "{}",
        stderr(&o)
    );
    assert_eq!(leftovers(&d), {
        let mut v = vec![live_here, dead_elsewhere, other_target];
        v.sort();
        v
    });
    assert_eq!(simulated(&d.join("out")), 0.2);
}

// ---------------------------------------------------------------------------------------
// 5. Racing processes.

/// A long run starts into `race`, a short one into the same folder starts after it and ends
/// first: the long one finds the folder written by another process and keeps its own result
/// beside it in the first free `race.k`, with a warning and exit 0. Both when the folder did
/// not exist and when it held a previous result (then replaced by the short run).
#[test]
fn two_runs_racing_into_one_folder_both_keep_their_results() {
    let d = tmp("safety", "race");
    for (previous, sibling, verb) in [(false, "race.1", "written"), (true, "race.2", "replaced")] {
        if previous {
            assert_ok(&mf_run(&d, "race", "0.3", &[]));
        }
        let mut long = spawn(
            &[
                "run",
                "--quiet",
                "--set",
                "run.duration=1000",
                "--set",
                "run.output_interval=0.1",
                "--out",
                "race",
            ],
            &d,
        );
        wait_for_staging(&d, "race", None, &mut long);
        let short = mf_run(&d, "race", "0.2", &[]);
        assert_ok(&short);
        assert!(
            long.try_wait().unwrap().is_none(),
            "the long run ended first: no race to test"
        );
        let o = long.wait_with_output().unwrap();
        assert_ok(&o);
        let warning = format!(
            "warning: race was {verb} by another process while this one ran; this result was kept in {sibling} instead"
        );
        assert!(stderr(&o).contains(&warning), "{}", stderr(&o));
        assert!(
            stdout(&o).contains(&format!("results written to {sibling}\n")),
            "{}",
            stdout(&o)
        );
        assert_eq!(
            read_json(&d.join("race/summary.json"))["scenario"],
            "moving_force"
        );
        assert_eq!(simulated(&d.join("race")), 0.2);
        assert_eq!(
            read_json(&d.join(sibling).join("summary.json"))["scenario"],
            "odu"
        );
        assert_eq!(simulated(&d.join(sibling)), 1000.0);
        assert!(leftovers(&d).is_empty());
    }
}

// ---------------------------------------------------------------------------------------
// 4. sweep merge.

fn shard(d: &Path, i: usize, out: &str) -> Output {
    let sc = scenario_path("moving_force.toml");
    let s = format!("{i}/2");
    maglev(
        &[
            "sweep",
            "--quiet",
            "--scenario",
            &sc,
            "--set",
            "run.duration=0.2",
            "--vary",
            "motion.speed=40:70:10",
            "--shard",
            &s,
            "--out",
            out,
        ],
        d,
    )
}

fn sha256_hex(path: &Path) -> String {
    use sha2::Digest;
    let bytes = std::fs::read(path).unwrap();
    sha2::Sha256::digest(&bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

#[test]
fn merge_refuses_an_out_over_its_inputs() {
    let d = tmp("safety", "merge-out");
    std::fs::create_dir(d.join("shards")).unwrap();
    assert_ok(&shard(&d, 1, "shards/a"));
    assert_ok(&shard(&d, 2, "shards/b"));
    let a_csv = std::fs::read(d.join("shards/a/sweep.csv")).unwrap();
    for (out, how) in [
        ("shards/a", "is the input shard shards/a"),
        ("shards/./b", "is the input shard shards/b"),
        ("shards/a/merged", "lies inside the input shard shards/a"),
        ("shards", "holds the input shard shards/a"),
    ] {
        let o = maglev(
            &[
                "sweep", "merge", "--quiet", "shards/a", "shards/b", "--out", out, "--force",
            ],
            &d,
        );
        assert_eq!(code(&o), Some(2), "{out}: {}", stderr(&o));
        assert!(
            stderr(&o).contains(&format!("--out {out} {how}")),
            "{out}: {}",
            stderr(&o)
        );
    }
    assert_eq!(std::fs::read(d.join("shards/a/sweep.csv")).unwrap(), a_csv);
    assert!(!d.join("shards/a/merged").exists());
    assert!(leftovers(&d).is_empty() && leftovers(&d.join("shards")).is_empty());
    assert_ok(&maglev(
        &[
            "sweep", "merge", "--quiet", "shards/a", "shards/b", "--out", "merged",
        ],
        &d,
    ));
    assert_complete(&d.join("merged"));
}

#[test]
fn merge_detects_a_shard_table_edited_after_it_was_written() {
    let d = tmp("safety", "merge-edit");
    assert_ok(&shard(&d, 1, "a"));
    assert_ok(&shard(&d, 2, "b"));
    // Each table's SHA-256 is recorded beside it (the value `sha256sum` prints).
    for s in ["a", "b"] {
        let meta = read_json(&d.join(s).join("sweep.json"));
        assert_eq!(
            meta["table"]["csv_sha256"],
            sha256_hex(&d.join(s).join("sweep.csv")),
            "{s}"
        );
    }
    // One digit of a result changed by hand.
    let path = d.join("b/sweep.csv");
    let text = std::fs::read_to_string(&path).unwrap();
    let (head, rows) = text.split_once('\n').unwrap();
    let first_row = rows.split('\n').next().unwrap();
    let pos = first_row.rfind(|c: char| ('1'..='8').contains(&c)).unwrap();
    let mut edited = rows.to_string();
    let digit = edited.as_bytes()[pos];
    edited.replace_range(pos..=pos, &char::from(digit + 1).to_string());
    std::fs::write(&path, format!("{head}\n{edited}")).unwrap();
    let o = maglev(&["sweep", "merge", "--quiet", "a", "b", "--out", "merged"], &d);
    assert_eq!(code(&o), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("b: sweep.csv was changed after the shard wrote it"),
        "{}",
        stderr(&o)
    );
    assert!(!d.join("merged").exists() && leftovers(&d).is_empty());
    // The table restored, the merge goes through; its own checksum is recorded too.
    std::fs::write(&path, text).unwrap();
    assert_ok(&maglev(
        &["sweep", "merge", "--quiet", "a", "b", "--out", "merged"],
        &d,
    ));
    let meta = read_json(&d.join("merged/sweep.json"));
    assert_eq!(
        meta["table"]["csv_sha256"],
        sha256_hex(&d.join("merged/sweep.csv"))
    );
    // A shard written before checksums were recorded merges with a warning.
    let mut old = read_json(&d.join("a/sweep.json"));
    old["table"].as_object_mut().unwrap().remove("csv_sha256");
    std::fs::write(
        d.join("a/sweep.json"),
        serde_json::to_string_pretty(&old).unwrap(),
    )
    .unwrap();
    let o = maglev(&["sweep", "merge", "--quiet", "a", "b", "--out", "merged"], &d);
    assert_ok(&o);
    assert!(
        stderr(&o).contains("a: sweep.json records no checksum of sweep.csv"),
        "{}",
        stderr(&o)
    );
}

// ---------------------------------------------------------------------------------------
// 8. Threads.

#[test]
fn jobs_are_capped_at_the_runs_and_the_cores() {
    let d = tmp("safety", "jobs");
    let cores = std::thread::available_parallelism().unwrap().get();
    let sc = scenario_path("moving_force.toml");
    let sweep = |out: &str, speeds: &str, jobs: &str| {
        maglev(
            &[
                "sweep",
                "--scenario",
                &sc,
                "--set",
                "run.duration=0.2",
                "--vary",
                speeds,
                "--jobs",
                jobs,
                "--out",
                out,
            ],
            &d,
        )
    };
    let threads = |n: usize| format!(" on {n} thread{}\n", if n == 1 { "" } else { "s" });
    // Ten points: as many threads as the machine has (up to ten).
    let o = sweep("many", "motion.speed=40:130:10", "10000");
    assert_ok(&o);
    let used = cores.min(10);
    assert!(stdout(&o).contains(&threads(used)), "{}", stdout(&o));
    assert!(
        stderr(&o).contains(&format!("note: --jobs 10000: {used} thread")),
        "{}",
        stderr(&o)
    );
    let one = sweep("one", "motion.speed=40:130:10", "1");
    assert_ok(&one);
    assert!(stdout(&one).contains(&threads(1)), "{}", stdout(&one));
    assert_eq!(
        std::fs::read(d.join("many/sweep.csv")).unwrap(),
        std::fs::read(d.join("one/sweep.csv")).unwrap()
    );
    // One point: one thread.
    let o = sweep("single", "motion.speed=40", "10000");
    assert_ok(&o);
    assert!(stdout(&o).contains(&threads(1)), "{}", stdout(&o));
}

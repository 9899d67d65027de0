//! The real `maglev run` binary: ride results in `summary.json`, `psd.csv`, figures,
//! `report.html`, Parquet, `[ride]` scenario keys, determinism and the progress bar.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

use serde_json::Value;

mod common;

use common::{maglev, read_json, scenario_path, stderr, tmp};

fn summary(dir: &Path) -> Value {
    read_json(&dir.join("summary.json"))
}

/// Header and columns of a CSV file of numbers.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let mut cols = vec![Vec::new(); header.len()];
    for l in lines {
        for (c, v) in l.split(',').enumerate() {
            cols[c].push(v.parse::<f64>().unwrap());
        }
    }
    (header, cols)
}

fn column(path: &Path, name: &str) -> Vec<f64> {
    let (h, cols) = read_csv(path);
    let i = h.iter().position(|x| x == name).unwrap();
    cols[i].clone()
}

fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect()
}

const FIGURES: [&str; 5] = [
    "fig11_gaps",
    "fig12_body_accel",
    "fig13_deflection",
    "fig14_psd",
    "position",
];

/// ODU run: the ride object agrees with the core's own peak and with the RMS computed here
/// from `timeseries.csv`; `psd.csv` has the stated bins and units; every figure is written as
/// SVG and 960 x 540 PNG; the report is self-contained and says no UTACV curve was supplied;
/// a second run gives byte-identical files.
#[test]
fn odu_run_writes_ride_figures_and_report_deterministically() {
    let d = tmp("run", "odu");
    let o = maglev(&["run", "--quiet", "--out", "a"], &d);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let s = summary(&d.join("a"));
    let r = &s["ride"];
    assert_eq!(r["status"], "assessed");
    assert_eq!(r["channel"], "body_accel");
    let peak = r["max_abs_accel"].as_f64().unwrap();
    assert!((peak - s["max_abs_body_accel"].as_f64().unwrap()).abs() < 1e-12);
    assert_eq!(r["verdicts"]["peak_0_05g"], s["accel_ok"]);
    let a = column(&d.join("a/timeseries.csv"), "body_accel");
    let rms = (a.iter().map(|x| x * x).sum::<f64>() / a.len() as f64).sqrt();
    assert!((r["rms_accel"].as_f64().unwrap() / rms - 1.0).abs() < 1e-12);
    assert_eq!(r["samples"], a.len());
    // 2 ms output interval.
    assert!((r["sample_rate_hz"].as_f64().unwrap() - 500.0).abs() < 1e-6);
    for k in [
        "weighted_rms_wk",
        "sperling_vertical",
        "resolution_hz",
        "segment_s",
    ] {
        assert!(r[k].as_f64().is_some_and(|x| x > 0.0), "{k}: {}", r[k]);
    }
    assert_eq!(r["utacv_supplied"], false);

    // `maglev ride` on the run's own CSV gives the same assessment as the run.
    let o = maglev(
        &["ride", "a/timeseries.csv", "--column", "body_accel", "--json"],
        &d,
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let standalone: Value = serde_json::from_slice(&o.stdout).unwrap();
    for k in [
        "max_abs_accel",
        "rms_accel",
        "weighted_rms_wk",
        "sperling_vertical",
        "resolution_hz",
    ] {
        let (x, y) = (r[k].as_f64().unwrap(), standalone[k].as_f64().unwrap());
        assert!((x - y).abs() <= 1e-9 * x.abs(), "{k}: run {x}, ride {y}");
    }

    // psd.csv: bins 1 / segment duration apart, from 0 to Nyquist, g^2/Hz = (m/s^2)^2/Hz / g^2.
    let f = column(&d.join("a/psd.csv"), "frequency_hz");
    let g = column(&d.join("a/psd.csv"), "psd_m2_s4_per_hz");
    let g2 = column(&d.join("a/psd.csv"), "psd_g2_per_hz");
    let df = f[1] - f[0];
    assert!((df * r["segment_s"].as_f64().unwrap() - 1.0).abs() < 1e-9);
    assert_eq!(f[0], 0.0);
    assert!((f[f.len() - 1] - 250.0).abs() <= df);
    for (x, y) in g.iter().zip(&g2) {
        assert!((x / 9.80665f64.powi(2) - y).abs() <= 1e-12 * x.abs().max(1e-300));
    }

    let out = files(&d.join("a"));
    for fig in FIGURES {
        let svg = String::from_utf8(out[&format!("{fig}.svg")].clone()).unwrap();
        assert!(
            svg.contains("<svg") && svg.trim_end().ends_with("</svg>"),
            "{fig}.svg"
        );
        let png = png::Decoder::new(std::io::Cursor::new(out[&format!("{fig}.png")].clone()));
        let info = png.read_info().unwrap().info().clone();
        assert_eq!(
            (info.width, info.height),
            (1920, 1080),
            "{fig}.png: twice the SVG size"
        );
    }

    let html = String::from_utf8(out["report.html"].clone()).unwrap();
    for needle in [
        "No UTACV curve was supplied",
        "Peak body vertical acceleration",
        "ISO 2631-1 frequency-weighted RMS",
        "Sperling ride index",
        "Modal tables",
        "heave",
        "Levitation per magnet",
        "Assumptions",
        concat!("maglev ", env!("CARGO_PKG_VERSION")),
        "hann window, segment",
    ] {
        assert!(html.contains(needle), "report.html lacks `{needle}`");
    }
    // Where the peaks happened, as summary.json has them (issue 16, item 10): the ODU peak
    // body acceleration as the vehicle leaves the last span.
    let s: Value = serde_json::from_slice(&out["summary.json"]).unwrap();
    for key in ["max_abs_body_accel_at", "min_gap_at", "max_gap_at"] {
        let p = &s[key];
        let magnet = p["magnet"]
            .as_u64()
            .map_or(String::new(), |m| format!("magnet {m}, "));
        let want = format!(
            "at {magnet}t = {:.3} s, x = {:.3} m, {}",
            p["time"].as_f64().unwrap(),
            p["position"].as_f64().unwrap(),
            p["place"].as_str().unwrap()
        );
        assert!(
            html.contains(&want),
            "report.html lacks the place of {key}: `{want}`"
        );
    }
    assert_eq!(s["max_abs_body_accel_at"]["place"], "leaving the guideway");
    assert_eq!(html.matches("<img ").count(), FIGURES.len());
    assert_eq!(
        html.matches("src=\"data:image/svg+xml;base64,").count(),
        FIGURES.len()
    );
    assert!(!html.contains("Figure not drawn"));
    for bad in ["src=\"http", "href=\"http", "url(http", "<script", "<link"] {
        assert!(!html.contains(bad), "report.html must not load `{bad}`");
    }

    // Same scenario, same bytes.
    let o = maglev(&["run", "--quiet", "--out", "b"], &d);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let again = files(&d.join("b"));
    assert_eq!(out.keys().collect::<Vec<_>>(), again.keys().collect::<Vec<_>>());
    for (name, bytes) in &out {
        assert!(bytes == &again[name], "{name} differs between two runs");
    }
}

/// `--format both` writes a Parquet file that reads back (parquet crate) equal to the CSV,
/// column by column, bit for bit; `--format parquet` writes no CSV.
#[test]
fn parquet_reads_back_equal_to_csv() {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    use parquet::record::Field;
    let d = tmp("run", "parquet");
    let o = maglev(&["run", "--quiet", "--format", "both", "--out", "both"], &d);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let (header, cols) = read_csv(&d.join("both/timeseries.csv"));
    let file = std::fs::File::open(d.join("both/timeseries.parquet")).unwrap();
    let reader = SerializedFileReader::new(file).unwrap();
    let schema = reader.metadata().file_metadata().schema_descr_ptr();
    let names: Vec<String> = schema.columns().iter().map(|c| c.name().to_string()).collect();
    assert_eq!(names, header);
    let mut rows = 0;
    for (r, row) in reader.get_row_iter(None).unwrap().enumerate() {
        let row = row.unwrap();
        for (c, (_, field)) in row.get_column_iter().enumerate() {
            let Field::Double(v) = field else {
                panic!("column {} is not DOUBLE", header[c])
            };
            assert_eq!(v.to_bits(), cols[c][r].to_bits(), "row {r} column {}", header[c]);
        }
        rows += 1;
    }
    assert_eq!(rows, cols[0].len());
    let kv = reader.metadata().file_metadata().key_value_metadata().unwrap();
    assert!(kv
        .iter()
        .any(|k| k.key == "scenario" && k.value.as_deref() == Some("odu")));

    let o = maglev(&["run", "--quiet", "--format", "parquet", "--out", "pq"], &d);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(d.join("pq/timeseries.parquet").exists());
    assert!(!d.join("pq/timeseries.csv").exists());
    let html = std::fs::read_to_string(d.join("pq/report.html")).unwrap();
    assert!(
        html.contains("<code>timeseries.parquet</code>") && !html.contains("<code>timeseries.csv</code>")
    );
}

/// Moving forces: no car body, no magnets. The ride is "not applicable", the figures that
/// need them are skipped and the report says which and why; the others are drawn.
#[test]
fn moving_force_skips_body_figures() {
    let d = tmp("run", "mf");
    let o = maglev(
        &[
            "run",
            "--quiet",
            "--scenario",
            &scenario_path("moving_force.toml"),
            "--out",
            "mf",
        ],
        &d,
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let s = summary(&d.join("mf"));
    assert_eq!(s["ride"]["status"], "not applicable");
    assert!(s["ride"]["reason"].as_str().unwrap().contains("no car body"));
    let out = files(&d.join("mf"));
    for fig in ["fig11_gaps", "fig12_body_accel", "fig14_psd"] {
        assert!(!out.contains_key(&format!("{fig}.svg")) && !out.contains_key(&format!("{fig}.png")));
    }
    for fig in ["fig13_deflection", "position"] {
        assert!(out.contains_key(&format!("{fig}.svg")) && out.contains_key(&format!("{fig}.png")));
    }
    assert!(!out.contains_key("psd.csv"));
    let html = String::from_utf8(out["report.html"].clone()).unwrap();
    assert_eq!(html.matches("Figure not drawn").count(), 3);
    assert!(html.contains("no magnets in this vehicle"));
    assert!(html.contains("Ride quality was not assessed"));
    assert!(html.contains("No vehicle modes"));
}

/// A run too short for a PSD (2 samples): the ride is an error with its reason, the PSD
/// figure is missing with that reason, and every number is still written.
#[test]
fn too_short_for_a_psd_still_writes_numbers() {
    let d = tmp("run", "short");
    let o = maglev(
        &["run", "--quiet", "--set", "run.duration=0.002", "--out", "s"],
        &d,
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("warning: ride quality not assessed"),
        "{}",
        stderr(&o)
    );
    let s = summary(&d.join("s"));
    assert_eq!(s["status"], "ok");
    assert_eq!(s["ride"]["status"], "error");
    assert!(
        s["ride"]["reason"].as_str().unwrap().contains("no PSD bin"),
        "{}",
        s["ride"]
    );
    assert!(d.join("s/timeseries.csv").exists());
    let html = std::fs::read_to_string(d.join("s/report.html")).unwrap();
    assert!(html.contains("Figure not drawn") && html.contains("no PSD bin"));
    assert!(d.join("s/fig12_body_accel.svg").exists());
}

/// A run that fails physically (gains far too low) still writes its report, marked failed.
#[test]
fn failed_run_report() {
    let d = tmp("run", "fail");
    let o = maglev(
        &[
            "run",
            "--quiet",
            "--allow-unstable",
            "--set",
            "levitation.proportional_gain=100.0",
            "--out",
            "f",
        ],
        &d,
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let s = summary(&d.join("f"));
    assert_eq!(s["status"], "failed");
    let html = std::fs::read_to_string(d.join("f/report.html")).unwrap();
    assert!(html.contains("Run FAILED"));
}

/// `[ride]` keys: inline and file limit curves and Welch options reach the assessment; the
/// worst ratio matches `psd.csv` read here; bad values name their key and exit 2.
#[test]
fn scenario_ride_keys() {
    let d = tmp("run", "keys");
    std::fs::create_dir_all(d.join("sc")).unwrap();
    let base = std::fs::read_to_string(scenario_path("sprung_mass.toml")).unwrap();
    std::fs::write(
        d.join("sc/curve.csv"),
        "# name: from file\nfrequency_hz,limit_g2_per_hz\n1,1e-2\n20,1e-2\n",
    )
    .unwrap();
    let text = format!(
        "{base}\n[ride]\nwindow = \"hamming\"\noverlap = 0.25\nsegment = 2.0\n\n[[ride.criteria]]\nfile = \"curve.csv\"\n\n[[ride.criteria]]\nname = \"inline\"\nvertices = [[1.0, 1.0e-9], [20.0, 1.0e-9]]\n"
    );
    std::fs::write(d.join("sc/s.toml"), text).unwrap();
    let o = maglev(&["run", "--quiet", "--scenario", "sc/s.toml", "--out", "o"], &d);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let r = &summary(&d.join("o"))["ride"];
    assert_eq!(r["status"], "assessed", "{r}");
    assert_eq!(r["window"], "hamming");
    assert!((r["overlap"].as_f64().unwrap() - 0.25).abs() < 1e-12);
    assert!((r["segment_s"].as_f64().unwrap() - 2.0).abs() < 1e-9);
    let f = column(&d.join("o/psd.csv"), "frequency_hz");
    let g2 = column(&d.join("o/psd.csv"), "psd_g2_per_hz");
    let crit = r["criteria"].as_array().unwrap();
    assert_eq!(crit.len(), 2);
    assert_eq!(crit[0]["name"], "from file");
    assert_eq!(crit[1]["name"], "inline");
    for (c, limit) in crit.iter().zip([1e-2, 1e-9]) {
        let (bins, worst) = f
            .iter()
            .zip(&g2)
            .filter(|(f, _)| (1.0..=20.0).contains(*f))
            .fold((0, 0.0f64), |(n, w), (_, g)| (n + 1, w.max(g / limit)));
        assert_eq!(c["bins_compared"], bins);
        assert!((c["worst_ratio"].as_f64().unwrap() / worst - 1.0).abs() < 1e-12);
        assert_eq!(c["pass"], worst <= 1.0);
    }
    assert_eq!(crit[1]["pass"], false, "1e-9 g2/Hz is far below any crossing");
    let html = std::fs::read_to_string(d.join("o/report.html")).unwrap();
    assert!(html.contains("PSD criterion <b>from file</b>") && html.contains("PSD criterion <b>inline</b>"));
    let psd_svg = std::fs::read_to_string(d.join("o/fig14_psd.svg")).unwrap();
    assert!(
        psd_svg.contains("from file") && psd_svg.contains("inline"),
        "curves in the legend"
    );

    let mf = scenario_path("moving_force.toml");
    for (set, needle) in [
        ("ride.window=\"kaiser\"", "ride.window: `kaiser` is not a window"),
        (
            "ride.overlap=1.5",
            "ride.overlap: must be a fraction in [0, 1) (got 1.5)",
        ),
        (
            "ride.segment=0.0",
            "ride.segment: must be a positive finite number of seconds (got 0)",
        ),
        (
            "ride.criteria=[{ name = \"x\", vertices = [[2.0, 1.0], [1.0, 1.0]] }]",
            "ride.criteria[0].vertices[1]: limit curve 'x': vertex 1 frequency 1 Hz is not above",
        ),
        (
            "ride.criteria=[{ name = \"x\", vertices = [[1.0, 1.0], [2.0, -1.0]] }]",
            "ride.criteria[0].vertices[1]: limit curve 'x': vertex 1 has limit -1",
        ),
        (
            "ride.criteria=[{ name = \"x\", vertices = [[1.0, 1.0, 3.0]] }]",
            "ride.criteria[0].vertices[0]: must be a pair",
        ),
        (
            "ride.criteria=[{ vertices = [[1.0, 1.0], [2.0, 1.0]] }]",
            "ride.criteria[0].name: is required",
        ),
        (
            "ride.criteria=[{ file = \"nope.csv\" }]",
            "ride.criteria[0].file: cannot read criterion file",
        ),
        ("ride.criteria=[{ name = \"x\" }]", "ride.criteria[0]: needs file"),
        (
            "ride.windw=\"hann\"",
            "ride.windw: unknown key (did you mean `ride.window`?)",
        ),
    ] {
        let o = maglev(
            &["run", "--quiet", "--scenario", &mf, "--set", set, "--out", "bad"],
            &d,
        );
        assert_eq!(o.status.code(), Some(2), "{set}: {}", stderr(&o));
        assert!(
            stderr(&o).contains(needle),
            "{set}: expected `{needle}` in\n{}",
            stderr(&o)
        );
    }
    assert!(!d.join("bad").exists(), "no output for bad input");
}

/// The progress bar shows simulated time, speed and ETA on a terminal (a pseudo-terminal
/// from `script`), and never with `--quiet` or when stderr is a pipe.
#[test]
fn progress_bar_only_on_a_terminal() {
    let d = tmp("run", "progress");
    let bin = env!("CARGO_BIN_EXE_maglev");
    let via_pty = |extra: &str| -> String {
        let cmd = format!("{bin} run --out p {extra}");
        let o = Command::new("script")
            .args(["-qec", &cmd, "/dev/null"])
            .current_dir(&d)
            .output()
            .expect("`script` (util-linux) is needed for this test");
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    let shown = via_pty("");
    assert!(
        shown.contains("ETA") && shown.contains("/ 5.500 s") && shown.contains("m/s"),
        "{shown}"
    );
    let quiet = via_pty("--quiet");
    assert!(!quiet.contains("ETA"), "{quiet}");
    assert!(quiet.contains("results written to p"));
    let o = maglev(&["run", "--out", "p"], &d);
    assert_eq!(o.status.code(), Some(0));
    assert!(
        stderr(&o).is_empty(),
        "piped stderr must stay clean: {}",
        stderr(&o)
    );
}

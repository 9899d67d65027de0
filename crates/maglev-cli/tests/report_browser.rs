//! `report.html` in a real browser: headless Debian Chromium opens the page of an ODU run from
//! disk, every figure must load, and a screenshot must show a page with figures, not a blank.
//! `sweep.html` of a small speed x damping sweep must fit a 1280 px window: no horizontal
//! scrolling, every plot shown whole.
//!
//! Chromium is required (`.ci/run` installs it: `apt-get install chromium`); without it the
//! test fails, unless `MAGLEV_SKIP_BROWSER=1` is set explicitly. `MAGLEV_CHROMIUM` may name
//! the browser binary.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

mod common;

use common::{maglev, stderr, tmp};

/// How long one browser invocation may take before the test fails.
const BROWSER_TIMEOUT: Duration = Duration::from_secs(90);

/// Counts the images that loaded and writes the count into the page, for `--dump-dom`.
const PROBE: &str = "<script>window.addEventListener('load',function(){var i=Array.prototype.slice.call(document.images);var ok=i.filter(function(x){return x.complete&&x.naturalWidth>0;}).length;document.body.setAttribute('data-figures-loaded',ok+'/'+i.length);});</script>";

/// Writes whether the page fits the window and how many inline plots are shown whole.
const FIT_PROBE: &str = "<script>window.addEventListener('load',function(){var d=document.documentElement;var s=Array.prototype.slice.call(document.querySelectorAll('figure svg'));var shown=s.filter(function(x){var r=x.getBoundingClientRect();return r.width>0&&r.height>0&&r.left>=0&&r.right<=window.innerWidth+1;}).length;document.body.setAttribute('data-fit',(d.scrollWidth<=window.innerWidth?'fits':'overflows '+d.scrollWidth+' > '+window.innerWidth)+' '+shown+'/'+s.length);});</script>";

/// The browser, or `None` when the test is explicitly skipped (`MAGLEV_SKIP_BROWSER=1`).
fn browser_or_skip() -> Option<PathBuf> {
    let found = chromium();
    if found.is_none() {
        if std::env::var("MAGLEV_SKIP_BROWSER").as_deref() == Ok("1") {
            eprintln!("MAGLEV_SKIP_BROWSER=1: browser test skipped");
            return None;
        }
        panic!("chromium not found: install it (apt-get install chromium), set MAGLEV_CHROMIUM, or set MAGLEV_SKIP_BROWSER=1 to skip this test explicitly");
    }
    found
}

fn chromium() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("MAGLEV_CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH")?;
    ["chromium", "chromium-browser"]
        .iter()
        .flat_map(|name| std::env::split_paths(&path).map(move |d| d.join(name)))
        .find(|p| p.is_file())
}

/// Runs headless Chromium on `page` with `extra` arguments; returns stdout.
fn browse(browser: &Path, page: &Path, extra: &[String], profile: &Path) -> String {
    let mut child = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--hide-scrollbars",
            "--virtual-time-budget=5000",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(extra)
        .arg(format!("file://{}", page.display()))
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start chromium");
    // Read stdout on a thread so a large DOM cannot block the browser.
    let mut out = child.stdout.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut out, &mut s).ok();
        s
    });
    let start = Instant::now();
    let status = loop {
        if let Some(st) = child.try_wait().unwrap() {
            break st;
        }
        if start.elapsed() > BROWSER_TIMEOUT {
            let _ = child.kill();
            let _ = child.wait();
            panic!("chromium did not finish within {BROWSER_TIMEOUT:?}");
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let stdout = reader.join().unwrap();
    if !status.success() {
        let mut err = String::new();
        if let Some(mut e) = child.stderr.take() {
            std::io::Read::read_to_string(&mut e, &mut err).ok();
        }
        panic!("chromium failed ({status}):\n{err}");
    }
    stdout
}

#[test]
fn sweep_page_fits_the_window_in_headless_chromium() {
    let Some(browser) = browser_or_skip() else {
        return;
    };
    let d = tmp("browser", "sweep");
    let o = maglev(
        &[
            "sweep",
            "--quiet",
            "--vary",
            "motion.speed=18:30:4",
            "--vary",
            "vehicle.springs[0].damping_ratio=0.025,0.05",
            "--out",
            "s",
        ],
        &d,
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let html = std::fs::read_to_string(d.join("s/sweep.html")).unwrap();
    let plots = html.matches("<svg").count();
    assert!(plots >= 5, "{plots} plots");
    let probed = d.join("s/probe.html");
    std::fs::write(&probed, html.replace("</body>", &format!("{FIT_PROBE}\n</body>"))).unwrap();
    let dom = browse(
        &browser,
        &probed,
        &["--dump-dom".into(), "--window-size=1280,900".into()],
        &d.join("profile-sweep"),
    );
    let want = format!("data-fit=\"fits {plots}/{plots}\"");
    assert!(dom.contains(&want), "expected {want}; found {:?}", {
        let i = dom.find("data-fit").unwrap_or(0);
        &dom[i..(i + 60).min(dom.len())]
    });
}

#[test]
fn report_renders_in_headless_chromium() {
    let Some(browser) = browser_or_skip() else {
        return;
    };
    let d = tmp("browser", "report");
    let o = maglev(&["run", "--quiet", "--out", "r"], &d);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let report = d.join("r/report.html");
    let html = std::fs::read_to_string(&report).unwrap();
    let figures = html.matches("<img ").count();
    assert_eq!(figures, 5, "the ODU run has five figures");

    // 1. Every figure loads: a copy of the page with a probe script, DOM dumped after load.
    let probed = d.join("r/probe.html");
    std::fs::write(&probed, html.replace("</body>", &format!("{PROBE}\n</body>"))).unwrap();
    let dom = browse(&browser, &probed, &["--dump-dom".into()], &d.join("profile-dom"));
    let want = format!("data-figures-loaded=\"{figures}/{figures}\"");
    assert!(
        dom.contains(&want),
        "expected {want} in the DOM after load; found {:?}",
        {
            let i = dom.find("data-figures-loaded").unwrap_or(0);
            &dom[i..(i + 40).min(dom.len())]
        }
    );

    // 2. The page as a person sees it: not blank, with the figures' line colours visible.
    let shot = d.join("shot.png");
    browse(
        &browser,
        &report,
        &[
            format!("--screenshot={}", shot.display()),
            "--window-size=1100,4000".into(),
        ],
        &d.join("profile-shot"),
    );
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&shot).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    assert!(channels >= 3, "screenshot colour type {:?}", info.color_type);
    let px: Vec<[u8; 3]> = buf[..info.buffer_size()]
        .chunks_exact(channels)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    let n = px.len() as f64;
    let lum: Vec<f64> = px
        .iter()
        .map(|p| 0.299 * f64::from(p[0]) + 0.587 * f64::from(p[1]) + 0.114 * f64::from(p[2]))
        .collect();
    let mean = lum.iter().sum::<f64>() / n;
    let sd = (lum.iter().map(|l| (l - mean).powi(2)).sum::<f64>() / n).sqrt();
    let non_white = px.iter().filter(|p| p.iter().any(|&c| c < 240)).count() as f64 / n;
    // First series colour of every figure (31, 119, 180), allowing for anti-aliasing.
    let blue = px
        .iter()
        .filter(|p| {
            (i32::from(p[0]) - 31).abs() < 30
                && (i32::from(p[1]) - 119).abs() < 30
                && (i32::from(p[2]) - 180).abs() < 30
        })
        .count();
    assert!(sd > 10.0, "screenshot looks blank: luminance sd {sd:.2}");
    assert!(
        non_white > 0.03,
        "screenshot looks blank: {:.2} % non-white",
        100.0 * non_white
    );
    assert!(
        blue > 300,
        "no figure line visible in the screenshot ({blue} pixels of the first series colour)"
    );
    eprintln!(
        "screenshot {}x{}: luminance sd {sd:.1}, {:.1} % non-white, {blue} series pixels",
        info.width,
        info.height,
        100.0 * non_white
    );
}

//! Output files: written into a temporary folder and renamed into place only when complete.

use anyhow::{anyhow, Context, Result};
use maglev_core::simulation::Record;
use std::io::Write;
use std::path::{Path, PathBuf};

/// A folder being written: files go to `<dir>.partial-<pid>` until [`Staging::commit`].
pub struct Staging {
    tmp: PathBuf,
    target: PathBuf,
}

/// Name of the file whose presence marks a folder as a maglev result.
pub const MARKER: &str = "summary.json";

/// Name of the file whose presence marks a folder as a `maglev sweep` result.
pub const SWEEP_MARKER: &str = "sweep.json";

impl Staging {
    /// Prepare to write `target`; refuses to replace a non-empty folder that is not a previous
    /// result unless `force`.
    pub fn new(target: &Path, force: bool) -> Result<Self> {
        let shown = target.display();
        // A folder is replaced whole: never one that is not a plain named folder, nor one the
        // command runs in (`--out . --force` must not delete the working directory).
        let name = match target.components().next_back() {
            Some(std::path::Component::Normal(n)) => n.to_string_lossy().into_owned(),
            _ => return Err(anyhow!("output path `{shown}` must end in a folder name")),
        };
        if target.is_dir() {
            let here = std::env::current_dir().and_then(|d| d.canonicalize());
            if let (Ok(t), Ok(here)) = (target.canonicalize(), here) {
                if here.starts_with(&t) {
                    return Err(anyhow!(
                        "output folder {shown} holds the working directory; choose another --out"
                    ));
                }
            }
        }
        if target.exists() {
            if !target.is_dir() {
                return Err(anyhow!("output path {shown} exists and is not a folder"));
            }
            let empty = std::fs::read_dir(target)
                .map(|mut d| d.next().is_none())
                .unwrap_or(false);
            if !empty && !target.join(MARKER).exists() && !target.join(SWEEP_MARKER).exists() && !force {
                return Err(anyhow!(
                    "output folder {shown} exists and does not hold a previous maglev result; choose another --out or pass --force to replace it"
                ));
            }
        }
        let parent = target
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        if let Some(file) = parent.ancestors().find(|a| a.is_file()) {
            return Err(anyhow!(
                "cannot write output folder {shown}: {} is a file, not a folder",
                file.display()
            ));
        }
        std::fs::create_dir_all(parent).with_context(|| {
            format!(
                "cannot write output folder {shown}: cannot create {}",
                parent.display()
            )
        })?;
        let tmp = parent.join(format!(".{name}.partial-{}", std::process::id()));
        if tmp.exists() {
            std::fs::remove_dir_all(&tmp).ok();
        }
        std::fs::create_dir(&tmp).with_context(|| {
            format!(
                "cannot write output folder {shown}: cannot create a folder in {}",
                parent.display()
            )
        })?;
        Ok(Self {
            tmp,
            target: target.to_path_buf(),
        })
    }

    /// Path of a file inside the staging folder.
    pub fn path(&self, file: &str) -> PathBuf {
        self.tmp.join(file)
    }

    /// Replace the target by the staging folder.
    pub fn commit(self) -> Result<PathBuf> {
        if self.target.exists() {
            std::fs::remove_dir_all(&self.target)
                .with_context(|| format!("cannot replace output folder {}", self.target.display()))?;
        }
        std::fs::rename(&self.tmp, &self.target)
            .with_context(|| format!("cannot move results into {}", self.target.display()))?;
        Ok(self.target.clone())
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        // Not committed (error or panic): leave nothing that looks like a result.
        if self.tmp.exists() {
            std::fs::remove_dir_all(&self.tmp).ok();
        }
    }
}

/// Write a record as CSV: header, then one row per output instant (shortest round-trip decimal).
pub fn write_csv(path: &Path, rec: &Record) -> Result<()> {
    write_table(path, &rec.names(), &rec.data)
}

/// Write a table as CSV: the header `names`, then `data` row by row (row-major, one value per
/// name; shortest round-trip decimal).
pub fn write_table(path: &Path, names: &[impl AsRef<str>], data: &[f64]) -> Result<()> {
    let f = std::fs::File::create(path).with_context(|| format!("cannot create {}", path.display()))?;
    let mut w = std::io::BufWriter::new(f);
    let header: Vec<&str> = names.iter().map(|n| n.as_ref()).collect();
    writeln!(w, "{}", header.join(","))?;
    let n = names.len();
    let mut line = String::new();
    for row in data.chunks_exact(n) {
        line.clear();
        for (i, v) in row.iter().enumerate() {
            if i > 0 {
                line.push(',');
            }
            use std::fmt::Write as _;
            write!(line, "{v}").ok();
        }
        line.push('\n');
        w.write_all(line.as_bytes())?;
    }
    w.flush()
        .with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}

/// Write JSON, pretty-printed, with a trailing newline.
pub fn write_json(path: &Path, v: &serde_json::Value) -> Result<()> {
    let mut s = serde_json::to_string_pretty(v)?;
    s.push('\n');
    std::fs::write(path, s).with_context(|| format!("cannot write {}", path.display()))
}

/// A JSON number, or null if not finite.
pub fn num(v: f64) -> serde_json::Value {
    serde_json::Number::from_f64(v).map_or(serde_json::Value::Null, serde_json::Value::Number)
}

//! Result folders written whole: files go into a staging folder beside the target,
//! `.NAME.partial-PID@HOST`, which is moved into place only when complete.
//!
//! - A folder is replaced only if it is empty or a previous result ([`manifest::judge`]), unless
//!   `--force`.
//! - Replacing is atomic where the file system can exchange two folders (Linux
//!   `renameat2(RENAME_EXCHANGE)`); elsewhere the old result is first moved aside to
//!   `.NAME.old-PID@HOST`, then the new one moved in, then the old one deleted. A crash at any
//!   point leaves the old or the new result complete, and the next run into the same folder
//!   finishes or undoes what the crash left.
//! - SIGINT and SIGTERM remove this process's staging folders and exit with 130 / 143.
//! - Staging and old folders of processes that are no longer running (on this host) are
//!   removed by the next run into the same folder; those of live processes are never touched.
//! - When another process wrote the target while this one ran, this result is kept in the
//!   first free sibling `NAME.1`, `NAME.2`, ... and a warning says so.

use super::manifest::{self, Verdict};
use anyhow::{anyhow, Context, Result};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard, PoisonError};

/// Test hook: kill this process with SIGKILL at a point of [`Staging::commit`]: `staged` (the
/// manifest written, nothing moved yet), `aside` (the old result moved aside, the new one not
/// yet in place; implies the two-rename path) or `swapped` (the new result in place, the old
/// one not yet deleted).
const KILL_AT: &str = "MAGLEV_TEST_KILL_AT";
/// Test hook: `fallback` replaces by two renames even where the folders could be exchanged.
const RENAME_MODE: &str = "MAGLEV_TEST_RENAME";

/// A staging (or old) folder that SIGINT / SIGTERM must remove, and the target it is for.
struct Pending {
    tmp: PathBuf,
    target: PathBuf,
}

/// The folders of this process to remove on a signal; locked while folders are being moved.
static PENDING: Mutex<Vec<Pending>> = Mutex::new(Vec::new());

fn pending() -> MutexGuard<'static, Vec<Pending>> {
    PENDING.lock().unwrap_or_else(PoisonError::into_inner)
}

/// A folder being written: files go to the staging folder until [`Staging::commit`].
pub struct Staging {
    tmp: PathBuf,
    target: PathBuf,
    /// The folder that holds the target (`.` for a bare name).
    parent: PathBuf,
    name: String,
    force: bool,
    /// Identity of what was at `target` when staging began (`None`: nothing).
    found: Option<Identity>,
    committed: bool,
}

impl Staging {
    /// Prepare to write `target`; refuses to replace a non-empty folder that is not a previous
    /// result unless `force`, naming the files in the way.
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
        if target.exists() && !target.is_dir() {
            return Err(anyhow!("output path {shown} exists and is not a folder"));
        }
        let parent = target
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."))
            .to_path_buf();
        if let Some(file) = parent.ancestors().find(|a| a.is_file()) {
            return Err(anyhow!(
                "cannot write output folder {shown}: {} is a file, not a folder",
                file.display()
            ));
        }
        // What interrupted runs left may be the result that belongs at the target.
        if parent.is_dir() {
            recover(&parent, &name, target);
        }
        if target.exists() && !force {
            match manifest::judge(target) {
                Ok(Verdict::Empty | Verdict::Result) => {}
                Ok(Verdict::Foreign(way)) => {
                    return Err(anyhow!(
                        "output folder {shown} exists and does not hold a previous maglev result; in the way: {}. Choose another --out, move those files, or pass --force to replace the folder",
                        list(&way)
                    ))
                }
                Err(e) => return Err(anyhow!("cannot read output folder {shown}: {e}")),
            }
        }
        let found = identity(target);
        std::fs::create_dir_all(&parent).with_context(|| {
            format!(
                "cannot write output folder {shown}: cannot create {}",
                parent.display()
            )
        })?;
        install_signal_handlers();
        let tmp = target.with_file_name(leftover_name(&name, Kind::Partial));
        let mut reg = pending();
        remove_all(&tmp);
        std::fs::create_dir(&tmp).with_context(|| {
            format!(
                "cannot write output folder {shown}: cannot create a folder in {}",
                parent.display()
            )
        })?;
        reg.push(Pending {
            tmp: tmp.clone(),
            target: target.to_path_buf(),
        });
        Ok(Self {
            tmp,
            target: target.to_path_buf(),
            parent,
            name,
            force,
            found,
            committed: false,
        })
    }

    /// Path of a file inside the staging folder.
    pub fn path(&self, file: &str) -> PathBuf {
        self.tmp.join(file)
    }

    /// Write the manifest and move the staging folder into place, replacing the previous
    /// result. Returns where the result now is: the target, or a sibling `NAME.k` when another
    /// process wrote the target in the meantime (a warning on stderr says so).
    pub fn commit(mut self) -> Result<PathBuf> {
        manifest::write(&self.tmp)?;
        fault("staged");
        let mut reg = pending();
        // Processes committing into one folder take turns; the lock goes with the file.
        let lock = lock_dir(&self.parent);
        let shown = self.target.display().to_string();
        let now = identity(&self.target);
        let clash = match (self.found, now) {
            (_, None) => None,
            (None, Some(_)) => Some(format!(
                "{shown} was written by another process while this one ran"
            )),
            (Some(a), Some(b)) if a != b => Some(format!(
                "{shown} was replaced by another process while this one ran"
            )),
            _ if self.force => None,
            _ => match manifest::judge(&self.target) {
                Ok(Verdict::Empty | Verdict::Result) => None,
                Ok(Verdict::Foreign(way)) => Some(format!(
                    "files were added to {shown} while this run went on (in the way: {})",
                    list(&way)
                )),
                Err(e) => Some(format!("{shown} cannot be read any more ({e})")),
            },
        };
        if let Some(why) = clash {
            return self.keep_beside(&mut reg, &why);
        }
        if now.is_none() {
            return match rename_noreplace(&self.tmp, &self.target) {
                Ok(()) => Ok(self.done(&mut reg)),
                Err(e) if is_taken(&e) => self.keep_beside(
                    &mut reg,
                    &format!("{shown} was written by another process while this one ran"),
                ),
                Err(e) => Err(anyhow!(e).context(format!("cannot move results into {shown}"))),
            };
        }
        let fallback = std::env::var(RENAME_MODE).is_ok_and(|v| v == "fallback")
            || std::env::var(KILL_AT).is_ok_and(|v| v == "aside");
        if !fallback {
            match exchange(&self.tmp, &self.target) {
                Ok(()) => {
                    fault("swapped");
                    drop(lock);
                    drop(reg);
                    // The staging path now holds the old result (removed on a signal too).
                    remove_all(&self.tmp);
                    return Ok(self.done(&mut pending()));
                }
                Err(e) if is_unsupported(&e) => {}
                Err(e) => return Err(anyhow!(e).context(format!("cannot replace output folder {shown}"))),
            }
        }
        let old = self.target.with_file_name(leftover_name(&self.name, Kind::Old));
        remove_all(&old);
        std::fs::rename(&self.target, &old)
            .with_context(|| format!("cannot replace output folder {shown}"))?;
        fault("aside");
        if let Err(e) = std::fs::rename(&self.tmp, &self.target) {
            std::fs::rename(&old, &self.target).ok();
            return Err(anyhow!(e).context(format!("cannot move results into {shown}")));
        }
        fault("swapped");
        for p in reg.iter_mut().filter(|p| p.tmp == self.tmp) {
            p.tmp = old.clone();
        }
        drop(lock);
        drop(reg);
        remove_all(&old);
        pending().retain(|p| p.tmp != old);
        Ok(self.done(&mut pending()))
    }

    /// The staging folder is in place (or gone): nothing to remove any more.
    fn done(&mut self, reg: &mut Vec<Pending>) -> PathBuf {
        reg.retain(|p| p.tmp != self.tmp);
        self.committed = true;
        self.target.clone()
    }

    /// Keep the result in the first free sibling `NAME.k` of the target and say why.
    fn keep_beside(&mut self, reg: &mut Vec<Pending>, why: &str) -> Result<PathBuf> {
        for k in 1..=9999 {
            let sibling = self.target.with_file_name(format!("{}.{k}", self.name));
            match rename_noreplace(&self.tmp, &sibling) {
                Ok(()) => {
                    eprintln!(
                        "warning: {why}; this result was kept in {} instead",
                        sibling.display()
                    );
                    self.done(reg);
                    return Ok(sibling);
                }
                Err(e) if is_taken(&e) => continue,
                Err(e) => {
                    return Err(anyhow!(e).context(format!(
                        "{why}, and this result cannot be kept beside it in {}",
                        sibling.display()
                    )))
                }
            }
        }
        Err(anyhow!(
            "{why}, and no free folder name {}.1 ... {}.9999 is left beside it",
            self.name,
            self.name
        ))
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        // Not committed (error or panic): leave nothing that looks like a result.
        if !self.committed {
            let mut reg = pending();
            remove_all(&self.tmp);
            reg.retain(|p| p.tmp != self.tmp);
        }
    }
}

/// At most a few of `way`, for a message.
fn list(way: &[String]) -> String {
    const SHOWN: usize = 8;
    let mut s = way.iter().take(SHOWN).cloned().collect::<Vec<_>>().join(", ");
    if way.len() > SHOWN {
        s.push_str(&format!(" and {} more", way.len() - SHOWN));
    }
    s
}

/// Remove a folder (tolerating entries that appear while it goes, and its absence). Worker
/// threads of a sweep may still be writing runs into it when a signal arrives: enough
/// attempts that their writes, which fail once its parent has gone, cannot keep it alive.
fn remove_all(p: &Path) {
    for _ in 0..100 {
        match std::fs::remove_dir_all(p) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => continue,
            _ => return,
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Kind {
    Partial,
    Old,
}

impl Kind {
    fn word(self) -> &'static str {
        match self {
            Kind::Partial => "partial",
            Kind::Old => "old",
        }
    }
}

/// `.NAME.partial-PID@HOST` or `.NAME.old-PID@HOST` of this process.
fn leftover_name(name: &str, kind: Kind) -> String {
    format!(".{name}.{}-{}@{}", kind.word(), std::process::id(), host())
}

/// The kind, process id and host (absent in names written by older versions) of a staging or
/// old folder for `name`.
fn parse_leftover(file: &str, name: &str) -> Option<(Kind, u32, Option<String>)> {
    [Kind::Partial, Kind::Old].into_iter().find_map(|kind| {
        let rest = file.strip_prefix(&format!(".{name}.{}-", kind.word()))?;
        let (pid, host) = match rest.split_once('@') {
            Some((p, h)) => (p, Some(h.to_string())),
            None => (rest, None),
        };
        let pid = pid
            .parse()
            .ok()
            .filter(|_| pid.bytes().all(|b| b.is_ascii_digit()))?;
        Some((kind, pid, host))
    })
}

/// Finish or undo what interrupted processes left beside `target`, then remove their
/// leftovers. Only folders of processes of this host that are no longer running are touched.
fn recover(parent: &Path, name: &str, target: &Path) {
    let Ok(entries) = std::fs::read_dir(parent) else {
        return;
    };
    let here = host();
    let mut partials = Vec::new();
    let mut olds = Vec::new();
    for e in entries.flatten() {
        let file = e.file_name().to_string_lossy().into_owned();
        let Some((kind, pid, h)) = parse_leftover(&file, name) else {
            continue;
        };
        if h.is_some_and(|h| h != here) || alive(pid) {
            continue;
        }
        let path = target.with_file_name(&file);
        match kind {
            Kind::Partial => partials.push((pid, path)),
            Kind::Old => olds.push((pid, path)),
        }
    }
    partials.sort();
    olds.sort();
    if std::fs::symlink_metadata(target).is_err() {
        // A replacement stopped between its two renames: move in the new result it had
        // finished, or else put back the old one.
        let finished = partials
            .iter()
            .enumerate()
            .filter(|(_, (_, p))| {
                manifest::is_complete(p) && matches!(manifest::judge(p), Ok(Verdict::Result))
            })
            .max_by_key(|(_, (_, p))| {
                std::fs::metadata(p.join(manifest::MANIFEST))
                    .and_then(|m| m.modified())
                    .ok()
            })
            .map(|(i, _)| i);
        let pick = match finished {
            Some(i) => Some((partials.remove(i), "moved in the complete result it had written")),
            None => olds
                .pop()
                .map(|o| (o, "put back the previous result it had moved aside")),
        };
        if let Some(((pid, p), what)) = pick {
            if rename_noreplace(&p, target).is_ok() {
                eprintln!(
                    "note: {} was missing after maglev process {pid} was stopped while replacing it: {what}",
                    target.display()
                );
            }
        }
    }
    let gone: Vec<String> = partials
        .iter()
        .chain(&olds)
        .filter(|(_, p)| {
            remove_all(p);
            std::fs::symlink_metadata(p).is_err()
        })
        .map(|(_, p)| p.display().to_string())
        .collect();
    if !gone.is_empty() {
        eprintln!(
            "note: removed what stopped maglev processes left: {}",
            gone.join(", ")
        );
    }
}

/// Kill this process at `point` of a commit when the crash-test hook asks for it.
fn fault(point: &str) {
    if std::env::var(KILL_AT).is_ok_and(|v| v == point) {
        #[cfg(unix)]
        // SAFETY: sending a signal to this process.
        unsafe {
            libc::kill(libc::getpid(), libc::SIGKILL);
        }
        std::process::abort();
    }
}

/// What a folder is on disk, to notice that another process put a different one there.
type Identity = (u64, u64);

#[cfg(unix)]
fn identity(p: &Path) -> Option<Identity> {
    use std::os::unix::fs::MetadataExt;
    std::fs::symlink_metadata(p).ok().map(|m| (m.dev(), m.ino()))
}

#[cfg(not(unix))]
fn identity(p: &Path) -> Option<Identity> {
    std::fs::symlink_metadata(p).ok().map(|_| (0, 0))
}

/// This host's name as it goes into folder names (characters other than letters, digits,
/// `.`, `-`, `_` replaced by `_`).
fn host() -> &'static str {
    static HOST: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    HOST.get_or_init(|| {
        #[cfg(unix)]
        let raw = {
            let mut buf = [0u8; 256];
            // SAFETY: the buffer is writable for its whole length.
            let r = unsafe { libc::gethostname(buf.as_mut_ptr().cast(), buf.len()) };
            let end = buf.iter().position(|&b| b == 0).unwrap_or(buf.len());
            if r == 0 {
                String::from_utf8_lossy(&buf[..end]).into_owned()
            } else {
                String::new()
            }
        };
        #[cfg(not(unix))]
        let raw = std::env::var("COMPUTERNAME").unwrap_or_default();
        let clean: String = raw
            .chars()
            .take(64)
            .map(|c| {
                if c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '_') {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        if clean.is_empty() {
            "localhost".into()
        } else {
            clean
        }
    })
}

/// Is process `pid` running? This process's own id counts as not running: a folder with it was
/// left by an earlier process that had the same id.
#[cfg(unix)]
fn alive(pid: u32) -> bool {
    if pid == std::process::id() {
        return false;
    }
    let Ok(p) = libc::pid_t::try_from(pid) else {
        return true;
    };
    if p <= 0 {
        return true;
    }
    // SAFETY: signal 0 only checks that the process exists.
    let r = unsafe { libc::kill(p, 0) };
    r == 0 || std::io::Error::last_os_error().raw_os_error() == Some(libc::EPERM)
}

#[cfg(not(unix))]
fn alive(pid: u32) -> bool {
    pid != std::process::id()
}

/// Hold an exclusive advisory lock on a folder while the returned file is open (none where the
/// file system has no locks).
#[cfg(unix)]
fn lock_dir(dir: &Path) -> Option<std::fs::File> {
    use std::os::fd::AsRawFd;
    let f = std::fs::File::open(dir).ok()?;
    // SAFETY: `f` is an open descriptor for the duration of the call.
    let r = unsafe { libc::flock(f.as_raw_fd(), libc::LOCK_EX) };
    (r == 0).then_some(f)
}

#[cfg(not(unix))]
fn lock_dir(_dir: &Path) -> Option<std::fs::File> {
    None
}

#[cfg(target_os = "linux")]
fn renameat2(from: &Path, to: &Path, flags: libc::c_uint) -> std::io::Result<()> {
    use std::os::unix::ffi::OsStrExt;
    let f = std::ffi::CString::new(from.as_os_str().as_bytes())?;
    let t = std::ffi::CString::new(to.as_os_str().as_bytes())?;
    // SAFETY: two NUL-terminated paths that outlive the call.
    let r = unsafe {
        libc::syscall(
            libc::SYS_renameat2,
            libc::AT_FDCWD,
            f.as_ptr(),
            libc::AT_FDCWD,
            t.as_ptr(),
            flags,
        )
    };
    if r == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error())
    }
}

/// Swap two folders atomically.
fn exchange(a: &Path, b: &Path) -> std::io::Result<()> {
    #[cfg(target_os = "linux")]
    return renameat2(a, b, libc::RENAME_EXCHANGE);
    #[cfg(not(target_os = "linux"))]
    {
        let _ = (a, b);
        Err(std::io::ErrorKind::Unsupported.into())
    }
}

/// Rename `from` to `to`, failing if `to` exists.
fn rename_noreplace(from: &Path, to: &Path) -> std::io::Result<()> {
    #[cfg(target_os = "linux")]
    match renameat2(from, to, libc::RENAME_NOREPLACE) {
        Err(e) if is_unsupported(&e) => {}
        r => return r,
    }
    if std::fs::symlink_metadata(to).is_ok() {
        return Err(std::io::ErrorKind::AlreadyExists.into());
    }
    std::fs::rename(from, to)
}

/// The file system (or kernel) cannot do this kind of rename.
fn is_unsupported(e: &std::io::Error) -> bool {
    #[cfg(unix)]
    if matches!(
        e.raw_os_error(),
        Some(libc::EINVAL | libc::ENOSYS | libc::ENOTSUP)
    ) {
        return true;
    }
    e.kind() == std::io::ErrorKind::Unsupported
}

/// The destination of a rename exists.
fn is_taken(e: &std::io::Error) -> bool {
    e.kind() == std::io::ErrorKind::AlreadyExists || e.kind() == std::io::ErrorKind::DirectoryNotEmpty
}

/// Whether [`Staging::new`] takes over SIGINT and SIGTERM (see [`leave_signals_to_host`]).
static TAKE_SIGNALS: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(true);

/// For a host program that handles SIGINT and SIGTERM itself (the Python package: Ctrl-C in a
/// notebook must not end the interpreter): [`Staging`] then installs no handlers. Call it
/// before the first staging folder. A staging folder left by an interrupted write is removed
/// by the next write into the same folder once this process has ended, as after a crash.
pub fn leave_signals_to_host() {
    TAKE_SIGNALS.store(false, std::sync::atomic::Ordering::SeqCst);
}

/// On the first staging folder: SIGINT and SIGTERM remove this process's staging folders and
/// end it with 128 + the signal number. A signal the process was started with ignored (a
/// background job, `nohup`) stays ignored. Nothing after [`leave_signals_to_host`].
fn install_signal_handlers() {
    if !TAKE_SIGNALS.load(std::sync::atomic::Ordering::SeqCst) {
        return;
    }
    #[cfg(unix)]
    {
        static ONCE: std::sync::Once = std::sync::Once::new();
        ONCE.call_once(|| {
            use signal_hook::consts::{SIGINT, SIGTERM};
            let wanted: Vec<i32> = [SIGINT, SIGTERM].into_iter().filter(|&s| !ignored(s)).collect();
            if wanted.is_empty() {
                return;
            }
            let Ok(mut signals) = signal_hook::iterator::Signals::new(&wanted) else {
                return;
            };
            let _ = std::thread::Builder::new()
                .name("maglev-signals".into())
                .spawn(move || {
                    if let Some(sig) = signals.forever().next() {
                        // Waits for a commit in progress: folders are never removed mid-move.
                        let reg = pending();
                        for p in reg.iter() {
                            remove_all(&p.tmp);
                        }
                        let what = if sig == SIGINT { "SIGINT" } else { "SIGTERM" };
                        let targets: Vec<String> = reg.iter().map(|p| p.target.display().to_string()).collect();
                        if targets.is_empty() {
                            eprintln!("maglev: stopped by {what}");
                        } else {
                            eprintln!(
                                "maglev: stopped by {what}; the unfinished output was removed and {} left as it was",
                                targets.join(", ")
                            );
                        }
                        std::process::exit(128 + sig);
                    }
                });
        });
    }
}

/// Was `sig` ignored when the process started?
#[cfg(unix)]
fn ignored(sig: i32) -> bool {
    // SAFETY: reading the current disposition into a zeroed struct, changing nothing.
    unsafe {
        let mut old: libc::sigaction = std::mem::zeroed();
        libc::sigaction(sig, std::ptr::null(), &mut old) == 0 && old.sa_sigaction == libc::SIG_IGN
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn leftover_names_round_trip_and_older_names_parse() {
        let n = leftover_name("odu", Kind::Partial);
        assert_eq!(
            parse_leftover(&n, "odu"),
            Some((Kind::Partial, std::process::id(), Some(host().to_string())))
        );
        assert_eq!(
            parse_leftover(".odu.old-12@h-1.x", "odu"),
            Some((Kind::Old, 12, Some("h-1.x".into())))
        );
        assert_eq!(
            parse_leftover(".odu.partial-345", "odu"),
            Some((Kind::Partial, 345, None))
        );
        // Another target's, or not a leftover at all.
        assert_eq!(parse_leftover(".odu2.partial-345", "odu"), None);
        assert_eq!(parse_leftover(".odu.partial-+3", "odu"), None);
        assert_eq!(parse_leftover("odu.1", "odu"), None);
    }

    #[cfg(unix)]
    #[test]
    fn liveness_of_processes() {
        // The parent of this test process is running; a child that has been reaped is not.
        let parent = std::os::unix::process::parent_id();
        assert!(alive(parent));
        let mut c = std::process::Command::new("true").spawn().unwrap();
        let pid = c.id();
        c.wait().unwrap();
        assert!(!alive(pid));
        assert!(
            !alive(std::process::id()),
            "an own-id folder is an earlier process's"
        );
    }
}

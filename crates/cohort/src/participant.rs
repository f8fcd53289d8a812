//! The participant level: each subject-hemisphere's job in a process of its own (`bhf run`
//! on its config), a few side by side. A process per job, not a thread: a job that fails,
//! panics or runs out of memory takes no other with it, and its peak memory is its own.

use crate::entries::{Entry, Status};
use crate::shipped::write_if_changed;
use std::path::Path;
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

/// How one subject-hemisphere's job ended.
#[derive(Debug, Clone, serde::Serialize)]
pub struct RunOutcome {
    pub name: String,
    pub ok: bool,
    pub seconds: f64,
    /// Its error, on one line.
    pub error: Option<String>,
}

/// Runs the job of every ready entry with the program `exe` (`exe --threads T run CONFIG`,
/// its log in the entry's `log_file`), `jobs` at a time; records each failure's one line in
/// its `error_file` (and removes a stale one on success); `on_done` hears of each as it ends.
/// Entries that could not be made ready fail at once, with their error. In entry order.
pub fn run_participants(
    entries: &[Entry],
    exe: &Path,
    jobs: usize,
    threads: usize,
    on_done: impl Fn(&Entry, &RunOutcome) + Sync,
) -> Vec<RunOutcome> {
    let results: Mutex<Vec<Option<RunOutcome>>> = Mutex::new(vec![None; entries.len()]);
    let next = AtomicUsize::new(0);
    std::thread::scope(|scope| {
        for _ in 0..jobs.max(1) {
            scope.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                let Some(entry) = entries.get(k) else {
                    break;
                };
                let outcome = run_one(entry, exe, threads);
                record(entry, &outcome);
                on_done(entry, &outcome);
                results.lock().expect("no worker panics")[k] = Some(outcome);
            });
        }
    });
    results
        .into_inner()
        .expect("no worker panics")
        .into_iter()
        .map(|r| r.expect("every entry ran"))
        .collect()
}

/// One entry's job, in a child process.
fn run_one(entry: &Entry, exe: &Path, threads: usize) -> RunOutcome {
    let clock = Instant::now();
    let failed = |error: String| RunOutcome {
        name: entry.name.clone(),
        ok: false,
        seconds: clock.elapsed().as_secs_f64(),
        error: Some(error),
    };
    let (Status::Ready, Some(config)) = (entry.status, &entry.config) else {
        return failed(entry.error.clone().unwrap_or_else(|| "not ready".into()));
    };
    let log = match open_log(&entry.log_file) {
        Ok(log) => log,
        Err(e) => return failed(format!("{}: {e}", entry.log_file.display())),
    };
    let status = Command::new(exe)
        .args(["--threads", &threads.to_string(), "run", config])
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(log)
        .status();
    match status {
        Ok(s) if s.success() => RunOutcome {
            name: entry.name.clone(),
            ok: true,
            seconds: clock.elapsed().as_secs_f64(),
            error: None,
        },
        Ok(s) => failed(error_line(&entry.log_file).unwrap_or_else(|| {
            format!(
                "bhf run ended with {s} (its log: {})",
                entry.log_file.display()
            )
        })),
        Err(e) => failed(format!("cannot start {}: {e}", exe.display())),
    }
}

fn open_log(path: &Path) -> std::io::Result<std::fs::File> {
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent)?;
    }
    std::fs::File::create(path)
}

/// The last `error: …` line of a log, without its prefix.
fn error_line(log: &Path) -> Option<String> {
    let text = std::fs::read_to_string(log).ok()?;
    text.lines()
        .rev()
        .find_map(|l| l.strip_prefix("error: "))
        .map(str::to_string)
}

/// The entry's error file: its error's line, or no file when it succeeded.
fn record(entry: &Entry, outcome: &RunOutcome) {
    let path = Path::new(&entry.error_file);
    match &outcome.error {
        Some(error) => {
            // The failure is already reported on the terminal and in the outcome: a record
            // that cannot be written loses only the group level's copy of it.
            let _ = write_if_changed(path, format!("{error}\n").as_bytes());
        }
        None => {
            let _ = std::fs::remove_file(path);
        }
    }
}

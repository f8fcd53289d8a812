//! The bad inputs, files and interruptions real batch jobs meet: each is refused on one line
//! naming the file and the problem, with exit code 1 (130/143 for signals), no panic, no abort,
//! and nothing left behind.

use super::{bhf, cortex_config, path_str};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Every entry under `dir`, hidden ones too, as paths relative to it.
fn tree(dir: &Path) -> Vec<String> {
    let mut found = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            found.push(path.strip_prefix(dir).unwrap().display().to_string());
            if path.is_dir() {
                stack.push(path);
            }
        }
    }
    found.sort();
    found
}

/// Asserts exit code 1 and exactly one line on stderr, holding each of `expect`.
fn assert_one_line(out: &std::process::Output, expect: &[&str]) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    let lines: Vec<&str> = stderr.lines().filter(|l| !l.contains("INFO")).collect();
    assert_eq!(lines.len(), 1, "not one line: {stderr}");
    for e in expect {
        assert!(lines[0].contains(e), "lacks '{e}': {stderr}");
    }
}

#[test]
fn an_output_in_the_way_leaves_no_partial_set() {
    let dir = tempfile::tempdir().unwrap();
    let config = cortex_config(dir.path(), &[]);
    std::fs::create_dir_all(dir.path().join("out/flat.png")).unwrap();
    let out = bhf(&["run", path_str(&config)]);
    assert_one_line(&out, &["flat.png", "is a folder"]);
    assert_eq!(tree(&dir.path().join("out")), ["flat.png"]);
}

/// Starts the main job with `edit`, waits until `ready` says so of the output folder, sends
/// `signal`, and checks the exit code, the message and that nothing is left.
fn interrupt(signal: &str, code: i32, edit: &[(&str, &str)], ready: impl Fn(&Path) -> bool) {
    let dir = tempfile::tempdir().unwrap();
    let config = cortex_config(dir.path(), edit);
    let child = Command::new(env!("CARGO_BIN_EXE_bhf"))
        .args(["run", path_str(&config)])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while !ready(dir.path()) {
        assert!(start.elapsed() < Duration::from_secs(300), "never ready");
        std::thread::sleep(Duration::from_millis(1));
    }
    let kill = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        out.status.code(),
        Some(code),
        "{signal}: {:?} {stderr}",
        out.status
    );
    assert!(
        stderr.contains(&format!("interrupted by SIG{signal}")),
        "{stderr}"
    );
    assert_eq!(tree(dir.path()), ["cortex.toml"], "{signal}: left behind");
}

#[test]
fn an_interrupt_while_solving_or_writing_leaves_nothing_and_says_so() {
    // While solving: the run has read its config and is working (no folder yet).
    let started = Instant::now();
    // Subdivided once, so it is still solving well after 300 ms.
    let finer = [("mode = \"stitched\"", "mode = \"stitched\"\nsubdivide = 1")];
    interrupt("INT", 130, &finer, |_| {
        started.elapsed() > Duration::from_millis(300)
    });
    // While writing: the staging folder exists beside the output folder's files.
    let staging = |d: &Path| {
        std::fs::read_dir(d.join("out")).is_ok_and(|mut e| {
            e.any(|f| {
                f.unwrap()
                    .file_name()
                    .to_string_lossy()
                    .starts_with(".bhf-output-")
            })
        })
    };
    interrupt("TERM", 143, &[], staging);
}

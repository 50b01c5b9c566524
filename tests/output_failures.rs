//! A write that fails, at any step of any output file, never leaves a corrupt file
//! under a final name. After each failure every file under a final name is the previous run's
//! (byte for byte) or a new complete one that its independent reader accepts (Python `mcap`,
//! `rerun rrd verify` of rerun-sdk 0.36.3, Python `json.load`: code shared with ours, none);
//! what was written stays under `.partial`; the exit code is the output-failure code, 74.
//!
//! Failures come from the testing hook `HYPERBEAM_INJECT_OUTPUT_FAULT` (recorder::OutputFile,
//! the one writer of every output file) and from real failing file systems: `/dev/full` under
//! the `.partial` name (every write is ENOSPC from the kernel), a non-empty directory under the
//! final name (rename(2) refuses), the output directory removed during the run.

mod common;

use common::root;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

const OUTPUT_FAILURE: i32 = 74;
const FILES: [&str; 3] = ["flight.mcap", "flight.rrd", "summary.json"];
const UNTIL_S: &str = "0.3";

fn run(out: &Path, fault: Option<&str>) -> Output {
    let scenario = root().join("scenarios/x51a-boost-ma6.toml");
    let mut command = Command::new(env!("CARGO_BIN_EXE_hyperbeam"));
    command
        .args(["run", scenario.to_str().expect("path"), "--out"])
        .arg(out)
        .args(["--until-s", UNTIL_S])
        .env_remove("HYPERBEAM_INJECT_FAULT")
        .env_remove("HYPERBEAM_INJECT_OUTPUT_FAULT");
    if let Some(fault) = fault {
        command.env("HYPERBEAM_INJECT_OUTPUT_FAULT", fault);
    }
    command.output().expect("run hyperbeam")
}

fn text(out: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

/// The bytes of the files under final names in `dir`.
fn final_files(dir: &Path) -> BTreeMap<&'static str, Vec<u8>> {
    FILES
        .iter()
        .filter_map(|name| Some((*name, std::fs::read(dir.join(name)).ok()?)))
        .collect()
}

/// Files to be read by the independent readers, checked together at the end of a test (one
/// Python process and one `rerun rrd verify` for all: the readers start in about a second).
#[derive(Default)]
struct ToRead {
    scratch: Vec<tempfile::TempDir>,
    files: Vec<PathBuf>,
}

impl ToRead {
    /// Keep a copy of `path` (the test's directories are reused).
    fn add(&mut self, path: &Path) {
        let dir = tempfile::tempdir().expect("tempdir");
        let copy = dir.path().join(path.file_name().expect("name"));
        std::fs::copy(path, &copy).expect("copy");
        self.files.push(copy);
        self.scratch.push(dir);
    }

    /// Every kept file passes its reader: Python `mcap` reads every message and the summary
    /// section (the message count agrees), `json.load` parses, `rerun rrd verify` accepts.
    fn check(self) {
        let Some(venv) = common::venv() else { return };
        let by_ext = |ext: &str| -> Vec<&PathBuf> {
            self.files
                .iter()
                .filter(|f| f.extension().is_some_and(|e| e == ext))
                .collect()
        };
        let python = r#"
import json, sys
from mcap.reader import make_reader
for path in sys.argv[1:]:
    if path.endswith(".json"):
        with open(path) as f:
            json.load(f)
        continue
    with open(path, "rb") as f:
        reader = make_reader(f)
        count = sum(1 for _ in reader.iter_messages())
        summary = reader.get_summary()
        assert summary is not None, path
        assert summary.statistics.message_count == count, (path, count)
print("ok")
"#;
        let mut readable = by_ext("mcap");
        readable.extend(by_ext("json"));
        let out = Command::new(venv.join("bin/python"))
            .arg("-c")
            .arg(python)
            .args(&readable)
            .output()
            .expect("python");
        assert!(out.status.success(), "python readers: {}", text(&out));
        let rrds = by_ext("rrd");
        if !rrds.is_empty() {
            let scratch = tempfile::tempdir().expect("tempdir");
            let out = common::rerun_cli(&venv, scratch.path())
                .args(["rrd", "verify"])
                .args(&rrds)
                .output()
                .expect("rerun");
            assert!(out.status.success(), "rerun rrd verify: {}", text(&out));
        }
    }
}

/// After a run whose `failed` file could not be written: exit 74, the message names the file;
/// that file's final name holds the previous bytes (or nothing, if there were none); every
/// other final name is the previous file or a new one, queued for its reader.
fn check_failed_run(
    dir: &Path,
    out: &Output,
    failed: &str,
    previous: &BTreeMap<&str, Vec<u8>>,
    to_read: &mut ToRead,
    case: &str,
) {
    assert_eq!(
        out.status.code(),
        Some(OUTPUT_FAILURE),
        "{case}: {}",
        text(out)
    );
    assert!(
        text(out).contains(failed),
        "{case}: the message names the file: {}",
        text(out)
    );
    assert!(!text(out).contains("panicked"), "{case}: {}", text(out));
    let now = final_files(dir);
    assert_eq!(
        now.get(failed),
        previous.get(failed),
        "{case}: {failed} under its final name is not the previous file"
    );
    for (name, bytes) in &now {
        if previous.get(name) != Some(bytes) {
            to_read.add(&dir.join(name));
        }
    }
}

/// Each step of each file fails through the hook, over a previous good result: open, a write
/// at the first byte, in the middle and in the last bytes (the MCAP summary section, the .rrd
/// footer), flush, fsync and rename.
#[test]
fn every_step_of_every_file_fails_cleanly() {
    let dir = tempfile::tempdir().expect("tempdir");
    let good = run(dir.path(), None);
    assert!(good.status.success(), "{}", text(&good));
    let previous = final_files(dir.path());
    assert_eq!(previous.len(), 3);
    let mut to_read = ToRead::default();
    for name in FILES {
        to_read.add(&dir.path().join(name));
    }
    for file in FILES {
        // The last write: 4 kB before the end (at most a tenth of the file) lies in what the
        // end of the run writes: the MCAP's last chunk and summary section, the .rrd's footer
        // (its manifest is about 130 kB here; the .rrd's size varies by some 600 bytes from run
        // to run, as its random ids compress differently), the JSON's last lines.
        let size = previous[file].len() as u64;
        let late = size - (size / 10).min(4096);
        let steps = [
            "open".to_string(),
            "write@0".into(),
            format!("write@{}", size / 2),
            format!("write@{late}"),
            "flush".into(),
            "sync".into(),
            "rename".into(),
        ];
        for step in steps {
            let fault = format!("{file}:{step}");
            // The previous result is put back before each case.
            for (name, bytes) in &previous {
                std::fs::write(dir.path().join(name), bytes).expect("restore");
            }
            let out = run(dir.path(), Some(&fault));
            check_failed_run(dir.path(), &out, file, &previous, &mut to_read, &fault);
            if step != "open" {
                assert!(
                    dir.path().join(format!("{file}.partial")).exists(),
                    "{fault}: what was written stays under .partial"
                );
            }
        }
    }
    to_read.check();
}

/// Real failures from the kernel: every write to `/dev/full` is ENOSPC, and rename(2) onto a
/// non-empty directory is EISDIR. Into a fresh directory each time: nothing appears under the
/// failing file's final name, the others are complete.
#[cfg(unix)]
#[test]
fn a_full_disk_and_a_refused_rename_fail_cleanly() {
    let mut to_read = ToRead::default();
    for file in FILES {
        let dir = tempfile::tempdir().expect("tempdir");
        std::os::unix::fs::symlink("/dev/full", dir.path().join(format!("{file}.partial")))
            .expect("symlink");
        let out = run(dir.path(), None);
        let case = format!("{file} on /dev/full");
        check_failed_run(
            dir.path(),
            &out,
            file,
            &BTreeMap::new(),
            &mut to_read,
            &case,
        );
        assert!(
            text(&out).contains("No space left on device"),
            "{case}: the OS error: {}",
            text(&out)
        );
        // The .rrd's stream header is written when its recorder is created, so /dev/full
        // stops that run before it starts (no summary, the MCAP left partial); the MCAP's first
        // write and the summary fail during and after the run, whose other files are whole.
        let others: &[&str] = match file {
            "flight.mcap" => &["flight.rrd", "summary.json"],
            "flight.rrd" => &[],
            _ => &["flight.mcap", "flight.rrd"],
        };
        for name in FILES.iter().filter(|n| **n != file) {
            assert_eq!(
                dir.path().join(name).is_file(),
                others.contains(name),
                "{case}: {name} under its final name"
            );
        }

        let dir = tempfile::tempdir().expect("tempdir");
        std::fs::create_dir(dir.path().join(file)).expect("dir");
        std::fs::write(dir.path().join(file).join("keep"), b"").expect("keep");
        let out = run(dir.path(), None);
        let case = format!("{file} over a directory");
        assert_eq!(
            out.status.code(),
            Some(OUTPUT_FAILURE),
            "{case}: {}",
            text(&out)
        );
        assert!(
            text(&out).contains("cannot rename into place"),
            "{case}: {}",
            text(&out)
        );
        assert!(dir.path().join(file).join("keep").exists(), "{case}");
        assert!(
            dir.path().join(format!("{file}.partial")).exists(),
            "{case}"
        );
        // Every observer finishes even if one fails, and the summary is written last: each
        // other file is there, whole, under its final name.
        for name in FILES.iter().filter(|n| **n != file) {
            assert!(
                dir.path().join(name).is_file(),
                "{case}: {name} is missing under its final name"
            );
            to_read.add(&dir.path().join(name));
        }
    }
    to_read.check();
}

/// The output directory removed while the run writes (and the run then interrupted, so it
/// ends soon): the open files keep going to the removed directory, the renames and the summary
/// fail with ENOENT, the exit is 74 and nothing recreates the directory.
#[cfg(unix)]
#[test]
fn a_directory_removed_under_the_run_fails_cleanly() {
    let scenario_dir = tempfile::tempdir().expect("tempdir");
    let scenario = common::boost_flushing_often(scenario_dir.path());
    let parent = tempfile::tempdir().expect("tempdir");
    let out_dir = parent.path().join("out");
    let mut command = Command::new(env!("CARGO_BIN_EXE_hyperbeam"));
    command
        .args(["run", scenario.to_str().expect("path"), "--out"])
        .arg(&out_dir)
        .args(["--integrator", "reference"])
        .env_remove("HYPERBEAM_INJECT_FAULT")
        .env_remove("HYPERBEAM_INJECT_OUTPUT_FAULT")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    std::fs::create_dir(&out_dir).expect("out");
    let child = common::spawn_until_recording(&mut command, &out_dir);
    std::fs::remove_dir_all(&out_dir).expect("remove the output directory");
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill");
    assert!(status.success());
    let out = child.wait_with_output().expect("wait");
    assert_eq!(out.status.code(), Some(OUTPUT_FAILURE), "{}", text(&out));
    assert!(
        text(&out).contains("No such file or directory"),
        "{}",
        text(&out)
    );
    assert!(!out_dir.exists(), "the removed directory came back");
}

/// `figures --out`: a figure that cannot be written stops the command with 74 and leaves no
/// file under its name; the figures written before it are complete; a page on a full disk
/// leaves no page.
#[test]
fn figures_output_failures_fail_cleanly() {
    for (fault, failed) in [
        (
            Some("fig3-f1-vs-speed.png:write@1000"),
            "fig3-f1-vs-speed.png",
        ),
        (Some("fig3-f1-vs-speed.svg:rename"), "fig3-f1-vs-speed.svg"),
        (None, "validation.md"),
    ] {
        let dir = tempfile::tempdir().expect("tempdir");
        if fault.is_none() {
            #[cfg(unix)]
            std::os::unix::fs::symlink("/dev/full", dir.path().join("validation.md.partial"))
                .expect("symlink");
        }
        let mut command = Command::new(env!("CARGO_BIN_EXE_hyperbeam"));
        command
            .args(["figures", "--out"])
            .arg(dir.path())
            .current_dir(root())
            .env_remove("HYPERBEAM_INJECT_OUTPUT_FAULT");
        if let Some(fault) = fault {
            command.env("HYPERBEAM_INJECT_OUTPUT_FAULT", fault);
        }
        let out = command.output().expect("figures");
        let case = format!("{fault:?} {failed}");
        assert_eq!(
            out.status.code(),
            Some(OUTPUT_FAILURE),
            "{case}: {}",
            text(&out)
        );
        assert!(text(&out).contains(failed), "{case}: {}", text(&out));
        assert!(!dir.path().join(failed).exists(), "{case}");
        assert!(
            dir.path().join(format!("{failed}.partial")).exists(),
            "{case}"
        );
        // Figure 2 comes before figure 3: complete (PNG signature and IEND chunk at the end).
        let png = std::fs::read(dir.path().join("fig2-stiffness-vs-speed.png")).expect("fig2");
        assert!(png.starts_with(b"\x89PNG\r\n\x1a\n"), "{case}");
        assert!(png.ends_with(b"IEND\xae\x42\x60\x82"), "{case}");
    }
}

/// The exit-code table is the same in `--help`, in the README and in the program's behaviour
/// for 0, 1, 2 and 74 (130 is pinned by tests/recording.rs, interrupt_finalises_the_recordings).
#[test]
fn exit_codes_are_the_documented_table() {
    let help = Command::new(env!("CARGO_BIN_EXE_hyperbeam"))
        .arg("--help")
        .output()
        .expect("help");
    let help = String::from_utf8_lossy(&help.stdout).into_owned();
    let readme = std::fs::read_to_string(root().join("README.md")).expect("README");
    for (code, words) in [
        (0, "success"),
        (1, "numerical failure"),
        (2, "bad input"),
        (74, "output failure"),
        (130, "interrupted"),
    ] {
        assert!(
            help.lines()
                .any(|l| l.trim_start().starts_with(&format!("{code} ")) && l.contains(words)),
            "--help lacks {code} {words}:\n{help}"
        );
        assert!(
            readme.contains(&format!("| {code} | {words}")),
            "README lacks the row `| {code} | {words}`"
        );
    }
    let dir = tempfile::tempdir().expect("tempdir");
    assert_eq!(run(dir.path(), None).status.code(), Some(0));
    let scenario = root().join("scenarios/x51a-boost-ma6.toml");
    let numerical = Command::new(env!("CARGO_BIN_EXE_hyperbeam"))
        .args([
            "run",
            scenario.to_str().expect("path"),
            "--no-mcap",
            "--no-rrd",
        ])
        .arg("--out")
        .arg(dir.path())
        .args(["--until-s", "0.1"])
        .env("HYPERBEAM_INJECT_FAULT", "nonfinite@0.05")
        .env_remove("HYPERBEAM_INJECT_OUTPUT_FAULT")
        .output()
        .expect("run");
    assert_eq!(numerical.status.code(), Some(1), "{}", text(&numerical));
    let bad = Command::new(env!("CARGO_BIN_EXE_hyperbeam"))
        .args(["modes", "--modes", "0"])
        .output()
        .expect("modes");
    assert_eq!(bad.status.code(), Some(2), "{}", text(&bad));
    let bad_hook = run(dir.path(), Some("flight.mcap:explode"));
    assert_eq!(bad_hook.status.code(), Some(2), "{}", text(&bad_hook));
    let output = run(dir.path(), Some("summary.json:sync"));
    assert_eq!(
        output.status.code(),
        Some(OUTPUT_FAILURE),
        "{}",
        text(&output)
    );
}

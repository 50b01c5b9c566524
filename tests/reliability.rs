//! A run that fails numerically, or is killed hard, never leaves a corrupt or
//! complete-looking file. Failures are forced with `HYPERBEAM_INJECT_FAULT` (structure::fault),
//! which goes through the same checks and error paths as a real failure.

mod common;

use common::root;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// The MCAP magic that opens and closes a finished file (MCAP spec, "Magic").
const MCAP_MAGIC: &[u8] = b"\x89MCAP0\r\n";

fn hyperbeam(out: &Path, extra: &[&str]) -> Command {
    let scenario = root().join("scenarios/x51a-boost-ma6.toml");
    let mut command = Command::new(env!("CARGO_BIN_EXE_hyperbeam"));
    command
        .args(["run", scenario.to_str().expect("path"), "--out"])
        .arg(out)
        .args(extra)
        .env_remove("HYPERBEAM_INJECT_FAULT");
    command
}

fn names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .expect("dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

fn summary_json(dir: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(dir.join("summary.json")).expect("summary.json"))
        .expect("JSON")
}

/// The `summary.json` attachment of a finalised MCAP and its response message count.
fn mcap_contents(path: &Path) -> (Value, u64) {
    let bytes = std::fs::read(path).expect("mcap");
    assert!(
        bytes.ends_with(MCAP_MAGIC),
        "{}: no closing magic",
        path.display()
    );
    let summary = mcap::Summary::read(&bytes)
        .expect("summary section readable")
        .expect("summary section written");
    let index = summary
        .attachment_indexes
        .iter()
        .find(|a| a.name == recorder::ATTACHMENT_SUMMARY)
        .expect("summary attachment");
    let attachment = mcap::read::attachment(&bytes, index).expect("attachment");
    let run_summary: Value = serde_json::from_slice(&attachment.data).expect("JSON");
    let mut responses = 0;
    for message in mcap::MessageStream::new(&bytes).expect("stream") {
        let message = message.expect("every message readable");
        serde_json::from_slice::<Value>(&message.data).expect("JSON message");
        if message.channel.topic == recorder::TOPIC_RESPONSE {
            responses += 1;
        }
    }
    (run_summary, responses)
}

/// With `HYPERBEAM_VENV` (CI), the files are also read by the Python `mcap` package and by
/// `rerun rrd verify` of rerun-sdk 0.36.3: tools that share no code with ours.
fn independent_readers(dir: &Path) {
    let Some(venv) = std::env::var_os("HYPERBEAM_VENV").map(PathBuf::from) else {
        assert!(
            std::env::var_os("CI").is_none(),
            "HYPERBEAM_VENV must be set in CI (see .ci/run)"
        );
        eprintln!("note: HYPERBEAM_VENV not set; skipping the independent readers");
        return;
    };
    let python = r#"
import json, sys
from mcap.reader import make_reader
with open(sys.argv[1], "rb") as f:
    reader = make_reader(f)
    count = sum(1 for _ in reader.iter_messages())
    summary = reader.get_summary()
    assert summary.statistics.message_count == count, (summary.statistics.message_count, count)
    attachment = [a for a in reader.iter_attachments() if a.name == "summary.json"][0]
    print(json.loads(attachment.data)["status"])
"#;
    let out = Command::new(venv.join("bin/python"))
        .args(["-c", python])
        .arg(dir.join("flight.mcap"))
        .output()
        .expect("python");
    assert!(
        out.status.success(),
        "python mcap: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(String::from_utf8_lossy(&out.stdout).trim(), "failed");
    let scratch = tempfile::tempdir().expect("tempdir");
    let out = Command::new(venv.join("bin/rerun"))
        .args(["rrd", "verify"])
        .arg(dir.join("flight.rrd"))
        .env("XDG_CONFIG_HOME", scratch.path().join("config"))
        .env("XDG_DATA_HOME", scratch.path().join("data"))
        .env("XDG_CACHE_HOME", scratch.path().join("cache"))
        .env("CI", "1")
        .output()
        .expect("rerun");
    assert!(
        out.status.success(),
        "rerun rrd verify: {}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A non-finite value, a failed eigen-solve and a step-size underflow (both integrators) stop
/// the run with exit 1 and an error giving t, the flight state and the mode; the recordings up
/// to that point are finalised under their normal names and `summary.json` says "failed".
#[test]
fn numerical_failures_finalise_the_recordings() {
    // (fault, integrator, fault time, the error's kind, words the error must contain)
    let cases = [
        (
            "nonfinite",
            "fast",
            0.25,
            "non_finite",
            vec!["K(6,6) = NaN", "elastic mode 6"],
        ),
        (
            "eigen",
            "fast",
            0.25,
            "eigen_solve",
            vec!["eigen-solve", "12x12"],
        ),
        (
            "stiff",
            "fast",
            0.25,
            "step_size_underflow",
            vec!["fast integrator step-size underflow", "elastic mode"],
        ),
        // Dop853 takes about 1 s per 0.1 s of flight: fail it early.
        (
            "stiff",
            "reference",
            0.05,
            "step_size_underflow",
            vec!["reference integrator (Dop853): step-size underflow"],
        ),
    ];
    for (kind, integrator, from_s, error_kind, words) in cases {
        let name = format!("{kind}-{integrator}");
        let dir = tempfile::tempdir().expect("tempdir");
        let fault = format!("{kind}@{from_s}");
        let out = hyperbeam(dir.path(), &["--until-s", "1", "--integrator", integrator])
            .env("HYPERBEAM_INJECT_FAULT", &fault)
            .output()
            .expect("run");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{name}: {stderr}");
        assert!(stderr.contains("fails on purpose"), "{name}: {stderr}");
        assert!(!stderr.contains("panicked"), "{name}: {stderr}");
        assert_eq!(
            names(dir.path()),
            ["flight.mcap", "flight.rrd", "summary.json"],
            "{name}"
        );

        let summary = summary_json(dir.path());
        assert_eq!(summary["status"], "failed", "{name}");
        assert_eq!(summary["injected_fault"], fault.as_str(), "{name}");
        // The error's kind, its time, and a message with t, the kind, the flight state and
        // what failed in which mode.
        assert_eq!(summary["error"]["kind"], error_kind, "{name}");
        let error = summary["error"]["message"].as_str().expect("error");
        let kind_in_message = format!("({error_kind}): ");
        for word in [
            "numerical failure at t = ",
            &kind_in_message,
            "v = ",
            "Mach ",
            "fuel ",
        ]
        .iter()
        .chain(&words)
        {
            assert!(error.contains(word), "{name}: `{word}` not in: {error}");
        }
        let t_fail: f64 = error["numerical failure at t = ".len()..]
            .split(' ')
            .next()
            .and_then(|t| t.parse().ok())
            .expect("t in the message");
        assert_eq!(summary["error"]["t_s"].as_f64(), Some(t_fail), "{name}");
        // The fault starts at from_s; the failure is reported within one output interval.
        assert!(
            (from_s..from_s + 1e-3 + 1e-12).contains(&t_fail),
            "{name}: t = {t_fail}"
        );
        let t_end = summary["t_end_s"].as_f64().expect("t_end_s");
        assert!(
            t_end <= t_fail && t_end > t_fail - 2e-3,
            "{name}: time reached {t_end} vs failure at {t_fail}"
        );

        // The MCAP is finalised, holds every sample up to the failure, and says "failed".
        let (recorded, responses) = mcap_contents(&dir.path().join("flight.mcap"));
        assert_eq!(recorded["status"], "failed", "{name}");
        assert_eq!(recorded["error"], summary["error"], "{name}");
        assert_eq!(
            responses,
            (t_end * 1000.0).round() as u64 + 1,
            "{name}: one /response per ms up to t_end"
        );
        independent_readers(dir.path());
    }
}

/// Bad values of the testing hook itself are bad input: exit 2, nothing written.
/// `command` with the frozen-time eigen-solve forced to fail: exit 1 (a numerical failure,
/// not bad input), the kind and the time in the message, no panic.
fn frozen_command_fails_numerically(command: &[&str]) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_hyperbeam"))
        .args(command)
        .env("HYPERBEAM_INJECT_FAULT", "eigen@0")
        .output()
        .expect("hyperbeam");
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(1), "{command:?}: {stderr}");
    assert!(!stderr.contains("panicked"), "{command:?}: {stderr}");
    assert!(
        stderr.contains("error: numerical failure at t = 0 s (eigen_solve): "),
        "{command:?}: {stderr}"
    );
    stderr
}

/// Defect guarded: a failed eigen-solve in `modes` reported as bad input (exit 2), or without
/// its kind.
#[test]
fn modes_exits_1_when_the_eigen_solve_fails() {
    frozen_command_fails_numerically(&["modes", "--mach", "2"]);
}

/// Defect guarded: as for `modes`, in a sweep's parallel analyses.
#[test]
fn sweep_exits_1_when_the_eigen_solve_fails() {
    frozen_command_fails_numerically(&["sweep", "--mach", "0:3:0.5"]);
}

/// Defect guarded: as for `modes`, in the figures; and no figure under a final name.
#[test]
fn figures_exits_1_when_the_eigen_solve_fails() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("figures");
    frozen_command_fails_numerically(&["figures", "--out", out.to_str().expect("path")]);
    let written: Vec<String> = std::fs::read_dir(&out)
        .map(|d| {
            d.map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    assert!(written.is_empty(), "{written:?}");
}

#[test]
fn bad_fault_specification_is_rejected() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out_dir = dir.path().join("out");
    let out = hyperbeam(&out_dir, &[])
        .env("HYPERBEAM_INJECT_FAULT", "meltdown@1")
        .output()
        .expect("run");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("HYPERBEAM_INJECT_FAULT") && stderr.contains("meltdown"),
        "{stderr}"
    );
    assert!(!out_dir.exists());
}

/// Start a slow run (reference integrator, MCAP flushed every 10 ms of flight) into `dir`, wait
/// until complete chunks of samples are on disk (observable progress, no guessed sleep), and
/// SIGKILL it. Returns the number of complete chunks seen before the kill.
#[cfg(unix)]
fn kill_hard_while_writing(dir: &Path) -> usize {
    let scenario_dir = tempfile::tempdir().expect("tempdir");
    let scenario = common::boost_flushing_often(scenario_dir.path());
    let mut command = Command::new(env!("CARGO_BIN_EXE_hyperbeam"));
    command
        .args(["run", scenario.to_str().expect("path"), "--out"])
        .arg(dir)
        .args(["--integrator", "reference"])
        .env_remove("HYPERBEAM_INJECT_FAULT")
        .stdout(Stdio::null())
        .stderr(Stdio::null());
    let mut child = common::spawn_until_recording(&mut command, dir);
    let chunks = common::mcap_complete_chunks(&dir.join("flight.mcap.partial"));
    child.kill().expect("SIGKILL");
    let status = child.wait().expect("wait");
    assert_eq!(
        std::os::unix::process::ExitStatusExt::signal(&status),
        Some(9),
        "killed by SIGKILL"
    );
    chunks
}

/// SIGKILL mid-run: no file under a normal name appears, an earlier good result is left
/// byte-for-byte as it was, the leftovers are `.partial` and visibly unfinished (no closing
/// magic) but keep the chunks flushed before the kill, and the next run replaces them.
#[cfg(unix)]
#[test]
fn sigkill_never_leaves_a_complete_looking_file() {
    // Into an empty directory: nothing under a normal name.
    let fresh = tempfile::tempdir().expect("tempdir");
    let chunks = kill_hard_while_writing(fresh.path());
    assert_eq!(
        names(fresh.path()),
        ["flight.mcap.partial", "flight.rrd.partial"]
    );
    let partial = fresh.path().join("flight.mcap.partial");
    let bytes = std::fs::read(&partial).expect("partial");
    assert!(bytes.starts_with(MCAP_MAGIC) && !bytes.ends_with(MCAP_MAGIC));
    // What was flushed before the kill is still there, record by record.
    assert!(common::mcap_complete_chunks(&partial) >= chunks);

    // Over an earlier good result: it survives unchanged.
    let dir = tempfile::tempdir().expect("tempdir");
    let out = hyperbeam(dir.path(), &["--until-s", "0.2"])
        .output()
        .expect("run");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let good = ["flight.mcap", "flight.rrd", "summary.json"];
    let before: Vec<Vec<u8>> = good
        .iter()
        .map(|f| std::fs::read(dir.path().join(f)).expect("file"))
        .collect();
    kill_hard_while_writing(dir.path());
    for (file, bytes) in good.iter().zip(&before) {
        assert!(
            std::fs::read(dir.path().join(file)).expect("file") == *bytes,
            "{file} changed"
        );
    }
    assert_eq!(summary_json(dir.path())["t_end_s"], 0.2);

    // The next run finalises over the leftovers.
    let out = hyperbeam(dir.path(), &["--until-s", "0.1"])
        .output()
        .expect("run");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(names(dir.path()), good);
    assert_eq!(summary_json(dir.path())["t_end_s"], 0.1);
}

//! `hyperbeam study`: the table against `hyperbeam run`, the same table whatever the jobs and
//! the shards, an independent Parquet reader, kills and resumes, bad studies.

mod common;

use common::root;
use hyperbeam::study::plan::Manifest;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::Duration;

fn hyperbeam(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hyperbeam"))
        .args(args)
        .output()
        .expect("run hyperbeam")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// The boost scenario into `dir`, ending at `end_mach` (a short flight keeps a case quick).
fn base_scenario(dir: &Path, end_mach: f64) -> PathBuf {
    let text =
        std::fs::read_to_string(root().join("scenarios/x51a-boost-ma6.toml")).expect("boost");
    let assets = root().join("assets");
    let body = text
        .replace("\"../assets", &format!("\"{}", assets.display()))
        .replace(
            "end = { mach = 6.0 }",
            &format!("end = {{ mach = {end_mach} }}"),
        );
    assert!(body.contains(&format!("mach = {end_mach} }}")));
    let path = dir.join("base.toml");
    std::fs::write(&path, body).expect("write scenario");
    path
}

/// `hyperbeam study STUDY --out OUT`, which must succeed.
fn run_study(study: &Path, out: &Path) {
    let o = hyperbeam(&[
        "study",
        study.to_str().expect("utf-8"),
        "--out",
        out.to_str().expect("utf-8"),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
}

fn study_file(dir: &Path, name: &str, body: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, format!("scenario = \"base.toml\"\n{body}")).expect("write study");
    path
}

/// The cells of one CSV line (RFC 4180 quoting: "a, ""b""" is `a, "b"`).
fn csv_cells(line: &str) -> Vec<String> {
    let (mut cells, mut cell, mut quoted) = (Vec::new(), String::new(), false);
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cell.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => cells.push(std::mem::take(&mut cell)),
            (c, _) => cell.push(c),
        }
    }
    cells.push(cell);
    cells
}

/// cases.csv as rows of cells by column name.
fn csv_rows(path: &Path) -> Vec<BTreeMap<String, String>> {
    let body = std::fs::read_to_string(path).expect("cases.csv");
    let mut lines = body.lines();
    let header = csv_cells(lines.next().expect("header"));
    lines
        .map(|l| {
            let cells = csv_cells(l);
            assert_eq!(cells.len(), header.len(), "{l}");
            header.iter().cloned().zip(cells).collect()
        })
        .collect()
}

fn without_wall(rows: &[BTreeMap<String, String>]) -> Vec<BTreeMap<String, String>> {
    rows.iter()
        .map(|r| {
            r.iter()
                .filter(|(k, _)| *k != "wall_s")
                .map(|(k, v)| (k.clone(), v.clone()))
                .collect()
        })
        .collect()
}

fn number(cell: &str) -> Option<f64> {
    (!cell.is_empty()).then(|| cell.parse().expect("a number"))
}

/// The summary.json value at `path` (a.b), None for null or absent.
fn summary_value(summary: &serde_json::Value, path: &str) -> Option<f64> {
    path.split('.')
        .try_fold(summary, |v, k| v.get(k))
        .and_then(serde_json::Value::as_f64)
}

/// Each result column of `row` against the summary.json of the same case, exactly.
fn assert_row_is_summary(row: &BTreeMap<String, String>, summary: &serde_json::Value) {
    for (column, path) in [
        ("final_log_growth", "final_log_growth"),
        ("onset_time_s", "onset.time_s"),
        ("onset_mach", "onset.mach"),
        ("worst_case_final_log_growth", "worst_case.final_log_growth"),
        ("worst_case_onset_time_s", "worst_case.onset.time_s"),
        ("frozen_prediction_time_s", "frozen_prediction.time_s"),
        ("stiffness_critical_mach", "stiffness_critical.mach"),
        ("divergence_mach", "divergence.mach"),
        ("steps", "steps"),
    ] {
        assert_eq!(
            number(&row[column]),
            summary_value(summary, path),
            "{column} of case {}",
            row["case"]
        );
    }
    assert_eq!(row["status"], summary["status"].as_str().expect("status"));
}

#[test]
fn a_grid_study_equals_hyperbeam_run_case_by_case() {
    let dir = tempfile::tempdir().expect("tempdir");
    base_scenario(dir.path(), 0.8);
    let study = study_file(
        dir.path(),
        "grid.study.toml",
        r#"
[[parameter]]
key = "flight.accel_m_s2"
range = { start = 150.0, stop = 300.0, count = 2 }

[[parameter]]
key = "flight.burn[0].rate_kg_m_s"
values = [4.2, 40.0]

[output]
record = "summary"
"#,
    );
    let out = dir.path().join("out");
    let o = hyperbeam(&[
        "study",
        study.to_str().expect("test input"),
        "--out",
        out.to_str().expect("test input"),
        "--jobs",
        "2",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let rows = csv_rows(&out.join("cases.csv"));
    // The grid, the last parameter fastest.
    let grid: Vec<(&str, &str)> = rows
        .iter()
        .map(|r| {
            (
                r["flight.accel_m_s2"].as_str(),
                r["flight.burn[0].rate_kg_m_s"].as_str(),
            )
        })
        .collect();
    assert_eq!(
        grid,
        [("150", "4.2"), ("150", "40"), ("300", "4.2"), ("300", "40")]
    );
    for (k, row) in rows.iter().enumerate() {
        assert_eq!(row["case"], k.to_string());
        let summary: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out.join(format!("cases/{k:06}/summary.json")))
                .expect("case summary"),
        )
        .expect("json");
        assert_row_is_summary(row, &summary);
    }
    // The burn rate changes the answer (so the key reached the run), and a case is what
    // `hyperbeam run` gives for the same scenario written by hand.
    assert_ne!(rows[2]["final_log_growth"], rows[3]["final_log_growth"]);
    let base = std::fs::read_to_string(dir.path().join("base.toml")).expect("base");
    let by_hand = base
        .replace("accel_m_s2 = 200.0", "accel_m_s2 = 300.0")
        .replace("rate_kg_m_s = 8.4", "rate_kg_m_s = 40.0");
    assert_ne!(by_hand, base);
    let scenario = dir.path().join("by-hand.toml");
    std::fs::write(&scenario, by_hand).expect("write");
    let run_out = dir.path().join("run");
    let o = hyperbeam(&[
        "run",
        scenario.to_str().expect("test input"),
        "--no-mcap",
        "--no-rrd",
        "--out",
        run_out.to_str().expect("test input"),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(run_out.join("summary.json")).expect("summary"),
    )
    .expect("json");
    assert_row_is_summary(&rows[3], &summary);
    // The manifest names the inputs by hash.
    let manifest: Manifest =
        serde_json::from_str(&std::fs::read_to_string(out.join("study.json")).expect("study.json"))
            .expect("manifest");
    assert_eq!(
        (
            manifest.case_count,
            manifest.complete,
            manifest.cases_in_table
        ),
        (4, true, Some(4))
    );
    assert!(manifest.shard.is_none() && manifest.seed.is_none());
    let names: Vec<&str> = manifest
        .files
        .iter()
        .map(|f| f.path.rsplit('/').next().expect("test input"))
        .collect();
    assert_eq!(names, ["base.toml", "ma2.csv", "ma4.csv", "x51a.toml"]);
    // Each file's hash against coreutils' sha256sum of the file on disk (a hash of the wrong
    // bytes, or of nothing, would pass a length check).
    for f in &manifest.files {
        let o = Command::new("sha256sum")
            .arg(&f.path)
            .output()
            .expect("sha256sum");
        assert!(o.status.success(), "sha256sum {}", f.path);
        let independent = text(&o.stdout);
        assert_eq!(
            independent.split_whitespace().next(),
            Some(f.sha256.as_str()),
            "{}",
            f.path
        );
    }
}

/// A sampled study over a scenario key and a vehicle key.
const SOBOL_STUDY: &str = r#"
description = "sobol over the acceleration and the wall of segment c"
[sampling]
method = "sobol"
samples = 7
seed = 11

[[parameter]]
key = "flight.accel_m_s2"
distribution = { uniform = [150.0, 400.0] }

[[parameter]]
key = "vehicle.segment[2].section.wall_m"
distribution = { log_uniform = [0.03, 0.07] }
"#;

#[test]
fn the_table_is_the_same_whatever_the_jobs_and_the_shards() {
    let dir = tempfile::tempdir().expect("tempdir");
    base_scenario(dir.path(), 0.5);
    let study = study_file(dir.path(), "sobol.study.toml", SOBOL_STUDY);
    let study = study.to_str().expect("test input");
    let run = |name: &str, extra: &[&str]| {
        let out = dir.path().join(name);
        let mut args = vec!["study", study, "--out", out.to_str().expect("test input")];
        args.extend_from_slice(extra);
        let o = hyperbeam(&args);
        assert!(o.status.success(), "{args:?}: {}", text(&o.stderr));
        out
    };
    let serial = csv_rows(&run("serial", &["--jobs", "1"]).join("cases.csv"));
    let parallel = csv_rows(&run("parallel", &["--jobs", "2"]).join("cases.csv"));
    let sharded = dir.path().join("sharded");
    for k in 0..3 {
        let shard = format!("{k}/3");
        let o = hyperbeam(&[
            "study",
            study,
            "--out",
            sharded.to_str().expect("test input"),
            "--shard",
            &shard,
            "--jobs",
            "1",
        ]);
        assert!(o.status.success(), "{}", text(&o.stderr));
    }
    let o = hyperbeam(&["study", "merge", sharded.to_str().expect("test input")]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let merged = csv_rows(&sharded.join("cases.csv"));
    assert_eq!(serial.len(), 7);
    assert_eq!(without_wall(&serial), without_wall(&parallel));
    assert_eq!(without_wall(&serial), without_wall(&merged));
    // The samples are inside their distributions' support, distinct, and change the answer.
    let walls: Vec<f64> = serial
        .iter()
        .map(|r| number(&r["vehicle.segment[2].section.wall_m"]).expect("test input"))
        .collect();
    assert!(walls.iter().all(|w| (0.03..=0.07).contains(w)), "{walls:?}");
    let g: Vec<&str> = serial
        .iter()
        .map(|r| r["final_log_growth"].as_str())
        .collect();
    assert!(g.windows(2).all(|w| w[0] != w[1]), "{g:?}");
    assert!(serial.iter().all(|r| r["status"] == "completed"));
    // The vehicle key alone reaches the run (through the vehicle inlined into the case).
    let walls_only = study_file(
        dir.path(),
        "wall.study.toml",
        "[[parameter]]\nkey = \"vehicle.segment[2].section.wall_m\"\nvalues = [0.03, 0.07]\n",
    );
    let o = hyperbeam(&[
        "study",
        walls_only.to_str().expect("test input"),
        "--out",
        dir.path().join("wall").to_str().expect("test input"),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let wall = csv_rows(&dir.path().join("wall/cases.csv"));
    assert_ne!(wall[0]["final_log_growth"], wall[1]["final_log_growth"]);
    // A merge of an incomplete set of shards is refused.
    std::fs::remove_file(sharded.join("shard-1-of-3.json")).expect("remove");
    let o = hyperbeam(&["study", "merge", sharded.to_str().expect("test input")]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    assert!(
        text(&o.stderr).contains("shards [1] of 3 have no manifest"),
        "{}",
        text(&o.stderr)
    );
}

#[test]
fn an_independent_reader_sees_the_types_and_the_nulls() {
    let Some(venv) = common::venv() else { return };
    let dir = tempfile::tempdir().expect("tempdir");
    base_scenario(dir.path(), 0.8);
    let study = study_file(
        dir.path(),
        "grid.study.toml",
        "[[parameter]]\nkey = \"flight.accel_m_s2\"\nvalues = [150.0, 400.0]\n\n[[parameter]]\nkey = \"analysis.modes\"\nvalues = [4, 6]\n",
    );
    let out = dir.path().join("out");
    // From 0.7 s on the last basis function's stiffness is NaN: the 150 m/s² cases (1.8 s of
    // flight to Mach 0.8) fail there, the 400 m/s² ones end at 0.68 s and complete.
    let o = Command::new(env!("CARGO_BIN_EXE_hyperbeam"))
        .args([
            "study",
            study.to_str().expect("test input"),
            "--out",
            out.to_str().expect("test input"),
        ])
        .env("HYPERBEAM_INJECT_FAULT", "nonfinite@0.7")
        .output()
        .expect("run");
    assert!(o.status.success(), "{}", text(&o.stderr));
    let script = r#"
import json, sys
import pyarrow.parquet as pq
t = pq.read_table(sys.argv[1])
print(json.dumps({f.name: [str(f.type), f.nullable, t.column(f.name).null_count] for f in t.schema}))
print(json.dumps(t.column("status").to_pylist()))
print(json.dumps(t.column("analysis.modes").to_pylist()))
"#;
    let o = Command::new(venv.join("bin/python"))
        .args([
            "-c",
            script,
            out.join("cases.parquet").to_str().expect("test input"),
        ])
        .output()
        .expect("python");
    assert!(o.status.success(), "{}", text(&o.stderr));
    let stdout = text(&o.stdout);
    let lines: Vec<&str> = stdout.lines().collect();
    let schema: BTreeMap<String, (String, bool, u64)> =
        serde_json::from_str::<BTreeMap<String, serde_json::Value>>(lines[0])
            .expect("json")
            .into_iter()
            .map(|(k, v)| {
                (
                    k,
                    (
                        v[0].as_str().expect("test input").to_string(),
                        v[1].as_bool().expect("test input"),
                        v[2].as_u64().expect("test input"),
                    ),
                )
            })
            .collect();
    let ty = |name: &str| schema[name].0.as_str();
    assert_eq!(ty("case"), "int64");
    assert_eq!(ty("flight.accel_m_s2"), "double");
    assert_eq!(ty("analysis.modes"), "int64");
    assert_eq!(
        (ty("status"), ty("error_kind"), ty("error")),
        ("string", "string", "string")
    );
    assert_eq!(
        (ty("steps"), ty("wall_s"), ty("onset_time_s")),
        ("int64", "double", "double")
    );
    assert!(
        !schema["case"].1
            && !schema["status"].1
            && schema["error"].1
            && schema["error_kind"].1
            && schema["divergence_mach"].1
    );
    assert_eq!(
        lines[1],
        r#"["failed", "failed", "completed", "completed"]"#
    );
    assert_eq!(lines[2], "[4, 6, 4, 6]");
    // Two failed cases have an error; the 0.8 Mach flights reach neither critical speed.
    assert_eq!(schema["error"].2, 2);
    assert_eq!(schema["error_kind"].2, 2);
    assert_eq!(schema["divergence_mach"].2, 4);
    assert_eq!(schema["final_log_growth"].2, 0);
    let rows = csv_rows(&out.join("cases.csv"));
    assert!(
        rows[0]["error"].contains("K(4,4) = NaN"),
        "{}",
        rows[0]["error"]
    );
    assert_eq!(
        (
            rows[0]["error_kind"].as_str(),
            rows[2]["error_kind"].as_str()
        ),
        ("non_finite", "")
    );
}

/// A 24-case study to stop in the middle: boosts to Mach 5.9, a tenth of a second or more a
/// case. Run with `--part-interval-s 0`, each row reaches a part file as soon as its case ends,
/// so the tests wait on the first part, not on a duration.
fn long_study(dir: &Path) -> PathBuf {
    base_scenario(dir, 5.9);
    study_file(
        dir,
        "long.study.toml",
        "[[parameter]]\nkey = \"flight.accel_m_s2\"\nrange = { start = 150.0, stop = 400.0, count = 24 }\n",
    )
}

fn parts(out: &Path) -> Vec<PathBuf> {
    std::fs::read_dir(out.join("parts/all"))
        .map(|d| {
            d.flatten()
                .map(|e| e.path())
                .filter(|p| p.extension().is_some_and(|e| e == "parquet"))
                .collect()
        })
        .unwrap_or_default()
}

/// Starts `study` into `out` with `--jobs 2 --part-interval-s 0` (each finished row reaches a
/// part at once) and returns once the first part file is there, the study still running.
fn study_until_first_part(study: &Path, out: &Path) -> std::process::Child {
    let mut child = Command::new(env!("CARGO_BIN_EXE_hyperbeam"))
        .args(study_args(study, out))
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("spawn");
    common::wait_while_running(
        &mut child,
        "the first part",
        Duration::from_secs(120),
        || !parts(out).is_empty(),
    );
    child
}

/// `study STUDY --out OUT --jobs 2 --part-interval-s 0`.
fn study_args<'a>(study: &'a Path, out: &'a Path) -> [&'a str; 8] {
    [
        "study",
        study.to_str().expect("utf-8"),
        "--out",
        out.to_str().expect("utf-8"),
        "--jobs",
        "2",
        "--part-interval-s",
        "0",
    ]
}

/// Sends SIGINT (what Ctrl-C sends) to `child`.
fn sigint(child: &std::process::Child) {
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill");
    assert!(kill.success());
}

fn manifest(out: &Path) -> Manifest {
    serde_json::from_str(&std::fs::read_to_string(out.join("study.json")).expect("study.json"))
        .expect("manifest")
}

#[test]
fn a_killed_study_resumes_without_running_a_case_twice() {
    let dir = tempfile::tempdir().expect("tempdir");
    let study = long_study(dir.path());
    let out = dir.path().join("out");
    let mut child = study_until_first_part(&study, &out);
    child.kill().expect("SIGKILL");
    child.wait().expect("wait");
    assert!(
        !out.join("cases.parquet").exists(),
        "killed before the table"
    );
    let m = manifest(&out);
    let columns = m.columns().expect("columns");
    let mut before = BTreeMap::new();
    for part in parts(&out) {
        for row in columns.read_parquet(&part, &m.study_sha256).expect("part") {
            assert!(
                before.insert(row.case, row).is_none(),
                "a case twice in the parts"
            );
        }
    }
    assert!(
        !before.is_empty() && before.len() < 24,
        "{} rows before the kill",
        before.len()
    );
    let o = hyperbeam(&[
        "study",
        study.to_str().expect("test input"),
        "--out",
        out.to_str().expect("test input"),
        "--resume",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(
        text(&o.stdout).contains(&format!("{} from earlier runs", before.len())),
        "{}",
        text(&o.stdout)
    );
    let rows = columns
        .read_parquet(&out.join("cases.parquet"), &m.study_sha256)
        .expect("table");
    assert_eq!(
        rows.iter().map(|r| r.case).collect::<Vec<_>>(),
        (0..24).collect::<Vec<_>>()
    );
    // The cases finished before the kill were not run again: their rows, wall time included
    // (which differs between two runs of a case), are those of the parts.
    for row in &rows {
        if let Some(earlier) = before.get(&row.case) {
            assert_eq!(row, earlier);
        }
    }
    assert!(manifest(&out).complete);
    assert!(
        parts(&out).is_empty(),
        "the parts are folded into the table"
    );
    // Without --resume, a directory holding results is refused; with it, nothing is left to run.
    let o = hyperbeam(&[
        "study",
        study.to_str().expect("test input"),
        "--out",
        out.to_str().expect("test input"),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).contains("already holds results of this study: --resume"),
        "{}",
        text(&o.stderr)
    );
    let o = hyperbeam(&[
        "study",
        study.to_str().expect("test input"),
        "--out",
        out.to_str().expect("test input"),
        "--resume",
    ]);
    assert!(
        text(&o.stdout).contains("24 from earlier runs"),
        "{}",
        text(&o.stdout)
    );
}

#[test]
fn a_finished_row_reaches_a_part_while_a_slow_case_still_runs() {
    let dir = tempfile::tempdir().expect("tempdir");
    base_scenario(dir.path(), 1.5);
    // Case 0 flies 1.3 s, case 1 (at 8 m/s²) 64 s: seconds of work after case 0 is done.
    let study = study_file(
        dir.path(),
        "slow.study.toml",
        "[[parameter]]\nkey = \"flight.accel_m_s2\"\nvalues = [400.0, 8.0]\n",
    );
    let out = dir.path().join("out");
    let mut child = study_until_first_part(&study, &out);
    let m = manifest(&out);
    let first = parts(&out).into_iter().min().expect("a part");
    let rows = m
        .columns()
        .expect("columns")
        .read_parquet(&first, &m.study_sha256)
        .expect("part");
    child.kill().ok();
    child.wait().expect("wait");
    // Case 0's row went to disk on its own, not with case 1's at the end.
    assert_eq!(rows.iter().map(|r| r.case).collect::<Vec<_>>(), [0]);
}

#[test]
fn sigint_stops_after_the_cases_in_flight_with_a_valid_partial_table() {
    let dir = tempfile::tempdir().expect("tempdir");
    let study = long_study(dir.path());
    let out = dir.path().join("out");
    let child = study_until_first_part(&study, &out);
    sigint(&child);
    let o = child.wait_with_output().expect("wait");
    assert_eq!(o.status.code(), Some(130), "{}", text(&o.stderr));
    let m = manifest(&out);
    assert!(!m.complete);
    let rows = m
        .columns()
        .expect("test input")
        .read_parquet(&out.join("cases.parquet"), &m.study_sha256)
        .expect("partial table");
    assert!(!rows.is_empty() && rows.len() < 24, "{} rows", rows.len());
    assert_eq!(m.cases_in_table, Some(rows.len() as u64));
    // The cases in flight finished: every row is complete.
    assert!(
        rows.iter()
            .all(|r| r.status == hyperbeam::study::table::CaseStatus::Completed)
    );
    assert_eq!(csv_rows(&out.join("cases.csv")).len(), rows.len());
    let o = hyperbeam(&[
        "study",
        study.to_str().expect("test input"),
        "--out",
        out.to_str().expect("test input"),
        "--resume",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(
        text(&o.stdout).contains("24 of 24 cases in"),
        "{}",
        text(&o.stdout)
    );
    assert!(manifest(&out).complete);
}

/// Ctrl-C after the last case has started: the cases in flight finish, so the table is
/// complete, and the study still exits 130, so a script around it stops as the user asked.
/// Guards against a stop that is heard but reported as a plain success.
#[test]
fn sigint_after_every_case_started_gives_a_complete_table_and_exit_130() {
    let dir = tempfile::tempdir().expect("tempdir");
    base_scenario(dir.path(), 1.5);
    // Both cases start at once (--jobs 2): case 0 flies 1.3 s, case 1 (at 8 m/s²) 64 s.
    let study = study_file(
        dir.path(),
        "last.study.toml",
        "[[parameter]]\nkey = \"flight.accel_m_s2\"\nvalues = [400.0, 8.0]\n",
    );
    let out = dir.path().join("out");
    let child = study_until_first_part(&study, &out);
    sigint(&child);
    let o = child.wait_with_output().expect("wait");
    assert_eq!(o.status.code(), Some(130), "{}", text(&o.stderr));
    let m = manifest(&out);
    assert!(m.complete, "every case had started, so every case finished");
    let rows = csv_rows(&out.join("cases.csv"));
    assert_eq!(rows.len(), 2);
    assert!(rows.iter().all(|r| r["status"] == "completed"), "{rows:?}");
}

#[test]
fn an_output_failure_of_a_case_stops_the_study_and_resume_finishes_it() {
    let dir = tempfile::tempdir().expect("tempdir");
    base_scenario(dir.path(), 0.5);
    let study = study_file(
        dir.path(),
        "summary.study.toml",
        "[[parameter]]\nkey = \"flight.accel_m_s2\"\nvalues = [150.0, 200.0, 300.0]\n[output]\nrecord = \"summary\"\n",
    );
    let out = dir.path().join("out");
    let args = [
        "study",
        study.to_str().expect("utf-8"),
        "--out",
        out.to_str().expect("utf-8"),
    ];
    let o = Command::new(env!("CARGO_BIN_EXE_hyperbeam"))
        .args(args)
        .env("HYPERBEAM_INJECT_OUTPUT_FAULT", "summary.json:rename")
        .output()
        .expect("run");
    assert_eq!(o.status.code(), Some(74), "{}", text(&o.stderr));
    assert!(
        text(&o.stderr).contains("summary.json"),
        "{}",
        text(&o.stderr)
    );
    assert!(
        !out.join("cases.parquet").exists(),
        "no table after an output failure"
    );
    // No row claims a case whose summary is missing: --resume runs all three.
    let o = hyperbeam(&[&args[..], &["--resume"]].concat());
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(
        text(&o.stdout).contains("3 of 3 cases"),
        "{}",
        text(&o.stdout)
    );
    assert!(
        !text(&o.stdout).contains("from earlier runs"),
        "{}",
        text(&o.stdout)
    );
    for k in 0..3 {
        assert!(out.join(format!("cases/{k:06}/summary.json")).is_file());
    }
}

#[test]
fn record_full_writes_each_case_recordings_under_their_final_names() {
    let dir = tempfile::tempdir().expect("tempdir");
    base_scenario(dir.path(), 0.3);
    let study = study_file(
        dir.path(),
        "full.study.toml",
        "[[parameter]]\nkey = \"flight.accel_m_s2\"\nvalues = [200.0, 400.0]\n[output]\nrecord = \"full\"\n",
    );
    let out = dir.path().join("out");
    run_study(&study, &out);
    for k in 0..2 {
        let case = out.join(format!("cases/{k:06}"));
        let summary: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(case.join("summary.json")).expect("summary"),
        )
        .expect("json");
        let files: Vec<&str> = summary["files"]
            .as_array()
            .expect("files")
            .iter()
            .map(|f| f.as_str().expect("a path"))
            .collect();
        assert_eq!(files.len(), 2, "{files:?}");
        for name in ["flight.mcap", "flight.rrd"] {
            let path = case.join(name);
            assert!(files.contains(&path.to_str().expect("utf-8")), "{files:?}");
            assert!(std::fs::metadata(&path).expect(name).len() > 0);
            assert!(!case.join(format!("{name}.partial")).exists());
        }
        // The MCAP file is complete: it ends with the magic (MCAP spec, "File structure").
        let mcap = std::fs::read(case.join("flight.mcap")).expect("mcap");
        assert_eq!(&mcap[mcap.len() - 8..], b"\x89MCAP0\r\n");
        // The .rrd is a whole recording for Rerun's own reader: its footer and every chunk
        // decode, and it holds the case's summary (logged last).
        if let Some(venv) = common::venv() {
            let rrd = case.join("flight.rrd");
            common::rerun_rrd_verify(&venv, &rrd);
            let listing = common::rerun_cli(&venv, dir.path())
                .args(["rrd", "print"])
                .arg(&rrd)
                .output()
                .expect("rerun rrd print");
            assert!(
                String::from_utf8_lossy(&listing.stdout).contains(" - /summary - "),
                "case {k}: no /summary in the .rrd"
            );
        }
    }
}

/// Defect guarded: a key that holds text (the thrust operator) written into the cases as
/// something else, or its names shifted in the table; and two result columns swapped. Each row
/// of a study over `model.thrust` equals `hyperbeam run` of the scenario with that operator
/// written by hand, and carries the operator's name. The boosts go to Ma 6, so K(1,1) ≤ 0
/// (Ma 5.40) and divergence (Ma 5.82) are numbers, not nulls on both sides, and differ.
#[test]
fn a_study_over_the_thrust_operator_equals_hyperbeam_run_by_name() {
    let dir = tempfile::tempdir().expect("tempdir");
    let base = base_scenario(dir.path(), 6.0);
    let study = study_file(
        dir.path(),
        "thrust.study.toml",
        "[[parameter]]\nkey = \"model.thrust\"\nvalues = [\"follower\", \"dead\", \"paper\"]\n",
    );
    let out = dir.path().join("out");
    run_study(&study, &out);
    let rows = csv_rows(&out.join("cases.csv"));
    let names: Vec<&str> = rows.iter().map(|r| r["model.thrust"].as_str()).collect();
    assert_eq!(names, ["follower", "dead", "paper"]);
    let text = std::fs::read_to_string(&base).expect("base");
    let mut growth = Vec::new();
    for row in &rows {
        let name = &row["model.thrust"];
        let by_hand = dir.path().join(format!("{name}.toml"));
        let body = text.replace(
            "preset = \"paper\"",
            &format!("preset = \"paper\"\nthrust = \"{name}\""),
        );
        assert!(body.contains(&format!("thrust = \"{name}\"")));
        std::fs::write(&by_hand, body).expect("write");
        let run_out = dir.path().join(format!("run-{name}"));
        let o = hyperbeam(&[
            "run",
            by_hand.to_str().expect("utf-8"),
            "--out",
            run_out.to_str().expect("utf-8"),
            "--no-mcap",
            "--no-rrd",
        ]);
        assert!(o.status.success(), "{}", self::text(&o.stderr));
        let summary: serde_json::Value =
            serde_json::from_slice(&std::fs::read(run_out.join("summary.json")).expect("summary"))
                .expect("JSON");
        assert_row_is_summary(row, &summary);
        let (critical, divergence) = (
            number(&row["stiffness_critical_mach"]).expect("K(1,1) <= 0 by Ma 6"),
            number(&row["divergence_mach"]).expect("divergence by Ma 6"),
        );
        assert!(critical < divergence, "{critical} vs {divergence}");
        growth.push(row["final_log_growth"].clone());
    }
    // The operators give different runs, so a case run with the wrong one would show.
    assert!(
        growth[0] != growth[1] && growth[1] != growth[2],
        "{growth:?}"
    );
}

#[test]
fn a_sampled_integer_key_takes_whole_values() {
    let dir = tempfile::tempdir().expect("tempdir");
    base_scenario(dir.path(), 0.3);
    let study = study_file(
        dir.path(),
        "modes.study.toml",
        "[sampling]\nmethod = \"latin_hypercube\"\nsamples = 4\n[[parameter]]\nkey = \"analysis.modes\"\ndistribution = { uniform = [2.0, 7.0] }\n",
    );
    let out = dir.path().join("out");
    run_study(&study, &out);
    let modes: Vec<String> = csv_rows(&out.join("cases.csv"))
        .iter()
        .map(|r| r["analysis.modes"].clone())
        .collect();
    // One draw in each quarter of [2, 7], rounded: 2–3, 3–4, 4–6, 6–7, in some order.
    let mut whole: Vec<i64> = modes
        .iter()
        .map(|m| m.parse().expect("an integer"))
        .collect();
    // The unrounded draws: the same method, seed and distribution on a float key (a case's draw
    // depends only on the seed, the case and the parameter's place), here the burn rate.
    let raw_study = study_file(
        dir.path(),
        "raw.study.toml",
        "[sampling]\nmethod = \"latin_hypercube\"\nsamples = 4\n[[parameter]]\nkey = \"flight.burn[0].rate_kg_m_s\"\ndistribution = { uniform = [2.0, 7.0] }\n",
    );
    let raw_out = dir.path().join("raw");
    run_study(&raw_study, &raw_out);
    let raw: Vec<f64> = csv_rows(&raw_out.join("cases.csv"))
        .iter()
        .map(|r| r["flight.burn[0].rate_kg_m_s"].parse().expect("a number"))
        .collect();
    // Rounded to the nearest, not floored or ceiled: each case's modes is round(draw), and the
    // draws include one whose floor and one whose ceiling differ from it (else this could pass
    // with either).
    for (m, x) in whole.iter().zip(&raw) {
        assert_eq!(*m, x.round() as i64, "draw {x}: {modes:?}");
    }
    assert!(raw.iter().any(|x| x.round() != x.floor()), "{raw:?}");
    assert!(raw.iter().any(|x| x.round() != x.ceil()), "{raw:?}");
    whole.sort_unstable();
    assert!(whole.iter().all(|m| (2..=7).contains(m)), "{modes:?}");
    assert!(whole[0] <= 3 && whole[3] >= 6, "{modes:?}");
}

#[test]
fn bad_studies_exit_2_naming_the_key_and_write_nothing() {
    let dir = tempfile::tempdir().expect("tempdir");
    base_scenario(dir.path(), 0.5);
    let grid =
        |key: &str, values: &str| format!("[[parameter]]\nkey = \"{key}\"\nvalues = {values}\n");
    let cases: Vec<(String, &str)> = vec![
        (grid("flight.nope", "[1.0]"), "parameter flight.nope: no such key in the scenario"),
        (grid("vehicle.segment[9].length_m", "[1.0]"), "no such key in the scenario"),
        (grid("flight.accel_m_s2", "[\"fast\"]"), "parameter flight.accel_m_s2: the key holds a number, not a name"),
        (grid("flight.accel_m_s2", "[1.0, \"fast\"]"), "parameter flight.accel_m_s2: values mixes numbers and names"),
        (grid("model.thrust", "[\"paper\", \"sideways\"]"), "case 1 (model.thrust = \"sideways\"): "),
        (grid("analysis.modes", "[6.5]"), "parameter analysis.modes = 6.5: the key holds an integer"),
        (grid("analysis.integrator", "[1.0]"), "parameter analysis.integrator: the key holds text: give its values by name"),
        (grid("flight.accel_m_s2", "[200.0, -5.0]"), "case 1 (flight.accel_m_s2 = -5): "),
        (grid("vehicle.segment[2].section.wall_m", "[0.5]"), "x51a.toml: `segment[2].section.wall_m` = 0.5: expected a thickness in [8e-7, 0.4] m"),
        (grid("flight.accel_m_s2", "[]"), "parameter flight.accel_m_s2: values is empty"),
        (
            "[sampling]\nmethod = \"random\"\nsamples = 1000000000\n[[parameter]]\nkey = \"flight.accel_m_s2\"\ndistribution = { uniform = [1.0, 2.0] }\n".into(),
            "sampling.samples = 1000000000: must be in [1, 1000000]",
        ),
        (
            "[sampling]\nmethod = \"sobol\"\nsamples = 4\n[[parameter]]\nkey = \"flight.accel_m_s2\"\ndistribution = { normal = { mean = 200.0, std = -1.0 } }\n".into(),
            "needs a finite mean and std > 0",
        ),
        (
            "[sampling]\nmethod = \"sobol\"\nsamples = 70000\n[[parameter]]\nkey = \"flight.accel_m_s2\"\ndistribution = { uniform = [100.0, 200.0] }\n".into(),
            "method sobol has at most 65536 distinct points",
        ),
        (grid("flight.accel_m_s2", "[1.0").to_string(), "TOML parse error"),
        ("".into(), "no [[parameter]]"),
    ];
    for (k, (body, expected)) in cases.iter().enumerate() {
        let study = study_file(dir.path(), &format!("bad{k}.study.toml"), body);
        let out = dir.path().join(format!("out{k}"));
        let o = hyperbeam(&[
            "study",
            study.to_str().expect("test input"),
            "--out",
            out.to_str().expect("test input"),
        ]);
        let stderr = text(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{body}: {stderr}");
        assert!(
            stderr.contains(study.to_str().expect("test input")),
            "names the study: {stderr}"
        );
        assert!(
            stderr.contains(expected),
            "{body}: expected {expected:?} in {stderr}"
        );
        assert!(!out.exists(), "{body}: wrote {}", out.display());
    }
    // `--jobs 0` (a study that would run nothing, forever): refused before anything runs.
    let good = study_file(
        dir.path(),
        "good.study.toml",
        &grid("flight.accel_m_s2", "[200.0]"),
    );
    let out = dir.path().join("out-jobs0");
    let o = hyperbeam(&[
        "study",
        good.to_str().expect("test input"),
        "--out",
        out.to_str().expect("test input"),
        "--jobs",
        "0",
    ]);
    let stderr = text(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "--jobs 0: {stderr}");
    assert!(
        stderr.contains("--jobs 0: must be an integer >= 1"),
        "{stderr}"
    );
    assert!(!out.exists(), "--jobs 0 wrote {}", out.display());
    // A study whose scenario is missing.
    let study = dir.path().join("missing.study.toml");
    std::fs::write(
        &study,
        "scenario = \"nowhere.toml\"\n".to_string() + &grid("flight.accel_m_s2", "[1.0]"),
    )
    .expect("test input");
    let o = hyperbeam(&[
        "study",
        study.to_str().expect("test input"),
        "--out",
        dir.path().join("m").to_str().expect("test input"),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).contains("scenario nowhere.toml: "),
        "{}",
        text(&o.stderr)
    );
    assert!(!dir.path().join("m").exists());
}

/// `study merge` refuses, with exit 2, a message naming the defect and nothing written, each
/// way a set of shards can fail to be one whole study: a shard of another study (its hash), a
/// shard of another split (its count), a shard not run to the end, and a table holding another
/// slice's cases. Guards each refusal separately: the well-formed set merges.
#[test]
fn merge_refuses_shards_that_are_not_one_whole_study() {
    let dir = tempfile::tempdir().expect("tempdir");
    base_scenario(dir.path(), 0.5);
    let study = study_file(
        dir.path(),
        "four.study.toml",
        "[[parameter]]\nkey = \"flight.accel_m_s2\"\nvalues = [150.0, 200.0, 250.0, 300.0]\n",
    );
    let sharded = dir.path().join("sharded");
    for shard in ["0/2", "1/2"] {
        let o = hyperbeam(&[
            "study",
            study.to_str().expect("utf-8"),
            "--out",
            sharded.to_str().expect("utf-8"),
            "--shard",
            shard,
            "--jobs",
            "1",
        ]);
        assert!(o.status.success(), "{}", text(&o.stderr));
    }
    let copy = |name: &str| {
        let to = dir.path().join(name);
        std::fs::create_dir(&to).expect("mkdir");
        for entry in std::fs::read_dir(&sharded).expect("list").flatten() {
            if entry.path().is_file() {
                std::fs::copy(entry.path(), to.join(entry.file_name())).expect("copy");
            }
        }
        to
    };
    let edit_manifest = |dir: &Path, shard: &str, edit: &dyn Fn(&mut serde_json::Value)| {
        let path = dir.join(format!("shard-{shard}.json"));
        let mut v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&path).expect("read")).expect("json");
        edit(&mut v);
        std::fs::write(&path, serde_json::to_string_pretty(&v).expect("json")).expect("write");
    };
    let refused = |dir: &Path, expected: &str| {
        let o = hyperbeam(&["study", "merge", dir.to_str().expect("utf-8")]);
        assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
        assert!(
            text(&o.stderr).contains(expected),
            "{expected}: {}",
            text(&o.stderr)
        );
        for written in ["cases.parquet", "cases.csv", "study.json"] {
            assert!(
                !dir.join(written).exists(),
                "{written} written by a refused merge"
            );
        }
    };

    let other_study = copy("other-study");
    edit_manifest(&other_study, "1-of-2", &|v| {
        v["study_sha256"] = "0".repeat(64).into()
    });
    refused(&other_study, "of another study");

    let other_split = copy("other-split");
    edit_manifest(&other_split, "1-of-2", &|v| v["shard"]["count"] = 3.into());
    refused(&other_split, "the others are of");

    let unfinished = copy("unfinished");
    edit_manifest(&unfinished, "0-of-2", &|v| v["complete"] = false.into());
    refused(&unfinished, "shard-0-of-2 is not complete");

    let swapped = copy("swapped");
    let (a, b) = (
        swapped.join("shard-0-of-2.parquet"),
        swapped.join("shard-1-of-2.parquet"),
    );
    let tmp = swapped.join("swap.tmp");
    std::fs::rename(&a, &tmp).expect("swap");
    std::fs::rename(&b, &a).expect("swap");
    std::fs::rename(&tmp, &b).expect("swap");
    refused(
        &swapped,
        "shard-0-of-2.parquet holds case 1 where case 0 should be",
    );

    let o = hyperbeam(&["study", "merge", sharded.to_str().expect("utf-8")]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert_eq!(csv_rows(&sharded.join("cases.csv")).len(), 4);
}

/// A part file damaged outside the study (garbage, or cut short) is refused by `--resume`
/// with exit 2 naming the part, and the table already there is left as it was. Guards against
/// a resume that reads a damaged part as rows, or skips it and reruns cases silently.
#[test]
fn resume_refuses_a_damaged_part_and_keeps_the_table() {
    let dir = tempfile::tempdir().expect("tempdir");
    base_scenario(dir.path(), 0.5);
    let study = study_file(
        dir.path(),
        "two.study.toml",
        "[[parameter]]\nkey = \"flight.accel_m_s2\"\nvalues = [150.0, 300.0]\n",
    );
    let out = dir.path().join("out");
    let args = [
        "study",
        study.to_str().expect("utf-8"),
        "--out",
        out.to_str().expect("utf-8"),
        "--jobs",
        "1",
    ];
    let o = hyperbeam(&args);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let table = std::fs::read(out.join("cases.parquet")).expect("table");
    let parts_dir = out.join("parts/all");
    std::fs::create_dir_all(&parts_dir).expect("parts");
    for (name, bytes) in [
        ("000007.parquet", b"not a parquet file".to_vec()),
        ("000008.parquet", table[..table.len() / 2].to_vec()),
    ] {
        let part = parts_dir.join(name);
        std::fs::write(&part, &bytes).expect("damaged part");
        let o = hyperbeam(&[&args[..], &["--resume"]].concat());
        assert_eq!(o.status.code(), Some(2), "{name}: {}", text(&o.stderr));
        assert!(
            text(&o.stderr).contains(name),
            "{name}: {}",
            text(&o.stderr)
        );
        assert_eq!(
            std::fs::read(out.join("cases.parquet")).expect("table"),
            table,
            "{name}: the table is unchanged"
        );
        std::fs::remove_file(&part).expect("remove");
    }
}

/// A study whose every case fails numerically (K = NaN injected from t = 0.05 s) still
/// runs every case, exits 0 and writes a whole table: one failed row per case, each with the
/// run's error and no result, all listed on stdout. Guards against a failed case that is
/// dropped, stops the study, or leaves a result behind.
#[test]
fn a_study_whose_cases_all_fail_writes_every_failed_row() {
    let dir = tempfile::tempdir().expect("tempdir");
    base_scenario(dir.path(), 0.5);
    let study = study_file(
        dir.path(),
        "failing.study.toml",
        "[[parameter]]\nkey = \"flight.accel_m_s2\"\nvalues = [150.0, 200.0, 300.0]\n",
    );
    let out = dir.path().join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_hyperbeam"))
        .args([
            "study",
            study.to_str().expect("utf-8"),
            "--out",
            out.to_str().expect("utf-8"),
        ])
        .env("HYPERBEAM_INJECT_FAULT", "nonfinite@0.05")
        .output()
        .expect("run");
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let stdout = text(&o.stdout);
    assert!(stdout.contains("3 of 3 cases"), "{stdout}");
    assert!(stdout.contains("(0 completed, 3 failed"), "{stdout}");
    let rows = csv_rows(&out.join("cases.csv"));
    assert_eq!(rows.len(), 3);
    for (k, row) in rows.iter().enumerate() {
        assert_eq!(row["case"], k.to_string());
        assert_eq!(row["status"], "failed", "{row:?}");
        assert!(row["error"].contains("= NaN"), "{row:?}");
        assert_eq!(row["error_kind"], "non_finite", "{row:?}");
        assert!(row["onset_time_s"].is_empty(), "{row:?}");
        assert!(stdout.contains(&format!("case {k} failed")), "{stdout}");
    }
    assert!(manifest(&out).complete);
}

/// A second Ctrl-C stops the cases in flight: a quick case 0 finishes (its row reaches a part
/// at once with `--part-interval-s 0`), then two SIGINTs reach the two slow cases still flying
/// (255 s of flight each). The study exits 130 with both as `interrupted` rows, and `--resume`
/// runs exactly those two again. Guards the second signal's cancel, the interrupted rows and
/// their rerun.
#[test]
fn a_second_sigint_interrupts_the_cases_in_flight_and_resume_reruns_them() {
    let dir = tempfile::tempdir().expect("tempdir");
    base_scenario(dir.path(), 1.5);
    let study = study_file(
        dir.path(),
        "interrupt.study.toml",
        "[[parameter]]\nkey = \"flight.accel_m_s2\"\nvalues = [400.0, 2.0, 2.0001]\n",
    );
    let out = dir.path().join("out");
    let args = study_args(&study, &out);
    let mut child = study_until_first_part(&study, &out);
    // The second signal only once the first was handled: two SIGINTs sent back to back can
    // reach a busy process as one (a pending signal is not queued twice).
    let stderr = child.stderr.take().expect("piped stderr");
    let (said, heard) = std::sync::mpsc::channel();
    let reader = std::thread::spawn(move || {
        let mut all = String::new();
        for line in std::io::BufRead::lines(std::io::BufReader::new(stderr)) {
            let line = line.expect("stderr");
            if line.contains("a second Ctrl-C stops them") {
                let _ = said.send(());
            }
            all.push_str(&line);
            all.push('\n');
        }
        all
    });
    sigint(&child);
    heard
        .recv_timeout(Duration::from_secs(120))
        .expect("the study says it heard the first Ctrl-C");
    sigint(&child);
    let o = child.wait_with_output().expect("wait");
    let stderr = reader.join().expect("stderr reader");
    assert_eq!(o.status.code(), Some(130), "{stderr}");
    assert!(
        text(&o.stdout).contains("2 interrupted"),
        "{}",
        text(&o.stdout)
    );
    let rows = csv_rows(&out.join("cases.csv"));
    let statuses: Vec<(&str, &str)> = rows
        .iter()
        .map(|r| (r["case"].as_str(), r["status"].as_str()))
        .collect();
    assert_eq!(
        statuses,
        [
            ("0", "completed"),
            ("1", "interrupted"),
            ("2", "interrupted")
        ]
    );
    let o = hyperbeam(&[&args[..], &["--resume"]].concat());
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(
        text(&o.stdout).contains("1 from earlier runs"),
        "{}",
        text(&o.stdout)
    );
    let rows = csv_rows(&out.join("cases.csv"));
    assert!(rows.iter().all(|r| r["status"] == "completed"), "{rows:?}");
}

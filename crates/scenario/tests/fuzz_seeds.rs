//! Replays the fuzz seeds: every file of `fuzz/seeds/<target>/` (named valid inputs),
//! `fuzz/corpus/<target>/` (the minimised fuzzer corpus) and `fuzz/regressions/<target>/` (the
//! inputs that failed once) goes through the same check as the cargo-fuzz target
//! (`fuzz_checks`, shared with `fuzz/fuzz_targets/`), so a stable `cargo test` keeps the fixed
//! findings fixed without nightly or cargo-fuzz. A missing or empty seed directory fails (no
//! vacuous pass).

mod fuzz_checks;

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

/// The workspace root (the seeds live in `<root>/fuzz/`).
fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Files of `dir`, sorted; panics when the directory is missing or empty.
fn seed_files(dir: &Path) -> Vec<PathBuf> {
    let entries = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: cannot list the seed directory: {e}", dir.display()));
    let mut files: Vec<PathBuf> = entries
        .map(|entry| entry.expect("a directory entry").path())
        .filter(|path| path.is_file())
        .collect();
    files.sort();
    assert!(!files.is_empty(), "{}: no seed files", dir.display());
    files
}

/// Runs `check` on every seed of `target`; reports every failing file at once. The named
/// seeds (`fuzz/seeds/`) are valid inputs, so each must also load: that keeps the deeper checks
/// (model, matrices, flight states) replayed, not only the rejections.
fn replay(target: &str, check: fn(&Path, &str) -> bool) {
    let root = root();
    let mut failures = Vec::new();
    let (mut count, mut loaded) = (0, 0);
    for kind in ["seeds", "corpus", "regressions"] {
        for file in seed_files(&root.join("fuzz").join(kind).join(target)) {
            let bytes = std::fs::read(&file)
                .unwrap_or_else(|e| panic!("{}: cannot read: {e}", file.display()));
            count += 1;
            // The targets skip non-UTF-8 input, as here.
            let Ok(text) = std::str::from_utf8(&bytes) else {
                continue;
            };
            match catch_unwind(AssertUnwindSafe(|| check(&root, text))) {
                Ok(true) => loaded += 1,
                Ok(false) if kind == "seeds" => {
                    failures.push(format!("{}: a named seed must load", file.display()));
                }
                Ok(false) => {}
                Err(panic) => {
                    let message = panic
                        .downcast_ref::<String>()
                        .cloned()
                        .or_else(|| panic.downcast_ref::<&str>().map(|s| (*s).to_string()))
                        .unwrap_or_default();
                    failures.push(format!("{}: {message}", file.display()));
                }
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{target}: {} of {count} seeds fail:\n{}",
        failures.len(),
        failures.join("\n")
    );
    eprintln!("{target}: {count} seeds replayed, {loaded} loaded");
}

#[test]
fn scenario_loader_seeds() {
    replay("scenario_loader", fuzz_checks::check_scenario);
}

#[test]
fn vehicle_loader_seeds() {
    replay("vehicle_loader", fuzz_checks::check_vehicle);
}

#[test]
fn thermal_csv_seeds() {
    replay("thermal_csv", fuzz_checks::check_thermal_csv);
}

/// The loaded name of a seed is not a real file: the loaders see only the text.
#[test]
fn fuzz_input_names_are_not_real_files() {
    let root = root();
    assert!(!fuzz_checks::scenario_path(&root).exists());
    assert!(root.join("scenarios").is_dir() && root.join("assets/thermal/ma2.csv").is_file());
}

//! The invariants of ARCHITECTURE.md ("Invariants"), checked on the repository's own files with
//! std only: the workspace's Cargo.toml files, its source files and its Markdown pages. Each rule
//! has a test that it holds and a test that its check bites: the same check run on a copy of
//! the real file with one violation planted must report it, so a check that scans nothing, or
//! parses past what it should find, goes red.
//!
//! `HYPERBEAM_ARCHITECTURE_ROOT=DIR` runs the checks on another checkout instead of this one
//! (a broken copy, to see a rule fail on real files).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The checkout whose files are checked.
fn root() -> PathBuf {
    std::env::var_os("HYPERBEAM_ARCHITECTURE_ROOT")
        .map_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")), PathBuf::from)
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Every file under `dir` whose name ends with one of `extensions`, as paths relative to `base`
/// with `/` separators, sorted. Build output, git's store and run output are skipped.
fn files_under(base: &Path, dir: &str, extensions: &[&str]) -> Vec<String> {
    fn walk(base: &Path, dir: &Path, extensions: &[&str], out: &mut Vec<String>) {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        for entry in entries {
            let entry = entry.expect("directory entry");
            let path = entry.path();
            let name = entry.file_name().to_string_lossy().into_owned();
            if path.is_dir() {
                if !matches!(name.as_str(), "target" | ".git" | "out" | "study-out") {
                    walk(base, &path, extensions, out);
                }
            } else if extensions.iter().any(|e| name.ends_with(e)) {
                let relative = path.strip_prefix(base).expect("under the base");
                let parts: Vec<_> = relative
                    .components()
                    .map(|c| c.as_os_str().to_string_lossy().into_owned())
                    .collect();
                out.push(parts.join("/"));
            }
        }
    }
    let mut out = Vec::new();
    walk(base, &base.join(dir), extensions, &mut out);
    out.sort();
    out
}

// ---------------------------------------------------------------------------------------------
// Cargo.toml files, read as text.

/// The kind of a dependency section.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum DepKind {
    Normal,
    Dev,
    Build,
}

/// The dependencies a Cargo.toml names, by kind: `[dependencies]`, `[dev-dependencies]`,
/// `[build-dependencies]`, their `[target.….*]` forms and the `[dependencies.NAME]` form (a
/// renamed dependency counts under its `package`). `[workspace.dependencies]` declares and is
/// not counted.
fn dependencies(cargo_toml: &str) -> BTreeSet<(DepKind, String)> {
    fn kind_of(section: &str) -> Option<(DepKind, Option<String>)> {
        if section.starts_with("workspace") {
            return None;
        }
        for (word, kind) in [
            ("dependencies", DepKind::Normal),
            ("dev-dependencies", DepKind::Dev),
            ("build-dependencies", DepKind::Build),
        ] {
            if section == word || section.ends_with(&format!(".{word}")) {
                return Some((kind, None));
            }
            if let Some(name) = section.strip_prefix(&format!("{word}.")) {
                return Some((kind, Some(name.trim_matches('"').to_string())));
            }
        }
        None
    }
    let mut out = BTreeSet::new();
    let mut section: Option<(DepKind, Option<String>)> = None;
    for line in cargo_toml.lines() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        if line.starts_with('[') {
            let name = line.trim_matches(|c| c == '[' || c == ']').trim();
            section = kind_of(name);
            if let Some((kind, Some(dep))) = &section {
                out.insert((*kind, dep.clone()));
            }
            continue;
        }
        let Some((kind, table)) = &section else {
            continue;
        };
        let Some((key, value)) = line.split_once('=') else {
            continue;
        };
        if let Some(dep) = table {
            // `package = "…"` inside `[dependencies.NAME]` renames it.
            if key.trim() == "package" {
                out.remove(&(*kind, dep.clone()));
                out.insert((*kind, value.trim().trim_matches('"').to_string()));
            }
            continue;
        }
        let key = key.trim();
        let name = key.split('.').next().unwrap_or(key).trim_matches('"');
        let renamed = value.split("package").nth(1).and_then(|rest| {
            let rest = rest.trim_start().strip_prefix('=')?.trim_start();
            let rest = rest.strip_prefix('"')?;
            Some(rest[..rest.find('"')?].to_string())
        });
        out.insert((*kind, renamed.unwrap_or_else(|| name.to_string())));
    }
    out
}

/// `[package] name` of a Cargo.toml.
fn package_name(cargo_toml: &str) -> Option<String> {
    let mut in_package = false;
    for line in cargo_toml.lines() {
        let line = line.trim();
        if line.starts_with('[') {
            in_package = line == "[package]";
        } else if in_package && let Some(value) = line.strip_prefix("name") {
            let value = value.trim_start().strip_prefix('=')?.trim();
            return Some(value.trim_matches('"').to_string());
        }
    }
    None
}

/// The workspace's packages: name → (directory relative to the root, its Cargo.toml's text).
/// The root package is "hyperbeam" in ".".
fn workspace_packages(root: &Path) -> BTreeMap<String, (String, String)> {
    let manifest = read(&root.join("Cargo.toml"));
    let start = manifest.find("members").expect("[workspace] members");
    let list = &manifest[start..];
    let list = &list[list.find('[').expect("members = [")..=list.find(']').expect("]")];
    let mut dirs = vec![".".to_string()];
    dirs.extend(
        list.split('"')
            .skip(1)
            .step_by(2)
            .map(str::to_string)
            .collect::<Vec<_>>(),
    );
    dirs.into_iter()
        .map(|dir| {
            let text = read(&root.join(&dir).join("Cargo.toml"));
            let name = package_name(&text).unwrap_or_else(|| panic!("{dir}: no [package] name"));
            (name, (dir, text))
        })
        .collect()
}

/// The layers: each package with the workspace packages it may depend on (any kind of
/// dependency). Every workspace package has a line; a package that is not a key here, or a
/// dependency not in its line, is a violation.
const LAYERS: &[(&str, &[&str])] = &[
    ("trajectory", &[]),
    ("structure", &["trajectory"]),
    ("scenario", &["structure", "trajectory"]),
    ("recorder", &["structure", "scenario", "trajectory"]),
    ("hyperbeam-python", &["scenario", "structure", "trajectory"]),
    (
        "hyperbeam",
        &["trajectory", "structure", "recorder", "scenario"],
    ),
];

/// What breaks the layering in `packages` (name → Cargo.toml text).
fn layering_violations(packages: &BTreeMap<String, String>) -> Vec<String> {
    let layers: BTreeMap<&str, &[&str]> = LAYERS.iter().copied().collect();
    let mut out = Vec::new();
    for name in layers.keys() {
        if !packages.contains_key(*name) {
            out.push(format!(
                "ARCHITECTURE names `{name}`, the workspace has no such package"
            ));
        }
    }
    for (name, text) in packages {
        let Some(allowed) = layers.get(name.as_str()) else {
            out.push(format!(
                "`{name}` has no line in the layers (ARCHITECTURE.md, Invariants)"
            ));
            continue;
        };
        for (kind, dep) in dependencies(text) {
            if packages.contains_key(&dep) && !allowed.contains(&dep.as_str()) {
                out.push(format!("`{name}` depends on `{dep}` ({kind:?})"));
            }
        }
    }
    out
}

/// Each workspace package's Cargo.toml text, by package name.
fn manifests() -> BTreeMap<String, String> {
    workspace_packages(&root())
        .into_iter()
        .map(|(name, (_, text))| (name, text))
        .collect()
}

/// Invariant: the workspace's crates depend on each other only down the layers.
#[test]
fn workspace_crates_depend_only_down_the_layers() {
    let packages = manifests();
    assert_eq!(packages.len(), LAYERS.len(), "{:?}", packages.keys());
    // The parser sees what is there: the root names all four library crates.
    let root_deps = dependencies(&packages["hyperbeam"]);
    for dep in ["trajectory", "structure", "recorder", "scenario"] {
        assert!(
            root_deps.contains(&(DepKind::Normal, dep.to_string())),
            "{dep}"
        );
    }
    let violations = layering_violations(&packages);
    assert!(violations.is_empty(), "{violations:#?}");
}

#[test]
fn the_layering_check_bites() {
    let real = manifests();
    let plant = |package: &str, from: &str, to: &str| {
        let mut packages = real.clone();
        let text = packages[package].replacen(from, to, 1);
        assert_ne!(text, packages[package], "{package}: nothing planted");
        packages.insert(package.to_string(), text);
        layering_violations(&packages)
    };
    let dep = "[dependencies]\nstructure.workspace = true\n";
    assert_eq!(
        plant("trajectory", "[dependencies]\n", dep),
        ["`trajectory` depends on `structure` (Normal)"]
    );
    let dev = "[dev-dependencies]\nrecorder = { path = \"../recorder\" }\n";
    assert_eq!(
        plant("structure", "[dev-dependencies]\n", dev),
        ["`structure` depends on `recorder` (Dev)"]
    );
    let table = "[dependencies.rec]\npackage = \"recorder\"\npath = \"../recorder\"\n\n[dev-dependencies]\n";
    assert_eq!(
        plant("hyperbeam-python", "[dependencies]\n", table),
        ["`hyperbeam-python` depends on `recorder` (Normal)"]
    );
    let mut with_new_crate = real.clone();
    with_new_crate.insert("extra".into(), "[package]\nname = \"extra\"\n".into());
    assert_eq!(
        layering_violations(&with_new_crate),
        ["`extra` has no line in the layers (ARCHITECTURE.md, Invariants)"]
    );
}

// ---------------------------------------------------------------------------------------------
// The physics crate knows no file format.

/// Crates of file formats and encodings the physics crates (`trajectory`, `structure`) must not
/// depend on: their results are typed, and the recorder, the scenario crate and the root turn
/// them into files (the summary's JSON is `recorder::recorded_summary`).
const FORMAT_CRATES: &[&str] = &["serde_json", "mcap", "rerun", "parquet", "arrow", "csv"];

fn format_dependencies(packages: &BTreeMap<String, String>) -> Vec<String> {
    let mut out = Vec::new();
    for physics in ["trajectory", "structure"] {
        for (kind, dep) in dependencies(&packages[physics]) {
            if kind == DepKind::Normal && FORMAT_CRATES.contains(&dep.as_str()) {
                out.push(format!("`{physics}` depends on `{dep}`"));
            }
        }
    }
    out
}

/// Invariant: `trajectory` and `structure` depend on no file-format crate (serde_json, mcap,
/// rerun, parquet, arrow, csv); `serde`'s derives are allowed.
#[test]
fn the_physics_crates_depend_on_no_file_format() {
    let packages = manifests();
    let found = format_dependencies(&packages);
    assert!(found.is_empty(), "{found:#?}");
}

#[test]
fn the_file_format_check_bites() {
    let mut packages = manifests();
    let text = packages["structure"].replacen(
        "[dependencies]\n",
        "[dependencies]\nserde_json.workspace = true\n",
        1,
    );
    packages.insert("structure".into(), text);
    assert_eq!(
        format_dependencies(&packages),
        ["`structure` depends on `serde_json`"]
    );
}

// ---------------------------------------------------------------------------------------------
// Only the recorder names MCAP and Rerun.

/// The recording formats' crates: only `recorder` names them outside tests.
const RECORDING_CRATES: &[&str] = &["mcap", "rerun"];

fn is_ident(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// The first line of `text` that names the crate `name` in Rust paths (`name::…`, `use name`,
/// `extern crate name`), as (line number, line).
fn names_crate(text: &str, name: &str) -> Option<(usize, String)> {
    for (number, line) in text.lines().enumerate() {
        let mut from = 0;
        while let Some(at) = line[from..].find(name) {
            let start = from + at;
            let end = start + name.len();
            from = end;
            let before = line[..start].chars().next_back();
            let after = line[end..].chars().next();
            if before.is_some_and(is_ident) || after.is_some_and(is_ident) {
                continue;
            }
            let head = line[..start].trim();
            let imported = matches!(
                head,
                "use" | "pub use" | "pub(crate) use" | "extern crate" | "pub extern crate"
            );
            if line[end..].starts_with("::") || imported {
                return Some((number + 1, line.trim().to_string()));
            }
        }
    }
    None
}

/// The Rust files outside the recorder crate and outside tests (a path component `tests`).
fn non_recorder_sources(root: &Path) -> Vec<String> {
    files_under(root, ".", &[".rs"])
        .into_iter()
        .map(|f| f.trim_start_matches("./").to_string())
        .filter(|f| !f.starts_with("crates/recorder/") && !f.split('/').any(|c| c == "tests"))
        .collect()
}

/// What names a recording crate outside the recorder: a `[dependencies]` or
/// `[build-dependencies]` entry (`mcap`, `rerun`, `re_*`) of another package, or a source line.
fn recording_crate_violations(
    packages: &BTreeMap<String, String>,
    sources: &[(String, String)],
) -> Vec<String> {
    let mut out = Vec::new();
    for (name, text) in packages {
        if name == "recorder" {
            continue;
        }
        for (kind, dep) in dependencies(text) {
            let recording = RECORDING_CRATES.contains(&dep.as_str()) || dep.starts_with("re_");
            if recording && kind != DepKind::Dev {
                out.push(format!("`{name}` depends on `{dep}` ({kind:?})"));
            }
        }
    }
    for (file, text) in sources {
        for krate in RECORDING_CRATES {
            if let Some((line, code)) = names_crate(text, krate) {
                out.push(format!("{file}:{line} names `{krate}`: {code}"));
            }
        }
    }
    out
}

/// Invariant: only the recorder crate names the `mcap` and `rerun` crates (tests may read the
/// files with `mcap`, as a dev-dependency).
#[test]
fn only_the_recorder_names_mcap_and_rerun() {
    let root = root();
    let packages: BTreeMap<String, String> = workspace_packages(&root)
        .into_iter()
        .map(|(name, (_, text))| (name, text))
        .collect();
    let sources: Vec<(String, String)> = non_recorder_sources(&root)
        .into_iter()
        .map(|f| {
            let text = read(&root.join(&f));
            (f, text)
        })
        .collect();
    assert!(sources.len() > 60, "only {} files scanned", sources.len());
    assert!(sources.iter().any(|(f, _)| f == "src/commands/run.rs"));
    assert!(sources.iter().any(|(f, _)| f.starts_with("fuzz/")));
    let violations = recording_crate_violations(&packages, &sources);
    assert!(violations.is_empty(), "{violations:#?}");
}

#[test]
fn the_recording_crate_check_bites() {
    let root = root();
    let mut packages: BTreeMap<String, String> = workspace_packages(&root)
        .into_iter()
        .map(|(name, (_, text))| (name, text))
        .collect();
    let run = read(&root.join("src/commands/run.rs"));
    let planted = vec![(
        "src/commands/run.rs".to_string(),
        format!("{run}\nfn f(s: &rerun::RecordingStream) {{}}\n"),
    )];
    assert_eq!(
        recording_crate_violations(&packages, &planted),
        ["src/commands/run.rs:".to_string()
            + &(run.lines().count() + 2).to_string()
            + " names `rerun`: fn f(s: &rerun::RecordingStream) {}"]
    );
    for (line, named) in [
        ("use mcap::Writer;", true),
        ("    let s = mcap::Summary::read(&b);", true),
        ("extern crate rerun;", true),
        ("use rerun as viewer;", true),
        ("//! we use mcap files", false),
        ("use recorder::RerunRecorder;", false),
        ("let a = re_mcap::x;", false),
        ("// the rerun_recorder's batches", false),
        ("mcap_recorder::McapRecorder", false),
    ] {
        let found = RECORDING_CRATES
            .iter()
            .any(|k| names_crate(line, k).is_some());
        assert_eq!(found, named, "{line}");
    }
    let structure = packages["structure"].replacen(
        "[dependencies]\n",
        "[dependencies]\nrerun.workspace = true\n",
        1,
    );
    packages.insert("structure".into(), structure);
    assert_eq!(
        recording_crate_violations(&packages, &[]),
        ["`structure` depends on `rerun` (Normal)"]
    );
}

// ---------------------------------------------------------------------------------------------
// Lints silenced.

/// How many attributes silence `clippy::too_many_arguments` in `text`.
fn too_many_arguments_allows(text: &str) -> usize {
    text.lines()
        .filter(|l| l.trim_start().starts_with('#') && l.contains("clippy::too_many_arguments"))
        .count()
}

/// Where `clippy::too_many_arguments` is silenced: file → count.
fn too_many_arguments_by_file(files: &[(String, String)]) -> BTreeMap<String, usize> {
    files
        .iter()
        .map(|(f, text)| (f.clone(), too_many_arguments_allows(text)))
        .filter(|(_, n)| *n > 0)
        .collect()
}

/// Invariant: `clippy::too_many_arguments` is silenced nowhere: a function with more than seven
/// parameters takes a struct instead (Python's keywords are parameters of Python functions in
/// python/python/hyperbeam_sim/).
#[test]
fn too_many_arguments_is_silenced_nowhere() {
    let root = root();
    let files: Vec<(String, String)> = files_under(&root, ".", &[".rs"])
        .into_iter()
        .map(|f| {
            let f = f.trim_start_matches("./").to_string();
            let text = read(&root.join(&f));
            (f, text)
        })
        .collect();
    assert!(files.len() > 100, "only {} files scanned", files.len());
    let by_file = too_many_arguments_by_file(&files);
    assert!(by_file.is_empty(), "silenced in {by_file:?}");
}

#[test]
fn the_too_many_arguments_check_bites() {
    let planted = [
        (
            "src/commands/state.rs".to_string(),
            "/// A state.\n#[allow(clippy::too_many_arguments)]\nfn f() {}\n".to_string(),
        ),
        (
            "python/src/lib.rs".to_string(),
            "        #[allow(clippy::too_many_arguments)]\n        fn g() {}\n".to_string(),
        ),
        ("src/lib.rs".to_string(), "fn h() {}\n".to_string()),
    ];
    assert_eq!(
        too_many_arguments_by_file(&planted),
        BTreeMap::from([
            ("python/src/lib.rs".to_string(), 1),
            ("src/commands/state.rs".to_string(), 1)
        ])
    );
    assert_eq!(
        too_many_arguments_allows("#![expect(clippy::too_many_arguments, reason = \"x\")]"),
        1
    );
    assert_eq!(
        too_many_arguments_allows("// clippy::too_many_arguments"),
        0
    );
}

// ---------------------------------------------------------------------------------------------
// How source files open.

/// The first line of a source file that says something: after a shebang and blank lines, with
/// the comment and docstring markers taken off.
fn opening_words(text: &str) -> &str {
    text.lines()
        .filter(|l| !l.starts_with("#!") || l.starts_with("#![")) // a shebang, not an inner attribute
        .map(|l| {
            l.trim()
                .trim_start_matches(['/', '!', '*', '#', '"', '\''])
                .trim()
        })
        .find(|l| !l.is_empty())
        .unwrap_or("")
}

/// The words begin with an issue number: "Issue 7", "issue #15", "Issues 3 and 4".
fn opens_with_issue_number(text: &str) -> bool {
    let words = opening_words(text).to_lowercase();
    let Some(rest) = words.strip_prefix("issue") else {
        return false;
    };
    let rest = rest.strip_prefix('s').unwrap_or(rest);
    rest.trim_start_matches([' ', '#'])
        .starts_with(|c: char| c.is_ascii_digit())
}

/// Invariant: no source file (Rust or Python) opens with an issue number.
#[test]
fn no_source_file_opens_with_an_issue_number() {
    let root = root();
    let files = files_under(&root, ".", &[".rs", ".py"]);
    assert!(files.len() > 100, "only {} files scanned", files.len());
    let opening: Vec<_> = files
        .iter()
        .filter(|f| opens_with_issue_number(&read(&root.join(f))))
        .collect();
    assert!(opening.is_empty(), "{opening:?}");
}

#[test]
fn the_issue_number_check_bites() {
    let test = read(&root().join("tests/events.rs"));
    assert!(!opens_with_issue_number(&test));
    assert!(opens_with_issue_number(&format!(
        "//! Issue 7: the events.\n{test}"
    )));
    for (text, opens) in [
        ("//! issue #15: output failures", true),
        ("\n\n/// Issues 3 and 4", true),
        (
            "#!/usr/bin/env python3\n\"\"\"Issue 12: the wheel\"\"\"",
            true,
        ),
        ("# Issue 14's study benchmark", true),
        ("//! The loop (issue 13's target)", false),
        ("//! Issue-free", false),
        ("#![allow(missing_docs)]\n//! Issue 2", false),
    ] {
        assert_eq!(opens_with_issue_number(text), opens, "{text:?}");
    }
}

/// The library and binary sources: `crates/*/src`, `src`, `python/src`.
fn library_sources(root: &Path) -> Vec<String> {
    let mut files = files_under(root, "src", &[".rs"]);
    files.extend(files_under(root, "python/src", &[".rs"]));
    for krate in files_under(root, "crates", &["Cargo.toml"]) {
        let dir = krate.trim_end_matches("/Cargo.toml");
        files.extend(files_under(root, &format!("{dir}/src"), &[".rs"]));
    }
    files.sort();
    files
}

/// Invariant: every library and binary source file opens with its module doc (`//!`).
#[test]
fn every_source_file_opens_with_its_module_doc() {
    let root = root();
    let files = library_sources(&root);
    assert!(files.len() > 100, "only {} files", files.len());
    assert!(files.contains(&"crates/structure/src/simulation/run_loop.rs".to_string()));
    let files: Vec<(String, String)> = files
        .into_iter()
        .map(|f| {
            let text = read(&root.join(&f));
            (f, text)
        })
        .collect();
    let undocumented = undocumented(&files);
    assert!(undocumented.is_empty(), "{undocumented:?}");
}

/// The files that do not open with a module doc comment.
fn undocumented(files: &[(String, String)]) -> Vec<&str> {
    files
        .iter()
        .filter(|(_, text)| !text.starts_with("//!"))
        .map(|(f, _)| f.as_str())
        .collect()
}

#[test]
fn the_module_doc_check_bites() {
    let file = "crates/trajectory/src/us76.rs".to_string();
    let real = read(&root().join(&file));
    assert!(undocumented(&[(file.clone(), real.clone())]).is_empty());
    let above = format!("use std::f64::consts::PI;\n{real}");
    let inner = real.replacen("//!", "///", 1);
    for planted in [above, inner] {
        assert_eq!(undocumented(&[(file.clone(), planted)]), [file.as_str()]);
    }
}

// ---------------------------------------------------------------------------------------------
// Panics outside tests say why they cannot happen.

/// The `.unwrap()` calls, and the `.expect("…")` calls whose message has fewer than four words,
/// in the non-test part of a source file (before its `#[cfg(test)]`), as `file:line`.
fn unexplained_panics(file: &str, text: &str) -> Vec<String> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if line.trim() == "#[cfg(test)]" {
            break;
        }
        let code = line.split("//").next().unwrap_or("");
        let short_expect = code.split(".expect(\"").skip(1).any(|rest| {
            let message = rest.split('"').next().unwrap_or("");
            message.split_whitespace().count() < 4
        });
        if code.contains(".unwrap()") || short_expect {
            out.push(format!("{file}:{}", i + 1));
        }
    }
    out
}

/// Invariant: outside tests no source calls `.unwrap()`, and every `.expect` says in its
/// message (four words or more) why it cannot fail.
#[test]
fn panics_outside_tests_say_why_they_cannot_happen() {
    let root = root();
    let found: Vec<String> = library_sources(&root)
        .iter()
        .flat_map(|f| unexplained_panics(f, &read(&root.join(f))))
        .collect();
    assert!(found.is_empty(), "{found:#?}");
}

#[test]
fn the_panic_check_bites() {
    let file = "crates/structure/src/eigen.rs";
    let real = read(&root().join(file));
    assert!(unexplained_panics(file, &real).is_empty());
    let unwrap = real.replacen("let n = a.nrows();", "let n = Some(a.nrows()).unwrap();", 1);
    let short = real.replacen(
        "let n = a.nrows();",
        "let n = Some(a.nrows()).expect(\"n\");",
        1,
    );
    for planted in [unwrap, short] {
        assert_ne!(planted, real, "nothing planted");
        assert_eq!(unexplained_panics(file, &planted).len(), 1);
    }
    let test_only = format!("{real}\nfn f() {{ Some(1).unwrap(); }}\n");
    assert!(
        unexplained_panics(file, &test_only).is_empty(),
        "after #[cfg(test)]"
    );
}

// ---------------------------------------------------------------------------------------------
// Exit codes.

/// A line of `text` that makes an exit code from a number or exits the process directly.
fn numbers_an_exit_code(text: &str) -> Option<String> {
    text.lines()
        .find(|l| l.contains("ExitCode::from(") || l.contains("process::exit("))
        .map(|l| l.trim().to_string())
}

/// Invariant: the exit codes are numbered in one place, `src/exit.rs`: no other library or
/// binary source makes an `ExitCode` from a number or calls `process::exit`.
#[test]
fn exit_codes_are_numbered_only_in_exit_rs() {
    let root = root();
    let exit = read(&root.join("src/exit.rs"));
    assert!(
        numbers_an_exit_code(&exit).is_some(),
        "src/exit.rs numbers the codes"
    );
    let others: Vec<_> = library_sources(&root)
        .into_iter()
        .filter(|f| f != "src/exit.rs")
        .filter_map(|f| numbers_an_exit_code(&read(&root.join(&f))).map(|l| format!("{f}: {l}")))
        .collect();
    assert!(others.is_empty(), "{others:#?}");
}

#[test]
fn the_exit_code_check_bites() {
    let main = read(&root().join("src/main.rs"));
    assert_eq!(numbers_an_exit_code(&main), None);
    let planted = main.replacen("Exit::BadInput.into()", "ExitCode::from(2)", 1);
    assert_eq!(
        numbers_an_exit_code(&planted).as_deref(),
        Some("ExitCode::from(2)")
    );
    assert!(numbers_an_exit_code("    std::process::exit(3);").is_some());
}

// ---------------------------------------------------------------------------------------------
// ARCHITECTURE.md and the READMEs.

/// The `### ` section of `markdown` whose heading holds `marker`, up to the next `## `/`### `.
fn section<'a>(markdown: &'a str, marker: &str) -> Option<&'a str> {
    let start = markdown
        .lines()
        .find(|l| l.starts_with("### ") && l.contains(marker))?;
    let at = markdown.find(start)? + start.len();
    let rest = &markdown[at..];
    let end = rest
        .find("\n## ")
        .into_iter()
        .chain(rest.find("\n### "))
        .min()
        .unwrap_or(rest.len());
    Some(&rest[..end])
}

/// The source files of each source directory that its ARCHITECTURE.md section (`### … (`DIR`)`)
/// does not name as `` `path/relative/to/DIR` ``.
fn unlisted_modules(architecture: &str, dirs: &BTreeMap<String, Vec<String>>) -> Vec<String> {
    let mut out = Vec::new();
    for (dir, files) in dirs {
        let marker = format!("(`{dir}/`)");
        let Some(text) = section(architecture, &marker) else {
            out.push(format!("no section headed with {marker}"));
            continue;
        };
        for file in files {
            let relative = file.strip_prefix(&format!("{dir}/")).unwrap_or(file);
            if !text.contains(&format!("`{relative}`")) {
                out.push(format!("{file}: not in the section {marker}"));
            }
        }
    }
    out
}

/// Each package's source directory and its files.
fn source_dirs(root: &Path) -> BTreeMap<String, Vec<String>> {
    workspace_packages(root)
        .into_values()
        .map(|(dir, _)| {
            let src = if dir == "." {
                "src".to_string()
            } else {
                format!("{dir}/src")
            };
            let files = files_under(root, &src, &[".rs"]);
            (src, files)
        })
        .collect()
}

/// Invariant: ARCHITECTURE.md lists every module of every crate, in the crate's own section.
#[test]
fn architecture_lists_every_module() {
    let root = root();
    let dirs = source_dirs(&root);
    assert_eq!(dirs.len(), LAYERS.len());
    assert!(dirs.values().map(Vec::len).sum::<usize>() > 100);
    let missing = unlisted_modules(&read(&root.join("ARCHITECTURE.md")), &dirs);
    assert!(missing.is_empty(), "{missing:#?}");
}

#[test]
fn the_module_list_check_bites() {
    let root = root();
    let dirs = source_dirs(&root);
    let architecture = read(&root.join("ARCHITECTURE.md"));
    let without = architecture.replace("`simulation/run_loop.rs`", "the loop's file");
    assert_eq!(
        unlisted_modules(&without, &dirs),
        [
            "crates/structure/src/simulation/run_loop.rs: not in the section (`crates/structure/src/`)"
        ]
    );
    // A name in another crate's section does not count for this one.
    let moved = architecture.replace("`us76.rs`", "US76");
    assert_eq!(
        unlisted_modules(&moved, &dirs),
        ["crates/trajectory/src/us76.rs: not in the section (`crates/trajectory/src/`)"]
    );
}

/// The package directories of `dirs` without a README.md file.
fn missing_readmes(root: &Path, dirs: &[String]) -> Vec<String> {
    dirs.iter()
        .map(|dir| format!("{dir}/README.md"))
        .filter(|readme| !root.join(readme).is_file())
        .collect()
}

fn package_dirs(root: &Path) -> Vec<String> {
    workspace_packages(root)
        .into_values()
        .map(|(dir, _)| dir)
        .collect()
}

/// Invariant: every workspace package has a README.md beside its Cargo.toml.
#[test]
fn every_crate_has_a_readme() {
    let root = root();
    let dirs = package_dirs(&root);
    assert_eq!(dirs.len(), LAYERS.len());
    let missing = missing_readmes(&root, &dirs);
    assert!(missing.is_empty(), "{missing:?}");
}

#[test]
fn the_readme_check_bites() {
    let root = root();
    let mut dirs = package_dirs(&root);
    // A directory, but no README.md in it.
    dirs.push("crates/structure/src".into());
    assert_eq!(
        missing_readmes(&root, &dirs),
        ["crates/structure/src/README.md"]
    );
}

/// What in `text` is history rather than a description of the code: a date (2026-12-18), an
/// issue number ("issue 13", "Issue #15"), a commit hash (7 to 40 hex digits, with a digit and
/// a letter), a sitting.
fn history_in(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let lower = text.to_lowercase();
    let bytes = lower.as_bytes();
    // Dates: 19dd-dd-dd or 20dd-dd-dd.
    for i in 0..bytes.len().saturating_sub(9) {
        let d = |k: usize| bytes[i + k].is_ascii_digit();
        let starts = (bytes[i] == b'1' && bytes[i + 1] == b'9')
            || (bytes[i] == b'2' && bytes[i + 1] == b'0');
        if starts
            && d(2)
            && d(3)
            && bytes[i + 4] == b'-'
            && d(5)
            && d(6)
            && bytes[i + 7] == b'-'
            && d(8)
            && d(9)
        {
            out.push(format!("date {}", &lower[i..i + 10]));
        }
    }
    // Issue numbers.
    let mut from = 0;
    while let Some(at) = lower[from..].find("issue") {
        let start = from + at;
        from = start + 5;
        if lower[..start].chars().next_back().is_some_and(is_ident) {
            continue;
        }
        let rest = &lower[from..];
        let rest = rest.strip_prefix('s').unwrap_or(rest);
        if rest
            .trim_start_matches([' ', '#'])
            .starts_with(|c: char| c.is_ascii_digit())
        {
            let end = (start + 12).min(lower.len());
            out.push(format!(
                "issue number {:?}",
                lower.get(start..end).unwrap_or("issue")
            ));
        }
    }
    // Commit hashes and sittings, word by word.
    for word in text.split(|c: char| !c.is_ascii_alphanumeric()) {
        let hex = word
            .chars()
            .all(|c| c.is_ascii_digit() || ('a'..='f').contains(&c));
        let digit = word.chars().any(|c| c.is_ascii_digit());
        let letter = word.chars().any(|c| c.is_ascii_alphabetic());
        if (7..=40).contains(&word.len()) && hex && digit && letter {
            out.push(format!("commit {word}"));
        }
        if word.eq_ignore_ascii_case("sitting") || word.eq_ignore_ascii_case("sittings") {
            out.push(format!("{word:?}"));
        }
    }
    out
}

/// The pages that describe the code as it is: README.md, ARCHITECTURE.md, CODE_STYLE.md and
/// each package's README.md (CHANGELOG.md, benches/runs/ and the measurement records of docs/
/// hold history by design).
fn timeless_pages(root: &Path) -> Vec<String> {
    let mut pages: Vec<String> = ["README.md", "ARCHITECTURE.md", "CODE_STYLE.md"]
        .map(String::from)
        .to_vec();
    pages.extend(
        workspace_packages(root)
            .into_values()
            .map(|(dir, _)| format!("{dir}/README.md"))
            .filter(|p| p != "./README.md"),
    );
    pages
}

/// Invariant: README.md, ARCHITECTURE.md, CODE_STYLE.md and the crates' READMEs carry no
/// dates, issue numbers, commit hashes or sittings.
#[test]
fn the_descriptive_pages_carry_no_history() {
    let root = root();
    let pages = timeless_pages(&root);
    assert_eq!(pages.len(), 3 + LAYERS.len() - 1, "{pages:?}");
    let found: Vec<_> = pages
        .iter()
        .flat_map(|p| {
            history_in(&read(&root.join(p)))
                .into_iter()
                .map(move |h| format!("{p}: {h}"))
        })
        .collect();
    assert!(found.is_empty(), "{found:#?}");
}

#[test]
fn the_history_check_bites() {
    let readme = read(&root().join("README.md"));
    assert!(history_in(&readme).is_empty());
    let planted = format!(
        "{readme}\nMeasured 2026-12-14 (93c46fa → now, issue 13's target) in the second sitting.\n"
    );
    assert_eq!(
        history_in(&planted),
        [
            "date 2026-12-14",
            "issue number \"issue 13's t\"",
            "commit 93c46fa",
            "\"sitting\""
        ]
    );
    for clean in [
        "x51a-boost-ma6.toml",
        "flight.rrd:write@300000",
        "1e-10 and 3676.340",
        "tissue 5",
        "deadline",
    ] {
        assert!(history_in(clean).is_empty(), "{clean}");
    }
}

// ---------------------------------------------------------------------------------------------
// Links.

/// The relative link targets of `markdown` (`[text](target)`, `![alt](target)`), without their
/// fragment or title; web links, mail links and in-page anchors left out.
fn relative_links(markdown: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut from = 0;
    while let Some(at) = markdown[from..].find("](") {
        let start = from + at + 2;
        let Some(len) = markdown[start..].find(')') else {
            break;
        };
        from = start + len;
        let target = markdown[start..start + len].trim();
        let target = target.split_whitespace().next().unwrap_or("");
        let target = target.trim_start_matches('<').trim_end_matches('>');
        if target.is_empty()
            || target.starts_with('#')
            || target.contains("://")
            || target.starts_with("mailto:")
        {
            continue;
        }
        out.push(target.split('#').next().unwrap_or(target).to_string());
    }
    out
}

/// The links of the page `page` (relative to `root`) whose target does not exist.
fn broken_links(root: &Path, page: &str, markdown: &str) -> Vec<String> {
    let dir = root.join(page);
    let dir = dir.parent().expect("a page is in a directory");
    relative_links(markdown)
        .into_iter()
        .filter(|target| !dir.join(target).exists())
        .map(|target| format!("{page}: {target}"))
        .collect()
}

/// Invariant: every relative link of the repository's Markdown pages points at a file or
/// directory that exists.
#[test]
fn markdown_links_point_at_files_that_exist() {
    let root = root();
    let pages: Vec<String> = files_under(&root, ".", &[".md"])
        .into_iter()
        .map(|p| p.trim_start_matches("./").to_string())
        .collect();
    assert!(
        pages.contains(&"README.md".to_string()) && pages.len() > 15,
        "{pages:?}"
    );
    let mut links = 0;
    let mut broken = Vec::new();
    for page in &pages {
        let text = read(&root.join(page));
        links += relative_links(&text).len();
        broken.extend(broken_links(&root, page, &text));
    }
    assert!(links > 30, "only {links} links found");
    assert!(broken.is_empty(), "{broken:#?}");
}

#[test]
fn the_link_check_bites() {
    let root = root();
    let readme = read(&root.join("README.md"));
    assert!(broken_links(&root, "README.md", &readme).is_empty());
    let planted = format!(
        "{readme}\nSee [the runs](benches/runs/1999-01-01-2core.md#n-6), ![x](docs/nope.png \"t\"), \
         [web](https://example.org/a), [here](#benchmarks), [up](../README.md).\n"
    );
    assert_eq!(
        broken_links(&root, "README.md", &planted),
        [
            "README.md: benches/runs/1999-01-01-2core.md",
            "README.md: docs/nope.png",
            "README.md: ../README.md"
        ]
    );
    assert!(broken_links(&root, "docs/model.md", "[a](../README.md)").is_empty());
}

// ---------------------------------------------------------------------------------------------
// No import circle between the files of a crate.

/// The module path of a source file, relative to its crate's `src/`: `lib.rs` and `main.rs` are
/// the crate root (`""`), `a.rs` and `a/mod.rs` are `a`, `a/b.rs` is `a::b`.
fn module_of(file: &str) -> String {
    let path = file.strip_suffix(".rs").expect("a Rust file");
    let path = path.strip_suffix("/mod").unwrap_or(path);
    if matches!(path, "lib" | "main") {
        String::new()
    } else {
        path.replace('/', "::")
    }
}

/// `text` without its comments and without its `#[cfg(test)]` modules (skipped from their
/// `mod` line to the brace that closes it).
fn non_test_code(text: &str) -> String {
    let mut out = String::new();
    let mut after_cfg_test = false;
    let mut skipping_depth = 0_i64;
    for line in text.lines() {
        let code = line.split("//").next().unwrap_or("");
        let braces = code.matches('{').count() as i64 - code.matches('}').count() as i64;
        if skipping_depth > 0 {
            skipping_depth += braces;
            continue;
        }
        let trimmed = code.trim();
        let declares_mod = ["mod ", "pub mod ", "pub(crate) mod "]
            .iter()
            .any(|m| trimmed.starts_with(m));
        if after_cfg_test && declares_mod {
            skipping_depth = braces;
            after_cfg_test = false;
            continue;
        }
        after_cfg_test = trimmed == "#[cfg(test)]";
        out.push_str(code);
        out.push('\n');
    }
    out
}

/// The paths of the use tree at the start of `text` (`a::b`, `a::{b, c::{d, e}}`, `a::*`), each
/// as its segments after `prefix`; what follows the last segment (`*`, `self`, `as x`, a call)
/// adds none.
fn use_tree(text: &str, prefix: &[String], out: &mut Vec<Vec<String>>) {
    let mut segments = prefix.to_vec();
    let mut rest = text.trim_start();
    loop {
        let len = rest.find(|c: char| !is_ident(c)).unwrap_or(rest.len());
        if len == 0 {
            break;
        }
        segments.push(rest[..len].to_string());
        let Some(after) = rest[len..].strip_prefix("::") else {
            break;
        };
        rest = after.trim_start();
        if let Some(group) = rest.strip_prefix('{') {
            // Each item of the group, split at the commas outside inner groups.
            let (mut depth, mut start) = (0, 0);
            for (i, c) in group.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' if depth == 0 => {
                        use_tree(&group[start..i], &segments, out);
                        return;
                    }
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        use_tree(&group[start..i], &segments, out);
                        start = i + 1;
                    }
                    _ => {}
                }
            }
            return;
        }
    }
    out.push(segments);
}

/// The paths that the code of the file at module path `module` names through `crate::…` and
/// `super::…` (in `use` and inline), each as its segments from the crate root.
fn named_paths(module: &str, code: &str) -> Vec<Vec<String>> {
    let mut paths = Vec::new();
    for start in ["crate::", "super::"] {
        for (at, _) in code.match_indices(start) {
            let before = code[..at].chars().next_back();
            if before.is_some_and(|c| is_ident(c) || c == ':') {
                continue;
            }
            use_tree(&code[at..], &[], &mut paths);
        }
    }
    let here: Vec<String> = module
        .split("::")
        .filter(|s| !s.is_empty())
        .map(String::from)
        .collect();
    paths
        .into_iter()
        .map(|path| {
            let mut absolute = here.clone();
            let mut segments = path.as_slice();
            if segments.first().is_some_and(|s| s == "crate") {
                absolute.clear();
                segments = &segments[1..];
            }
            while let Some(rest) = segments.strip_prefix(&["super".to_string()]) {
                absolute.pop();
                segments = rest;
            }
            absolute.extend(segments.iter().cloned());
            absolute
        })
        .collect()
}

/// The circles of imports between the files of one crate: `files` are (path relative to the
/// crate's `src/`, text). A file imports another when its non-test code names a path inside the
/// other's module (`crate::x::y::Item` resolved to the deepest module that is a file); the crate
/// root and the file itself do not count. Each circle is the sorted set of files that reach
/// each other (two or more).
fn import_circles(files: &[(String, String)]) -> Vec<Vec<String>> {
    let file_of: BTreeMap<String, &str> = files
        .iter()
        .map(|(f, _)| (module_of(f), f.as_str()))
        .filter(|(m, _)| !m.is_empty())
        .collect();
    let mut imports: BTreeMap<&str, BTreeSet<&str>> = BTreeMap::new();
    for (file, text) in files {
        let module = module_of(file);
        for path in named_paths(&module, &non_test_code(text)) {
            let target = (1..=path.len())
                .rev()
                .find_map(|n| file_of.get(&path[..n].join("::")));
            if let Some(&target) = target.filter(|&&t| t != file) {
                imports.entry(file).or_default().insert(target);
            }
        }
    }
    let reach = |from: &str| {
        let mut seen = BTreeSet::new();
        let mut stack = vec![from];
        while let Some(f) = stack.pop() {
            for &next in imports.get(f).into_iter().flatten() {
                if seen.insert(next) {
                    stack.push(next);
                }
            }
        }
        seen
    };
    let reachable: BTreeMap<&str, BTreeSet<&str>> =
        files.iter().map(|(f, _)| (f.as_str(), reach(f))).collect();
    let mut circles = BTreeSet::new();
    for (a, from_a) in &reachable {
        let circle: Vec<String> = from_a
            .iter()
            .filter(|b| reachable[*b].contains(a))
            .map(|b| b.to_string())
            .collect();
        if circle.len() >= 2 {
            circles.insert(circle);
        }
    }
    circles.into_iter().collect()
}

/// Each crate's source files, as (its `src/` directory, [(path relative to it, text)]).
fn crate_sources(root: &Path) -> Vec<(String, Vec<(String, String)>)> {
    source_dirs(root)
        .into_iter()
        .map(|(src, files)| {
            let files = files
                .iter()
                .map(|f| {
                    let relative = f.strip_prefix(&format!("{src}/")).expect("under src/");
                    (relative.to_string(), read(&root.join(f)))
                })
                .collect();
            (src, files)
        })
        .collect()
}

/// Invariant: inside each crate, imports between files point one way: no file reaches itself
/// through `crate::…` or `super::…` paths.
#[test]
fn no_import_circle_between_the_files_of_a_crate() {
    let root = root();
    let crates = crate_sources(&root);
    assert_eq!(crates.len(), LAYERS.len());
    let found: Vec<String> = crates
        .iter()
        .flat_map(|(src, files)| {
            import_circles(files)
                .into_iter()
                .map(move |circle| format!("{src}: {}", circle.join(" ↔ ")))
        })
        .collect();
    assert!(found.is_empty(), "{found:#?}");
}

#[test]
fn the_import_circle_check_bites() {
    // A small crate: a → b → c, a → d::e; d/mod.rs imports nothing.
    let base = [
        (
            "lib.rs",
            "mod a;\nmod b;\nmod c;\nmod d;\npub use a::Item;\n",
        ),
        (
            "a.rs",
            "//! A.\nuse crate::b::helper;\nuse crate::d::e::deep;\npub struct Item;\n",
        ),
        ("b.rs", "//! B.\nuse super::c::Leaf;\npub fn helper() {}\n"),
        ("c.rs", "//! C.\npub struct Leaf;\n"),
        ("d/mod.rs", "//! D.\npub mod e;\n"),
        ("d/e.rs", "//! E.\npub fn deep() {}\n"),
    ];
    let circles_with = |file: &str, planted: &str| {
        let files: Vec<(String, String)> = base
            .iter()
            .map(|(f, text)| {
                let extra = if *f == file { planted } else { "" };
                (f.to_string(), format!("{text}{extra}"))
            })
            .collect();
        import_circles(&files)
    };
    let circle = |files: &[&str]| vec![files.iter().map(|f| f.to_string()).collect::<Vec<_>>()];
    assert!(circles_with("b.rs", "").is_empty());
    for (file, planted, expected) in [
        ("b.rs", "use crate::a::Item;\n", circle(&["a.rs", "b.rs"])),
        (
            "b.rs",
            "use crate::{c::Leaf, a::{self, Item}};\n",
            circle(&["a.rs", "b.rs"]),
        ),
        (
            "b.rs",
            "fn f() -> crate::a::Item {\n    crate::a::Item\n}\n",
            circle(&["a.rs", "b.rs"]),
        ),
        (
            "b.rs",
            "#[cfg(test)]\nuse crate::a::Item;\n",
            circle(&["a.rs", "b.rs"]),
        ),
        (
            "c.rs",
            "use crate::a::Item;\n",
            circle(&["a.rs", "b.rs", "c.rs"]),
        ),
        (
            "d/e.rs",
            "use super::super::a::Item;\n",
            circle(&["a.rs", "d/e.rs"]),
        ),
        // a names d::e, the deepest file, not d/mod.rs.
        ("d/mod.rs", "use super::a::Item;\n", vec![]),
        // The crate root and its re-exports are no edge.
        ("b.rs", "use crate::Item;\n", vec![]),
        (
            "b.rs",
            "#[cfg(test)]\nmod tests {\n    use crate::a::Item;\n    fn f() {\n        if true {}\n    }\n}\n",
            vec![],
        ),
        (
            "b.rs",
            "// crate::a::Item\n/// [`crate::a::Item`]\n",
            vec![],
        ),
    ] {
        assert_eq!(circles_with(file, planted), expected, "{file}: {planted}");
    }

    // The real recorder, with mcap_header.rs importing from mcap_recorder.rs again.
    let recorder = crate_sources(&root())
        .into_iter()
        .find(|(src, _)| src == "crates/recorder/src")
        .map(|(_, files)| files)
        .expect("the recorder's sources");
    assert!(import_circles(&recorder).is_empty());
    let planted: Vec<(String, String)> = recorder
        .into_iter()
        .map(|(f, text)| {
            let text = if f == "mcap_header.rs" {
                text.replacen(
                    "use crate::mcap_topics::{",
                    "use crate::mcap_recorder::{",
                    1,
                )
            } else {
                text
            };
            (f, text)
        })
        .collect();
    assert_eq!(
        import_circles(&planted),
        circle(&["mcap_header.rs", "mcap_recorder.rs"])
    );
}

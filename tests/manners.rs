//! The command line's Unix manners: a reader that closes stdout early, negative and huge
//! numbers in options, and the completion scripts and manual page made from the clap
//! definitions. Guards against a panic with a backtrace on a closed pipe (`| head`), clap
//! taking a negative value for an option, messages that print a number with 300 digits, and
//! completions or a man page that drift from the commands.

use std::io::Read;
use std::process::{Command, Stdio};

mod common;

fn hyperbeam(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_hyperbeam"))
        .current_dir(common::root())
        .args(args)
        .output()
        .expect("run hyperbeam")
}

/// Run `args` with stdout into a pipe that is closed after `read` bytes (0: before anything is
/// read), and return the exit code and stderr.
fn with_early_close(args: &[&str], read: usize) -> (Option<i32>, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_hyperbeam"))
        .current_dir(common::root())
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn hyperbeam");
    let mut stdout = child.stdout.take().expect("stdout");
    let mut head = vec![0u8; read];
    stdout.read_exact(&mut head).expect("the first bytes");
    drop(stdout);
    let mut stderr = String::new();
    child
        .stderr
        .take()
        .expect("stderr")
        .read_to_string(&mut stderr)
        .expect("stderr");
    (child.wait().expect("wait").code(), stderr)
}

/// Every command with table output, into a reader that quits after the first line's worth of
/// bytes (as `| head -1` does) or before reading anything: exit 0 as ripgrep does, nothing on
/// stderr (no panic, no backtrace). The outputs are megabytes, far beyond a pipe's buffer, so
/// the writes do meet the closed pipe.
#[test]
fn a_reader_that_closes_early_ends_the_program_quietly() {
    let boost = "scenarios/x51a-boost-ma6.toml";
    for args in [
        vec!["sweep", "--mach", "0:7:0.0005", "--csv"],
        vec!["sweep", "--mach", "0:7:0.0005", "--json"],
        vec!["flight", boost, "--csv", "--every-s", "0.0005"],
        vec!["flight", boost, "--json", "--every-s", "0.0005"],
        vec!["flight", boost, "--every-s", "0.0005"],
    ] {
        for read in [0, 100] {
            let (code, stderr) = with_early_close(&args, read);
            assert_eq!(
                code,
                Some(0),
                "{args:?}, closed after {read} bytes: {stderr}"
            );
            assert!(
                stderr.is_empty(),
                "{args:?}, closed after {read} bytes: {stderr}"
            );
        }
    }
}

/// Negative and out-of-range values reach the range check (clap would otherwise take `-5` for
/// an option), and the message writes numbers compactly.
#[test]
fn out_of_range_numbers_are_named_with_their_range_compactly() {
    for (args, message) in [
        (
            vec!["modes", "--fuel-kg-m", "-5"],
            "error: --fuel-kg-m = -5: must be a number in [0, 1e6]",
        ),
        (
            vec!["modes", "--mach", "1e300"],
            "error: --mach = 1e300: must be a number in [0, 100]",
        ),
        (
            vec!["modes", "--mach", "-1"],
            "error: --mach = -1: must be a number in [0, 100]",
        ),
        (
            vec!["modes", "--speed-m-s", "-2e-7"],
            "error: --speed-m-s = -2e-7: must be a number in [0, 100000]",
        ),
        (
            vec!["flight", "scenarios/x51a-boost-ma6.toml", "--every-s", "-1"],
            "error: --every-s = -1: must be a number in [1e-6, 1e6]",
        ),
        (
            vec!["run", "scenarios/x51a-boost-ma6.toml", "--until-s", "-3"],
            "error: --until-s -3: must be a number > 0",
        ),
    ] {
        let out = hyperbeam(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(stderr.trim_end(), message, "{args:?}");
    }
}

/// The completion scripts and the man page come from the same clap definitions: every
/// subcommand is in each, the bash script parses, and the page is roff with the program's name.
#[test]
fn completions_and_man_page_cover_every_subcommand() {
    let subcommands = [
        "modes",
        "sweep",
        "flight",
        "run",
        "figures",
        "completions",
        "man",
    ];
    for shell in ["bash", "zsh", "fish"] {
        let out = hyperbeam(&["completions", shell]);
        assert!(out.status.success(), "{shell}");
        let script = String::from_utf8(out.stdout).expect("utf8");
        for sub in subcommands {
            assert!(script.contains(sub), "{shell}: no `{sub}`");
        }
        assert!(script.contains("fuel-kg-m"), "{shell}: options missing");
    }
    let bash = hyperbeam(&["completions", "bash"]).stdout;
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("hyperbeam.bash");
    std::fs::write(&path, bash).expect("write");
    let check = Command::new("bash")
        .arg("-n")
        .arg(&path)
        .output()
        .expect("bash -n");
    assert!(
        check.status.success(),
        "{}",
        String::from_utf8_lossy(&check.stderr)
    );
    let man = hyperbeam(&["man"]);
    assert!(man.status.success());
    let page = String::from_utf8(man.stdout).expect("utf8");
    assert!(page.contains(".TH hyperbeam 1"), "{page}");
    for sub in subcommands {
        assert!(
            page.contains(&format!("hyperbeam\\-{sub}(1)")),
            "man page: no `{sub}`"
        );
    }
    // --out writes the page of every subcommand that the main page refers to, with its options.
    let pages = dir.path().join("man");
    let out = hyperbeam(&["man", "--out", pages.to_str().expect("path")]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for sub in subcommands {
        let page = std::fs::read_to_string(pages.join(format!("hyperbeam-{sub}.1")))
            .unwrap_or_else(|e| panic!("hyperbeam-{sub}.1: {e}"));
        assert!(
            page.contains(&format!(".TH hyperbeam-{sub} 1")),
            "{sub}: {page}"
        );
    }
    let sweep = std::fs::read_to_string(pages.join("hyperbeam-sweep.1")).expect("sweep page");
    assert!(sweep.contains("fuel\\-kg\\-m"), "{sweep}");
}

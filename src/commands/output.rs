//! Output files: the directory checked before a long run, files renamed into place only when
//! complete ([`recorder::OutputFile`]), standard output that reports its errors.

use recorder::{OutputError, OutputFile};
use std::io::{BufWriter, StdoutLock, Write};
use std::path::{Path, PathBuf};

/// Standard output, locked and buffered, for a command's tables. Writes return errors (a
/// closed pipe among them, which `main` turns into a quiet exit) instead of panicking as
/// `println!` does; flush it at the end to see the last one.
pub fn stdout() -> BufWriter<StdoutLock<'static>> {
    BufWriter::new(std::io::stdout().lock())
}

/// Write `bytes` as `PATH.partial`, then commit it to `path` (fsync, rename): `path` is the
/// previous file or the new complete one, whatever fails.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<PathBuf, OutputError> {
    let mut file = OutputFile::create(path)?;
    file.write_all(bytes).map_err(|source| OutputError {
        path: file.partial_path().to_owned(),
        step: "write",
        source,
    })?;
    file.commit()
}

/// Reads the output testing hook (`HYPERBEAM_INJECT_OUTPUT_FAULT`, [`recorder::OutputFault`])
/// before anything is written: a malformed value is bad input; a set one is announced.
pub fn announce_output_fault() -> anyhow::Result<()> {
    match recorder::OutputFault::from_env() {
        Err(message) => anyhow::bail!("{message}"),
        Ok(Some(fault)) => eprintln!(
            "warning: {}={fault}: writing this file fails on purpose (testing hook)",
            recorder::OutputFault::VARIABLE
        ),
        Ok(None) => {}
    }
    Ok(())
}

/// Check that a directory can be written, before a long run starts.
pub fn ensure_writable_dir(dir: &Path) -> Result<(), OutputError> {
    std::fs::create_dir_all(dir).map_err(|source| OutputError {
        path: dir.to_owned(),
        step: "create the directory",
        source,
    })?;
    // A name of this process's own: shards on other nodes probe the same directory at once.
    let probe = dir.join(format!(".hyperbeam-write-test-{}", std::process::id()));
    std::fs::write(&probe, b"").map_err(|source| OutputError {
        path: dir.to_owned(),
        step: "write into the directory",
        source,
    })?;
    std::fs::remove_file(&probe).ok();
    Ok(())
}

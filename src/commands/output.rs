//! Output files: the directory checked before a long run, files renamed into place.

use anyhow::{Context, Result};
use std::io::{BufWriter, StdoutLock};
use std::path::Path;

/// Standard output, locked and buffered, for a command's tables. Writes return errors (a
/// closed pipe among them, which `main` turns into a quiet exit) instead of panicking as
/// `println!` does; flush it at the end to see the last one.
pub fn stdout() -> BufWriter<StdoutLock<'static>> {
    BufWriter::new(std::io::stdout().lock())
}

/// Write a file under a temporary name, then rename it into place.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<()> {
    let tmp = path.with_extension("json.partial");
    std::fs::write(&tmp, bytes).with_context(|| format!("{}: cannot write", tmp.display()))?;
    std::fs::rename(&tmp, path)
        .with_context(|| format!("{}: cannot rename into place", path.display()))?;
    Ok(())
}

/// Check that a directory can be written, before a long run starts.
pub fn ensure_writable_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("--out {}: cannot create directory", dir.display()))?;
    let probe = dir.join(".hyperbeam-write-test");
    std::fs::write(&probe, b"")
        .with_context(|| format!("--out {}: directory is not writable", dir.display()))?;
    std::fs::remove_file(&probe).ok();
    Ok(())
}

//! Output files that never carry their final name half-written.
//!
//! A file `NAME` is written as `NAME.partial`. [`OutputFile::commit`] flushes it, fsyncs it,
//! renames it to `NAME` and fsyncs the directory; so `NAME` is absent, the previous complete
//! file, or the new complete one, whatever fails and whenever (a full disk, a quota, a
//! directory removed under the run, a rename refused). What was written stays under `.partial`,
//! and every error names the file and the OS error.
//!
//! The testing hook `HYPERBEAM_INJECT_OUTPUT_FAULT=<file name>:<step>` makes one step of one
//! file fail as the operating system would: `open`, `write@<bytes>` (the disk is full once the
//! file would grow past that many bytes: a short write, then ENOSPC), `flush`, `sync` or
//! `rename` (EIO). E.g. `flight.mcap:write@200000`, `summary.json:rename`.

use std::fmt;
use std::fs::File;
use std::io::{self, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::sync::OnceLock;

/// `NAME.partial`: where `NAME` is written until it is complete.
pub fn partial_path(path: &Path) -> PathBuf {
    let mut name = path.as_os_str().to_owned();
    name.push(".partial");
    PathBuf::from(name)
}

/// The step of writing a file that an injected fault makes fail.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputStep {
    /// Creating `NAME.partial`.
    Open,
    /// Writing: the file cannot grow past this many bytes (a full disk).
    Write {
        /// Size at which the disk is full.
        capacity_bytes: u64,
    },
    /// Flushing the file.
    Flush,
    /// `fsync` before the rename.
    Sync,
    /// Renaming `NAME.partial` to `NAME`.
    Rename,
}

/// A forced failure of one step of one output file (the testing hook).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OutputFault {
    /// The final file name it concerns (`flight.mcap`, `summary.json`, …).
    pub file_name: String,
    /// The step that fails.
    pub step: OutputStep,
}

impl OutputFault {
    /// The environment variable the hook reads.
    pub const VARIABLE: &'static str = "HYPERBEAM_INJECT_OUTPUT_FAULT";

    /// The fault set in the environment, read once per process (None when unset; an error
    /// message when it does not parse).
    pub fn from_env() -> Result<Option<&'static Self>, &'static str> {
        static FAULT: OnceLock<Result<Option<OutputFault>, String>> = OnceLock::new();
        let fault = FAULT.get_or_init(|| match std::env::var(Self::VARIABLE) {
            Ok(text) => text
                .parse()
                .map(Some)
                .map_err(|e| format!("{}: {e}", Self::VARIABLE)),
            Err(_) => Ok(None),
        });
        match fault {
            Ok(fault) => Ok(fault.as_ref()),
            Err(message) => Err(message),
        }
    }

    /// The fault for the file at `path` (the final path), if the environment sets one.
    fn for_path(path: &Path) -> Option<Self> {
        let fault = Self::from_env().ok().flatten()?;
        let name = path.file_name()?.to_str()?;
        (fault.file_name == name).then(|| fault.clone())
    }
}

impl FromStr for OutputFault {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, String> {
        let expected = "expected `<file name>:<step>` with step open, write@<bytes>, flush, sync \
                        or rename, e.g. `flight.mcap:write@200000`";
        let (file_name, step) = text
            .rsplit_once(':')
            .ok_or_else(|| format!("`{text}`: {expected}"))?;
        let step = match step.trim() {
            "open" => OutputStep::Open,
            "flush" => OutputStep::Flush,
            "sync" => OutputStep::Sync,
            "rename" => OutputStep::Rename,
            other => match other.strip_prefix("write@").map(str::parse::<u64>) {
                Some(Ok(capacity_bytes)) => OutputStep::Write { capacity_bytes },
                _ => return Err(format!("`{text}`: unknown step `{other}`; {expected}")),
            },
        };
        if file_name.is_empty() {
            return Err(format!("`{text}`: no file name; {expected}"));
        }
        Ok(Self {
            file_name: file_name.to_owned(),
            step,
        })
    }
}

impl fmt::Display for OutputFault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.step {
            OutputStep::Open => write!(f, "{}:open", self.file_name),
            OutputStep::Write { capacity_bytes } => {
                write!(f, "{}:write@{capacity_bytes}", self.file_name)
            }
            OutputStep::Flush => write!(f, "{}:flush", self.file_name),
            OutputStep::Sync => write!(f, "{}:sync", self.file_name),
            OutputStep::Rename => write!(f, "{}:rename", self.file_name),
        }
    }
}

/// An I/O error at one step of one output file.
#[derive(Debug, thiserror::Error)]
#[error("{}: cannot {step}: {source}", path.display())]
pub struct OutputError {
    /// The file the step concerns (`NAME.partial`, or `NAME` for the rename).
    pub path: PathBuf,
    /// `create`, `write`, `sync`, `rename into place`, ….
    pub step: &'static str,
    /// The operating system's error.
    #[source]
    pub source: io::Error,
}

/// A file being written as `NAME.partial`, renamed to `NAME` by [`Self::commit`].
#[derive(Debug)]
pub struct OutputFile {
    file: File,
    path: PathBuf,
    partial: PathBuf,
    /// Current position and end of the file, for the injected full disk.
    position: u64,
    len: u64,
    fault: Option<OutputFault>,
}

impl OutputFile {
    /// Creates (truncates) `PATH.partial`, to become `path` on commit.
    pub fn create(path: &Path) -> Result<Self, OutputError> {
        Self::create_with_fault(path, OutputFault::for_path(path))
    }

    /// [`Self::create`] with a forced failure (tests).
    pub fn create_with_fault(path: &Path, fault: Option<OutputFault>) -> Result<Self, OutputError> {
        let partial = partial_path(path);
        let opened = if Self::fails(fault.as_ref(), OutputStep::Open) {
            Err(injected(io::ErrorKind::PermissionDenied))
        } else {
            File::create(&partial)
        };
        let file = opened.map_err(|source| OutputError {
            path: partial.clone(),
            step: "create",
            source,
        })?;
        Ok(Self {
            file,
            path: path.to_owned(),
            partial,
            position: 0,
            len: 0,
            fault,
        })
    }

    /// The final name.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The name it is written under until committed.
    pub fn partial_path(&self) -> &Path {
        &self.partial
    }

    /// Flush, fsync, rename `NAME.partial` → `NAME`, fsync the directory; returns `NAME`.
    pub fn commit(mut self) -> Result<PathBuf, OutputError> {
        let partial = self.partial.clone();
        let at = |step: &'static str, path: &Path| {
            let path = path.to_owned();
            move |source| OutputError { path, step, source }
        };
        self.flush().map_err(at("flush", &partial))?;
        if Self::fails(self.fault.as_ref(), OutputStep::Sync) {
            return Err(at("sync", &partial)(injected(io::ErrorKind::Other)));
        }
        self.file.sync_all().map_err(at("sync", &partial))?;
        let renamed = if Self::fails(self.fault.as_ref(), OutputStep::Rename) {
            Err(injected(io::ErrorKind::Other))
        } else {
            std::fs::rename(&partial, &self.path)
        };
        renamed.map_err(at("rename into place", &self.path))?;
        // The rename itself reaches the disk with the directory.
        if let Some(dir) = self.path.parent() {
            let dir = if dir.as_os_str().is_empty() {
                Path::new(".")
            } else {
                dir
            };
            File::open(dir)
                .and_then(|d| d.sync_all())
                .map_err(at("sync the directory of", &self.path))?;
        }
        Ok(self.path)
    }

    fn fails(fault: Option<&OutputFault>, step: OutputStep) -> bool {
        fault.is_some_and(|f| f.step == step)
    }
}

/// The error an injected fault raises: the OS error of that kind, marked as injected.
fn injected(kind: io::ErrorKind) -> io::Error {
    let what = match kind {
        io::ErrorKind::StorageFull => "No space left on device",
        io::ErrorKind::PermissionDenied => "Permission denied",
        _ => "Input/output error",
    };
    io::Error::new(
        kind,
        format!("{what} (injected: {})", OutputFault::VARIABLE),
    )
}

impl Write for OutputFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let mut buf = buf;
        if let Some(OutputStep::Write { capacity_bytes }) = self.fault.as_ref().map(|f| f.step) {
            let room = capacity_bytes.saturating_sub(self.position);
            if room == 0 && !buf.is_empty() {
                return Err(injected(io::ErrorKind::StorageFull));
            }
            // As the kernel does on a full disk: a short write first, ENOSPC on the next.
            buf = &buf[..buf.len().min(usize::try_from(room).unwrap_or(usize::MAX))];
        }
        let n = self.file.write(buf)?;
        self.position += n as u64;
        self.len = self.len.max(self.position);
        Ok(n)
    }

    fn flush(&mut self) -> io::Result<()> {
        if Self::fails(self.fault.as_ref(), OutputStep::Flush) {
            return Err(injected(io::ErrorKind::Other));
        }
        self.file.flush()
    }
}

impl Seek for OutputFile {
    fn seek(&mut self, to: SeekFrom) -> io::Result<u64> {
        self.position = self.file.seek(to)?;
        Ok(self.position)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fault(step: OutputStep) -> Option<OutputFault> {
        Some(OutputFault {
            file_name: "x.bin".into(),
            step,
        })
    }

    #[test]
    fn commit_renames_the_complete_file_into_place() {
        let dir = tempfile::tempdir().expect("tempdir");
        let path = dir.path().join("x.bin");
        let mut file = OutputFile::create(&path).expect("create");
        assert!(dir.path().join("x.bin.partial").exists());
        file.write_all(b"hello").expect("write");
        assert_eq!(file.commit().expect("commit"), path);
        assert_eq!(std::fs::read(&path).expect("read"), b"hello");
        assert!(!dir.path().join("x.bin.partial").exists());
    }

    #[test]
    fn a_full_disk_writes_short_then_fails_and_nothing_is_renamed() {
        let dir = tempfile::tempdir().expect("tempdir");
        let path = dir.path().join("x.bin");
        std::fs::write(&path, b"previous").expect("previous");
        let mut file =
            OutputFile::create_with_fault(&path, fault(OutputStep::Write { capacity_bytes: 3 }))
                .expect("create");
        assert_eq!(file.write(b"hello").expect("short write"), 3);
        let err = file.write_all(b"lo").expect_err("disk full");
        assert_eq!(err.kind(), io::ErrorKind::StorageFull);
        drop(file);
        assert_eq!(std::fs::read(&path).expect("read"), b"previous");
        assert_eq!(
            std::fs::read(dir.path().join("x.bin.partial")).expect("partial"),
            b"hel"
        );
    }

    #[test]
    fn each_failing_step_names_the_file_and_keeps_the_previous_result() {
        for (step, word) in [
            (OutputStep::Open, "create"),
            (OutputStep::Flush, "flush"),
            (OutputStep::Sync, "sync"),
            (OutputStep::Rename, "rename into place"),
        ] {
            let dir = tempfile::tempdir().expect("tempdir");
            let path = dir.path().join("x.bin");
            std::fs::write(&path, b"previous").expect("previous");
            let err = OutputFile::create_with_fault(&path, fault(step))
                .and_then(|mut file| {
                    file.write_all(b"new").expect("write");
                    file.commit()
                })
                .expect_err("the step fails");
            assert_eq!(err.step, word, "{step:?}");
            assert!(err.to_string().contains("x.bin"), "{err}");
            assert!(err.to_string().contains("injected"), "{err}");
            assert_eq!(std::fs::read(&path).expect("read"), b"previous", "{step:?}");
        }
    }

    #[test]
    fn a_real_rename_failure_is_reported() {
        // A non-empty directory under the final name: rename(2) refuses (EISDIR/ENOTEMPTY).
        let dir = tempfile::tempdir().expect("tempdir");
        let path = dir.path().join("x.bin");
        std::fs::create_dir(&path).expect("dir");
        std::fs::write(path.join("keep"), b"").expect("keep");
        let mut file = OutputFile::create(&path).expect("create");
        file.write_all(b"new").expect("write");
        let err = file.commit().expect_err("rename onto a directory");
        assert_eq!(err.step, "rename into place");
        assert_eq!(
            std::fs::read(dir.path().join("x.bin.partial")).expect("partial"),
            b"new"
        );
    }

    #[test]
    fn the_hook_parses_and_prints_back() {
        for text in [
            "flight.mcap:open",
            "flight.rrd:write@1000",
            "summary.json:flush",
            "a:b.json:sync",
            "fig.png:rename",
        ] {
            let fault: OutputFault = text.parse().expect(text);
            assert_eq!(fault.to_string(), text);
        }
        for bad in ["flight.mcap", ":open", "x:write@", "x:write@-1", "x:delete"] {
            assert!(bad.parse::<OutputFault>().is_err(), "{bad}");
        }
    }
}

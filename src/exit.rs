//! The exit codes: one table, printed by `hyperbeam --help` and copied in the README.

use std::process::ExitCode;

/// How a command ended, as its exit code.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Exit {
    /// Done (also when a reader closed stdout early, as `| head` does).
    Success,
    /// The run stopped on a numerical failure; the recordings up to then are complete.
    NumericalFailure,
    /// Bad input: a file, key, value or option; nothing was run.
    BadInput,
    /// An output could not be written completely (a full disk, a removed directory, a refused
    /// rename, …): what was written stays under `NAME.partial`; final names hold complete files
    /// only (EX_IOERR of sysexits.h).
    OutputFailure,
    /// Stopped by Ctrl-C / SIGTERM; the recordings up to then are complete (128 + SIGINT).
    Interrupted,
}

impl Exit {
    /// The code.
    pub const fn code(self) -> u8 {
        match self {
            Self::Success => 0,
            Self::NumericalFailure => 1,
            Self::BadInput => 2,
            Self::OutputFailure => 74,
            Self::Interrupted => 130,
        }
    }
}

impl From<Exit> for ExitCode {
    fn from(exit: Exit) -> Self {
        ExitCode::from(exit.code())
    }
}

/// The table shown at the end of `hyperbeam --help`.
pub const TABLE: &str = "\
Exit codes:
  0    success
  1    numerical failure (the run stopped; recordings up to then are complete)
  2    bad input (a file, key, value or option; nothing was run)
  74   output failure (a file could not be written; what was written stays as NAME.partial)
  130  interrupted (Ctrl-C / SIGTERM; recordings up to then are complete)";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_lists_every_code_once() {
        for exit in [
            Exit::Success,
            Exit::NumericalFailure,
            Exit::BadInput,
            Exit::OutputFailure,
            Exit::Interrupted,
        ] {
            let line = format!("\n  {:<4} ", exit.code());
            assert_eq!(TABLE.matches(&line).count(), 1, "{exit:?}");
        }
    }
}

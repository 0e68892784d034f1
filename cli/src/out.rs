//! Output that cannot panic. `println!` panics when standard output is a
//! closed pipe (`cdpr generate … | head`) or a full device (`> /dev/full`);
//! every line the CLI prints goes through here instead. The first write
//! error is kept and later writes are skipped; [`finish`] then decides the
//! exit status:
//!
//! - a closed pipe (the reader stopped reading) is not an error of ours: the
//!   command's own status stands and nothing more is printed, as `grep` and
//!   `rg` do;
//! - any other error (a full disk) is reported on standard error and the
//!   command fails, since its output was lost.
//!
//! Standard error is written the same way but its errors are ignored: there
//! is nowhere left to report them.

use std::fmt;
use std::io::{self, Write};
use std::process::ExitCode;
use std::sync::Mutex;

/// The first error writing standard output, if any.
static STDOUT_ERROR: Mutex<Option<io::Error>> = Mutex::new(None);

fn stdout_failed() -> bool {
    STDOUT_ERROR.lock().map_or(true, |e| e.is_some())
}

fn keep(error: io::Error) {
    if let Ok(mut slot) = STDOUT_ERROR.lock() {
        slot.get_or_insert(error);
    }
}

/// Write `args` (and a newline) to standard output.
pub fn stdout(args: fmt::Arguments<'_>, newline: bool) {
    if stdout_failed() {
        return;
    }
    let mut out = io::stdout().lock();
    let written = out.write_fmt(args).and_then(|()| {
        if newline {
            out.write_all(b"\n")
        } else {
            Ok(())
        }
    });
    if let Err(e) = written {
        keep(e);
    }
}

/// Write `args` and a newline to standard error, ignoring failure.
pub fn stderr(args: fmt::Arguments<'_>) {
    let mut err = io::stderr().lock();
    let _ = err.write_fmt(args).and_then(|()| err.write_all(b"\n"));
}

/// The exit status once the command is done: `code`, unless standard output
/// failed for another reason than a closed pipe.
pub fn finish(code: ExitCode) -> ExitCode {
    if !stdout_failed() {
        if let Err(e) = io::stdout().lock().flush() {
            keep(e);
        }
    }
    let error = STDOUT_ERROR.lock().ok().and_then(|mut e| e.take());
    match error {
        None => code,
        Some(e) if e.kind() == io::ErrorKind::BrokenPipe => code,
        Some(e) => {
            stderr(format_args!("error: cannot write to standard output: {e}"));
            ExitCode::FAILURE
        }
    }
}

//! Problems found in a description, each pointing at its place in the file.

use crate::yaml::Mark;
use std::fmt;

/// One problem: `FILE:LINE:COL: error: <what is wrong>; <what is allowed>`.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Diagnostic {
    /// The description's path as the user gave it.
    pub file: String,
    /// Where the offending value starts.
    pub mark: Mark,
    /// What is wrong.
    pub message: String,
    /// What is allowed.
    pub help: String,
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.located("error: "))
    }
}

impl Diagnostic {
    /// `PATH:LINE:COL: what is wrong; what is allowed`, without the `error:`
    /// that `Display` puts after the location: for a front end whose host
    /// already prefixes one (rustc's `compile_error!` prints `error: ` itself).
    pub fn without_severity(&self) -> String {
        self.located("")
    }

    /// `PATH:LINE:COL: SEVERITY what is wrong; what is allowed`.
    fn located(&self, severity: &str) -> String {
        format!(
            "{}:{}:{}: {severity}{}; {}",
            self.file, self.mark.line, self.mark.col, self.message, self.help
        )
    }
}

/// Every problem found in one description, in file order.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct Diagnostics(pub Vec<Diagnostic>);

impl Diagnostics {
    /// The problems, in file order.
    pub fn iter(&self) -> impl Iterator<Item = &Diagnostic> {
        self.0.iter()
    }

    /// Number of problems.
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// No problems.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

impl fmt::Display for Diagnostics {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, d) in self.0.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{d}")?;
        }
        Ok(())
    }
}

impl std::error::Error for Diagnostics {}

/// A file name (or any text from the user) as messages show it: control
/// characters (a newline, a terminal escape) written as escapes, so that a
/// hostile name or value can neither forge a line of output nor drive the
/// terminal.
pub fn shown_file_name(name: &str) -> String {
    let mut out = String::with_capacity(name.len());
    for c in name.chars() {
        // Bidirectional overrides and isolates would reorder what the terminal shows.
        if c.is_control() || matches!(c, '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}') {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}

/// Collects problems for one file (and the base file it is laid over, if any:
/// a [`Mark`]'s `origin` says which).
#[derive(Debug)]
pub struct Reporter {
    files: Vec<String>,
    found: Vec<Diagnostic>,
}

impl Reporter {
    /// A reporter for `file`.
    pub fn new(file: &str) -> Self {
        Reporter {
            files: vec![shown_file_name(file)],
            found: Vec::new(),
        }
    }

    /// A reporter for `file` laid over `base`: marks of origin 1 are in `base`.
    pub fn with_base(file: &str, base: &str) -> Self {
        Reporter {
            files: vec![shown_file_name(file), shown_file_name(base)],
            found: Vec::new(),
        }
    }

    /// Record a problem at `mark`. Control characters in the text (a YAML
    /// escape such as `"\e[31m"` decodes to one) are written as escapes.
    pub fn error(&mut self, mark: Mark, message: impl Into<String>, help: impl Into<String>) {
        let file = self
            .files
            .get(usize::from(mark.origin))
            .unwrap_or(&self.files[0])
            .clone();
        self.found.push(Diagnostic {
            file,
            mark,
            message: shown_file_name(&message.into()),
            help: shown_file_name(&help.into()),
        });
    }

    /// Problems so far.
    pub fn count(&self) -> usize {
        self.found.len()
    }

    /// All problems, sorted by file and position (stable for problems at one place).
    pub fn finish(mut self) -> Diagnostics {
        self.found.sort_by_key(|d| d.mark);
        self.found.dedup();
        Diagnostics(self.found)
    }
}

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
        write!(
            f,
            "{}:{}:{}: error: {}; {}",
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

/// Collects problems for one file.
#[derive(Debug)]
pub struct Reporter {
    file: String,
    found: Vec<Diagnostic>,
}

impl Reporter {
    /// A reporter for `file`.
    pub fn new(file: &str) -> Self {
        Reporter {
            file: file.to_string(),
            found: Vec::new(),
        }
    }

    /// Record a problem at `mark`.
    pub fn error(&mut self, mark: Mark, message: impl Into<String>, help: impl Into<String>) {
        self.found.push(Diagnostic {
            file: self.file.clone(),
            mark,
            message: message.into(),
            help: help.into(),
        });
    }

    /// Problems so far.
    pub fn count(&self) -> usize {
        self.found.len()
    }

    /// All problems, sorted by position (stable for problems at one place).
    pub fn finish(mut self) -> Diagnostics {
        self.found.sort_by_key(|d| d.mark);
        self.found.dedup();
        Diagnostics(self.found)
    }
}

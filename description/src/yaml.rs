//! YAML to a tree that remembers where every value stands. The only module
//! that touches the YAML parser (`yaml-rust2`).
//!
//! serde_yaml stops at the first error and keeps no position for a value,
//! so a description is read into this tree first and then decoded by
//! [`crate::schema`], which reports every problem with its line and column.

use yaml_rust2::parser::{Event, Parser};
use yaml_rust2::scanner::{Marker, TScalarStyle};

/// Deepest nesting accepted: descriptions need 4 levels; this bounds the
/// work and the stack on hostile input.
pub const MAX_DEPTH: usize = 16;

/// Largest file read, in bytes (1 MiB): a description of 32 cables with every
/// optional section is about 4 KiB, so this leaves room for any real robot or
/// trajectory and bounds the memory and time hostile input can take.
pub const MAX_FILE_BYTES: usize = 1 << 20;

/// A 1-based line and column in one of the files a [`crate::diagnostics::Reporter`] knows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct Mark {
    /// Which file: 0 is the reporter's own, 1 the base a plant file is laid over.
    pub origin: u8,
    /// Line, from 1.
    pub line: usize,
    /// Column, from 1.
    pub col: usize,
}

impl Mark {
    /// Line `line`, column `col` of the reporter's own file.
    pub const fn at(line: usize, col: usize) -> Mark {
        Mark {
            origin: 0,
            line,
            col,
        }
    }

    fn from_marker(m: Marker) -> Mark {
        Mark::at(m.line().max(1), m.col() + 1)
    }
}

/// A YAML value.
#[derive(Clone, Debug, PartialEq)]
pub enum NodeKind {
    /// A scalar; `plain` is false for quoted and block scalars (always strings).
    Scalar {
        /// Its text.
        text: String,
        /// Unquoted.
        plain: bool,
    },
    /// A sequence.
    Sequence(Vec<Node>),
    /// A mapping, in document order.
    Mapping(Vec<(Node, Node)>),
}

/// A value and where it starts.
#[derive(Clone, Debug, PartialEq)]
pub struct Node {
    /// The value.
    pub kind: NodeKind,
    /// Where it starts.
    pub mark: Mark,
}

impl Node {
    /// A plain scalar that YAML reads as null (`~`, `null`, empty).
    pub fn is_null(&self) -> bool {
        matches!(&self.kind, NodeKind::Scalar { text, plain: true }
            if text.is_empty() || text == "~" || text.eq_ignore_ascii_case("null"))
    }

    /// How a message names this value's kind.
    pub fn describe(&self) -> String {
        match &self.kind {
            NodeKind::Sequence(items) => format!("a list of {}", items.len()),
            NodeKind::Mapping(_) => "a mapping".to_string(),
            NodeKind::Scalar { .. } if self.is_null() => "empty (null)".to_string(),
            NodeKind::Scalar { text, plain } => {
                let shown: String = text.chars().take(40).collect();
                if *plain {
                    format!("`{shown}`")
                } else {
                    format!("the string \"{shown}\"")
                }
            }
        }
    }
}

/// Why a document could not be read as YAML.
#[derive(Clone, Debug, PartialEq)]
pub struct SyntaxError {
    /// Where.
    pub mark: Mark,
    /// What is wrong.
    pub message: String,
    /// What is allowed.
    pub help: String,
}

enum Frame {
    Sequence(Mark, Vec<Node>),
    Mapping(Mark, Vec<Node>),
}

#[derive(Default)]
struct TreeBuilder {
    stack: Vec<Frame>,
    documents: Vec<Node>,
    error: Option<SyntaxError>,
}

impl TreeBuilder {
    fn push_value(&mut self, node: Node) {
        match self.stack.last_mut() {
            Some(Frame::Sequence(_, items)) | Some(Frame::Mapping(_, items)) => items.push(node),
            None => self.documents.push(node),
        }
    }

    fn fail(&mut self, mark: Mark, message: &str, help: &str) {
        if self.error.is_none() {
            self.error = Some(SyntaxError {
                mark,
                message: message.to_string(),
                help: help.to_string(),
            });
        }
    }
}

impl TreeBuilder {
    /// One event, at `mark` (already inside the text).
    fn on_event(&mut self, event: Event, mark: Mark) {
        if self.error.is_some() {
            return;
        }
        match event {
            Event::Scalar(text, style, _, _) => self.push_value(Node {
                kind: NodeKind::Scalar {
                    text,
                    plain: style == TScalarStyle::Plain,
                },
                mark,
            }),
            Event::SequenceStart(..) | Event::MappingStart(..) => {
                if self.stack.len() >= MAX_DEPTH {
                    self.fail(
                        mark,
                        &format!("nesting deeper than {MAX_DEPTH} levels"),
                        "expected at most the 4 levels a robot description needs",
                    );
                    return;
                }
                self.stack
                    .push(if matches!(event, Event::SequenceStart(..)) {
                        Frame::Sequence(mark, Vec::new())
                    } else {
                        Frame::Mapping(mark, Vec::new())
                    });
            }
            Event::SequenceEnd | Event::MappingEnd => match self.stack.pop() {
                Some(Frame::Sequence(start, items)) => self.push_value(Node {
                    kind: NodeKind::Sequence(items),
                    mark: start,
                }),
                Some(Frame::Mapping(start, items)) => {
                    // A block mapping's start event stands at its first `:`; its first key is where it starts.
                    let start = items.first().map_or(start, |k| k.mark.min(start));
                    let mut pairs = Vec::with_capacity(items.len() / 2);
                    let mut it = items.into_iter();
                    while let (Some(k), Some(v)) = (it.next(), it.next()) {
                        pairs.push((k, v));
                    }
                    self.push_value(Node {
                        kind: NodeKind::Mapping(pairs),
                        mark: start,
                    });
                }
                None => {}
            },
            Event::Alias(_) => self.fail(
                mark,
                "YAML aliases (*name) are not supported",
                "expected the value written out",
            ),
            _ => {}
        }
    }
}

/// The length of every line, to keep the parser's positions inside the
/// text: at end of input it points one line past the last, and on some
/// errors (found by fuzzing: a simple key that runs into multi-byte
/// characters) past the end of the line. Computed once per document: doing
/// it per event made parsing quadratic in the file's length.
struct End {
    /// Characters of each line.
    line_chars: Vec<usize>,
}

impl End {
    fn of(source: &str) -> End {
        End {
            line_chars: source.split('\n').map(|l| l.chars().count()).collect(),
        }
    }

    /// `mark` moved inside the text: past the last line to the end of the
    /// text, past the end of a line to just after its last character.
    fn clamp(&self, mark: Mark) -> Mark {
        let lines = self.line_chars.len();
        if mark.line > lines {
            return Mark::at(lines, self.line_chars[lines - 1] + 1);
        }
        let width = self.line_chars[mark.line.max(1) - 1];
        Mark {
            col: mark.col.min(width + 1),
            ..mark
        }
    }
}

/// The text with every line ending made `\n`: CR LF (Windows) and a lone CR
/// (classic Mac OS) both end a line, as YAML says, so positions count lines
/// the way an editor shows them. Columns are unchanged (a CR ends its line).
pub fn normalise_line_endings(text: &str) -> std::borrow::Cow<'_, str> {
    if text.contains('\r') {
        std::borrow::Cow::Owned(text.replace("\r\n", "\n").replace('\r', "\n"))
    } else {
        std::borrow::Cow::Borrowed(text)
    }
}

/// Characters YAML does not allow in a document (its `c-printable` set
/// excludes them): C0 controls but tab and line breaks, DEL, C1 controls
/// but NEL, and the non-characters U+FFFE and U+FFFF. A NUL in particular
/// would otherwise end the parser's input early and silently drop the rest.
pub fn is_forbidden_char(c: char) -> bool {
    matches!(c, '\u{0}'..='\u{8}' | '\u{b}' | '\u{c}' | '\u{e}'..='\u{1f}' | '\u{7f}'
        | '\u{80}'..='\u{84}' | '\u{86}'..='\u{9f}' | '\u{fffe}' | '\u{ffff}')
}

/// Most forbidden characters reported one by one (the rest are counted).
const MAX_CHAR_REPORTS: usize = 8;

/// Every character of `text` that YAML forbids, with where it stands (at most
/// [`MAX_CHAR_REPORTS`], then how many more), so none is silently dropped.
pub fn forbidden_chars(text: &str) -> Vec<SyntaxError> {
    let mut found = Vec::new();
    let mut extra = 0usize;
    for (i, line) in text.split('\n').enumerate() {
        for (j, c) in line.chars().enumerate() {
            if !is_forbidden_char(c) {
                continue;
            }
            if found.len() < MAX_CHAR_REPORTS {
                found.push(SyntaxError {
                    mark: Mark::at(i + 1, j + 1),
                    message: format!("the file holds the control character U+{:04X}", c as u32),
                    help: "expected printable text: YAML allows no control characters but tab and line breaks"
                        .to_string(),
                });
            } else {
                extra += 1;
            }
        }
    }
    if extra > 0 {
        if let Some(last) = found.last_mut() {
            last.message
                .push_str(&format!(" (and {extra} more after it)"));
        }
    }
    found
}

/// Parse one YAML document. `Ok(None)` for a stream with no document.
///
/// Events are pulled one at a time (the parser's own `load` recurses once per
/// nesting level, which hostile input could use to exhaust the stack); reading
/// stops at the first error, including nesting deeper than [`MAX_DEPTH`].
pub fn parse(source: &str) -> Result<Option<Node>, SyntaxError> {
    let end = End::of(source);
    let mut builder = TreeBuilder::default();
    let mut parser = Parser::new_from_str(source);
    loop {
        match parser.next_token() {
            Ok((Event::StreamEnd, _)) => break,
            // Values at the very end (`!` alone) are reported past the last line: keep them inside.
            Ok((event, marker)) => builder.on_event(event, end.clamp(Mark::from_marker(marker))),
            Err(e) => {
                return Err(SyntaxError {
                    mark: end.clamp(Mark::from_marker(*e.marker())),
                    message: format!("invalid YAML: {}", e.info()),
                    help: "expected YAML: `key: value` lines, indented mappings, `[a, b]` lists and `- item` lists"
                        .to_string(),
                })
            }
        }
        if builder.error.is_some() {
            break;
        }
    }
    if let Some(error) = builder.error {
        return Err(error);
    }
    let mut documents = builder.documents.into_iter();
    let first = documents.next();
    if let Some(second) = documents.next() {
        return Err(SyntaxError {
            mark: second.mark,
            message: "a second YAML document begins here".to_string(),
            help: "expected one document per description".to_string(),
        });
    }
    Ok(first)
}

/// The first line and column after `valid` (where an invalid byte stands).
fn end_of(valid: &str) -> Mark {
    let end = End::of(valid);
    end.clamp(Mark::at(usize::MAX, 1))
}

/// The one document in a file's bytes: at most [`MAX_FILE_BYTES`], UTF-8
/// (a byte-order mark is skipped), line endings normalised, no character YAML
/// forbids, then [`parse`]. `Ok(None)` for a file with no document; every
/// problem found otherwise, each at its place.
/// `what` names the kind of file in the help of an encoding error ("a YAML
/// robot description").
pub fn read_document(bytes: &[u8], what: &str) -> Result<Option<Node>, Vec<SyntaxError>> {
    if bytes.len() > MAX_FILE_BYTES {
        return Err(vec![SyntaxError {
            mark: Mark::at(1, 1),
            message: format!("the file is {} bytes long", bytes.len()),
            help: format!(
                "expected at most {MAX_FILE_BYTES} bytes (1 MiB): a description or trajectory is a few KiB"
            ),
        }]);
    }
    let text = match std::str::from_utf8(bytes) {
        Ok(t) => t,
        Err(e) => {
            let valid = std::str::from_utf8(&bytes[..e.valid_up_to()]).unwrap_or("");
            let valid = valid.strip_prefix('\u{feff}').unwrap_or(valid);
            return Err(vec![SyntaxError {
                mark: end_of(&normalise_line_endings(valid)),
                message: format!(
                    "the file is not UTF-8 text (invalid byte at offset {})",
                    e.valid_up_to()
                ),
                help: format!("expected {what} in UTF-8"),
            }]);
        }
    };
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let text = normalise_line_endings(text);
    let forbidden = forbidden_chars(&text);
    if !forbidden.is_empty() {
        return Err(forbidden);
    }
    parse(&text).map_err(|e| vec![e])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_one_based_positions() {
        let node = parse("a: 1\nb:\n  - x\n  - [1, 2]\n").unwrap().unwrap();
        let NodeKind::Mapping(pairs) = &node.kind else {
            panic!("not a mapping")
        };
        assert_eq!(pairs[0].0.mark, Mark::at(1, 1));
        assert_eq!(pairs[0].1.mark, Mark::at(1, 4));
        let NodeKind::Sequence(items) = &pairs[1].1.kind else {
            panic!("not a sequence")
        };
        assert_eq!(items[1].mark, Mark::at(4, 5));
    }

    #[test]
    fn positions_stay_inside_their_line() {
        // Found by `fuzz/run` (trajectory target): the scanner reported
        // column 38 on a line of 35 characters.
        let bytes = include_bytes!("../../fuzz/seeds/trajectory/found_column_past_line_end.yaml");
        let text = std::str::from_utf8(bytes).unwrap();
        let err = read_document(bytes, "a file").unwrap_err();
        for e in err {
            let line = text.split('\n').nth(e.mark.line - 1).unwrap();
            assert!(e.mark.col <= line.chars().count() + 1, "{e:?}");
        }
    }

    #[test]
    fn rejects_aliases_and_deep_nesting() {
        assert!(parse("a: &x 1\nb: *x\n").is_err());
        let deep = "[".repeat(100) + &"]".repeat(100);
        let err = parse(&deep).unwrap_err();
        assert!(err.message.contains("nesting deeper"), "{}", err.message);
    }
}

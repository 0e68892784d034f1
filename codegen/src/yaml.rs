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

/// A 1-based line and column.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct Mark {
    /// Line, from 1.
    pub line: usize,
    /// Column, from 1.
    pub col: usize,
}

impl Mark {
    fn from_marker(m: Marker) -> Mark {
        Mark {
            line: m.line().max(1),
            col: m.col() + 1,
        }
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

/// `mark`, or the end of the text when the parser points past it (errors at end of input).
fn within(source: &str, mark: Mark) -> Mark {
    let lines: Vec<&str> = source.split('\n').collect();
    if mark.line <= lines.len() {
        return mark;
    }
    let last = lines.last().map_or(0, |l| l.chars().count());
    Mark {
        line: lines.len(),
        col: last + 1,
    }
}

/// Parse one YAML document. `Ok(None)` for a stream with no document.
///
/// Events are pulled one at a time (the parser's own `load` recurses once per
/// nesting level, which hostile input could use to exhaust the stack); reading
/// stops at the first error, including nesting deeper than [`MAX_DEPTH`].
pub fn parse(source: &str) -> Result<Option<Node>, SyntaxError> {
    let mut builder = TreeBuilder::default();
    let mut parser = Parser::new_from_str(source);
    loop {
        match parser.next_token() {
            Ok((Event::StreamEnd, _)) => break,
            // Values at the very end (`!` alone) are reported past the last line: keep them inside.
            Ok((event, marker)) => builder.on_event(event, within(source, Mark::from_marker(marker))),
            Err(e) => {
                return Err(SyntaxError {
                    mark: within(source, Mark::from_marker(*e.marker())),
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_one_based_positions() {
        let node = parse("a: 1\nb:\n  - x\n  - [1, 2]\n").unwrap().unwrap();
        let NodeKind::Mapping(pairs) = &node.kind else {
            panic!("not a mapping")
        };
        assert_eq!(pairs[0].0.mark, Mark { line: 1, col: 1 });
        assert_eq!(pairs[0].1.mark, Mark { line: 1, col: 4 });
        let NodeKind::Sequence(items) = &pairs[1].1.kind else {
            panic!("not a sequence")
        };
        assert_eq!(items[1].mark, Mark { line: 4, col: 5 });
    }

    #[test]
    fn rejects_aliases_and_deep_nesting() {
        assert!(parse("a: &x 1\nb: *x\n").is_err());
        let deep = "[".repeat(100) + &"]".repeat(100);
        let err = parse(&deep).unwrap_err();
        assert!(err.message.contains("nesting deeper"), "{}", err.message);
    }
}

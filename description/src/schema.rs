//! Typed reading of the YAML tree: mappings with known fields, numbers,
//! lists. Every problem is reported to the [`Reporter`] and reading goes on,
//! so that one run lists all of them.

use crate::diagnostics::Reporter;
use crate::yaml::{Mark, Node, NodeKind};

/// A value and where it stood.
#[derive(Clone, Debug, PartialEq)]
pub struct Spanned<T> {
    /// The value.
    pub value: T,
    /// Where it starts in the file.
    pub mark: Mark,
}

/// One field a mapping may have.
#[derive(Clone, Copy, Debug)]
pub struct Field {
    /// Its key.
    pub name: &'static str,
    /// Whether it must be present.
    pub required: bool,
}

/// A mapping whose keys have been checked against its fields.
pub struct Section<'n> {
    /// The dotted path of the mapping ("" at the top level).
    pub path: String,
    /// Where the mapping starts.
    pub mark: Mark,
    entries: Vec<(&'n str, &'n Node)>,
}

impl<'n> Section<'n> {
    /// The value of `key`, if present.
    pub fn get(&self, key: &str) -> Option<&'n Node> {
        self.entries
            .iter()
            .find(|(k, _)| *k == key)
            .map(|(_, v)| *v)
    }

    /// The dotted path of `key`.
    pub fn path_of(&self, key: &str) -> String {
        join(&self.path, key)
    }
}

/// `a.b`, or `b` at the top level.
pub fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

/// Levenshtein distance, for "did you mean".
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

/// Longest text of the file a message repeats, in characters.
const SHOWN_CHARS: usize = 40;

/// `text` as a message repeats it: at most [`SHOWN_CHARS`] characters, then `…`.
pub fn clipped(text: &str) -> String {
    let mut chars = text.chars();
    let shown: String = chars.by_ref().take(SHOWN_CHARS).collect();
    if chars.next().is_some() {
        format!("{shown}…")
    } else {
        shown
    }
}

/// The closest allowed name, if it is close enough to be a typo. A name far
/// longer than any allowed one is no typo (and its edit distance would cost
/// time in proportion to its length).
pub fn did_you_mean<'a>(got: &str, allowed: &[&'a str]) -> Option<&'a str> {
    if got.len() > 2 * SHOWN_CHARS {
        return None;
    }
    let got_lower = got.to_ascii_lowercase();
    allowed
        .iter()
        .map(|a| (edit_distance(&got_lower, a), *a))
        .filter(|(d, a)| *d <= (a.len() / 3).max(1))
        .min_by_key(|(d, _)| *d)
        .map(|(_, a)| a)
}

/// Reads typed values, reporting each problem with its help text.
pub struct Decoder<'r> {
    /// Where problems go.
    pub report: &'r mut Reporter,
    /// Help text ("what is allowed") for a dotted path.
    pub help: fn(&str) -> &'static str,
}

impl Decoder<'_> {
    /// Report that `path` (at `mark`) is wrong, as `` `path` <what>; expected <help> ``.
    pub fn wrong(&mut self, mark: Mark, path: &str, what: impl AsRef<str>) {
        let help = (self.help)(path);
        self.report.error(
            mark,
            format!("`{path}` {}", what.as_ref()),
            format!("expected {help}"),
        );
    }

    /// A mapping with the given fields: unknown, duplicate and missing
    /// fields are reported; the known ones are returned.
    pub fn section<'n>(
        &mut self,
        node: &'n Node,
        path: &str,
        fields: &[Field],
    ) -> Option<Section<'n>> {
        let NodeKind::Mapping(pairs) = &node.kind else {
            let what = if path.is_empty() {
                format!("the description is {}, not a mapping", node.describe())
            } else {
                format!("is {}, not a mapping", node.describe())
            };
            if path.is_empty() {
                let help = (self.help)("");
                self.report
                    .error(node.mark, what, format!("expected {help}"));
            } else {
                self.wrong(node.mark, path, what);
            }
            return None;
        };
        let names: Vec<&str> = fields.iter().map(|f| f.name).collect();
        let place = if path.is_empty() {
            "at the top level".to_string()
        } else {
            format!("in `{path}`")
        };
        let mut entries: Vec<(&str, &Node)> = Vec::new();
        for (key, value) in pairs {
            let key_text = match &key.kind {
                NodeKind::Scalar { text, .. } => text.as_str(),
                _ => {
                    self.report.error(
                        key.mark,
                        format!("a key {place} is {}", key.describe()),
                        format!("expected one of {}", names.join(", ")),
                    );
                    continue;
                }
            };
            if !names.contains(&key_text) {
                let hint = did_you_mean(key_text, &names)
                    .map(|s| format!(" (did you mean `{s}`?)"))
                    .unwrap_or_default();
                self.report.error(
                    key.mark,
                    format!("unknown field `{}` {place}{hint}", clipped(key_text)),
                    format!("expected one of {}", names.join(", ")),
                );
            } else if entries.iter().any(|(k, _)| *k == key_text) {
                self.report.error(
                    key.mark,
                    format!("duplicate field `{key_text}` {place}"),
                    "expected each field once",
                );
            } else {
                entries.push((key_text, value));
            }
        }
        for field in fields.iter().filter(|f| f.required) {
            if !entries.iter().any(|(k, _)| *k == field.name) {
                let help = (self.help)(&join(path, field.name));
                self.report.error(
                    node.mark,
                    format!("missing field `{}` {place}", field.name),
                    format!("expected {help}"),
                );
            }
        }
        Some(Section {
            path: path.to_string(),
            mark: node.mark,
            entries,
        })
    }

    /// A finite number.
    pub fn number(&mut self, node: &Node, path: &str) -> Option<Spanned<f64>> {
        let NodeKind::Scalar { text, plain: true } = &node.kind else {
            self.wrong(
                node.mark,
                path,
                format!("is {}, not a number", node.describe()),
            );
            return None;
        };
        if node.is_null() {
            self.wrong(node.mark, path, "is empty (null), not a number");
            return None;
        }
        let Some(value) = parse_number(text) else {
            self.wrong(
                node.mark,
                path,
                format!("is {}, not a number", node.describe()),
            );
            return None;
        };
        if let Some(why) = not_finite_or_unrepresentable(text, value) {
            self.wrong(node.mark, path, why);
            return None;
        }
        Some(Spanned {
            value,
            mark: node.mark,
        })
    }

    /// A whole number (no fraction, no exponent), at least 0.
    pub fn count(&mut self, node: &Node, path: &str) -> Option<Spanned<usize>> {
        self.number(node, path)?;
        let text = match &node.kind {
            NodeKind::Scalar { text, .. } => text.as_str(),
            _ => "",
        };
        let digits = text.strip_prefix('+').unwrap_or(text);
        if !digits.bytes().all(|b| b.is_ascii_digit()) {
            self.wrong(
                node.mark,
                path,
                format!("is {}, not a whole number", node.describe()),
            );
            return None;
        }
        // Refused above MAX_COUNT in the user's digits, never saturated into another number.
        let value = match digits.parse::<u64>() {
            Ok(v) if v <= crate::limits::MAX_COUNT => v as usize,
            _ => {
                let shown: String = text.chars().take(40).collect();
                self.wrong(
                    node.mark,
                    path,
                    format!(
                        "is `{shown}`, larger than any count this tool takes (at most {})",
                        crate::limits::MAX_COUNT
                    ),
                );
                return None;
            }
        };
        Some(Spanned {
            value,
            mark: node.mark,
        })
    }

    /// A list of finite numbers (any length; the caller checks it).
    pub fn numbers(&mut self, node: &Node, path: &str) -> Option<Spanned<Vec<f64>>> {
        let NodeKind::Sequence(items) = &node.kind else {
            self.wrong(
                node.mark,
                path,
                format!("is {}, not a list of numbers", node.describe()),
            );
            return None;
        };
        let mut values = Vec::with_capacity(items.len());
        let mut ok = true;
        for (i, item) in items.iter().enumerate() {
            match self.number_in(item, path, i) {
                Some(v) => values.push(v),
                None => ok = false,
            }
        }
        ok.then_some(Spanned {
            value: values,
            mark: node.mark,
        })
    }

    /// Element `i` of the list at `path`; its help is the list's.
    fn number_in(&mut self, item: &Node, path: &str, i: usize) -> Option<f64> {
        let element = format!("{path}[{i}]");
        let NodeKind::Scalar { text, plain: true } = &item.kind else {
            self.element_wrong(
                item.mark,
                &element,
                path,
                format!("is {}, not a number", item.describe()),
            );
            return None;
        };
        match parse_number(text) {
            _ if item.is_null() => {
                self.element_wrong(item.mark, &element, path, "is empty (null), not a number");
                None
            }
            Some(v) => match not_finite_or_unrepresentable(text, v) {
                None => Some(v),
                Some(why) => {
                    self.element_wrong(item.mark, &element, path, why);
                    None
                }
            },
            None => {
                self.element_wrong(
                    item.mark,
                    &element,
                    path,
                    format!("is {}, not a number", item.describe()),
                );
                None
            }
        }
    }

    /// Report at an element, with the help of its list.
    pub fn element_wrong(&mut self, mark: Mark, element: &str, list: &str, what: impl AsRef<str>) {
        let help = (self.help)(list);
        self.report.error(
            mark,
            format!("`{element}` {}", what.as_ref()),
            format!("expected {help}"),
        );
    }

    /// A plain or quoted string.
    pub fn string(&mut self, node: &Node, path: &str) -> Option<Spanned<String>> {
        match &node.kind {
            NodeKind::Scalar { text, .. } if !node.is_null() => Some(Spanned {
                value: text.clone(),
                mark: node.mark,
            }),
            _ => {
                self.wrong(
                    node.mark,
                    path,
                    format!("is {}, not a string", node.describe()),
                );
                None
            }
        }
    }

    /// One of a few words.
    pub fn choice<T: Copy>(
        &mut self,
        node: &Node,
        path: &str,
        options: &[(&str, T)],
    ) -> Option<Spanned<T>> {
        let text = self.string(node, path)?;
        if let Some((_, v)) = options.iter().find(|(name, _)| *name == text.value) {
            return Some(Spanned {
                value: *v,
                mark: node.mark,
            });
        }
        let names: Vec<&str> = options.iter().map(|(n, _)| *n).collect();
        let hint = did_you_mean(&text.value, &names)
            .map(|s| format!(" (did you mean `{s}`?)"))
            .unwrap_or_default();
        let shown: String = text.value.chars().take(40).collect();
        self.wrong(node.mark, path, format!("is `{shown}`{hint}"));
        None
    }

    /// A list whose elements the caller decodes.
    pub fn list<'n>(&mut self, node: &'n Node, path: &str) -> Option<&'n [Node]> {
        match &node.kind {
            NodeKind::Sequence(items) => Some(items),
            _ => {
                self.wrong(
                    node.mark,
                    path,
                    format!("is {}, not a list", node.describe()),
                );
                None
            }
        }
    }
}

/// Why the number `text` (read as `v`) is refused: `.nan` and `.inf` are not
/// finite, and a number an f64 cannot hold is refused in the user's digits
/// ([`crate::limits::unrepresentable`]).
fn not_finite_or_unrepresentable(text: &str, v: f64) -> Option<String> {
    if v.is_nan() || text.to_ascii_lowercase().contains("inf") {
        Some(format!("is `{}`, not a finite number", clipped(text)))
    } else {
        // The whole text decides (a 0 followed by 330 zeros and a 1 is not 0).
        crate::limits::unrepresentable(text, v)
    }
}

/// YAML 1.2 core-schema floats and integers (`1`, `-2.5`, `3e7`, `.inf`, `.nan`).
pub fn parse_number(text: &str) -> Option<f64> {
    let t = text.trim();
    let lower = t.to_ascii_lowercase();
    match lower.as_str() {
        ".inf" | "+.inf" => return Some(f64::INFINITY),
        "-.inf" => return Some(f64::NEG_INFINITY),
        ".nan" => return Some(f64::NAN),
        _ => {}
    }
    // Rust also accepts "inf", "nan", "infinity": YAML does not.
    if lower.contains("inf") || lower.contains("nan") || t.is_empty() {
        return None;
    }
    let ok_chars = t
        .bytes()
        .all(|b| b.is_ascii_digit() || matches!(b, b'+' | b'-' | b'.' | b'e' | b'E'));
    if !ok_chars {
        return None;
    }
    t.parse::<f64>().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_follow_yaml_not_rust() {
        assert_eq!(parse_number("2e7"), Some(2e7));
        assert_eq!(parse_number("-0.5"), Some(-0.5));
        assert_eq!(parse_number("+3"), Some(3.0));
        assert!(parse_number(".NaN").unwrap().is_nan());
        assert_eq!(parse_number("-.inf"), Some(f64::NEG_INFINITY));
        assert_eq!(parse_number("inf"), None);
        assert_eq!(parse_number("0x10"), None);
        assert_eq!(parse_number("1_000"), None);
        assert_eq!(parse_number("ten"), None);
    }

    #[test]
    fn suggests_close_names_only() {
        assert_eq!(did_you_mean("masss", &["mass", "inertia"]), Some("mass"));
        assert_eq!(
            did_you_mean("Inertia", &["mass", "inertia"]),
            Some("inertia")
        );
        assert_eq!(did_you_mean("colour", &["mass", "inertia"]), None);
    }
}

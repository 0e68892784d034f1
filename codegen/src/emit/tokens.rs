//! Small builders for the tokens every emitter writes: literals, sums, products.

use proc_macro2::{Literal, TokenStream};
use quote::quote;

thread_local! {
    /// The first non-finite value an emitter asked to write, since [`take_non_finite`].
    static NON_FINITE: std::cell::Cell<Option<f64>> = const { std::cell::Cell::new(None) };
}

/// The first non-finite value asked of [`f`] since the last call (and forget it).
/// [`crate::emit::emit`] turns one into an error: validation's limits are
/// meant to make every derived value finite, and a literal that is not must
/// never reach a user's build as `inf`.
pub fn take_non_finite() -> Option<f64> {
    NON_FINITE.with(|c| c.take())
}

/// A float literal that reads back to exactly `v` (shortest round-trip form).
/// Negative values are parenthesised so they can stand anywhere.
pub fn f(v: f64) -> TokenStream {
    if !v.is_finite() {
        NON_FINITE.with(|c| {
            if c.get().is_none() {
                c.set(Some(v));
            }
        });
        return quote!(0.0);
    }
    let magnitude = v.abs();
    // The shorter of the two exact forms, the plain one unless the exponent
    // saves three characters or more: 0.01 and 16384, but 1e-10 and 2.5e6.
    let mut text = format!("{magnitude}");
    let exponent = format!("{magnitude:e}");
    if exponent.len() + 3 <= text.len() {
        text = exponent;
    }
    if !text.contains('.') && !text.contains('e') {
        text.push_str(".0");
    }
    let lit: Literal = text
        .parse()
        .unwrap_or_else(|_| Literal::f64_unsuffixed(magnitude));
    if v.is_sign_negative() && v != 0.0 {
        quote!((-#lit))
    } else {
        quote!(#lit)
    }
}

/// A float literal standing alone (a constant's value): no parentheses.
pub fn f_alone(v: f64) -> TokenStream {
    let lit = f(v.abs());
    if v.is_sign_negative() && v != 0.0 {
        quote!(-#lit)
    } else {
        lit
    }
}

/// An index literal.
pub fn u(i: usize) -> Literal {
    Literal::usize_unsuffixed(i)
}

/// A `[f64; N]` literal.
pub fn array(values: &[f64]) -> TokenStream {
    let items = values.iter().map(|&v| f_alone(v));
    quote!([#(#items),*])
}

/// `constant + Σ coef_k · expr_k`, written as a reader would: terms with a zero
/// coefficient left out, unit coefficients dropped, negative ones subtracted.
pub fn combo(constant: f64, terms: Vec<(f64, TokenStream)>) -> TokenStream {
    if terms.iter().all(|(coef, _)| *coef == 0.0) {
        return if constant == 0.0 {
            quote!(0.0)
        } else {
            f(constant)
        };
    }
    // Leading a sum, a negative constant needs no parentheses: `-0.3 + x` is (-0.3) + x.
    let mut out: Option<TokenStream> = (constant != 0.0).then(|| f_alone(constant));
    for (coef, expr) in terms {
        if coef == 0.0 {
            continue;
        }
        let magnitude = coef.abs();
        let term = if magnitude == 1.0 {
            expr
        } else {
            let c = f(magnitude);
            quote!(#c * #expr)
        };
        out = Some(match (out, coef < 0.0) {
            (None, false) => term,
            (None, true) => quote!(-#term),
            (Some(acc), false) => quote!(#acc + #term),
            (Some(acc), true) => quote!(#acc - #term),
        });
    }
    out.unwrap_or_else(|| quote!(0.0))
}

/// `(expr)`, or `expr` alone when it is one operand (a name, a literal or
/// an indexed name, no operator at its top level): `c * (a + b)` keeps its
/// parentheses, `c * b[0][1]` needs none. Only the text changes: an operand
/// in parentheses evaluates as it does without them.
pub fn operand(expr: TokenStream) -> TokenStream {
    let single = expr
        .clone()
        .into_iter()
        .all(|t| !matches!(t, proc_macro2::TokenTree::Punct(_)));
    if single {
        expr
    } else {
        quote!((#expr))
    }
}

/// `formatted` with a blank line between items, as rustfmt leaves them
/// (prettyplease writes none): before a line at an indent up to `outer + 4`
/// that starts an item, its doc comment, attribute or a comment, where the
/// line before, at the same indent, ends one (in `}` or `;`). `outer` is the
/// indent of the items (4 inside the module's `mod generated_controller`); the next
/// level is an impl block's items and also a free function's statements,
/// where a comment or a nested item after a statement gets its blank line
/// too. Only whitespace changes: the generated text holds no multi-line string.
pub fn space_items(formatted: &str, outer: usize) -> String {
    const STARTS: &[&str] = &[
        "///",
        "//",
        "#[",
        "pub ",
        "pub(",
        "fn ",
        "const ",
        "static ",
        "struct ",
        "enum ",
        "impl ",
        "impl<",
        "type ",
        "mod ",
        "use ",
        "trait ",
        "macro_rules!",
    ];
    let mut out = String::with_capacity(formatted.len() + formatted.len() / 16);
    let mut previous: Option<&str> = None;
    for line in formatted.lines() {
        let indent = line.len() - line.trim_start().len();
        let text = line.trim_start();
        let starts_item =
            indent % 4 == 0 && indent <= outer + 4 && STARTS.iter().any(|s| text.starts_with(s));
        let closes = previous.is_some_and(|p| {
            let p_indent = p.len() - p.trim_start().len();
            let p_text = p.trim_start();
            p_indent == indent
                && !p_text.starts_with("//")
                && !p_text.starts_with("#[")
                && (p_text.ends_with('}') || p_text.ends_with(';'))
        });
        if starts_item && closes {
            out.push('\n');
        }
        out.push_str(line);
        out.push('\n');
        previous = Some(line);
    }
    out
}

/// The macro name that carries a comment through formatting.
pub const COMMENT_MARKER: &str = "__cdpr_comment";

/// A one-line `// text` comment before the next statement or item of the
/// emitted code. Token streams hold no comments, so the text travels as a
/// marker macro call that [`restore_comments`] turns back into a comment
/// after prettyplease has laid the code out.
pub fn comment(text: &str) -> TokenStream {
    let marker = proc_macro2::Ident::new(COMMENT_MARKER, proc_macro2::Span::call_site());
    quote!(#marker!(#text);)
}

/// Replace each formatted marker `__cdpr_comment!("text");` (on one line, or
/// split by prettyplease over several) by `// text` at the marker's
/// indentation. A marker that does not hold exactly one string literal is
/// left as it is, for the caller's check to reject.
pub fn restore_comments(formatted: &str) -> String {
    let prefix = format!("{COMMENT_MARKER}!(");
    let mut out = String::with_capacity(formatted.len());
    let mut lines = formatted.lines();
    while let Some(line) = lines.next() {
        let trimmed = line.trim_start();
        let Some(rest) = trimmed.strip_prefix(prefix.as_str()) else {
            out.push_str(line);
            out.push('\n');
            continue;
        };
        let mut call = vec![line];
        let mut inner = rest.to_string();
        while !inner.trim_end().ends_with(");") {
            match lines.next() {
                Some(next) => {
                    call.push(next);
                    inner.push(' ');
                    inner.push_str(next.trim());
                }
                None => break,
            }
        }
        let literal = inner
            .trim()
            .strip_suffix(");")
            .and_then(|lit| syn::parse_str::<syn::LitStr>(lit.trim()).ok());
        match literal {
            Some(text) => {
                out.push_str(&line[..line.len() - trimmed.len()]);
                out.push_str("// ");
                out.push_str(&text.value());
                out.push('\n');
            }
            None => {
                for l in call {
                    out.push_str(l);
                    out.push('\n');
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn items_get_a_blank_line_between_them_and_nothing_else_changes() {
        let formatted = "pub const A: f64 = 1.0;\n/// B.\npub const B: f64 = 2.0;\nfn f() {\n    let x = 1;\n    g(x);\n}\nimpl S {\n    fn a() {}\n    /// b\n    fn b() {\n        c();\n        d();\n    }\n    fn e() {}\n}\nstruct T {\n    pub a: f64,\n    pub b: f64,\n}\n";
        let spaced = space_items(formatted, 0);
        assert_eq!(
            spaced,
            "pub const A: f64 = 1.0;\n\n/// B.\npub const B: f64 = 2.0;\n\nfn f() {\n    let x = 1;\n    g(x);\n}\n\nimpl S {\n    fn a() {}\n\n    /// b\n    fn b() {\n        c();\n        d();\n    }\n\n    fn e() {}\n}\n\nstruct T {\n    pub a: f64,\n    pub b: f64,\n}\n"
        );
        assert_eq!(spaced.replace("\n\n", "\n"), formatted);
    }

    #[test]
    fn literals_round_trip() {
        for v in [
            0.0,
            1.0,
            -2.5,
            1e-3,
            2e7,
            3.3e-3,
            0.1 + 0.2,
            1e-300,
            123456789.125,
        ] {
            let text = f(v).to_string().replace(['(', ')', ' '], "");
            assert_eq!(text.parse::<f64>().unwrap(), v, "{text}");
        }
    }

    #[test]
    fn comments_survive_formatting() {
        let marker = comment("eq. (3): a \"quoted\" word, and a long line that prettyplease would rather break over several lines of its own");
        let tokens = quote!(fn f() -> f64 { #marker let x = 1.0; x });
        let file: syn::File = syn::parse2(tokens).unwrap();
        let text = restore_comments(&prettyplease::unparse(&file));
        assert!(!text.contains(COMMENT_MARKER), "{text}");
        assert!(
            text.contains("    // eq. (3): a \"quoted\" word, and a long line"),
            "{text}"
        );
        syn::parse_file(&text).unwrap();
    }
}

//! The robot-independent part of every generated module, written once as
//! ordinary Rust: the sized types, the active-set QP solver, the loop
//! form of the free block's factor, Gauss-Newton forward kinematics, the
//! array helpers, the tension loop, the drive loop, the run-time tension limits and the Y_d
//! helpers. Each file here is a real module of this
//! crate in its tests (`harness`, where it is compiled at a few sizes against
//! small stand-ins for the robot's constants and checked against the
//! reference), and is *spliced* into each generated module by [`splice`]:
//! parsed, its `use super::*;` dropped, its `pub(crate)` items (what the rest of
//! the module uses) made private,
//! its `//` comments carried through formatting.
//!
//! Why spliced rather than a runtime crate the module depends on (the
//! prost / optimization-engine way): a generated module depends on `core`
//! and `libm` only (in its default, self-contained form) and is one file,
//! so that `include!` of it is the whole integration and the golden files
//! show every line that runs.
//! What stays generated is what generation-time knowledge pays for: the
//! robot's numbers, the model and prediction in their block structure, the
//! sizes. The size-free types are the `cdpr-types` crate's: [`SHARED_TYPES`]
//! is its source text, spliced, or re-exported instead when the build shares
//! that crate (`SharedTypes::CdprTypes`).
//!
//! A runtime file refers to the module's constants (`QP_SIZE`, `CABLES`,
//! `TENSION_MIN`, ...) and items by name; `comment` lines may stand where a
//! statement or an item may (a marker statement carries them).

use crate::emit::tokens::COMMENT_MARKER;
use proc_macro2::TokenStream;
use quote::quote;

#[cfg(test)]
mod harness;

/// A robot-independent source file.
pub struct RuntimeFile {
    /// Where it is, for messages.
    pub name: &'static str,
    /// Its text.
    pub source: &'static str,
}

/// Declares `$name`, the runtime file `$file` of this folder.
macro_rules! runtime_file {
    ($(#[doc = $doc:literal])* $name:ident = $file:literal) => {
        $(#[doc = $doc])*
        pub const $name: RuntimeFile = RuntimeFile {
            name: concat!("codegen/src/runtime/", $file),
            source: include_str!($file),
        };
    };
}

/// `Bound`, `QpStatus`, `StepStatus`, `TensionLimitsError`: the text that
/// defines them in the `cdpr-types` crate, which a module re-exports instead
/// when its build shares that crate's types (`SharedTypes::CdprTypes`).
pub const SHARED_TYPES: RuntimeFile = RuntimeFile {
    name: "types/src/shared.rs (cdpr-types)",
    source: cdpr_types::SOURCE,
};
runtime_file! {
    /// `Measurements`, `Diagnostics`, `StepOutput`.
    TYPES = "types.rs"
}
runtime_file! {
    /// `FreeFactor` as fixed-size loops.
    FREE_FACTOR = "free_factor.rs"
}
runtime_file! {
    /// `solve_qp`, `solve_box_qp`, `QpWorkspace` and their solutions.
    ACTIVE_SET = "active_set.rs"
}
runtime_file! {
    /// The array helpers.
    ARRAYS = "arrays.rs"
}
runtime_file! {
    /// Gauss-Newton forward kinematics.
    FORWARD_KINEMATICS = "forward_kinematics.rs"
}
runtime_file! {
    /// The cable-tension loop.
    TENSION_LOOP = "tension_loop.rs"
}
runtime_file! {
    /// `DriveInterface`, `DriveLoop` and their types.
    DRIVE_LOOP = "drive_loop.rs"
}
runtime_file! {
    /// `Controller::set_tension_limits`.
    TENSION_LIMITS = "tension_limits.rs"
}
runtime_file! {
    /// The Y_d helpers.
    REFERENCE = "reference.rs"
}

/// Every runtime file, for the tests.
#[cfg(test)]
pub const ALL: [&RuntimeFile; 10] = [
    &SHARED_TYPES,
    &TYPES,
    &FREE_FACTOR,
    &ACTIVE_SET,
    &ARRAYS,
    &FORWARD_KINEMATICS,
    &TENSION_LOOP,
    &DRIVE_LOOP,
    &TENSION_LIMITS,
    &REFERENCE,
];

thread_local! {
    /// The first runtime file that did not splice, since [`take_splice_error`].
    static SPLICE_ERROR: std::cell::RefCell<Option<String>> = const { std::cell::RefCell::new(None) };
}

/// The first splice failure since the last call (and forget it): a bug of
/// this crate (the tests splice every file), which [`crate::emit::emit`]
/// turns into an error rather than emitting a module without the file.
pub fn take_splice_error() -> Option<String> {
    SPLICE_ERROR.with(|e| e.borrow_mut().take())
}

/// `// text` lines become comment markers (see `emit::tokens::comment`), so
/// that they survive parsing and formatting; doc comments stay as they are.
fn comments_to_markers(source: &str) -> String {
    let mut out = String::with_capacity(source.len() + source.len() / 8);
    for line in source.lines() {
        let trimmed = line.trim_start();
        let is_comment =
            trimmed.starts_with("//") && !trimmed.starts_with("///") && !trimmed.starts_with("//!");
        if is_comment {
            let text = trimmed.trim_start_matches('/');
            let text = text.strip_prefix(' ').unwrap_or(text);
            out.push_str(&line[..line.len() - trimmed.len()]);
            out.push_str(&format!("{COMMENT_MARKER}!({text:?});"));
        } else {
            out.push_str(line);
        }
        out.push('\n');
    }
    out
}

/// `pub(crate)` (visible to the harness's tests) becomes private.
fn make_private(vis: &mut syn::Visibility) {
    if let syn::Visibility::Restricted(r) = vis {
        if r.path.is_ident("crate") {
            *vis = syn::Visibility::Inherited;
        }
    }
}

fn make_fields_private(fields: &mut syn::Fields) {
    for field in fields.iter_mut() {
        make_private(&mut field.vis);
    }
}

fn is_use_super(item: &syn::Item) -> bool {
    matches!(item, syn::Item::Use(u) if matches!(&u.tree, syn::UseTree::Path(p) if p.ident == "super"))
}

fn spliced_items(file: &RuntimeFile) -> Result<Vec<syn::Item>, String> {
    let parsed = syn::parse_file(&comments_to_markers(file.source))
        .map_err(|e| format!("{}: {e}", file.name))?;
    let mut items = parsed.items;
    items.retain(|item| !is_use_super(item));
    for item in &mut items {
        match item {
            syn::Item::Fn(f) => make_private(&mut f.vis),
            syn::Item::Const(c) => make_private(&mut c.vis),
            syn::Item::Struct(s) => {
                make_private(&mut s.vis);
                make_fields_private(&mut s.fields);
            }
            syn::Item::Enum(e) => make_private(&mut e.vis),
            syn::Item::Impl(i) => {
                for member in &mut i.items {
                    match member {
                        syn::ImplItem::Fn(f) => make_private(&mut f.vis),
                        syn::ImplItem::Const(c) => make_private(&mut c.vis),
                        _ => {}
                    }
                }
            }
            _ => {}
        }
    }
    Ok(items)
}

/// The items of `file` as the generated module holds them.
pub fn splice(file: &RuntimeFile) -> TokenStream {
    match spliced_items(file) {
        Ok(items) => quote!(#(#items)*),
        Err(error) => {
            SPLICE_ERROR.with(|e| {
                e.borrow_mut().get_or_insert(error);
            });
            TokenStream::new()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_runtime_file_splices() {
        for file in ALL {
            let items = spliced_items(file).unwrap_or_else(|e| panic!("{e}"));
            assert!(!items.is_empty(), "{}", file.name);
            let text = quote!(#(#items)*).to_string();
            assert!(!text.contains("pub (crate)"), "{}: {text}", file.name);
            assert!(!text.contains("use super"), "{}", file.name);
        }
        assert_eq!(take_splice_error(), None);
    }

    #[test]
    fn comments_become_markers_and_docs_stay() {
        let text =
            comments_to_markers("/// doc\nfn f() {\n    // a \"quoted\" ‖x‖\n    let x = 1;\n}\n");
        assert!(text.contains("/// doc"), "{text}");
        assert!(
            text.contains(&format!("    {COMMENT_MARKER}!(\"a \\\"quoted\\\" ‖x‖\");")),
            "{text}"
        );
    }
}

//! `controller!("robots/my_robot.yaml")` expands, in place, to the generated
//! controller module of that description: the same parse → validate → model
//! → emit pipeline as `cdpr generate` and `cdpr_codegen::compile`, so the
//! code is the same, byte for byte before formatting.
//!
//! ```
//! mod robot {
//!     cdpr_macros::controller!("../robots/planar4.yaml");
//! }
//! let mut controller = robot::Controller::new();
//! let at_rest = robot::Measurements {
//!     motor_positions: [0.0; robot::CABLES],
//!     motor_velocities: [0.0; robot::CABLES],
//!     tensions: robot::HOLD_TENSIONS,
//! };
//! let hold = [[0.0; robot::STATE_DIM]; robot::PREDICTION_HORIZON];
//! let out = controller.step(&at_rest, &hold);
//! assert_eq!(out.diagnostics.status, robot::StepStatus::Ok);
//! ```
//!
//! The path is relative to the invoking crate's manifest directory
//! (`CARGO_MANIFEST_DIR`). The expansion includes the description's bytes
//! with `include_bytes!`, so that the compiler tracks the file and an edit
//! rebuilds the crate. A bad description expands to one `compile_error!` per
//! problem, each `PATH:LINE:COL: <what is wrong>; <what is allowed>` (which
//! rustc shows as `error: PATH:LINE:COL: …`),
//! pointing at the macro's argument. The expansion needs `libm` as a
//! dependency of the invoking crate.

use proc_macro::TokenStream;
use proc_macro2::TokenStream as TokenStream2;
use quote::quote_spanned;
use std::path::PathBuf;
use syn::{parse_macro_input, LitStr};

/// The generated controller of the description at the given path (relative
/// to the crate's manifest directory). See the crate docs.
#[proc_macro]
pub fn controller(input: TokenStream) -> TokenStream {
    let literal = parse_macro_input!(input as LitStr);
    expand(&literal).into()
}

fn expand(literal: &LitStr) -> TokenStream2 {
    let span = literal.span();
    let shown = literal.value();
    let Some(manifest_dir) = std::env::var_os("CARGO_MANIFEST_DIR") else {
        return quote_spanned!(span=> compile_error!("controller!: CARGO_MANIFEST_DIR is not set; build with cargo"););
    };
    let path = PathBuf::from(manifest_dir).join(&shown);
    // Tracks the file: rustc rebuilds the crate when it changes.
    let tracked = path
        .to_str()
        .map(|p| quote_spanned!(span=> const _: &[u8] = include_bytes!(#p);));
    let generated = cdpr_codegen::read_description(&path, &shown)
        .map_err(cdpr_codegen::BuildError::Invalid)
        .and_then(|bytes| cdpr_codegen::generate_source(&shown, &bytes));
    match generated {
        Ok(source) => match source.parse::<TokenStream2>() {
            Ok(tokens) => quote_spanned!(span=> #tracked #tokens),
            Err(e) => {
                let message = format!("controller!: the generated code does not lex ({e}); this is a bug in cdpr-codegen");
                quote_spanned!(span=> compile_error!(#message);)
            }
        },
        Err(cdpr_codegen::BuildError::Invalid(diagnostics)) => {
            let errors = diagnostics.iter().map(|d| {
                // rustc prints `error: ` before it: not twice.
                let message = d.without_severity();
                quote_spanned!(span=> compile_error!(#message);)
            });
            quote_spanned!(span=> #tracked #(#errors)*)
        }
        Err(other) => {
            let message = format!(
                "controller!: {}",
                other.to_string().trim_start_matches("error: ")
            );
            quote_spanned!(span=> #tracked compile_error!(#message);)
        }
    }
}

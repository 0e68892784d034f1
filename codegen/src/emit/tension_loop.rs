//! Emits the cable-tension loop (section III-B, `cdpr_reference::tension_loop`).
//!
//! Robot-independent: written as ordinary Rust in
//! `codegen/src/runtime/tension_loop.rs` (tested there against the reference,
//! with and without corrections in flight) and spliced; a module without the
//! delay compensation calls it with an empty history.

use super::Ctx;
use proc_macro2::TokenStream;

/// How many past corrections the tension loop remembers (0: no compensation).
pub fn unseen_periods(ctx: &Ctx) -> usize {
    cdpr_reference::delay_compensation::tension_loop_weights(ctx.robot).len()
}

/// Emit `tension_loop`.
pub fn emit(_ctx: &Ctx) -> TokenStream {
    crate::runtime::splice(&crate::runtime::TENSION_LOOP)
}

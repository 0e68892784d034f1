//! Emits `Controller::set_tension_limits`: tension limits lowered at run
//! time, inside the described ones, refused when they cannot hold the
//! platform at its last pose (`cdpr_reference::tension_limits`, which states
//! the least-squares test and its tolerance).
//!
//! The test's m-variable box QP is solved by the controller's own solver,
//! which is sized for U (m·h_c variables): the problem is its first block,
//! the other blocks are decoupled (H = max diag(AᵀA) I, d = 0, so that ‖H‖∞
//! is the first block's) and warm-started on their lower bounds, where they
//! stay, so the first block's solution is the reference's.

//! Robot-independent: written as ordinary Rust in
//! `codegen/src/runtime/tension_limits.rs` (tested there on a point robot)
//! and spliced.

use super::Ctx;
use proc_macro2::TokenStream;

/// Emit `Controller::set_tension_limits` and its hold test (`TensionLimitsError` is `cdpr-types`').
pub fn emit(_ctx: &Ctx) -> TokenStream {
    crate::runtime::splice(&crate::runtime::TENSION_LIMITS)
}

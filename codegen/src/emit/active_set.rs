//! Emits the primal active-set solver of the box QP (eqs. 11-13), step for
//! step the method of `cdpr_reference::qp::active_set`: warm start from the
//! last active set with the projection of eq. 13, then add the blocking bound
//! or drop the most negative multiplier, until the KKT conditions hold or the
//! iteration cap is reached. Every iterate is feasible.
//!
//! The equality subproblem of each iteration is solved with `FreeFactor`
//! (see [`super::cholesky`]), which follows the working set by updates
//! instead of refactoring: the reference's iterates up to rounding (see
//! there for the one case that can differ), O(p²) work per iteration after
//! the first. The right-hand side only needs the fixed
//! columns of H, and ‖H‖∞ of the multipliers' tolerance is only summed
//! when the bound ‖H‖∞ ≤ QP_SIZE · max H_ii cannot decide (see the
//! runtime file: the decisions are the exact tolerance's).

//! Robot-independent: written as ordinary Rust in
//! `codegen/src/runtime/active_set.rs` (tested there against the reference)
//! and spliced.

use super::Ctx;
use proc_macro2::TokenStream;

/// Emit `solve_qp`, `solve_box_qp`, `QpWorkspace` and their solutions.
pub fn emit(_ctx: &Ctx) -> TokenStream {
    crate::runtime::splice(&crate::runtime::ACTIVE_SET)
}

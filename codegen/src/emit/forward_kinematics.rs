//! Emits forward kinematics: Gauss-Newton on the cable-length equations,
//! each step by QR least squares, with the reference's backtracking,
//! tolerance, iteration cap and consistency check
//! (`cdpr_reference::forward_kinematics`).

//!
//! Robot-independent: written as ordinary Rust in
//! `codegen/src/runtime/forward_kinematics.rs` (tested there on a point
//! robot) and spliced; the robot enters through the generated
//! `pose_geometry`, `length_jacobian`, `qr_factor` and `QrFactor::solve`.

use super::Ctx;
use proc_macro2::TokenStream;

/// Emit `forward_kinematics` and the small array helpers it uses.
pub fn emit(_ctx: &Ctx) -> TokenStream {
    let arrays = crate::runtime::splice(&crate::runtime::ARRAYS);
    let forward_kinematics = crate::runtime::splice(&crate::runtime::FORWARD_KINEMATICS);
    quote::quote!(#arrays #forward_kinematics)
}

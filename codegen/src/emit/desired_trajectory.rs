//! Emits the public helpers that build Y_d, the desired [pose; twist] over
//! the prediction horizon that `Controller::step` and `DriveLoop::cycle` take.
//!
//! A trajectory generator usually has poses and *pose rates* (ẋ of the
//! position and of the Euler angles ψ), while the state's velocity part is
//! the twist [ṗ; ω] with ω = S(ψ) ψ̇ (footnote 1; S is `angle_rate_map`). For
//! a planar robot the angle rate is the angular velocity and S = I. The
//! helpers are the same code for every robot of one motion; only the
//! conversion differs:
//!
//! * `twist_of_pose_rate` / `pose_rate_of_twist`: ω = S(ψ) ψ̇ and back;
//! * `reference_from_samples`: Y_d from h_p sampled poses and pose rates;
//! * `sample_reference`: Y_d of a trajectory given as a function of time;
//! * `hold_reference`: Y_d that holds one pose at rest;
//! * `min_jerk_reference`: Y_d along a minimum-jerk move between two poses,
//!   p(s) = p₀ + (p₁ − p₀)(10s³ − 15s⁴ + 6s⁵), s = t/T, at rest at both ends.

use super::Ctx;
use proc_macro2::TokenStream;
use quote::quote;

/// Emit the Y_d helpers.
pub fn emit(ctx: &Ctx) -> TokenStream {
    let (to_twist, to_rate) = if ctx.spatial() {
        (
            quote! {
                let s = angle_rate_map(pose);
                let mut twist = *rate;
                for (r, row) in s.iter().enumerate() {
                    twist[3 + r] = row[0] * rate[3] + row[1] * rate[4] + row[2] * rate[5];
                }
                twist
            },
            quote! {
                if !all_finite(pose) {
                    return None;
                }
                let s = angle_rate_inverse(pose)?;
                let mut rate = *twist;
                for (r, row) in s.iter().enumerate() {
                    rate[3 + r] = row[0] * twist[3] + row[1] * twist[4] + row[2] * twist[5];
                }
                Some(rate)
            },
        )
    } else {
        (
            quote! {
                let _ = pose;
                *rate
            },
            quote! {
                if !all_finite(pose) {
                    return None;
                }
                Some(*twist)
            },
        )
    };
    let conversions = quote! {
        /// The twist [ṗ; ω] of a pose moving at pose rate `rate` (ẋ of the
        /// position and of the angles): ω = S(ψ) ψ̇ (for a planar robot ω = θ̇).
        pub fn twist_of_pose_rate(pose: &[f64; DOF], rate: &[f64; DOF]) -> [f64; DOF] {
            #to_twist
        }

        /// The pose rate of a twist, ψ̇ = S(ψ)⁻¹ ω; None where S(ψ) is singular
        /// (pitch ±90°) or the pose is not finite.
        pub fn pose_rate_of_twist(pose: &[f64; DOF], twist: &[f64; DOF]) -> Option<[f64; DOF]> {
            #to_rate
        }
    };
    let helpers = crate::runtime::splice(&crate::runtime::REFERENCE);
    quote!(#conversions #helpers)
}

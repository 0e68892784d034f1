//! Emits the cable-tension loop (section III-B, `cdpr_reference::tension_loop`),
//! one straight-line block per cable.

use super::tokens::u;
use super::Ctx;
use proc_macro2::TokenStream;
use quote::quote;

/// Emit `tension_loop`.
pub fn emit(ctx: &Ctx) -> TokenStream {
    let (n, m) = (ctx.n, ctx.m);
    let cables = (0..m).map(|i| {
        let il = u(i);
        let ff = (0..n).map(|r| {
            let rl = u(r);
            quote!(w[#rl][#il] * twist[#rl])
        });
        quote! {
            let feed_forward = -(#(#ff)+*);
            let error = setpoints[#il] - measured[#il];
            integral[#il] = clamp(integral[#il] + error * DT, -TENSION_INTEGRAL_LIMIT, TENSION_INTEGRAL_LIMIT);
            let rate = feed_forward - TENSION_KP * error - TENSION_KI * integral[#il];
            commands[#il] = clamp(rate * MOTOR_RADIANS_PER_LENGTH, -MAX_MOTOR_VELOCITY, MAX_MOTOR_VELOCITY);
        }
    });
    quote! {
        /// Section III-B: l̇_cmd = −Wᵀ ẋ_MPC − k_p e − k_i ∫e (e = τ_d − τ, anti-windup
        /// on ∫e), turned into motor velocities q̇_d = l̇_cmd · G / r within ±MAX_MOTOR_VELOCITY.
        fn tension_loop(
            integral: &mut [f64; CABLES],
            setpoints: &[f64; CABLES],
            measured: &[f64; CABLES],
            w: &[[f64; CABLES]; DOF],
            twist: &[f64; DOF],
        ) -> [f64; CABLES] {
            let mut commands = [0.0; CABLES];
            #(#cables)*
            commands
        }
    }
}

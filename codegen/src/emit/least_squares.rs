//! Emits least squares by Householder QR for the m × n systems of forward
//! kinematics (∂l/∂x Δ ≈ −r) and of the twist (−Wᵀ ẋ ≈ l̇), unrolled.
//!
//! For each column k: v = a_k − α e_k with α = −sign(a_kk)‖a_k‖ (rows ≥ k),
//! every later column and b reflected by I − 2vvᵀ/vᵀv, R_kk = α. The system
//! is rank deficient when some |R_kk| ≤ 1e-12 · max |R_kk| (the reference's
//! rule); otherwise R x = (Qᵀb)₀..ₙ is solved by back substitution.
//!
//! Unrolled although it depends only on m and n: written once as loops
//! generic over both sizes (tried 2026-12-20, the same operations in the
//! same order), HRPCable's whole step took 58.7-60.1k instructions instead
//! of 52.0k (BENCHMARKS.md): the triangular loops (rows k+1.. of columns
//! k+1..) neither unroll nor vectorise, and forward kinematics solves one
//! of these systems per Gauss-Newton iteration.

use super::tokens::u;
use super::Ctx;
use proc_macro2::TokenStream;
use quote::quote;

/// Emit `least_squares`.
pub fn emit(ctx: &Ctx) -> TokenStream {
    let (n, m) = (ctx.n, ctx.m);
    let mut body = Vec::new();
    for k in 0..n {
        let kl = u(k);
        let col_sq = (k..m).map(|i| {
            let il = u(i);
            quote!(a[#il][#kl] * a[#il][#kl])
        });
        let below_sq = ((k + 1)..m).map(|i| {
            let il = u(i);
            quote!(+ a[#il][#kl] * a[#il][#kl])
        });
        let mut reflect = Vec::new();
        for j in (k + 1)..n {
            let jl = u(j);
            let dot = ((k + 1)..m).map(|i| {
                let il = u(i);
                quote!(+ a[#il][#kl] * a[#il][#jl])
            });
            let updates = ((k + 1)..m).map(|i| {
                let il = u(i);
                quote!(a[#il][#jl] -= s * a[#il][#kl];)
            });
            reflect.push(quote! {
                let s = (v_k * a[#kl][#jl] #(#dot)*) * scale;
                a[#kl][#jl] -= s * v_k;
                #(#updates)*
            });
        }
        let dot_b = ((k + 1)..m).map(|i| {
            let il = u(i);
            quote!(+ a[#il][#kl] * b[#il])
        });
        let updates_b = ((k + 1)..m).map(|i| {
            let il = u(i);
            quote!(b[#il] -= s * a[#il][#kl];)
        });
        body.push(quote! {
            let norm = libm::sqrt(#(#col_sq)+*);
            if !(norm > 0.0) {
                return None;
            }
            let alpha = if a[#kl][#kl] > 0.0 { -norm } else { norm };
            let v_k = a[#kl][#kl] - alpha;
            let vtv = v_k * v_k #(#below_sq)*;
            if vtv > 0.0 {
                let scale = 2.0 / vtv;
                #(#reflect)*
                let s = (v_k * b[#kl] #(#dot_b)*) * scale;
                b[#kl] -= s * v_k;
                #(#updates_b)*
            }
            r_diag[#kl] = alpha;
        });
    }
    let back = (0..n).rev().map(|k| {
        let kl = u(k);
        let prods = ((k + 1)..n).map(|j| {
            let jl = u(j);
            quote!(- a[#kl][#jl] * x[#jl])
        });
        quote!(x[#kl] = (b[#kl] #(#prods)*) / r_diag[#kl];)
    });
    quote! {
        /// argmin ‖a x − b‖ for the m × n matrix `a` (Householder QR); None when `a` is rank deficient.
        fn least_squares(mut a: [[f64; DOF]; CABLES], mut b: [f64; CABLES]) -> Option<[f64; DOF]> {
            let mut r_diag = [0.0; DOF];
            #(#body)*
            let largest = max_abs(&r_diag);
            if r_diag.iter().any(|v| !(libm::fabs(*v) > 1e-12 * largest)) {
                return None;
            }
            let mut x = [0.0; DOF];
            #(#back)*
            Some(x)
        }
    }
}

//! Emits least squares by Householder QR for the m × n systems of forward
//! kinematics (∂l/∂x Δ ≈ −r) and of the pose rates (∂l/∂x ṗ ≈ l̇, from which
//! the twist is ẋ = S_x ṗ), unrolled, as a factorisation (`qr_factor`) and
//! its solve (`QrFactor::solve`), so that one factorisation serves two
//! systems: the step factorises ∂l/∂x at the pose forward kinematics found,
//! solves it for the pose rates, and keeps it for the next step's first
//! Gauss-Newton iteration, which starts from that pose (1.1k instructions
//! per step on hrpcable).
//!
//! For each column k: v = a_k − α e_k with α = −sign(a_kk)‖a_k‖ (rows ≥ k),
//! every later column reflected by I − 2vvᵀ/vᵀv, R_kk = α; the solve
//! reflects b by the same reflectors in the same order (a reflector's vector
//! is final once its column is done, so b gets the operations of a
//! factorisation that reflects it along). The system is rank deficient when
//! some |R_kk| ≤ 1e-12 · max |R_kk| (the reference's rule); otherwise
//! R x = (Qᵀb)₀..ₙ is solved by back substitution.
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

/// Emit `QrFactor`, `qr_factor` and `QrFactor::solve`.
pub fn emit(ctx: &Ctx) -> TokenStream {
    let (n, m) = (ctx.n, ctx.m);
    let mut factor = Vec::new();
    let mut reflect_b = Vec::new();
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
        factor.push(quote! {
            let norm = libm::sqrt(#(#col_sq)+*);
            if !(norm > 0.0) {
                *out = None;
                return;
            }
            let alpha = if a[#kl][#kl] > 0.0 { -norm } else { norm };
            let v_k = a[#kl][#kl] - alpha;
            let vtv = v_k * v_k #(#below_sq)*;
            if vtv > 0.0 {
                let scale = 2.0 / vtv;
                #(#reflect)*
                v[#kl] = v_k;
                scales[#kl] = scale;
                reflected[#kl] = true;
            }
            r_diag[#kl] = alpha;
        });
        reflect_b.push(quote! {
            if self.reflected[#kl] {
                let (v_k, scale) = (self.v[#kl], self.scales[#kl]);
                let s = (v_k * b[#kl] #(#dot_b)*) * scale;
                b[#kl] -= s * v_k;
                #(#updates_b)*
            }
        });
    }
    let back = (0..n).rev().map(|k| {
        let kl = u(k);
        let prods = ((k + 1)..n).map(|j| {
            let jl = u(j);
            quote!(- a[#kl][#jl] * x[#jl])
        });
        quote!(x[#kl] = (b[#kl] #(#prods)*) / self.r_diag[#kl];)
    });
    quote! {
        /// The Householder QR of an m × n matrix (`qr_factor`): R above the
        /// diagonal of `a` and in `r_diag`; reflector k's vector below the diagonal
        /// of column k with its first entry in `v[k]`, and 2/vᵀv in `scales[k]`
        /// (no reflector where `reflected[k]` is false).
        #[derive(Clone, Copy, Debug)]
        struct QrFactor {
            a: [[f64; DOF]; CABLES],
            v: [f64; DOF],
            scales: [f64; DOF],
            reflected: [bool; DOF],
            r_diag: [f64; DOF],
        }

        /// The Householder QR of `a` into `out` (in place: the step keeps it in the
        /// controller), None when `a` is rank deficient.
        fn qr_factor(a: &[[f64; DOF]; CABLES], out: &mut Option<QrFactor>) {
            // Into the factorisation already there: building a new one and moving it in copied it twice.
            let factor = out.get_or_insert_with(|| QrFactor {
                a: [[0.0; DOF]; CABLES],
                v: [0.0; DOF],
                scales: [0.0; DOF],
                reflected: [false; DOF],
                r_diag: [0.0; DOF],
            });
            factor.a = *a;
            factor.reflected = [false; DOF];
            let QrFactor { a, v, scales, reflected, r_diag } = factor;
            #(#factor)*
            let largest = max_abs(r_diag);
            if r_diag.iter().any(|v| !(libm::fabs(*v) > 1e-12 * largest)) {
                *out = None;
            }
        }

        impl QrFactor {
            /// argmin ‖a x − b‖ for the factorised `a`.
            fn solve(&self, mut b: [f64; CABLES]) -> [f64; DOF] {
                let a = &self.a;
                #(#reflect_b)*
                let mut x = [0.0; DOF];
                #(#back)*
                x
            }
        }

    }
}

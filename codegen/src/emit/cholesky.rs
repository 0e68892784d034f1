//! Emits the Cholesky factorisation of the QP's free block and the two
//! triangular solves (the paper's appendix: H_F = L Lᵀ, L s = r, Lᵀ U = s).
//!
//! Which variables are free changes from iteration to iteration, so the
//! factorisation runs on H with the rows and columns of fixed variables
//! replaced by the identity: the free block's factor is embedded unchanged
//! (the extra terms are exact zeros) and one unrolled factorisation serves
//! every working set. A fixed variable's right-hand side is its bound, which
//! the solves return untouched.

use super::tokens::u;
use super::Ctx;
use proc_macro2::TokenStream;
use quote::quote;

/// Emit `factor_free_block`, `solve_factored` and `hessian_times`, fully
/// unrolled or as fixed-size loops (`Ctx::loops`).
pub fn emit(ctx: &Ctx) -> TokenStream {
    if ctx.loops {
        return emit_loops();
    }
    let nq = ctx.nq;
    let mut factor = Vec::new();
    for j in 0..nq {
        let jl = u(j);
        let squares = (0..j).map(|k| {
            let kl = u(k);
            quote!(- l[#jl][#kl] * l[#jl][#kl])
        });
        let pivot_index = j as u32;
        factor.push(quote! {
            let pivot = h[#jl][#jl] #(#squares)*;
            if free[#jl] && !(pivot > floor) {
                return Err(#pivot_index);
            }
            l[#jl][#jl] = libm::sqrt(pivot);
            inv[#jl] = 1.0 / l[#jl][#jl];
        });
        for i in (j + 1)..nq {
            let il = u(i);
            let products = (0..j).map(|k| {
                let kl = u(k);
                quote!(- l[#il][#kl] * l[#jl][#kl])
            });
            factor.push(quote!(l[#il][#jl] = (h[#il][#jl] #(#products)*) * inv[#jl];));
        }
    }
    let forward = (0..nq).map(|i| {
        let il = u(i);
        let products = (0..i).map(|k| {
            let kl = u(k);
            quote!(- l[#il][#kl] * s[#kl])
        });
        quote!(s[#il] = (s[#il] #(#products)*) * inv[#il];)
    });
    let backward = (0..nq).rev().map(|i| {
        let il = u(i);
        let products = ((i + 1)..nq).map(|k| {
            let kl = u(k);
            quote!(- l[#kl][#il] * s[#kl])
        });
        quote!(s[#il] = (s[#il] #(#products)*) * inv[#il];)
    });
    let products = (0..nq).map(|i| {
        let il = u(i);
        let terms = (0..nq).map(|k| {
            let kl = u(k);
            quote!(h[#il][#kl] * x[#kl])
        });
        quote!(#(#terms)+*)
    });
    quote! {
        /// Cholesky factorisation H_F = L Lᵀ of the free block (appendix, eq. 12),
        /// fixed rows and columns replaced by the identity. Returns L and 1/L_kk;
        /// Err(k) when free pivot k is not above 1e-14 · max_F H_kk.
        fn factor_free_block(
            hessian: &[[f64; QP_SIZE]; QP_SIZE],
            free: &[bool; QP_SIZE],
            l: &mut [[f64; QP_SIZE]; QP_SIZE],
            inv: &mut [f64; QP_SIZE],
        ) -> Result<(), u32> {
            let mut h = [[0.0; QP_SIZE]; QP_SIZE];
            let mut diag_max = 0.0f64;
            for (i, (row, source)) in h.iter_mut().zip(hessian.iter()).enumerate() {
                let free_i = free.get(i).copied().unwrap_or(false);
                for (j, (target, &value)) in row.iter_mut().zip(source.iter()).enumerate() {
                    let free_j = free.get(j).copied().unwrap_or(false);
                    *target = if free_i && free_j {
                        value
                    } else if i == j {
                        1.0
                    } else {
                        0.0
                    };
                    if i == j && free_i {
                        diag_max = diag_max.max(libm::fabs(value));
                    }
                }
            }
            let floor = 1e-14 * diag_max;
            #(#factor)*
            Ok(())
        }

        /// Solve L Lᵀ U = r: forward substitution L s = r, then back substitution Lᵀ U = s.
        fn solve_factored(l: &[[f64; QP_SIZE]; QP_SIZE], inv: &[f64; QP_SIZE], r: &[f64; QP_SIZE]) -> [f64; QP_SIZE] {
            let mut s = *r;
            #(#forward)*
            #(#backward)*
            s
        }

        /// H x.
        fn hessian_times(h: &[[f64; QP_SIZE]; QP_SIZE], x: &[f64; QP_SIZE]) -> [f64; QP_SIZE] {
            [#(#products),*]
        }
    }
}

/// The same three kernels as fixed-size loops over QP_SIZE: the same
/// arithmetic in the same order (so the same results), O(QP_SIZE) code
/// instead of O(QP_SIZE³), which the compiler vectorises and the
/// instruction cache holds.
fn emit_loops() -> TokenStream {
    quote! {
        /// Cholesky factorisation H_F = L Lᵀ of the free block (appendix, eq. 12),
        /// fixed rows and columns replaced by the identity, into `l` (lower
        /// triangle; the upper stays as it is) and `inv` = 1/L_kk;
        /// Err(k) when free pivot k is not above 1e-14 · max_F H_kk.
        fn factor_free_block(
            hessian: &[[f64; QP_SIZE]; QP_SIZE],
            free: &[bool; QP_SIZE],
            l: &mut [[f64; QP_SIZE]; QP_SIZE],
            inv: &mut [f64; QP_SIZE],
        ) -> Result<(), u32> {
            let mut diag_max = 0.0f64;
            for (i, row) in hessian.iter().enumerate() {
                if free[i] {
                    diag_max = diag_max.max(libm::fabs(row[i]));
                }
            }
            let floor = 1e-14 * diag_max;
            // The masked H, read in place: the free block, the identity elsewhere.
            let masked = |i: usize, j: usize| {
                match (free.get(i), free.get(j), hessian.get(i).and_then(|r| r.get(j))) {
                    (Some(true), Some(true), Some(&v)) => v,
                    _ if i == j => 1.0,
                    _ => 0.0,
                }
            };
            for j in 0..QP_SIZE {
                let (done, below) = l.split_at_mut(j + 1);
                let row_j = &mut done[j];
                let mut pivot = masked(j, j);
                for &v in row_j[..j].iter() {
                    pivot -= v * v;
                }
                if free[j] && !(pivot > floor) {
                    return Err(j as u32);
                }
                let diag = libm::sqrt(pivot);
                row_j[j] = diag;
                let inv_j = 1.0 / diag;
                inv[j] = inv_j;
                for (offset, row_i) in below.iter_mut().enumerate() {
                    let i = j + 1 + offset;
                    let mut v = masked(i, j);
                    for (a, b) in row_i[..j].iter().zip(row_j[..j].iter()) {
                        v -= a * b;
                    }
                    row_i[j] = v * inv_j;
                }
            }
            Ok(())
        }

        /// Solve L Lᵀ U = r: forward substitution L s = r, then back substitution Lᵀ U = s.
        fn solve_factored(l: &[[f64; QP_SIZE]; QP_SIZE], inv: &[f64; QP_SIZE], r: &[f64; QP_SIZE]) -> [f64; QP_SIZE] {
            let mut s = *r;
            for i in 0..QP_SIZE {
                let mut v = s[i];
                for (a, b) in l[i][..i].iter().zip(s[..i].iter()) {
                    v -= a * b;
                }
                s[i] = v * inv[i];
            }
            for i in (0..QP_SIZE).rev() {
                let mut v = s[i];
                for k in (i + 1)..QP_SIZE {
                    v -= l[k][i] * s[k];
                }
                s[i] = v * inv[i];
            }
            s
        }

        /// H x.
        fn hessian_times(h: &[[f64; QP_SIZE]; QP_SIZE], x: &[f64; QP_SIZE]) -> [f64; QP_SIZE] {
            let mut out = [0.0; QP_SIZE];
            for (o, row) in out.iter_mut().zip(h.iter()) {
                let mut v = 0.0;
                for (a, b) in row.iter().zip(x.iter()) {
                    v += a * b;
                }
                *o = v;
            }
            out
        }
    }
}

//! Emits the factor of the QP's free block that the active set iterates
//! on, `FreeFactor` (the paper's appendix: H_F = L Lᵀ, L s = r, Lᵀ U = s).
//!
//! Which variables are free changes from iteration to iteration;
//! `FreeFactor::sync` brings the factor to the working set of the
//! iteration and `FreeFactor::solve` returns H_FF⁻¹ r_F. Two forms:
//!
//! * **Unrolled** (small QPs): H with the rows and columns of fixed
//!   variables replaced by the identity is factored by one straight-line
//!   factorisation whenever the free set changes: the free block's factor is
//!   embedded unchanged (the extra terms are exact zeros) and one unrolled
//!   factorisation serves every working set.
//! * **Loops** (larger QPs): the free variables are gathered, in the order
//!   `order`, and factored once per QP by a right-looking Cholesky, four
//!   columns per pass: the pass's panel row by row (a row's four entries are
//!   contiguous, where a column of the row-major L is strided), then the
//!   trailing update (rank 4, row by row: contiguous, so it vectorises); every entry takes its terms
//!   in the order of the unrolled row-by-row factorisation. The
//!   factor then follows the working set by O(p²) updates instead of an
//!   O(p³) refactorisation:
//!
//!   - a variable **joins** the free set as the last row: its row of L
//!     solves L_F l = H_{F,i} (the solves' forward substitution), its pivot is
//!     H_ii − ‖l‖², which must exceed the floor; if it does not, or if a
//!     pivot already in the factor falls below a floor raised by the new
//!     variable's H_ii, the free block is refactored in index order, which
//!     decides (and names the failing pivot) as the reference does;
//!   - a variable **leaves** from position k: rows below k move up one and
//!     lose column k, w; the trailing block T then satisfies
//!     T' T'ᵀ = T Tᵀ + w wᵀ, a rank-one *update* (never a downdate, so it
//!     cannot fail), done by the rotations
//!     r = √(T_jj² + w_j²), c = r/T_jj, s = w_j/T_jj,
//!     T_ij ← (T_ij + s w_i)·(T_jj/r), w_i ← c w_i − s T_ij
//!     (one division per column, 1/r: 1/T_jj is kept beside T_jj; none per entry);
//!   - the solve after a join starts from the last forward substitution
//!     y = L_F⁻¹ r_F: the right-hand side only changed by H_{F,i} x_i (i
//!     left the fixed set at x_i), and the joined row l solves
//!     L_F l = H_{F,i}, so y ← y + x_i l, and the new last entry is
//!     (r_i − l·y)/L_kk (`FreeFactor::solve_after_join`; any leave or
//!     refactor since the last solve makes it solve afresh).
//!
//! Pivots must exceed 1e-14 · max_F |H_kk| (the reference's floor). The
//! decisions are the reference's except in one case: pivots depend on the
//! order of the variables in the factor, so a free block whose pivots all
//! pass in the factor's order can have one within rounding of the floor in
//! index order (H_FF conditioned near 1e14); there the reference stops with
//! NumericalFailure and this factor goes on. Reciprocals replace the
//! reference's divisions, as in the unrolled form.

use super::tokens::u;
use super::Ctx;
use proc_macro2::TokenStream;
use quote::quote;

/// Emit `FreeFactor`: fully unrolled or as fixed-size loops (`Ctx::loops`).
pub fn emit(ctx: &Ctx) -> TokenStream {
    if ctx.loops {
        return emit_loops();
    }
    let factor = unrolled_factorisation(ctx.nq);
    let solve = unrolled_substitutions(ctx.nq);
    let free_factor = unrolled_free_factor();
    quote! {
        #factor
        #solve
        #free_factor
    }
}

/// `factor_free_block`: the row-by-row Cholesky of the QP_SIZE × QP_SIZE
/// Hessian with the fixed rows and columns replaced by the identity, every
/// entry's terms written out.
fn unrolled_factorisation(nq: usize) -> TokenStream {
    let mut factor = Vec::new();
    for j in 0..nq {
        let jl = u(j);
        let squares = (0..j).map(|k| {
            let kl = u(k);
            quote!(- l[#jl][#kl] * l[#jl][#kl])
        });
        let pivot_index = proc_macro2::Literal::u32_unsuffixed(j as u32);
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
                        diag_max = larger(diag_max, libm::fabs(value));
                    }
                }
            }
            let floor = 1e-14 * diag_max;
            #(#factor)*
            Ok(())
        }

    }
}

/// `solve_factored`: L s = r then Lᵀ U = s, unrolled.
fn unrolled_substitutions(nq: usize) -> TokenStream {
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
    quote! {
        /// Solve L Lᵀ U = r: forward substitution L s = r, then back substitution Lᵀ U = s.
        fn solve_factored(l: &[[f64; QP_SIZE]; QP_SIZE], inv: &[f64; QP_SIZE], r: &[f64; QP_SIZE]) -> [f64; QP_SIZE] {
            let mut s = *r;
            #(#forward)*
            #(#backward)*
            s
        }

    }
}

/// `FreeFactor` over the unrolled factorisation: refactored whenever the
/// free set changes, the same for every robot.
fn unrolled_free_factor() -> TokenStream {
    quote! {
        /// The factor of H_FF for the free set it was last brought to.
        struct FreeFactor {
            l: [[f64; QP_SIZE]; QP_SIZE],
            inv: [f64; QP_SIZE],
            free: [bool; QP_SIZE],
            valid: bool,
        }

        impl FreeFactor {
            /// No factor yet.
            fn new() -> Self {
                FreeFactor {
                    l: [[0.0; QP_SIZE]; QP_SIZE],
                    inv: [0.0; QP_SIZE],
                    free: [false; QP_SIZE],
                    valid: false,
                }
            }

            /// Factor H_FF for `free` unless that is the set already factored.
            fn sync(&mut self, hessian: &[[f64; QP_SIZE]; QP_SIZE], free: &[bool; QP_SIZE]) -> Result<(), u32> {
                if self.valid && self.free == *free {
                    return Ok(());
                }
                self.valid = false;
                factor_free_block(hessian, free, &mut self.l, &mut self.inv)?;
                self.free = *free;
                self.valid = true;
                Ok(())
            }

            /// r_F ← H_FF⁻¹ r_F in place; the fixed entries of r are left as they are.
            fn solve(&self, r: &mut [f64; QP_SIZE]) {
                *r = solve_factored(&self.l, &self.inv, r);
            }

            /// The unrolled factor is redone for every free set, so no forward substitution carries over: the caller solves afresh.
            fn solve_after_join(
                &mut self,
                _hessian: &[[f64; QP_SIZE]; QP_SIZE],
                _gradient: &[f64; QP_SIZE],
                _x: &[f64; QP_SIZE],
                _joined: usize,
                _r: &mut [f64; QP_SIZE],
            ) -> bool {
                false
            }
        }

        /// The QP solver's scratch between solves: none in the unrolled form, whose factor is a local of each solve (its entries, at constant indices, can then stay in registers: kept in the controller, gantry8 took 7 % more instructions per QP).
        #[derive(Clone, Copy, Debug, PartialEq)]
        struct QpScratch;

        impl QpScratch {
            const fn new() -> Self {
                QpScratch
            }
        }

        /// The box QP by the active-set method (`solve_qp_in`), with a factor local to this solve.
        fn solve_qp(
            _scratch: &mut QpScratch,
            h: &[[f64; QP_SIZE]; QP_SIZE],
            d: &[f64; QP_SIZE],
            warm: &[Bound; QP_SIZE],
            lower: f64,
            upper: f64,
        ) -> QpSolution {
            let mut factor = FreeFactor::new();
            solve_qp_in(&mut factor, h, d, warm, lower, upper)
        }
    }
}

/// `FreeFactor` as fixed-size loops over the gathered free block, updated
/// when the working set changes: robot-independent, so written as ordinary
/// Rust in `codegen/src/runtime/free_factor.rs` and spliced.
fn emit_loops() -> TokenStream {
    crate::runtime::splice(&crate::runtime::FREE_FACTOR)
}

//! Emits the primal active-set solver of the box QP (eqs. 11-13), step for
//! step the method of `cdpr_reference::qp::active_set`: warm start from the
//! last active set with the projection of eq. 13, then add the blocking bound
//! or drop the most negative multiplier, until the KKT conditions hold or the
//! iteration cap is reached. Every iterate is feasible.

use super::Ctx;
use proc_macro2::TokenStream;
use quote::quote;

/// Emit `solve_qp`.
pub fn emit(_ctx: &Ctx) -> TokenStream {
    quote! {
        /// What [`solve_box_qp`] returns.
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct BoxQpSolution {
            /// U*.
            pub x: [f64; QP_SIZE],
            /// Its active set.
            pub active_set: [Bound; QP_SIZE],
            /// Active-set iterations.
            pub iterations: u32,
            /// How the solve ended.
            pub status: QpStatus,
        }

        /// The QP of eq. 11 alone, as the step solves it: min ½ Uᵀ H U + dᵀ U
        /// s.t. TENSION_MIN ≤ U ≤ TENSION_MAX, warm-started from `warm`, at most
        /// QP_MAX_ITERATIONS iterations (for benchmarks and tests; `step` builds H and d itself).
        pub fn solve_box_qp(
            hessian: &[[f64; QP_SIZE]; QP_SIZE],
            gradient: &[f64; QP_SIZE],
            warm: &[Bound; QP_SIZE],
        ) -> BoxQpSolution {
            let qp = Prediction {
                hessian: *hessian,
                gradient: *gradient,
                b_v: [[0.0; CABLES]; DOF],
                free_velocity: [0.0; DOF],
            };
            let s = solve_qp(&qp, warm);
            BoxQpSolution { x: s.x, active_set: s.active_set, iterations: s.iterations, status: s.status }
        }

        /// A QP solution.
        #[derive(Clone, Copy)]
        struct QpSolution {
            x: [f64; QP_SIZE],
            active_set: [Bound; QP_SIZE],
            iterations: u32,
            status: QpStatus,
        }

        /// min ½ Uᵀ H U + dᵀ U s.t. τ_min ≤ U ≤ τ_max by the primal active-set method,
        /// starting from `warm` (the last active set).
        fn solve_qp(qp: &Prediction, warm: &[Bound; QP_SIZE]) -> QpSolution {
            let h = &qp.hessian;
            let d = &qp.gradient;
            let mut working = *warm;
            let mut x = [0.0; QP_SIZE];
            for (xi, wi) in x.iter_mut().zip(working.iter()) {
                *xi = match wi {
                    Bound::Lower => TENSION_MIN,
                    Bound::Upper => TENSION_MAX,
                    Bound::Free => TENSION_MIN.max(0.0).min(TENSION_MAX),
                };
            }
            let h_norm = h
                .iter()
                .map(|row| row.iter().fold(0.0, |acc, v| acc + libm::fabs(*v)))
                .fold(0.0f64, f64::max);
            let d_norm = d.iter().fold(0.0f64, |acc, v| acc.max(libm::fabs(*v)));
            let mut first = true;
            let mut iterations = 0u32;
            // The factor's storage, reused by every iteration's factorisation.
            let mut l = [[0.0; QP_SIZE]; QP_SIZE];
            let mut inv = [0.0; QP_SIZE];
            let status = loop {
                if iterations >= QP_MAX_ITERATIONS {
                    break QpStatus::IterationLimit;
                }
                iterations += 1;
                let mut free = [false; QP_SIZE];
                for (f, w) in free.iter_mut().zip(working.iter()) {
                    *f = *w == Bound::Free;
                }
                __cdpr_comment!("Right-hand side of eq. 12: −d_F − H_{F,A} U_A; fixed rows keep their bound.");
                let mut fixed_x = [0.0; QP_SIZE];
                for ((fx, &xi), &fi) in fixed_x.iter_mut().zip(x.iter()).zip(free.iter()) {
                    *fx = if fi { 0.0 } else { xi };
                }
                let coupling = hessian_times(h, &fixed_x);
                let mut rhs = [0.0; QP_SIZE];
                for ((r, (&di, &ci)), (&fi, &xi)) in rhs
                    .iter_mut()
                    .zip(d.iter().zip(coupling.iter()))
                    .zip(free.iter().zip(x.iter()))
                {
                    *r = if fi { -di - ci } else { xi };
                }
                if let Err(pivot) = factor_free_block(h, &free, &mut l, &mut inv) {
                    break QpStatus::NumericalFailure { pivot };
                }
                let target = solve_factored(&l, &inv, &rhs);
                if first {
                    __cdpr_comment!("Warm start: project the subproblem's optimum onto the box (eq. 13).");
                    first = false;
                    let mut clamped = false;
                    for (((xi, wi), &ti), &fi) in x
                        .iter_mut()
                        .zip(working.iter_mut())
                        .zip(target.iter())
                        .zip(free.iter())
                    {
                        if !fi {
                            continue;
                        }
                        if ti < TENSION_MIN {
                            *xi = TENSION_MIN;
                            *wi = Bound::Lower;
                            clamped = true;
                        } else if ti > TENSION_MAX {
                            *xi = TENSION_MAX;
                            *wi = Bound::Upper;
                            clamped = true;
                        } else {
                            *xi = ti;
                        }
                    }
                    if clamped {
                        continue;
                    }
                } else {
                    __cdpr_comment!("Add: step towards the subproblem's optimum until a bound blocks.");
                    let mut alpha = 1.0;
                    let mut blocking: Option<(usize, Bound)> = None;
                    for (i, ((&xi, &ti), &fi)) in x.iter().zip(target.iter()).zip(free.iter()).enumerate() {
                        if !fi {
                            continue;
                        }
                        let p = ti - xi;
                        if p < 0.0 && ti < TENSION_MIN {
                            let a = (TENSION_MIN - xi) / p;
                            if a < alpha {
                                alpha = a;
                                blocking = Some((i, Bound::Lower));
                            }
                        } else if p > 0.0 && ti > TENSION_MAX {
                            let a = (TENSION_MAX - xi) / p;
                            if a < alpha {
                                alpha = a;
                                blocking = Some((i, Bound::Upper));
                            }
                        }
                    }
                    for ((xi, &ti), &fi) in x.iter_mut().zip(target.iter()).zip(free.iter()) {
                        if fi {
                            *xi = clamp(*xi + alpha * (ti - *xi), TENSION_MIN, TENSION_MAX);
                        }
                    }
                    if let Some((i, bound)) = blocking {
                        if let (Some(xi), Some(wi)) = (x.get_mut(i), working.get_mut(i)) {
                            *xi = if bound == Bound::Lower { TENSION_MIN } else { TENSION_MAX };
                            *wi = bound;
                        }
                        continue;
                    }
                }
                __cdpr_comment!("Drop: the multipliers of the working set, λ = ±(H U + d).");
                let hx = hessian_times(h, &x);
                let x_norm = x.iter().fold(0.0f64, |acc, v| acc.max(libm::fabs(*v)));
                let tol = 1e-10 * d_norm.max(h_norm * x_norm).max(1.0);
                let mut worst: Option<(usize, f64)> = None;
                for (i, ((&hxi, &di), &wi)) in hx.iter().zip(d.iter()).zip(working.iter()).enumerate() {
                    let g = hxi + di;
                    let lambda = match wi {
                        Bound::Free => continue,
                        Bound::Lower => g,
                        Bound::Upper => -g,
                    };
                    if lambda < -tol && worst.is_none_or(|(_, w)| lambda < w) {
                        worst = Some((i, lambda));
                    }
                }
                match worst {
                    None => break QpStatus::Optimal,
                    Some((i, _)) => {
                        if let Some(wi) = working.get_mut(i) {
                            *wi = Bound::Free;
                        }
                    }
                }
            };
            QpSolution { x, active_set: working, iterations, status }
        }
    }
}

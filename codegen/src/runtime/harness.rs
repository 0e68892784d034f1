//! The runtime files compiled as modules of this crate, against stand-ins
//! for what a generated module defines around them, at two sizes (one QP
//! variable, the edge of every loop, and seven), and tested here: the QP
//! solver against the reference's active-set method and the KKT conditions,
//! the factor's updates against a fresh factorisation.

/// What a generated module defines around the runtime files, at QP size `$size`.
macro_rules! stand_ins {
    ($size:expr) => {
        pub const QP_SIZE: usize = $size;
        pub const CABLES: usize = 1;
        pub const DOF: usize = 1;
        pub const QP_MAX_ITERATIONS: u32 = 200;
        pub const TENSION_MIN: f64 = 10.0;
        pub const TENSION_MAX: f64 = 200.0;
        pub const CABLE_COMPLIANCE: f64 = 1e-5;
    };
}
use stand_ins;

/// Loads runtime files as modules of the harness module it is invoked in,
/// their items re-exported, with the lints the generated module allows on
/// its `mod generated_controller` (`emit::emit`); the same files load once per harness on purpose.
macro_rules! runtime {
    ($($name:ident = $file:literal),* $(,)?) => {
        // The size-free types, as a module that shares them re-exports them.
        pub(crate) use cdpr_types::*;
        $(
            #[allow(clippy::all, clippy::pedantic, clippy::nursery, clippy::duplicate_mod)]
            #[path = $file]
            mod $name;
            pub(crate) use $name::*;
        )*
    };
}
use runtime;

#[allow(dead_code)]
mod drives;
#[allow(dead_code)]
mod eighteen;
#[allow(dead_code)]
mod one;
#[allow(dead_code)]
mod point;
#[allow(dead_code)]
mod seven;

#[cfg(test)]
mod tension_loop_tests;

#[cfg(test)]
mod tests {
    use cdpr_reference::qp::{active_set, BoxQp};
    use nalgebra::{DMatrix, DVector};

    /// A deterministic generator (xorshift), so failures reproduce.
    pub(super) struct Rng(pub(super) u64);
    impl Rng {
        pub(super) fn next(&mut self) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// H = AᵀA + εI (condition up to ~1e6) and d pushing some variables past each bound.
    fn random_qp<const N: usize>(rng: &mut Rng) -> ([[f64; N]; N], [f64; N]) {
        let mut a = [[0.0; N]; N];
        for row in &mut a {
            for v in row.iter_mut() {
                *v = 2.0 * rng.next() - 1.0;
            }
        }
        let eps = 10f64.powf(-6.0 * rng.next());
        let mut h = [[0.0; N]; N];
        for i in 0..N {
            for j in 0..N {
                h[i][j] =
                    (0..N).map(|k| a[k][i] * a[k][j]).sum::<f64>() + if i == j { eps } else { 0.0 };
            }
        }
        let d =
            std::array::from_fn(|_| 400.0 * (2.0 * rng.next() - 1.0) * (1.0 + 10.0 * rng.next()));
        (h, d)
    }

    fn reference_qp<const N: usize>(h: &[[f64; N]; N], d: &[f64; N]) -> BoxQp {
        BoxQp {
            hessian: DMatrix::from_fn(N, N, |i, j| h[i][j]),
            gradient: DVector::from_column_slice(d),
            lower: DVector::from_element(N, 10.0),
            upper: DVector::from_element(N, 200.0),
        }
    }

    macro_rules! solver_tests {
        ($module:ident, $test:ident) => {
            #[test]
            fn $test() {
                use super::$module::{solve_qp, Bound, QpScratch, QpStatus, QP_SIZE};
                let mut rng = Rng(0x9e37_79b9_7f4a_7c15 ^ QP_SIZE as u64);
                let mut active_seen = 0;
                for case in 0..400 {
                    let (h, d) = random_qp::<QP_SIZE>(&mut rng);
                    let warm: [Bound; QP_SIZE] =
                        std::array::from_fn(|_| match (rng.next() * 3.0) as u32 {
                            0 => Bound::Free,
                            1 => Bound::Lower,
                            _ => Bound::Upper,
                        });
                    let ours = solve_qp(&mut QpScratch::new(), &h, &d, &warm, 10.0, 200.0);
                    let qp = reference_qp(&h, &d);
                    let theirs = active_set::solve(&qp, Some(&warm), 200);
                    assert_eq!(ours.status, QpStatus::Optimal, "case {case}");
                    assert_eq!(theirs.status, QpStatus::Optimal, "case {case}");
                    let x = DVector::from_column_slice(&ours.x);
                    assert!(
                        qp.kkt_residual(&x) < 1e-9,
                        "case {case}: KKT {}",
                        qp.kkt_residual(&x)
                    );
                    for (a, b) in ours.x.iter().zip(theirs.x.iter()) {
                        assert!(
                            (a - b).abs() <= 1e-7 * (1.0 + b.abs()),
                            "case {case}: {a} vs {b}"
                        );
                    }
                    assert!(
                        ours.x.iter().all(|v| (10.0..=200.0).contains(v)),
                        "case {case}"
                    );
                    active_seen += ours
                        .active_set
                        .iter()
                        .filter(|b| **b != Bound::Free)
                        .count();
                }
                assert!(active_seen > 0, "the cases never reach a bound");
            }
        };
    }

    solver_tests!(one, one_variable_solves_match_the_reference);
    solver_tests!(seven, seven_variable_solves_match_the_reference);
    solver_tests!(eighteen, eighteen_variable_solves_match_the_reference);

    /// A bound held by a multiplier far above rounding but small against
    /// the QP's scale, in a direction of little curvature (cable_robot_simulator's
    /// recorded QPs have such: H's eigenvalues 3.5e-5 to 0.99, a multiplier
    /// of −6.4e-7 at a scale of 6.5e3): the variable must leave, or U stays
    /// |λ|/h = 1e-4 from the optimum. Both solvers, from the warm start that
    /// holds it, end at the optimum to rounding.
    #[test]
    fn a_weakly_held_bound_leaves() {
        use super::seven::{solve_qp, Bound, QpScratch, QpStatus, QP_SIZE};
        let soft = 3.5e-5;
        let mut h = [[0.0; QP_SIZE]; QP_SIZE];
        for (i, row) in h.iter_mut().enumerate() {
            row[i] = if i == QP_SIZE - 1 { soft } else { 1.0 };
        }
        // The optimum: 100 N everywhere but the soft variable, 1e-4 N above its lower bound.
        let optimum: [f64; QP_SIZE] =
            std::array::from_fn(|i| if i == QP_SIZE - 1 { 10.0 + 1e-4 } else { 100.0 });
        let d: [f64; QP_SIZE] = std::array::from_fn(|i| -h[i][i] * optimum[i]);
        let mut warm = [Bound::Free; QP_SIZE];
        warm[QP_SIZE - 1] = Bound::Lower;
        // Its multiplier there, −3.5e-9, is above the tolerance of 1e-10 · scale (2e-8) and below 1e-13 · scale.
        let ours = solve_qp(&mut QpScratch::new(), &h, &d, &warm, 10.0, 200.0);
        let qp = reference_qp(&h, &d);
        let theirs = active_set::solve(&qp, Some(&warm), 200);
        assert_eq!(ours.status, QpStatus::Optimal);
        assert_eq!(theirs.status, QpStatus::Optimal);
        for (i, &want) in optimum.iter().enumerate() {
            let (a, b) = (ours.x[i], theirs.x[i]);
            assert!((a - want).abs() < 1e-9, "generated {i}: {a} vs {want}");
            assert!((b - want).abs() < 1e-9, "reference {i}: {b} vs {want}");
        }
        assert_eq!(ours.active_set, [Bound::Free; QP_SIZE]);
    }

    /// The gap a capped solve states is a true bound: at points all over
    /// the box, f(U) − f(U*) ≤ gap(U) and ½ μ ‖U − U*‖² ≤ gap(U) (μ the
    /// smallest eigenvalue of H), it vanishes at the optimum, and a point that
    /// is not finite has no bound.
    #[test]
    fn the_stated_gap_bounds_cost_and_distance_to_the_optimum() {
        use super::seven::{optimality_gap, solve_qp, Bound, QpScratch, QpStatus, QP_SIZE};
        let mut rng = Rng(0x6a09_e667_f3bc_c908);
        let f = |h: &[[f64; QP_SIZE]; QP_SIZE], d: &[f64; QP_SIZE], u: &[f64; QP_SIZE]| {
            (0..QP_SIZE)
                .map(|i| u[i] * (0.5 * (0..QP_SIZE).map(|j| h[i][j] * u[j]).sum::<f64>() + d[i]))
                .sum::<f64>()
        };
        let (mut tight, mut points) = (0usize, 0usize);
        for case in 0..200 {
            let (h, d) = random_qp::<QP_SIZE>(&mut rng);
            let best = solve_qp(
                &mut QpScratch::new(),
                &h,
                &d,
                &[Bound::Free; QP_SIZE],
                10.0,
                200.0,
            );
            assert_eq!(best.status, QpStatus::Optimal, "case {case}");
            let scale = 1.0 + f(&h, &d, &best.x).abs();
            let at_optimum = optimality_gap(&h, &d, &best.x, 10.0, 200.0);
            assert!(
                at_optimum <= 1e-8 * scale,
                "case {case}: gap {at_optimum:e} at U*"
            );
            let mu =
                nalgebra::SymmetricEigen::new(DMatrix::from_fn(QP_SIZE, QP_SIZE, |i, j| h[i][j]))
                    .eigenvalues
                    .min();
            for _ in 0..20 {
                // Anywhere in the box, and on the segment towards U*, where the bound is tighter.
                let far: [f64; QP_SIZE] = std::array::from_fn(|_| 10.0 + 190.0 * rng.next());
                let t = rng.next();
                let near: [f64; QP_SIZE] =
                    std::array::from_fn(|i| best.x[i] + t * (far[i] - best.x[i]));
                for u in [far, near] {
                    let gap = optimality_gap(&h, &d, &u, 10.0, 200.0);
                    let above = f(&h, &d, &u) - f(&h, &d, &best.x);
                    assert!(
                        above <= gap + 1e-9 * scale,
                        "case {case}: f(U) − f* = {above:e} > gap {gap:e}"
                    );
                    let distance: f64 = u
                        .iter()
                        .zip(best.x.iter())
                        .map(|(a, b)| (a - b) * (a - b))
                        .sum();
                    assert!(
                        0.5 * mu * distance <= gap + 1e-9 * scale,
                        "case {case}: ½μ‖U − U*‖² above the gap"
                    );
                    tight += usize::from(gap <= 4.0 * above.max(1e-300));
                    points += 1;
                }
            }
        }
        // A bound is only useful if it is not vacuous: within 4× of the true excess at some of the points.
        assert!(
            tight * 20 > points,
            "the gap is within 4× of f(U) − f* at only {tight} of {points} points"
        );
        let (h, d) = random_qp::<QP_SIZE>(&mut rng);
        let mut u = [50.0; QP_SIZE];
        u[3] = f64::NAN;
        assert_eq!(optimality_gap(&h, &d, &u, 10.0, 200.0), f64::INFINITY);
    }

    /// The factor's tests at a QP size below and one at or above
    /// `PAIRED_ROWS_FROM` (one and two rows per pass of the triangular solves), each in
    /// its own module of the size.
    macro_rules! factor_tests {
        ($harness:ident, $module:ident) => {
            mod $module {
                use super::*;

                /// The factor, synced to a random walk of free sets (joins and leaves one
                /// at a time, and jumps), solves H_FF x = r_F as a fresh dense solve does.
                #[test]
                fn factor_updates_match_a_fresh_solve() {
                    use super::super::$harness::{FreeFactor, QP_SIZE};
                    let mut rng = Rng(42);
                    for _ in 0..50 {
                        let (h, _) = random_qp::<QP_SIZE>(&mut rng);
                        let mut factor = FreeFactor::new();
                        let mut free = [true; QP_SIZE];
                        for step in 0..30 {
                            if step % 7 == 6 {
                                free = std::array::from_fn(|_| rng.next() < 0.6);
                            } else {
                                let i = (rng.next() * QP_SIZE as f64) as usize % QP_SIZE;
                                free[i] = !free[i];
                            }
                            factor.sync(&h, &free).expect("positive definite");
                            let r: [f64; QP_SIZE] = std::array::from_fn(|_| rng.next() - 0.5);
                            let mut x = r;
                            factor.solve(&mut x);
                            let index: Vec<usize> = (0..QP_SIZE).filter(|&i| free[i]).collect();
                            // Fixed entries keep their right-hand side.
                            for i in (0..QP_SIZE).filter(|&i| !free[i]) {
                                assert_eq!(x[i], r[i]);
                            }
                            if index.is_empty() {
                                continue;
                            }
                            let hff = DMatrix::from_fn(index.len(), index.len(), |a, b| {
                                h[index[a]][index[b]]
                            });
                            let rf =
                                DVector::from_iterator(index.len(), index.iter().map(|&i| r[i]));
                            let expected = hff.lu().solve(&rf).expect("nonsingular");
                            for (k, &i) in index.iter().enumerate() {
                                let scale = expected.amax().max(1.0);
                                assert!(
                                    (x[i] - expected[k]).abs() <= 1e-6 * scale,
                                    "{} vs {}",
                                    x[i],
                                    expected[k]
                                );
                            }
                        }
                    }
                }

                /// A fresh factorisation (four columns per pass, any width of the last
                /// pass) sums every entry's terms in the order of the textbook
                /// row-by-row factorisation, so its solve is bit for bit that of
                /// l_ij = (h_ij − Σ_{k<j} l_ik l_jk) / l_jj (times 1/l_jj, as the
                /// factor stores it), on every free block of 1 to QP_SIZE variables.
                #[test]
                // Index loops: the textbook's formulas, written as they read.
                #[allow(clippy::needless_range_loop)]
                fn the_factorisation_sums_in_the_row_by_row_order() {
                    use super::super::$harness::{FreeFactor, QP_SIZE};
                    let mut rng = Rng(7);
                    for case in 0..200 {
                        let (h, _) = random_qp::<QP_SIZE>(&mut rng);
                        let mut free: [bool; QP_SIZE] = std::array::from_fn(|_| rng.next() < 0.7);
                        if case < QP_SIZE {
                            free = std::array::from_fn(|i| i <= case);
                        }
                        let index: Vec<usize> = (0..QP_SIZE).filter(|&i| free[i]).collect();
                        let p = index.len();
                        let mut l = vec![vec![0.0f64; p]; p];
                        let mut inv = vec![0.0f64; p];
                        for j in 0..p {
                            for i in j..p {
                                let mut v = h[index[i]][index[j]];
                                for k in 0..j {
                                    v -= l[i][k] * l[j][k];
                                }
                                l[i][j] = if i == j { v.sqrt() } else { v * inv[j] };
                                if i == j {
                                    inv[j] = 1.0 / l[j][j];
                                }
                            }
                        }
                        let r: [f64; QP_SIZE] = std::array::from_fn(|_| rng.next() - 0.5);
                        let mut s: Vec<f64> = index.iter().map(|&i| r[i]).collect();
                        for a in 0..p {
                            for c in 0..a {
                                s[a] -= l[a][c] * s[c];
                            }
                            s[a] *= inv[a];
                        }
                        for a in (0..p).rev() {
                            s[a] *= inv[a];
                            let u = s[a];
                            for c in 0..a {
                                s[c] -= l[a][c] * u;
                            }
                        }
                        let mut factor = FreeFactor::new();
                        factor.sync(&h, &free).expect("positive definite");
                        let mut x = r;
                        factor.solve(&mut x);
                        for (k, &i) in index.iter().enumerate() {
                            assert_eq!(x[i].to_bits(), s[k].to_bits(), "case {case}, variable {i}");
                        }
                    }
                }

                /// After one variable joins, the solve from the last forward
                /// substitution equals a fresh dense solve of the new subproblem; it is
                /// refused (false, nothing written) after a leave, for another variable
                /// than the one that joined, and before any solve.
                #[test]
                fn a_solve_after_a_join_reuses_the_last_forward_substitution() {
                    use super::super::$harness::{FreeFactor, QP_SIZE};
                    let mut rng = Rng(7);
                    let (mut reused, mut cases) = (0, 0);
                    for _ in 0..200 {
                        let (h, g) = random_qp::<QP_SIZE>(&mut rng);
                        let x: [f64; QP_SIZE] = std::array::from_fn(|_| 10.0 + 190.0 * rng.next());
                        let mut free: [bool; QP_SIZE] = std::array::from_fn(|_| rng.next() < 0.7);
                        let Some(i) = (0..QP_SIZE).find(|&i| !free[i]) else {
                            continue;
                        };
                        // r_F = g_F − H_{F,A} x_A: the subproblem's right-hand side with A fixed at x_A (the solver's −d_F − H_{F,A} x_A, d = −g).
                        let d = g.map(|v| -v);
                        let rhs = |free: &[bool; QP_SIZE]| -> [f64; QP_SIZE] {
                            std::array::from_fn(|a| {
                                g[a] - (0..QP_SIZE)
                                    .filter(|&j| !free[j])
                                    .map(|j| h[a][j] * x[j])
                                    .sum::<f64>()
                            })
                        };
                        let mut factor = FreeFactor::new();
                        factor.sync(&h, &free).expect("positive definite");
                        let mut untouched = rhs(&free);
                        assert!(
                            !factor.solve_after_join(&h, &d, &x, i, &mut untouched),
                            "reused before any solve"
                        );
                        let mut t = rhs(&free);
                        factor.solve(&mut t);
                        free[i] = true;
                        factor.sync(&h, &free).expect("positive definite");
                        let r = rhs(&free);
                        let other = (i + 1) % QP_SIZE;
                        let mut probe = r;
                        assert!(
                            !factor.solve_after_join(&h, &d, &x, other, &mut probe),
                            "reused for another variable"
                        );
                        assert_eq!(probe, r, "a refused reuse wrote");
                        let mut t = x;
                        cases += 1;
                        if !factor.solve_after_join(&h, &d, &x, i, &mut t) {
                            continue; // refactored (the floor rose): no forward substitution to reuse
                        }
                        reused += 1;
                        let index: Vec<usize> = (0..QP_SIZE).filter(|&a| free[a]).collect();
                        let hff = DMatrix::from_fn(index.len(), index.len(), |a, b| {
                            h[index[a]][index[b]]
                        });
                        let rf = DVector::from_iterator(index.len(), index.iter().map(|&a| r[a]));
                        let expected = hff.lu().solve(&rf).expect("nonsingular");
                        let scale = expected.amax().max(1.0);
                        for (k, &a) in index.iter().enumerate() {
                            assert!(
                                (t[a] - expected[k]).abs() <= 1e-6 * scale,
                                "{} vs {}",
                                t[a],
                                expected[k]
                            );
                        }
                        for a in (0..QP_SIZE).filter(|&a| !free[a]) {
                            assert_eq!(t[a], x[a], "a fixed entry was written");
                        }
                        // A leave invalidates the forward substitution.
                        if let Some(j) = index.iter().copied().find(|&j| j != i) {
                            free[j] = false;
                            factor.sync(&h, &free).expect("positive definite");
                            let mut t = x;
                            assert!(
                                !factor.solve_after_join(&h, &d, &x, i, &mut t),
                                "reused after a leave"
                            );
                        }
                    }
                    assert!(
                        reused * 10 > cases * 9,
                        "only {reused} of {cases} joins reused the forward substitution"
                    );
                }
            }
        };
    }

    factor_tests!(seven, seven_variables);
    factor_tests!(eighteen, eighteen_variables);

    /// Gauss-Newton finds the pose whose lengths it is given, from elsewhere,
    /// and says why when it cannot.
    #[test]
    fn forward_kinematics_finds_the_pose_or_says_why() {
        use super::point::{
            cable_geometry, cable_lengths, forward_kinematics, length_jacobian, qr_factor, FkError,
            PoseEvaluation, CONTRACTION_LIMIT, LINE_SEARCH_THRESHOLD, SECANT_MAX_RATIO,
            SECANT_MAX_SCALE, SECANT_RATIO,
        };
        let from = |pose: [f64; 2]| {
            let mut evaluation = PoseEvaluation::NONE;
            evaluation.move_to(&pose);
            evaluation
        };
        assert_eq!(
            LINE_SEARCH_THRESHOLD,
            cdpr_reference::forward_kinematics::LINE_SEARCH_THRESHOLD
        );
        assert_eq!(
            CONTRACTION_LIMIT,
            cdpr_reference::forward_kinematics::CONTRACTION_LIMIT
        );
        use cdpr_reference::forward_kinematics as reference;
        assert_eq!(
            (SECANT_RATIO, SECANT_MAX_RATIO, SECANT_MAX_SCALE),
            (
                reference::SECANT_RATIO,
                reference::SECANT_MAX_RATIO,
                reference::SECANT_MAX_SCALE
            )
        );
        let mut rng = Rng(7);
        for _ in 0..200 {
            let pose = [0.5 + 3.0 * rng.next(), 0.3 + 2.0 * rng.next()];
            let start = [
                pose[0] + 0.4 * (rng.next() - 0.5),
                pose[1] + 0.4 * (rng.next() - 0.5),
            ];
            let mut found = from(start);
            let iterations =
                forward_kinematics(&cable_lengths(&pose), &mut found).expect("converges");
            // A start carrying its factorised ∂l/∂x (as a step leaves it) takes the same iterates.
            let mut again = from(start);
            if let Some(g) = again.geometry.as_ref() {
                qr_factor(&length_jacobian(g), &mut again.jacobian_qr);
            }
            assert!(again.jacobian_qr.is_some());
            let again_iterations =
                forward_kinematics(&cable_lengths(&pose), &mut again).expect("converges");
            assert_eq!((again.pose, again_iterations), (found.pose, iterations));
            let PoseEvaluation {
                pose: found,
                lengths: found_lengths,
                geometry,
                jacobian_qr,
            } = found;
            // Forward kinematics leaves the found pose's factorisation to the step.
            assert!(jacobian_qr.is_none());
            assert_eq!(found_lengths, cable_lengths(&found));
            assert!(
                (found[0] - pose[0]).abs() < 1e-9 && (found[1] - pose[1]).abs() < 1e-9,
                "{found:?} vs {pose:?}"
            );
            // The geometry handed back is the found pose's, bit for bit.
            assert_eq!(geometry, cable_geometry(&found));
            assert!(geometry.is_some());
            assert!((1..30).contains(&iterations));
        }
        let mut lengths = cable_lengths(&[2.0, 1.0]);
        lengths[0] += 0.05;
        assert_eq!(
            forward_kinematics(&lengths, &mut from([2.0, 1.0])),
            Err(FkError::Inconsistent)
        );
        lengths[1] = f64::NAN;
        assert_eq!(
            forward_kinematics(&lengths, &mut from([2.0, 1.0])),
            Err(FkError::NonFinite)
        );
        // At an anchor a cable has no direction: the model is singular.
        assert_eq!(
            forward_kinematics(&cable_lengths(&[1.0, 1.0]), &mut from([0.0, 0.0])),
            Err(FkError::Singular)
        );
        // An evaluation is of its pose bit for bit: −0.0 is not 0.0.
        assert!(from([0.0, 1.0]).is_at(&[0.0, 1.0]));
        assert!(!from([0.0, 1.0]).is_at(&[-0.0, 1.0]));
    }

    /// Limits that can hold the point are taken, others refused with the reason.
    #[test]
    fn tension_limits_are_taken_only_when_they_hold_the_platform() {
        use super::point::{Controller, TensionLimitsError, HOLD_REGULARISATION, HOLD_TOLERANCE};
        use cdpr_reference::tension_limits as reference;
        assert_eq!(HOLD_TOLERANCE, reference::HOLD_TOLERANCE);
        assert_eq!(HOLD_REGULARISATION, reference::REGULARISATION);
        let mut c = Controller {
            tension_limits: (1.0, 100.0),
            last_pose: [2.0, 1.0],
        };
        // Hanging below the top cable, the point needs about its weight (19.6 N) there.
        assert_eq!(
            c.set_tension_limits(1.0, 15.0),
            Err(TensionLimitsError::CannotHold)
        );
        assert_eq!(
            c.tension_limits,
            (1.0, 100.0),
            "a refused set leaves the limits in force"
        );
        assert_eq!(c.set_tension_limits(2.0, 40.0), Ok(()));
        assert_eq!(c.tension_limits, (2.0, 40.0));
        assert_eq!(
            c.set_tension_limits(f64::NAN, 40.0),
            Err(TensionLimitsError::NotFinite)
        );
        assert_eq!(
            c.set_tension_limits(30.0, 30.0),
            Err(TensionLimitsError::Empty)
        );
        assert_eq!(
            c.set_tension_limits(0.5, 40.0),
            Err(TensionLimitsError::OutsideDescription)
        );
        // Widening back is never refused, even where a narrow set could not hold.
        c.last_pose = [2.0, 2.999_999];
        assert_eq!(c.set_tension_limits(1.0, 100.0), Ok(()));
    }

    /// Y_d from a minimum-jerk move: sampled Δt apart, at rest at both ends,
    /// the target reached, and a hold is one pose at rest.
    #[test]
    fn reference_helpers_sample_the_move() {
        use super::point::{
            hold_reference, min_jerk_reference, sample_reference, DT, PREDICTION_HORIZON,
        };
        let y = sample_reference(1.0, |t| ([t, 0.0], [1.0, 0.0]));
        for (k, row) in y.iter().enumerate() {
            assert!((row[0] - (1.0 + (k as f64 + 1.0) * DT)).abs() < 1e-12);
            assert_eq!(row[2], 1.0);
        }
        let (from, to) = ([0.0, 0.0], [1.0, -2.0]);
        let start = min_jerk_reference(&from, &to, 2.0, -10.0);
        let end = min_jerk_reference(&from, &to, 2.0, 10.0);
        for k in 0..PREDICTION_HORIZON {
            assert_eq!(start[k], [0.0, 0.0, 0.0, 0.0]);
            assert_eq!(end[k], [1.0, -2.0, 0.0, 0.0]);
        }
        let middle = min_jerk_reference(&from, &to, 2.0, 1.0 - DT);
        assert!((middle[0][0] - 0.5).abs() < 1e-12 && (middle[0][1] + 1.0).abs() < 1e-12);
        // Peak speed 15/8 of the mean at the middle.
        assert!(
            (middle[0][2] - 15.0 / 8.0 * 0.5).abs() < 1e-12,
            "{}",
            middle[0][2]
        );
        // A zero or NaN duration is a step.
        assert_eq!(
            min_jerk_reference(&from, &to, f64::NAN, 0.0)[0],
            [1.0, -2.0, 0.0, 0.0]
        );
        assert_eq!(
            hold_reference(&[3.0, 4.0])[PREDICTION_HORIZON - 1],
            [3.0, 4.0, 0.0, 0.0]
        );
    }

    /// A free block that is not positive definite names its pivot.
    #[test]
    fn an_indefinite_block_names_its_pivot() {
        use super::seven::{FreeFactor, QP_SIZE};
        let mut h = [[0.0; QP_SIZE]; QP_SIZE];
        for (i, row) in h.iter_mut().enumerate() {
            row[i] = 1.0;
        }
        h[3][3] = -1.0;
        let mut factor = FreeFactor::new();
        assert_eq!(factor.sync(&h, &[true; QP_SIZE]), Err(3));
    }
}

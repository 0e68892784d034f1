//! The generated QP solver alone against the reference's active set, on
//! QPs made to be hard (ill-conditioned, singular free blocks), for every
//! robot in `robots/`; a capped solve's stated gap checked against the
//! exact optimum.

use cdpr_reference::qp::Bound;
use cdpr_reference::robot::Robot;
use cdpr_tests::adapter::GeneratedController;
use cdpr_tests::*;
use nalgebra::DVector;
use rand::Rng;

/// What the generated solver returns: U*, its active set, the iterations, the status, the stated gap.
type GeneratedQp = (
    DVector<f64>,
    Vec<Bound>,
    usize,
    cdpr_reference::qp::QpStatus,
    f64,
);

/// The box QP with the robot's tension limits, solved by the reference's
/// active set and by the generated one from the same warm start.
fn solve_both<G: GeneratedController>(
    robot: &Robot,
    hessian: nalgebra::DMatrix<f64>,
    gradient: DVector<f64>,
    warm: &[Bound],
) -> (
    cdpr_reference::qp::BoxQp,
    cdpr_reference::qp::QpSolution,
    GeneratedQp,
) {
    let n = robot.qp_size();
    let ours = G::solve_box_qp(&hessian, &gradient, warm);
    let qp = cdpr_reference::qp::BoxQp {
        hessian,
        gradient,
        lower: DVector::from_element(n, robot.tension_min),
        upper: DVector::from_element(n, robot.tension_max),
    };
    let theirs =
        cdpr_reference::qp::active_set::solve(&qp, Some(warm), robot.mpc.qp_max_iterations);
    (qp, theirs, ours)
}

/// The generated active set alone against the reference's, on QPs made to
/// work the factor's updates hard: random SPD Hessians with condition numbers
/// up to 1e6, unconstrained optima spread past both bounds, and random warm
/// starts (free, lower, upper), so that a solve adds and drops many bounds.
fn box_qp_equivalence<G: GeneratedController>(file: &str) {
    use cdpr_reference::qp::QpStatus;
    use nalgebra::DMatrix;
    let robot = load(file);
    let n = robot.qp_size();
    let (lo, hi) = (robot.tension_min, robot.tension_max);
    let span = hi - lo;
    let mut rng = rng(0xb0c5);
    let (mut long_solves, mut mismatched, mut worst) = (0, 0, 0.0f64);
    let (mut capped, mut loosest) = (0, 0.0f64);
    let cases = 2000;
    for k in 0..cases {
        // H = Q diag(σ) Qᵀ-like: AᵀA/n with a spread of column scales, plus μI.
        let decades = rng.random_range(0.0..6.0);
        let a = DMatrix::from_fn(n, n, |_, j| {
            rng.random_range(-1.0..1.0) * 10f64.powf(-decades * j as f64 / n as f64)
        });
        let hessian = (a.transpose() * &a) / n as f64 + DMatrix::identity(n, n) * 1e-6;
        let optimum = DVector::from_fn(n, |_, _| rng.random_range((lo - span)..(hi + span)));
        let gradient = -(&hessian * &optimum);
        let warm = random_bounds(n, &mut rng);
        let (qp, theirs, (x, set, iterations, status, gap)) =
            solve_both::<G>(&robot, hessian, gradient, &warm);
        assert_eq!(status, theirs.status, "{file}: QP {k}: status differs");
        if status == QpStatus::IterationLimit {
            // The cap's worst case, stated: the gap bounds how far the applied cost is above the optimum's.
            let exact = cdpr_reference::qp::active_set::solve(&qp, None, 100 * n + 100);
            assert_eq!(
                exact.status,
                QpStatus::Optimal,
                "{file}: QP {k}: no exact optimum"
            );
            let above = qp.objective(&x) - qp.objective(&exact.x);
            let tol = 1e-9 * (1.0 + qp.objective(&exact.x).abs());
            let ours = frank_wolfe_gap(&qp, &x);
            assert!(
                (gap - ours).abs() <= 1e-9 * (1.0 + ours.abs()),
                "{file}: QP {k}: stated gap {gap:e}, Frank-Wolfe gap {ours:e}"
            );
            // A capped iterate can be the optimum itself (the cap met a cycle at it): then its gap is rounding, and may round to zero.
            assert!(
                above <= gap + tol && gap.is_finite() && gap >= 0.0,
                "{file}: QP {k}: capped with f(U) − f* = {above:e} but a stated gap of {gap:e}"
            );
            loosest = loosest.max(gap / above.max(tol));
            capped += 1;
        } else if status == QpStatus::Optimal {
            // Zero by contract; what it stands for: the iterate's own gap is rounding.
            assert_eq!(gap, 0.0, "{file}: QP {k}: optimal with a gap of {gap:e}");
            let ours = frank_wolfe_gap(&qp, &x);
            assert!(
                ours <= 1e-8 * (1.0 + qp.objective(&x).abs()),
                "{file}: QP {k}: optimal, but its Frank-Wolfe gap is {ours:e}"
            );
        }
        assert!(
            x.iter().all(|v| (lo..=hi).contains(v)),
            "{file}: QP {k}: U* leaves the box"
        );
        if status == QpStatus::Optimal {
            let residual = qp.kkt_residual(&x);
            assert!(residual < 1e-9, "{file}: QP {k}: KKT residual {residual:e}");
            let gap = (&x - &theirs.x).amax() / span;
            worst = worst.max(gap);
            assert!(
                gap < 1e-10,
                "{file}: QP {k}: U* differs by {gap:e} of the box"
            );
        }
        if iterations != theirs.iterations || set != theirs.active_set {
            mismatched += 1;
        }
        if iterations >= 5 {
            long_solves += 1;
        }
    }
    eprintln!(
        "{file}: {cases} QPs, {long_solves} of ≥ 5 iterations, {mismatched} with other iterations or active set, worst |ΔU| {worst:.1e} of the box, {capped} capped (stated gap at most {loosest:.1}× the true excess cost)"
    );
    // A cap under 2·QP_SIZE (gantry8's) stops some of these solves: the gap's check above must then have run.
    assert!(
        robot.mpc.qp_max_iterations >= 2 * n || capped > 0,
        "{file}: a cap of {} and no capped solve: the stated gap went unchecked",
        robot.mpc.qp_max_iterations
    );
    assert!(
        long_solves > cases / 4,
        "{file}: only {long_solves} solves took ≥ 5 iterations: the cases no longer work the updates"
    );
    assert!(
        mismatched <= cases / 100,
        "{file}: {mismatched} solves took another path than the reference's"
    );
}

/// max over the box of ∇f(U)ᵀ(U − V), computed here apart from the
/// generated `optimality_gap`.
fn frank_wolfe_gap(qp: &cdpr_reference::qp::BoxQp, u: &DVector<f64>) -> f64 {
    let g = &qp.hessian * u + &qp.gradient;
    (0..u.len())
        .map(|i| {
            let v = if g[i] > 0.0 { qp.lower[i] } else { qp.upper[i] };
            g[i] * (u[i] - v)
        })
        .sum()
}

/// A Hessian whose free block turns singular: variables 1 and 2 are the same
/// variable twice (equal rows and columns). With both free the factor must
/// fail at the second in index order, whether that happens in the first
/// factorisation, when a dropped bound frees variable 2, or when it frees
/// variable 1 after 2 (out of index order), and both solvers must say so alike.
fn singular_free_blocks<G: GeneratedController>(file: &str) {
    use cdpr_reference::qp::QpStatus;
    use nalgebra::DMatrix;
    let robot = load(file);
    let n = robot.qp_size();
    let (lo, hi) = (robot.tension_min, robot.tension_max);
    let mut rng = rng(0x51a6);
    let (mut first, mut later, mut out_of_order) = (0, 0, 0);
    for k in 0..400 {
        let a = DMatrix::from_fn(n, n, |_, _| rng.random_range(-1.0..1.0));
        let mut hessian = a.transpose() * &a + DMatrix::identity(n, n);
        for j in 0..n {
            hessian[(2, j)] = hessian[(1, j)];
        }
        for i in 0..n {
            hessian[(i, 2)] = hessian[(i, 1)];
        }
        let optimum = DVector::from_fn(n, |_, _| rng.random_range((lo - 0.5 * (hi - lo))..hi));
        let mut gradient = -(&hessian * &optimum);
        let mut warm = random_bounds(n, &mut rng);
        match k % 3 {
            0 => {
                warm[1] = Bound::Free;
                warm[2] = Bound::Free;
            }
            1 => {
                // Variable 2 starts at its lower bound and wants to rise: its
                // multiplier goes negative once variable 1 is free, so it is freed.
                warm[1] = Bound::Free;
                warm[2] = Bound::Lower;
                gradient[2] = gradient[1] - 10.0;
            }
            _ => {
                // The same out of index order: 1 joins a factor that holds 2,
                // and fails there, but the reference names variable 2.
                warm[1] = Bound::Lower;
                warm[2] = Bound::Free;
                gradient[1] = gradient[2] - 10.0;
            }
        }
        let (_, theirs, (_, _, iterations, status, _)) =
            solve_both::<G>(&robot, hessian, gradient, &warm);
        assert_eq!(status, theirs.status, "{file}: QP {k}: status differs");
        if let QpStatus::NumericalFailure { pivot } = status {
            assert_eq!(
                pivot, 2,
                "{file}: QP {k}: the factor failed at variable {pivot}"
            );
            if iterations == 1 {
                first += 1;
            } else if k % 3 == 1 {
                later += 1;
            } else {
                out_of_order += 1;
            }
        }
    }
    assert!(
        first > 10 && later > 10 && out_of_order > 10,
        "{file}: {first} failures in the first factorisation, {later} after a drop, {out_of_order} out of index order: the cases no longer reach all three"
    );
}

/// The generated QP solver alone against the reference's, two tests per
/// generated robot, in a module named after it.
mod generated_qp_equals_reference_active_set {
    macro_rules! qp_tests {
        ($module:ident, $file:literal) => {
            #[allow(non_snake_case)]
            mod $module {
                cdpr_tests::generated_adapter!(Adapter, $module);

                #[test]
                fn on_ill_conditioned_box_qps() {
                    super::super::box_qp_equivalence::<Adapter>($file);
                }

                #[test]
                fn on_singular_free_blocks() {
                    super::super::singular_free_blocks::<Adapter>($file);
                }
            }
        };
    }
    cdpr_generated::for_each_robot!(qp_tests);

    /// The unrolled QP kernels, on gantry8 (`cdpr_tests::gantry8_unrolled`,
    /// generated by the tests' build.rs): every bundled robot takes loops.
    mod gantry8_unrolled_kernels {
        cdpr_tests::generated_adapter!(Adapter, cdpr_tests::gantry8_unrolled);

        #[test]
        fn on_ill_conditioned_box_qps() {
            super::super::box_qp_equivalence::<Adapter>("robots/gantry8.yaml");
        }

        #[test]
        fn on_singular_free_blocks() {
            super::super::singular_free_blocks::<Adapter>("robots/gantry8.yaml");
        }
    }
}

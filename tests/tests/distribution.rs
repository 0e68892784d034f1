//! The tension distribution and margin (the generator's own simplex and
//! active-set method, `cdpr_reference::distribution`) against Clarabel, the
//! independent interior-point solver, on the bundled robots' workspaces and
//! on random wrench matrices, holdable or not.

use cdpr_reference::distribution::{holding_wrench, tension_distribution, tension_margin};
use cdpr_reference::kinematics::wrench_matrix;
use cdpr_reference::qp::clarabel::solve_conic;
use cdpr_tests::*;
use nalgebra::{DMatrix, DVector};

/// Clarabel's least-Σ τ² tensions inside the box with W τ = w.
fn clarabel_distribution(
    w: &DMatrix<f64>,
    wrench: &DVector<f64>,
    lo: f64,
    hi: f64,
) -> Option<DVector<f64>> {
    let m = w.ncols();
    let mut g = DMatrix::zeros(2 * m, m);
    let mut h = DVector::zeros(2 * m);
    for i in 0..m {
        g[(i, i)] = 1.0;
        h[i] = hi;
        g[(m + i, i)] = -1.0;
        h[m + i] = -lo;
    }
    let sol = solve_conic(
        &DMatrix::identity(m, m),
        &DVector::zeros(m),
        w,
        wrench,
        &g,
        &h,
    )
    .ok()?;
    let tau = sol.x.map(|t| t.clamp(lo, hi));
    ((w * &tau - wrench).amax() <= 1e-6 * hi).then_some(tau)
}

/// Clarabel's max s with W τ = w, lo + s ≤ τ ≤ hi − s, s ≤ (hi − lo)/2.
fn clarabel_margin(w: &DMatrix<f64>, wrench: &DVector<f64>, lo: f64, hi: f64) -> Option<f64> {
    let (n, m) = w.shape();
    let mut q = DVector::zeros(m + 1);
    q[m] = -1.0;
    let mut a_eq = DMatrix::zeros(n, m + 1);
    a_eq.view_mut((0, 0), (n, m)).copy_from(w);
    let mut g = DMatrix::zeros(2 * m + 1, m + 1);
    let mut h = DVector::zeros(2 * m + 1);
    for i in 0..m {
        g[(i, i)] = 1.0;
        g[(i, m)] = 1.0;
        h[i] = hi;
        g[(m + i, i)] = -1.0;
        g[(m + i, m)] = 1.0;
        h[m + i] = -lo;
    }
    g[(2 * m, m)] = 1.0;
    h[2 * m] = 0.5 * (hi - lo);
    let sol = solve_conic(&DMatrix::zeros(m + 1, m + 1), &q, &a_eq, wrench, &g, &h).ok()?;
    Some(sol.x[m])
}

/// One problem: both answers agree (margin to 1e-6 of the range, tensions to
/// 1e-5 of it), and the exact one balances the wrench and keeps the limits.
fn compare(case: &str, w: &DMatrix<f64>, wrench: &DVector<f64>, lo: f64, hi: f64) -> bool {
    let range = hi - lo;
    let margin = tension_margin(w, wrench, lo, hi);
    let expected = clarabel_margin(w, wrench, lo, hi);
    match (margin, expected) {
        (Some(a), Some(b)) => assert!(
            (a - b).abs() < 1e-6 * range,
            "{case}: margin {a} against Clarabel's {b}"
        ),
        (None, None) => {}
        (a, b) => panic!("{case}: margin {a:?} against Clarabel's {b:?}"),
    }
    let tau = tension_distribution(w, wrench, lo, hi);
    let held = margin.is_some_and(|s| s > 1e-6 * range);
    let unheld = margin.is_none_or(|s| s < -1e-6 * range);
    match (&tau, clarabel_distribution(w, wrench, lo, hi)) {
        (Some(t), Some(c)) => {
            assert!(
                (t - &c).amax() < 1e-5 * range,
                "{case}: {t} against Clarabel's {c}"
            );
            assert!((w * t - wrench).amax() < 1e-9 * hi, "{case}: unbalanced");
            assert!(
                t.iter().all(|&x| (lo..=hi).contains(&x)),
                "{case}: outside the limits"
            );
        }
        (None, None) => {}
        // Within rounding of the boundary either may say no.
        _ if !held && !unheld => {}
        (t, c) => panic!("{case}: {t:?} against Clarabel's {c:?} (margin {margin:?})"),
    }
    held
}

#[test]
fn agrees_with_clarabel_across_the_bundled_workspaces() {
    for (name, robot) in bundled_robots() {
        let mut rng = rng(11);
        let mut held = 0;
        for k in 0..60 {
            let pose = random_pose(&robot, &mut rng, 1.0);
            let w = wrench_matrix(&robot, &pose);
            let wrench = holding_wrench(&robot, &pose);
            held += compare(
                &format!("{name} pose {k}"),
                &w,
                &wrench,
                robot.tension_min,
                robot.tension_max,
            ) as usize;
        }
        assert!(
            held >= 10,
            "{name}: only {held} of 60 poses held, the case is not exercised"
        );
    }
}

#[test]
fn agrees_with_clarabel_on_random_wrench_matrices() {
    let mut rng = rng(12);
    let (mut held, mut unheld) = (0, 0);
    for k in 0..400 {
        let n = 2 + k % 5;
        let m = n + 1 + (k / 5) % 4;
        let w = DMatrix::from_fn(n, m, |_, _| sym(&mut rng));
        // Reachable wrenches (W of tensions in the box), stretched beyond it for some.
        let inside = DVector::from_fn(m, |_, _| 500.0 + 400.0 * sym(&mut rng));
        let stretch = if k % 3 == 0 {
            1.0 + 2.0 * sym(&mut rng).abs()
        } else {
            1.0
        };
        let wrench = &w * inside * stretch;
        if compare(&format!("random {k} ({n}×{m})"), &w, &wrench, 100.0, 1000.0) {
            held += 1;
        } else {
            unheld += 1;
        }
    }
    assert!(
        held > 100 && unheld > 20,
        "held {held}, not held {unheld}: both cases must be exercised"
    );
}

/// W τ = w without any solution (W of rank 1 in two rows) has no margin.
#[test]
fn an_unreachable_wrench_has_no_margin() {
    let w = DMatrix::from_row_slice(2, 3, &[1.0, 1.0, 1.0, 2.0, 2.0, 2.0]);
    let wrench = DVector::from_vec(vec![1.0, 3.0]);
    assert_eq!(tension_margin(&w, &wrench, 0.0, 10.0), None);
    assert_eq!(tension_distribution(&w, &wrench, 0.0, 10.0), None);
}

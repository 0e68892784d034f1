// Snapshot of what `least_squares` emits for snapshots/planar.yaml; `CDPR_BLESS=1 cargo test -p cdpr-codegen --lib snapshots` rewrites it.

/// argmin ‖a x − b‖ for the m × n matrix `a` (Householder QR); None when `a` is rank deficient.
fn least_squares(
    mut a: [[f64; DOF]; CABLES],
    mut b: [f64; CABLES],
) -> Option<[f64; DOF]> {
    let mut r_diag = [0.0; DOF];
    let norm = libm::sqrt(
        a[0][0] * a[0][0] + a[1][0] * a[1][0] + a[2][0] * a[2][0] + a[3][0] * a[3][0],
    );
    if !(norm > 0.0) {
        return None;
    }
    let alpha = if a[0][0] > 0.0 { -norm } else { norm };
    let v_k = a[0][0] - alpha;
    let vtv = v_k * v_k + a[1][0] * a[1][0] + a[2][0] * a[2][0] + a[3][0] * a[3][0];
    if vtv > 0.0 {
        let scale = 2.0 / vtv;
        let s = (v_k * a[0][1] + a[1][0] * a[1][1] + a[2][0] * a[2][1]
            + a[3][0] * a[3][1]) * scale;
        a[0][1] -= s * v_k;
        a[1][1] -= s * a[1][0];
        a[2][1] -= s * a[2][0];
        a[3][1] -= s * a[3][0];
        let s = (v_k * a[0][2] + a[1][0] * a[1][2] + a[2][0] * a[2][2]
            + a[3][0] * a[3][2]) * scale;
        a[0][2] -= s * v_k;
        a[1][2] -= s * a[1][0];
        a[2][2] -= s * a[2][0];
        a[3][2] -= s * a[3][0];
        let s = (v_k * b[0] + a[1][0] * b[1] + a[2][0] * b[2] + a[3][0] * b[3]) * scale;
        b[0] -= s * v_k;
        b[1] -= s * a[1][0];
        b[2] -= s * a[2][0];
        b[3] -= s * a[3][0];
    }
    r_diag[0] = alpha;
    let norm = libm::sqrt(a[1][1] * a[1][1] + a[2][1] * a[2][1] + a[3][1] * a[3][1]);
    if !(norm > 0.0) {
        return None;
    }
    let alpha = if a[1][1] > 0.0 { -norm } else { norm };
    let v_k = a[1][1] - alpha;
    let vtv = v_k * v_k + a[2][1] * a[2][1] + a[3][1] * a[3][1];
    if vtv > 0.0 {
        let scale = 2.0 / vtv;
        let s = (v_k * a[1][2] + a[2][1] * a[2][2] + a[3][1] * a[3][2]) * scale;
        a[1][2] -= s * v_k;
        a[2][2] -= s * a[2][1];
        a[3][2] -= s * a[3][1];
        let s = (v_k * b[1] + a[2][1] * b[2] + a[3][1] * b[3]) * scale;
        b[1] -= s * v_k;
        b[2] -= s * a[2][1];
        b[3] -= s * a[3][1];
    }
    r_diag[1] = alpha;
    let norm = libm::sqrt(a[2][2] * a[2][2] + a[3][2] * a[3][2]);
    if !(norm > 0.0) {
        return None;
    }
    let alpha = if a[2][2] > 0.0 { -norm } else { norm };
    let v_k = a[2][2] - alpha;
    let vtv = v_k * v_k + a[3][2] * a[3][2];
    if vtv > 0.0 {
        let scale = 2.0 / vtv;
        let s = (v_k * b[2] + a[3][2] * b[3]) * scale;
        b[2] -= s * v_k;
        b[3] -= s * a[3][2];
    }
    r_diag[2] = alpha;
    let largest = max_abs(&r_diag);
    if r_diag.iter().any(|v| !(libm::fabs(*v) > 1e-12 * largest)) {
        return None;
    }
    let mut x = [0.0; DOF];
    x[2] = (b[2]) / r_diag[2];
    x[1] = (b[1] - a[1][2] * x[2]) / r_diag[1];
    x[0] = (b[0] - a[0][1] * x[1] - a[0][2] * x[2]) / r_diag[0];
    Some(x)
}

// Snapshot of what `least_squares` emits for snapshots/spatial.yaml; `CDPR_BLESS=1 cargo test -p cdpr-codegen --lib snapshots` rewrites it.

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
    let factor = out
        .get_or_insert_with(|| QrFactor {
            a: [[0.0; DOF]; CABLES],
            v: [0.0; DOF],
            scales: [0.0; DOF],
            reflected: [false; DOF],
            r_diag: [0.0; DOF],
        });
    factor.a = *a;
    factor.reflected = [false; DOF];
    let QrFactor { a, v, scales, reflected, r_diag } = factor;
    let norm = libm::sqrt(
        a[0][0] * a[0][0] + a[1][0] * a[1][0] + a[2][0] * a[2][0] + a[3][0] * a[3][0]
            + a[4][0] * a[4][0] + a[5][0] * a[5][0] + a[6][0] * a[6][0],
    );
    if !(norm > 0.0) {
        *out = None;
        return;
    }
    let alpha = if a[0][0] > 0.0 { -norm } else { norm };
    let v_k = a[0][0] - alpha;
    let vtv = v_k * v_k + a[1][0] * a[1][0] + a[2][0] * a[2][0] + a[3][0] * a[3][0]
        + a[4][0] * a[4][0] + a[5][0] * a[5][0] + a[6][0] * a[6][0];
    if vtv > 0.0 {
        let scale = 2.0 / vtv;
        let s = (v_k * a[0][1] + a[1][0] * a[1][1] + a[2][0] * a[2][1]
            + a[3][0] * a[3][1] + a[4][0] * a[4][1] + a[5][0] * a[5][1]
            + a[6][0] * a[6][1]) * scale;
        a[0][1] -= s * v_k;
        a[1][1] -= s * a[1][0];
        a[2][1] -= s * a[2][0];
        a[3][1] -= s * a[3][0];
        a[4][1] -= s * a[4][0];
        a[5][1] -= s * a[5][0];
        a[6][1] -= s * a[6][0];
        let s = (v_k * a[0][2] + a[1][0] * a[1][2] + a[2][0] * a[2][2]
            + a[3][0] * a[3][2] + a[4][0] * a[4][2] + a[5][0] * a[5][2]
            + a[6][0] * a[6][2]) * scale;
        a[0][2] -= s * v_k;
        a[1][2] -= s * a[1][0];
        a[2][2] -= s * a[2][0];
        a[3][2] -= s * a[3][0];
        a[4][2] -= s * a[4][0];
        a[5][2] -= s * a[5][0];
        a[6][2] -= s * a[6][0];
        let s = (v_k * a[0][3] + a[1][0] * a[1][3] + a[2][0] * a[2][3]
            + a[3][0] * a[3][3] + a[4][0] * a[4][3] + a[5][0] * a[5][3]
            + a[6][0] * a[6][3]) * scale;
        a[0][3] -= s * v_k;
        a[1][3] -= s * a[1][0];
        a[2][3] -= s * a[2][0];
        a[3][3] -= s * a[3][0];
        a[4][3] -= s * a[4][0];
        a[5][3] -= s * a[5][0];
        a[6][3] -= s * a[6][0];
        let s = (v_k * a[0][4] + a[1][0] * a[1][4] + a[2][0] * a[2][4]
            + a[3][0] * a[3][4] + a[4][0] * a[4][4] + a[5][0] * a[5][4]
            + a[6][0] * a[6][4]) * scale;
        a[0][4] -= s * v_k;
        a[1][4] -= s * a[1][0];
        a[2][4] -= s * a[2][0];
        a[3][4] -= s * a[3][0];
        a[4][4] -= s * a[4][0];
        a[5][4] -= s * a[5][0];
        a[6][4] -= s * a[6][0];
        let s = (v_k * a[0][5] + a[1][0] * a[1][5] + a[2][0] * a[2][5]
            + a[3][0] * a[3][5] + a[4][0] * a[4][5] + a[5][0] * a[5][5]
            + a[6][0] * a[6][5]) * scale;
        a[0][5] -= s * v_k;
        a[1][5] -= s * a[1][0];
        a[2][5] -= s * a[2][0];
        a[3][5] -= s * a[3][0];
        a[4][5] -= s * a[4][0];
        a[5][5] -= s * a[5][0];
        a[6][5] -= s * a[6][0];
        v[0] = v_k;
        scales[0] = scale;
        reflected[0] = true;
    }
    r_diag[0] = alpha;
    let norm = libm::sqrt(
        a[1][1] * a[1][1] + a[2][1] * a[2][1] + a[3][1] * a[3][1] + a[4][1] * a[4][1]
            + a[5][1] * a[5][1] + a[6][1] * a[6][1],
    );
    if !(norm > 0.0) {
        *out = None;
        return;
    }
    let alpha = if a[1][1] > 0.0 { -norm } else { norm };
    let v_k = a[1][1] - alpha;
    let vtv = v_k * v_k + a[2][1] * a[2][1] + a[3][1] * a[3][1] + a[4][1] * a[4][1]
        + a[5][1] * a[5][1] + a[6][1] * a[6][1];
    if vtv > 0.0 {
        let scale = 2.0 / vtv;
        let s = (v_k * a[1][2] + a[2][1] * a[2][2] + a[3][1] * a[3][2]
            + a[4][1] * a[4][2] + a[5][1] * a[5][2] + a[6][1] * a[6][2]) * scale;
        a[1][2] -= s * v_k;
        a[2][2] -= s * a[2][1];
        a[3][2] -= s * a[3][1];
        a[4][2] -= s * a[4][1];
        a[5][2] -= s * a[5][1];
        a[6][2] -= s * a[6][1];
        let s = (v_k * a[1][3] + a[2][1] * a[2][3] + a[3][1] * a[3][3]
            + a[4][1] * a[4][3] + a[5][1] * a[5][3] + a[6][1] * a[6][3]) * scale;
        a[1][3] -= s * v_k;
        a[2][3] -= s * a[2][1];
        a[3][3] -= s * a[3][1];
        a[4][3] -= s * a[4][1];
        a[5][3] -= s * a[5][1];
        a[6][3] -= s * a[6][1];
        let s = (v_k * a[1][4] + a[2][1] * a[2][4] + a[3][1] * a[3][4]
            + a[4][1] * a[4][4] + a[5][1] * a[5][4] + a[6][1] * a[6][4]) * scale;
        a[1][4] -= s * v_k;
        a[2][4] -= s * a[2][1];
        a[3][4] -= s * a[3][1];
        a[4][4] -= s * a[4][1];
        a[5][4] -= s * a[5][1];
        a[6][4] -= s * a[6][1];
        let s = (v_k * a[1][5] + a[2][1] * a[2][5] + a[3][1] * a[3][5]
            + a[4][1] * a[4][5] + a[5][1] * a[5][5] + a[6][1] * a[6][5]) * scale;
        a[1][5] -= s * v_k;
        a[2][5] -= s * a[2][1];
        a[3][5] -= s * a[3][1];
        a[4][5] -= s * a[4][1];
        a[5][5] -= s * a[5][1];
        a[6][5] -= s * a[6][1];
        v[1] = v_k;
        scales[1] = scale;
        reflected[1] = true;
    }
    r_diag[1] = alpha;
    let norm = libm::sqrt(
        a[2][2] * a[2][2] + a[3][2] * a[3][2] + a[4][2] * a[4][2] + a[5][2] * a[5][2]
            + a[6][2] * a[6][2],
    );
    if !(norm > 0.0) {
        *out = None;
        return;
    }
    let alpha = if a[2][2] > 0.0 { -norm } else { norm };
    let v_k = a[2][2] - alpha;
    let vtv = v_k * v_k + a[3][2] * a[3][2] + a[4][2] * a[4][2] + a[5][2] * a[5][2]
        + a[6][2] * a[6][2];
    if vtv > 0.0 {
        let scale = 2.0 / vtv;
        let s = (v_k * a[2][3] + a[3][2] * a[3][3] + a[4][2] * a[4][3]
            + a[5][2] * a[5][3] + a[6][2] * a[6][3]) * scale;
        a[2][3] -= s * v_k;
        a[3][3] -= s * a[3][2];
        a[4][3] -= s * a[4][2];
        a[5][3] -= s * a[5][2];
        a[6][3] -= s * a[6][2];
        let s = (v_k * a[2][4] + a[3][2] * a[3][4] + a[4][2] * a[4][4]
            + a[5][2] * a[5][4] + a[6][2] * a[6][4]) * scale;
        a[2][4] -= s * v_k;
        a[3][4] -= s * a[3][2];
        a[4][4] -= s * a[4][2];
        a[5][4] -= s * a[5][2];
        a[6][4] -= s * a[6][2];
        let s = (v_k * a[2][5] + a[3][2] * a[3][5] + a[4][2] * a[4][5]
            + a[5][2] * a[5][5] + a[6][2] * a[6][5]) * scale;
        a[2][5] -= s * v_k;
        a[3][5] -= s * a[3][2];
        a[4][5] -= s * a[4][2];
        a[5][5] -= s * a[5][2];
        a[6][5] -= s * a[6][2];
        v[2] = v_k;
        scales[2] = scale;
        reflected[2] = true;
    }
    r_diag[2] = alpha;
    let norm = libm::sqrt(
        a[3][3] * a[3][3] + a[4][3] * a[4][3] + a[5][3] * a[5][3] + a[6][3] * a[6][3],
    );
    if !(norm > 0.0) {
        *out = None;
        return;
    }
    let alpha = if a[3][3] > 0.0 { -norm } else { norm };
    let v_k = a[3][3] - alpha;
    let vtv = v_k * v_k + a[4][3] * a[4][3] + a[5][3] * a[5][3] + a[6][3] * a[6][3];
    if vtv > 0.0 {
        let scale = 2.0 / vtv;
        let s = (v_k * a[3][4] + a[4][3] * a[4][4] + a[5][3] * a[5][4]
            + a[6][3] * a[6][4]) * scale;
        a[3][4] -= s * v_k;
        a[4][4] -= s * a[4][3];
        a[5][4] -= s * a[5][3];
        a[6][4] -= s * a[6][3];
        let s = (v_k * a[3][5] + a[4][3] * a[4][5] + a[5][3] * a[5][5]
            + a[6][3] * a[6][5]) * scale;
        a[3][5] -= s * v_k;
        a[4][5] -= s * a[4][3];
        a[5][5] -= s * a[5][3];
        a[6][5] -= s * a[6][3];
        v[3] = v_k;
        scales[3] = scale;
        reflected[3] = true;
    }
    r_diag[3] = alpha;
    let norm = libm::sqrt(a[4][4] * a[4][4] + a[5][4] * a[5][4] + a[6][4] * a[6][4]);
    if !(norm > 0.0) {
        *out = None;
        return;
    }
    let alpha = if a[4][4] > 0.0 { -norm } else { norm };
    let v_k = a[4][4] - alpha;
    let vtv = v_k * v_k + a[5][4] * a[5][4] + a[6][4] * a[6][4];
    if vtv > 0.0 {
        let scale = 2.0 / vtv;
        let s = (v_k * a[4][5] + a[5][4] * a[5][5] + a[6][4] * a[6][5]) * scale;
        a[4][5] -= s * v_k;
        a[5][5] -= s * a[5][4];
        a[6][5] -= s * a[6][4];
        v[4] = v_k;
        scales[4] = scale;
        reflected[4] = true;
    }
    r_diag[4] = alpha;
    let norm = libm::sqrt(a[5][5] * a[5][5] + a[6][5] * a[6][5]);
    if !(norm > 0.0) {
        *out = None;
        return;
    }
    let alpha = if a[5][5] > 0.0 { -norm } else { norm };
    let v_k = a[5][5] - alpha;
    let vtv = v_k * v_k + a[6][5] * a[6][5];
    if vtv > 0.0 {
        let scale = 2.0 / vtv;
        v[5] = v_k;
        scales[5] = scale;
        reflected[5] = true;
    }
    r_diag[5] = alpha;
    let largest = max_abs(r_diag);
    if r_diag.iter().any(|v| !(libm::fabs(*v) > 1e-12 * largest)) {
        *out = None;
    }
}

impl QrFactor {
    /// argmin ‖a x − b‖ for the factorised `a`.
    fn solve(&self, mut b: [f64; CABLES]) -> [f64; DOF] {
        let a = &self.a;
        if self.reflected[0] {
            let (v_k, scale) = (self.v[0], self.scales[0]);
            let s = (v_k * b[0] + a[1][0] * b[1] + a[2][0] * b[2] + a[3][0] * b[3]
                + a[4][0] * b[4] + a[5][0] * b[5] + a[6][0] * b[6]) * scale;
            b[0] -= s * v_k;
            b[1] -= s * a[1][0];
            b[2] -= s * a[2][0];
            b[3] -= s * a[3][0];
            b[4] -= s * a[4][0];
            b[5] -= s * a[5][0];
            b[6] -= s * a[6][0];
        }
        if self.reflected[1] {
            let (v_k, scale) = (self.v[1], self.scales[1]);
            let s = (v_k * b[1] + a[2][1] * b[2] + a[3][1] * b[3] + a[4][1] * b[4]
                + a[5][1] * b[5] + a[6][1] * b[6]) * scale;
            b[1] -= s * v_k;
            b[2] -= s * a[2][1];
            b[3] -= s * a[3][1];
            b[4] -= s * a[4][1];
            b[5] -= s * a[5][1];
            b[6] -= s * a[6][1];
        }
        if self.reflected[2] {
            let (v_k, scale) = (self.v[2], self.scales[2]);
            let s = (v_k * b[2] + a[3][2] * b[3] + a[4][2] * b[4] + a[5][2] * b[5]
                + a[6][2] * b[6]) * scale;
            b[2] -= s * v_k;
            b[3] -= s * a[3][2];
            b[4] -= s * a[4][2];
            b[5] -= s * a[5][2];
            b[6] -= s * a[6][2];
        }
        if self.reflected[3] {
            let (v_k, scale) = (self.v[3], self.scales[3]);
            let s = (v_k * b[3] + a[4][3] * b[4] + a[5][3] * b[5] + a[6][3] * b[6])
                * scale;
            b[3] -= s * v_k;
            b[4] -= s * a[4][3];
            b[5] -= s * a[5][3];
            b[6] -= s * a[6][3];
        }
        if self.reflected[4] {
            let (v_k, scale) = (self.v[4], self.scales[4]);
            let s = (v_k * b[4] + a[5][4] * b[5] + a[6][4] * b[6]) * scale;
            b[4] -= s * v_k;
            b[5] -= s * a[5][4];
            b[6] -= s * a[6][4];
        }
        if self.reflected[5] {
            let (v_k, scale) = (self.v[5], self.scales[5]);
            let s = (v_k * b[5] + a[6][5] * b[6]) * scale;
            b[5] -= s * v_k;
            b[6] -= s * a[6][5];
        }
        let mut x = [0.0; DOF];
        x[5] = (b[5]) / self.r_diag[5];
        x[4] = (b[4] - a[4][5] * x[5]) / self.r_diag[4];
        x[3] = (b[3] - a[3][4] * x[4] - a[3][5] * x[5]) / self.r_diag[3];
        x[2] = (b[2] - a[2][3] * x[3] - a[2][4] * x[4] - a[2][5] * x[5])
            / self.r_diag[2];
        x[1] = (b[1] - a[1][2] * x[2] - a[1][3] * x[3] - a[1][4] * x[4] - a[1][5] * x[5])
            / self.r_diag[1];
        x[0] = (b[0] - a[0][1] * x[1] - a[0][2] * x[2] - a[0][3] * x[3] - a[0][4] * x[4]
            - a[0][5] * x[5]) / self.r_diag[0];
        x
    }
}

// Snapshot of what `cholesky` emits for snapshots/planar.yaml; `CDPR_BLESS=1 cargo test -p cdpr-codegen --lib snapshots` rewrites it.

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
            *target = if free_i && free_j { value } else if i == j { 1.0 } else { 0.0 };
            if i == j && free_i {
                diag_max = larger(diag_max, libm::fabs(value));
            }
        }
    }
    let floor = 1e-14 * diag_max;
    let pivot = h[0][0];
    if free[0] && !(pivot > floor) {
        return Err(0);
    }
    l[0][0] = libm::sqrt(pivot);
    inv[0] = 1.0 / l[0][0];
    l[1][0] = (h[1][0]) * inv[0];
    l[2][0] = (h[2][0]) * inv[0];
    l[3][0] = (h[3][0]) * inv[0];
    let pivot = h[1][1] - l[1][0] * l[1][0];
    if free[1] && !(pivot > floor) {
        return Err(1);
    }
    l[1][1] = libm::sqrt(pivot);
    inv[1] = 1.0 / l[1][1];
    l[2][1] = (h[2][1] - l[2][0] * l[1][0]) * inv[1];
    l[3][1] = (h[3][1] - l[3][0] * l[1][0]) * inv[1];
    let pivot = h[2][2] - l[2][0] * l[2][0] - l[2][1] * l[2][1];
    if free[2] && !(pivot > floor) {
        return Err(2);
    }
    l[2][2] = libm::sqrt(pivot);
    inv[2] = 1.0 / l[2][2];
    l[3][2] = (h[3][2] - l[3][0] * l[2][0] - l[3][1] * l[2][1]) * inv[2];
    let pivot = h[3][3] - l[3][0] * l[3][0] - l[3][1] * l[3][1] - l[3][2] * l[3][2];
    if free[3] && !(pivot > floor) {
        return Err(3);
    }
    l[3][3] = libm::sqrt(pivot);
    inv[3] = 1.0 / l[3][3];
    Ok(())
}

/// Solve L Lᵀ U = r: forward substitution L s = r, then back substitution Lᵀ U = s.
fn solve_factored(
    l: &[[f64; QP_SIZE]; QP_SIZE],
    inv: &[f64; QP_SIZE],
    r: &[f64; QP_SIZE],
) -> [f64; QP_SIZE] {
    let mut s = *r;
    s[0] = (s[0]) * inv[0];
    s[1] = (s[1] - l[1][0] * s[0]) * inv[1];
    s[2] = (s[2] - l[2][0] * s[0] - l[2][1] * s[1]) * inv[2];
    s[3] = (s[3] - l[3][0] * s[0] - l[3][1] * s[1] - l[3][2] * s[2]) * inv[3];
    s[3] = (s[3]) * inv[3];
    s[2] = (s[2] - l[3][2] * s[3]) * inv[2];
    s[1] = (s[1] - l[2][1] * s[2] - l[3][1] * s[3]) * inv[1];
    s[0] = (s[0] - l[1][0] * s[1] - l[2][0] * s[2] - l[3][0] * s[3]) * inv[0];
    s
}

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
    fn sync(
        &mut self,
        hessian: &[[f64; QP_SIZE]; QP_SIZE],
        free: &[bool; QP_SIZE],
    ) -> Result<(), u32> {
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

// Snapshot of what `cholesky` emits for snapshots/planar.yaml; `CDPR_BLESS=1 cargo test -p cdpr-codegen --lib snapshots` rewrites it.

/// From this QP size on, the forward and backward substitutions take two rows
/// of L per pass (see `FreeFactor::forward_substitution` and `backward`).
const PAIRED_ROWS_FROM: usize = 16;

/// The Cholesky factor of the gathered free block H_FF: row and column
/// k < count belong to free variable order[k]; lower triangle only.
///
/// Scratch of the QP solver that the controller keeps, so that no solve
/// zeroes its 8·QP_SIZE² bytes again: each solve starts with `reset`, and
/// every entry it reads it has written, so nothing of one solve reaches
/// the next. Two copies therefore always compare equal.
#[derive(Clone, Copy)]
struct FreeFactor {
    l: [[f64; QP_SIZE]; QP_SIZE],
    inv: [f64; QP_SIZE],
    order: [usize; QP_SIZE],
    count: usize,
    free: [bool; QP_SIZE],
    valid: bool,
    /// Every pivot L_jj² of the factor is above this floor (the floor it
    /// was last checked against).
    checked_floor: f64,
    /// L⁻¹ r_F of the last `solve`, in factor order, over its first
    /// `forward_rows` rows; `forward_valid` until a variable leaves or the
    /// block is refactored (a join keeps it: see `solve_after_join`).
    forward: [f64; QP_SIZE],
    forward_rows: usize,
    forward_valid: bool,
}

/// The pivots' floor of the free set `free`: 1e-14 · max_F |H_kk| (the reference's).
#[inline(always)]
fn pivot_floor(hessian: &[[f64; QP_SIZE]; QP_SIZE], free: &[bool; QP_SIZE]) -> f64 {
    let mut diag_max = 0.0f64;
    for (i, (row, &f_i)) in hessian.iter().zip(free.iter()).enumerate() {
        if f_i {
            diag_max = larger(diag_max, libm::fabs(row.get(i).copied().unwrap_or(0.0)));
        }
    }
    1e-14 * diag_max
}

impl FreeFactor {
    /// No factor yet.
    const fn new() -> Self {
        FreeFactor {
            l: [[0.0; QP_SIZE]; QP_SIZE],
            inv: [0.0; QP_SIZE],
            order: [0; QP_SIZE],
            count: 0,
            free: [false; QP_SIZE],
            valid: false,
            checked_floor: 0.0,
            forward: [0.0; QP_SIZE],
            forward_rows: 0,
            forward_valid: false,
        }
    }

    /// Forget the last solve's factor (the next `sync` factors afresh).
    fn reset(&mut self) {
        self.valid = false;
        self.forward_valid = false;
        self.count = 0;
    }

    /// Bring the factor to the free set `free`: factor it the first
    /// time, then remove the variables that left and append those that
    /// joined. Err(i) when variable i's pivot is not above the floor in
    /// the factorisation in index order (the reference's). Pivots
    /// depend on the order the variables joined in, so when one is not
    /// above the floor (an appended one, or one the floor rose past
    /// because a variable with a larger H_ii joined) the case is
    /// decided, and named, by refactoring in index order.
    fn sync(
        &mut self,
        hessian: &[[f64; QP_SIZE]; QP_SIZE],
        free: &[bool; QP_SIZE],
    ) -> Result<(), u32> {
        if self.valid && self.free == *free {
            return Ok(());
        }
        if !self.valid {
            let floor = pivot_floor(hessian, free);
            self.factor(hessian, free, floor)?;
            self.valid = true;
            self.checked_floor = floor;
            return Ok(());
        }
        self.valid = false;
        for i in 0..QP_SIZE {
            if self.free[i] && !free[i] {
                self.forward_valid = false;
                self.remove(i);
            }
        }
        // Every pivot is still above `checked_floor` (see below): the floor is only needed for a join.
        if self.free == *free {
            self.valid = true;
            return Ok(());
        }
        let floor = pivot_floor(hessian, free);
        let (mut joined, mut refactor) = (false, false);
        for i in 0..QP_SIZE {
            if !self.free[i] && free[i] {
                joined = true;
                if self.append(hessian, i, floor).is_err() {
                    refactor = true;
                    break;
                }
            }
        }
        // Removals only raise the pivots below them and lower the floor, and each appended pivot was checked against this floor: only a floor that a join raised can leave a pivot under it.
        if joined && !refactor && floor > self.checked_floor {
            for (j, row) in self.l.iter().enumerate().take(self.count) {
                if !(row[j] * row[j] > floor) {
                    refactor = true;
                }
            }
        }
        if refactor {
            self.factor(hessian, free, floor)?;
        }
        self.checked_floor = floor;
        self.valid = true;
        Ok(())
    }

    /// Gather H_FF in index order and factor it, right-looking, four
    /// columns per pass: the pass's panel (its four columns, `panel`) row by
    /// row, then the trailing block below it.
    fn factor(
        &mut self,
        hessian: &[[f64; QP_SIZE]; QP_SIZE],
        free: &[bool; QP_SIZE],
        floor: f64,
    ) -> Result<(), u32> {
        self.forward_valid = false;
        let count = self.gather(hessian, free);
        // The pass's columns of L, each contiguous (in `l` a column is strided), for the trailing update.
        let mut cols = [[0.0; QP_SIZE]; 4];
        let mut j = 0;
        while j < count && j < QP_SIZE {
            let width = (count - j).min(4);
            self.panel(j, width, count, floor, &mut cols)?;
            let start = j + width;
            if width == 4 {
                self.trailing_update(start, count, &cols);
            }
            j += width;
        }
        Ok(())
    }

    /// The trailing block's update by the pass's four columns, rows
    /// start..count: L_ik −= Σ_t C_t[i] C_t[k], the terms in column order.
    /// (Two rows per pass, each load of the columns serving both, was tried:
    /// −2.5 % instructions on hrpcable, +5.5 % on spatial7 or a kept panic path,
    /// by how the compiler took it; BENCHMARKS.md.)
    #[inline(always)]
    fn trailing_update(
        &mut self,
        start: usize,
        count: usize,
        cols: &[[f64; QP_SIZE]; 4],
    ) {
        let [c0, c1, c2, c3] = cols;
        for i in start..QP_SIZE {
            if i >= count {
                break;
            }
            let (x0, x1, x2, x3) = (c0[i], c1[i], c2[i], c3[i]);
            // Checked slices: on thumbv7em the compiler does not carry start ≤ i through the loop.
            let (Some(row), Some(y0), Some(y1), Some(y2), Some(y3)) = (
                self.l[i].get_mut(start..=i),
                c0.get(start..=i),
                c1.get(start..=i),
                c2.get(start..=i),
                c3.get(start..=i),
            ) else {
                continue;
            };
            for ((((a, &y0), &y1), &y2), &y3) in row
                .iter_mut()
                .zip(y0)
                .zip(y1)
                .zip(y2)
                .zip(y3)
            {
                *a = (((*a - x0 * y0) - x1 * y1) - x2 * y2) - x3 * y3;
            }
        }
    }

    /// Columns j..j + width of L (width ≤ 4) from their updated entries,
    /// row by row: in a row the panel's entries are contiguous, and entry
    /// (i, j + t) takes the terms of the columns before it in column order,
    /// then the division by its pivot (a multiplication by `inv`): the
    /// order of the row-by-row factorisation, so the same bits (a column at
    /// a time, strided, cost 3.8k instructions per QP on hrpcable, this
    /// 2.2k). Each row's entries are also written to `cols`. Err(variable)
    /// at the first pivot (in column order) not above the floor.
    #[inline(always)]
    fn panel(
        &mut self,
        j: usize,
        width: usize,
        count: usize,
        floor: f64,
        cols: &mut [[f64; QP_SIZE]; 4],
    ) -> Result<(), u32> {
        let count = count.min(QP_SIZE);
        let head = (j + width).min(count);
        if width == 4 && j + 3 < count {
            let [c0, c1, c2, c3] = cols;
            let (j1, j2, j3) = (j + 1, j + 2, j + 3);
            // The diagonal block, written out: each row ends at its pivot.
            let i0 = self.pivot(j, self.l[j][j], floor)?;
            let l = &self.l;
            let (r1, r2, r3) = (&l[j1], &l[j2], &l[j3]);
            let (a10, a11) = (r1[j], r1[j1]);
            let (a20, a21, a22) = (r2[j], r2[j1], r2[j2]);
            let (a30, a31, a32, a33) = (r3[j], r3[j1], r3[j2], r3[j3]);
            let y10 = a10 * i0;
            let i1 = self.pivot(j1, a11 - y10 * y10, floor)?;
            let y20 = a20 * i0;
            let y21 = (a21 - y20 * y10) * i1;
            let i2 = self.pivot(j2, (a22 - y20 * y20) - y21 * y21, floor)?;
            let y30 = a30 * i0;
            let y31 = (a31 - y30 * y10) * i1;
            let y32 = ((a32 - y30 * y20) - y31 * y21) * i2;
            let i3 = self.pivot(j3, ((a33 - y30 * y30) - y31 * y31) - y32 * y32, floor)?;
            (self.l[j1][j], c0[j1]) = (y10, y10);
            (self.l[j2][j], self.l[j2][j1], c0[j2], c1[j2]) = (y20, y21, y20, y21);
            (self.l[j3][j], self.l[j3][j1], self.l[j3][j2]) = (y30, y31, y32);
            (c0[j3], c1[j3], c2[j3]) = (y30, y31, y32);
            // The rows below it, each one's four entries contiguous.
            for i in head..count {
                let Some([a0, a1, a2, a3]) = self
                    .l
                    .get_mut(i)
                    .and_then(|r| r.get_mut(j..j + 4)) else {
                    continue;
                };
                let v0 = *a0 * i0;
                let v1 = (*a1 - v0 * y10) * i1;
                let v2 = ((*a2 - v0 * y20) - v1 * y21) * i2;
                let v3 = (((*a3 - v0 * y30) - v1 * y31) - v2 * y32) * i3;
                (*a0, *a1, *a2, *a3) = (v0, v1, v2, v3);
                (c0[i], c1[i], c2[i], c3[i]) = (v0, v1, v2, v3);
            }
            return Ok(());
        }
        // A narrower panel (the last pass): the same by a loop over its columns.
        for i in j..count {
            for t in 0..(i - j + 1).min(width).min(4) {
                let c = j + t;
                // c ≤ i < QP_SIZE restated: the compiler does not derive it from t's range, and would keep a bounds check.
                if c > i || i >= QP_SIZE {
                    break;
                }
                let mut a = self.l[i][c];
                for col in cols.iter().take(t) {
                    a -= col[i] * col[c];
                }
                if c == i {
                    self.pivot(i, a, floor)?;
                } else {
                    let v = a * self.inv[c];
                    self.l[i][c] = v;
                    if let Some(col) = cols.get_mut(t) {
                        col[i] = v;
                    }
                }
            }
        }
        Ok(())
    }

    /// Row i's pivot, when above the floor: L_ii = √pivot in place, and its
    /// inverse, kept in `inv` and returned; else Err(its variable).
    #[inline(always)]
    fn pivot(&mut self, i: usize, pivot: f64, floor: f64) -> Result<f64, u32> {
        if !(pivot > floor) {
            return Err(self.order[i] as u32);
        }
        let diag = libm::sqrt(pivot);
        let inv = 1.0 / diag;
        self.l[i][i] = diag;
        self.inv[i] = inv;
        Ok(inv)
    }

    /// The free variables in index order (`order`, `count`, `free`) and the
    /// lower triangle of H_FF in `l`; returns the count.
    #[inline(always)]
    fn gather(
        &mut self,
        hessian: &[[f64; QP_SIZE]; QP_SIZE],
        free: &[bool; QP_SIZE],
    ) -> usize {
        let mut count = 0;
        for (i, &f_i) in free.iter().enumerate() {
            if f_i {
                if let Some(slot) = self.order.get_mut(count) {
                    *slot = i;
                }
                count += 1;
            }
        }
        // Entry by entry: a row copy would be a memcpy call per row.
        let order = self.order;
        for (k, row) in self.l.iter_mut().enumerate().take(count) {
            let Some(h_i) = hessian.get(order[k]) else {
                continue;
            };
            for (slot, &o) in row.iter_mut().zip(order.iter()).take(k + 1) {
                *slot = h_i.get(o).copied().unwrap_or(0.0);
            }
        }
        self.count = count;
        self.free = *free;
        count
    }

    /// Variable i joins the free set as the last row of the factor.
    fn append(
        &mut self,
        hessian: &[[f64; QP_SIZE]; QP_SIZE],
        i: usize,
        floor: f64,
    ) -> Result<(), u32> {
        let k = self.count;
        let (Some(h_i), true) = (hessian.get(i), k < QP_SIZE) else {
            return Ok(());
        };
        // L_F l = H_{F,i} by the solves' forward substitution (two rows of L per pass on a larger QP), then into row k.
        let mut s = [0.0; QP_SIZE];
        for (slot, &o) in s.iter_mut().zip(self.order.iter()).take(k) {
            *slot = h_i.get(o).copied().unwrap_or(0.0);
        }
        self.forward_substitution(&mut s, k);
        let mut pivot = h_i.get(i).copied().unwrap_or(0.0);
        for &v in s.iter().take(k) {
            pivot -= v * v;
        }
        let Some(row) = self.l.get_mut(k) else {
            return Ok(());
        };
        for (slot, &v) in row.iter_mut().zip(s.iter()).take(k) {
            *slot = v;
        }
        // Row k is variable i's (past `count` until its pivot passes, so a failure leaves the factor as it was).
        if let Some(slot) = self.order.get_mut(k) {
            *slot = i;
        }
        self.pivot(k, pivot, floor)?;
        self.count = k + 1;
        if let Some(f) = self.free.get_mut(i) {
            *f = true;
        }
        Ok(())
    }

    /// Variable i leaves the free set: close its row and column, then
    /// the rank-one update of the block below it.
    fn remove(&mut self, i: usize) {
        let count = self.count.min(QP_SIZE);
        let Some(pos) = self.order[..count].iter().position(|&o| o == i) else {
            return;
        };
        let last = count - 1;
        let mut w = [0.0; QP_SIZE];
        for r in 0..(QP_SIZE - 1) {
            if r < pos {
                continue;
            }
            if r >= last {
                break;
            }
            let (upper, lower) = self.l.split_at_mut(r + 1);
            let (Some(row), Some(below)) = (upper.last_mut(), lower.first()) else {
                break;
            };
            w[r] = below.get(pos).copied().unwrap_or(0.0);
            for (a, &b) in row.iter_mut().zip(below.iter()).take(pos) {
                *a = b;
            }
            for (a, &b) in row.iter_mut().skip(pos).zip(below.iter().skip(pos + 1)) {
                *a = b;
            }
            self.order[r] = self.order[r + 1];
            // Row r is row r + 1 now, its diagonal too: the division is kept with it.
            self.inv[r] = self.inv[r + 1];
        }
        for j in 0..QP_SIZE {
            if j < pos {
                continue;
            }
            if j >= last {
                break;
            }
            let l_jj = self.l[j][j];
            let w_j = w[j];
            // One division per column, not one per entry (a division costs several multiplications): 1/l_jj is kept beside l_jj (`inv`, the same bits as dividing again). No overflow to guard against, as hypot would: l_jj² is a pivot of H_FF.
            let r = libm::sqrt(l_jj * l_jj + w_j * w_j);
            let inv_r = 1.0 / r;
            let inv_l = self.inv[j];
            let c = r * inv_l;
            let inv_c = l_jj * inv_r;
            let s = w_j * inv_l;
            self.l[j][j] = r;
            self.inv[j] = inv_r;
            for k in (j + 1)..QP_SIZE {
                if k >= last {
                    break;
                }
                let l_kj = (self.l[k][j] + s * w[k]) * inv_c;
                self.l[k][j] = l_kj;
                w[k] = c * w[k] - s * l_kj;
            }
        }
        self.count = last;
        if let Some(f) = self.free.get_mut(i) {
            *f = false;
        }
    }

    /// r_F ← H_FF⁻¹ r_F in place; the fixed entries of r are left as they are.
    fn solve(&mut self, r: &mut [f64; QP_SIZE]) {
        let count = self.count;
        let mut s = [0.0; QP_SIZE];
        for a in 0..QP_SIZE {
            if a >= count {
                break;
            }
            s[a] = r.get(self.order[a]).copied().unwrap_or(0.0);
        }
        self.forward_substitution(&mut s, count);
        self.forward = s;
        self.forward_rows = count;
        self.forward_valid = true;
        self.backward(&mut s, r);
    }

    /// The solve that follows a drop, from the last one's forward
    /// substitution: when the only change since that `solve` is that
    /// variable i (`joined`) joined as the last row k, fixed until then at
    /// x_i, the right-hand side −d_F − H_{F,A} x_A changed by
    /// r_F ← r_F + H_{F,i} x_i, and the joined row l solves L_F l = H_{F,i},
    /// so L⁻¹ r_F ← s + x_i l without a forward substitution; row k's entry
    /// is (r_i − l·s)/L_kk, r_i = −d_i − H_{i,A} x_A. The subproblem's
    /// optimum goes into the free entries of r. Returns false, doing
    /// nothing, when the last forward substitution does not fit (anything
    /// else changed, or the last row is not variable `joined`).
    fn solve_after_join(
        &mut self,
        hessian: &[[f64; QP_SIZE]; QP_SIZE],
        gradient: &[f64; QP_SIZE],
        x: &[f64; QP_SIZE],
        joined: usize,
        r: &mut [f64; QP_SIZE],
    ) -> bool {
        let k = self.forward_rows;
        if !(self.forward_valid && self.valid && self.count == k + 1 && k < QP_SIZE)
            || self.order[k] != joined
        {
            return false;
        }
        let (Some(h_i), Some(&d_i), Some(&x_joined)) = (
            hessian.get(joined),
            gradient.get(joined),
            x.get(joined),
        ) else {
            return false;
        };
        let mut v = -d_i;
        for ((&h_ij, &f_j), &x_j) in h_i.iter().zip(self.free.iter()).zip(x.iter()) {
            if !f_j {
                v -= h_ij * x_j;
            }
        }
        let mut s = self.forward;
        let row = &self.l[k];
        for (s_a, &l_a) in s.iter_mut().zip(row.iter()).take(k) {
            *s_a += x_joined * l_a;
            v -= l_a * *s_a;
        }
        s[k] = v * self.inv[k];
        self.forward = s;
        self.forward_rows = k + 1;
        self.backward(&mut s, r);
        true
    }

    /// L s' = s in place over the first `count` rows. From QP size
    /// `PAIRED_ROWS_FROM` on, two rows per pass over s: row a + 1's dot
    /// product over the entries before a is summed beside row a's (each in
    /// column order, its own chain), then takes row a's new entry last, as
    /// the one-row form does: the same bits.
    #[inline(always)]
    fn forward_substitution(&self, s: &mut [f64; QP_SIZE], count: usize) {
        let mut first = 0;
        if QP_SIZE >= PAIRED_ROWS_FROM {
            let count = count.min(QP_SIZE);
            while first + 1 < count {
                let a = first;
                let (mut v0, mut v1) = (s[a], s[a + 1]);
                for ((&x0, &x1), &y) in self
                    .l[a][..a]
                    .iter()
                    .zip(self.l[a + 1][..a].iter())
                    .zip(s[..a].iter())
                {
                    v0 -= x0 * y;
                    v1 -= x1 * y;
                }
                let s0 = v0 * self.inv[a];
                s[a] = s0;
                s[a + 1] = (v1 - self.l[a + 1][a] * s0) * self.inv[a + 1];
                first += 2;
            }
        }
        // One row per pass: every row of a small QP (over a constant range,
        // which the compiler unrolls), the odd last row of a paired one.
        for a in first..QP_SIZE {
            if a >= count {
                break;
            }
            let mut v = s[a];
            for (x, y) in self.l[a][..a].iter().zip(s[..a].iter()) {
                v -= x * y;
            }
            s[a] = v * self.inv[a];
        }
    }

    /// Lᵀ U = s, scattered into the free entries of r (s is overwritten).
    // Inlined in both solves (out of line it costs a call and a copy of s per solve: measured, 3 % more instructions per step on planar4).
    #[inline(always)]
    fn backward(&self, s: &mut [f64; QP_SIZE], r: &mut [f64; QP_SIZE]) {
        let count = self.count;
        // Lᵀ U = s by columns of Lᵀ (rows of L), so that the inner loop is
        // contiguous. On the longer rows of a larger QP two rows per pass over
        // s (row a's term, then row a − 1's: the order of the one-row form, so
        // the same bits) halve the passes; on the short rows of a small one
        // the one-row loop over a constant range, which the compiler unrolls,
        // is faster (measured: BENCHMARKS.md, 2026-12-20).
        let mut rows = QP_SIZE;
        if QP_SIZE >= PAIRED_ROWS_FROM {
            let mut a = count.min(QP_SIZE);
            // a ≤ QP_SIZE restated each pass: the compiler does not carry it
            // through the loop, and would check every index (x86-64).
            while a >= 2 && a <= QP_SIZE {
                let (hi, lo) = (a - 1, a - 2);
                let u_hi = s[hi] * self.inv[hi];
                s[hi] = u_hi;
                s[lo] -= self.l[hi][lo] * u_hi;
                let u_lo = s[lo] * self.inv[lo];
                s[lo] = u_lo;
                for ((v, &l_hi), &l_lo) in s[..lo]
                    .iter_mut()
                    .zip(self.l[hi].iter())
                    .zip(self.l[lo].iter())
                {
                    *v -= l_hi * u_hi;
                    *v -= l_lo * u_lo;
                }
                a -= 2;
            }
            rows = a;
        }
        // One row per pass: every row of a small QP, row 0 of a paired one
        // with an odd count.
        for a in (0..rows.min(QP_SIZE)).rev() {
            if a >= count {
                continue;
            }
            let u_a = s[a] * self.inv[a];
            s[a] = u_a;
            for (v, &l_ac) in s[..a].iter_mut().zip(self.l[a].iter()) {
                *v -= l_ac * u_a;
            }
        }
        for a in 0..QP_SIZE {
            if a >= count {
                break;
            }
            if let Some(o) = r.get_mut(self.order[a]) {
                *o = s[a];
            }
        }
    }
}

/// The QP solver's scratch between solves, kept by the controller (and by
/// a `QpWorkspace`): in the loops form, the factor itself, reset at the
/// start of each solve, so that no solve zeroes its 8·QP_SIZE² bytes again.
#[derive(Clone, Copy, Debug, PartialEq)]
struct QpScratch {
    factor: FreeFactor,
}

impl QpScratch {
    const fn new() -> Self {
        QpScratch {
            factor: FreeFactor::new(),
        }
    }
}

/// The box QP by the active-set method (`solve_qp_in`), in the scratch's
/// factor.
fn solve_qp(
    scratch: &mut QpScratch,
    h: &[[f64; QP_SIZE]; QP_SIZE],
    d: &[f64; QP_SIZE],
    warm: &[Bound; QP_SIZE],
    lower: f64,
    upper: f64,
) -> QpSolution {
    scratch.factor.reset();
    solve_qp_in(&mut scratch.factor, h, d, warm, lower, upper)
}

/// Scratch, see [`FreeFactor`]: no state, so every two are equal.
impl PartialEq for FreeFactor {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl core::fmt::Debug for FreeFactor {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str("FreeFactor { .. }")
    }
}

//! The small array helpers the whole module uses (generic over the length,
//! inlined): differences, scaled sums, norms, finiteness, the cable stretch
//! and clamping.

use super::*;

/// x − y.
#[inline(always)]
pub(crate) fn difference<const K: usize>(x: &[f64; K], y: &[f64; K]) -> [f64; K] {
    let mut out = *x;
    for (o, v) in out.iter_mut().zip(y.iter()) {
        *o -= *v;
    }
    out
}

/// x + a·y.
#[inline(always)]
pub(crate) fn add_scaled<const K: usize>(x: &[f64; K], a: f64, y: &[f64; K]) -> [f64; K] {
    let mut out = *x;
    for (o, v) in out.iter_mut().zip(y.iter()) {
        *o += a * *v;
    }
    out
}

/// Σ x_i².
#[inline(always)]
pub(crate) fn squared_norm<const K: usize>(x: &[f64; K]) -> f64 {
    x.iter().fold(0.0, |acc, v| acc + v * v)
}

/// Σ a_i b_i in two partial sums, of the even and of the odd entries, so
/// that the additions form two chains of K/2 rather than one of K (they
/// vectorise, and a chain's latency is what a dot product waits on).
#[inline(always)]
pub(crate) fn dot<const K: usize>(a: &[f64; K], b: &[f64; K]) -> f64 {
    let (mut even, mut odd) = (0.0, 0.0);
    let (pairs_a, pairs_b) = (a.chunks_exact(2), b.chunks_exact(2));
    let tail = match (pairs_a.remainder(), pairs_b.remainder()) {
        ([x], [y]) => x * y,
        _ => 0.0,
    };
    for (p, q) in pairs_a.zip(pairs_b) {
        if let ([p0, p1], [q0, q1]) = (p, q) {
            even += p0 * q0;
            odd += p1 * q1;
        }
    }
    (even + odd) + tail
}

/// h[i][j] = h[j][i] = v: an entry of a symmetric matrix and its mirror, in
/// one statement (H_c's off-diagonal entries; the indices are constants, so
/// after inlining there is nothing to check).
#[inline(always)]
pub(crate) fn set_symmetric<const K: usize>(h: &mut [[f64; K]; K], i: usize, j: usize, v: f64) {
    h[i][j] = v;
    h[j][i] = v;
}

/// max |x_i|, NaN entries skipped.
#[inline(always)]
pub(crate) fn max_abs<const K: usize>(x: &[f64; K]) -> f64 {
    x.iter().fold(0.0, |acc, v| larger(acc, libm::fabs(*v)))
}

/// max(acc, v) for an `acc` that is not NaN, and acc when v is NaN: what
/// `acc.max(v)` gives, in one comparison (f64::max must also return v when
/// acc is NaN, three more instructions per call on x86).
#[inline(always)]
pub(crate) fn larger(acc: f64, v: f64) -> f64 {
    if v > acc {
        v
    } else {
        acc
    }
}

/// Every entry finite, without a branch per entry: v − v is 0 for a finite
/// v and NaN for ±∞ or NaN, and a NaN stays in a sum, so the sums are 0
/// exactly when every entry is finite (never overflowing, as a sum of the
/// entries themselves could). Four sums, so that it vectorises: checking the
/// inputs of a step entry by entry (the reference's h_p samples among them)
/// cost 930 instructions per step on hrpcable.
#[inline(always)]
pub(crate) fn all_finite(x: &[f64]) -> bool {
    let mut sums = [0.0f64; 4];
    let mut chunks = x.chunks_exact(4);
    for chunk in &mut chunks {
        for (s, &v) in sums.iter_mut().zip(chunk.iter()) {
            *s += v - v;
        }
    }
    for &v in chunks.remainder() {
        sums[0] += v - v;
    }
    (sums[0] + sums[1]) + (sums[2] + sums[3]) == 0.0
}

/// 1 + τ/EA: a cable under tension τ is this many times its paid-out length.
#[inline(always)]
pub(crate) fn stretch(tension: f64) -> f64 {
    1.0 + tension.max(0.0) * CABLE_COMPLIANCE
}

/// v clamped to [lo, hi] (lo ≤ hi, neither NaN); NaN becomes lo. By
/// comparisons: f64::max/min also handle NaN limits, which these never are.
#[inline(always)]
pub(crate) fn clamp(v: f64, lo: f64, hi: f64) -> f64 {
    let v = if v > lo { v } else { lo };
    if v < hi {
        v
    } else {
        hi
    }
}

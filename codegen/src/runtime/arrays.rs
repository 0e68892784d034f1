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

/// max |x_i|.
#[inline(always)]
pub(crate) fn max_abs<const K: usize>(x: &[f64; K]) -> f64 {
    x.iter().fold(0.0f64, |acc, v| acc.max(libm::fabs(*v)))
}

/// Every entry finite.
#[inline(always)]
pub(crate) fn all_finite<const K: usize>(x: &[f64; K]) -> bool {
    x.iter().all(|v| v.is_finite())
}

/// 1 + τ/EA: a cable under tension τ is this many times its paid-out length.
#[inline(always)]
pub(crate) fn stretch(tension: f64) -> f64 {
    1.0 + tension.max(0.0) * CABLE_COMPLIANCE
}

/// v clamped to [lo, hi]; NaN becomes lo.
#[inline(always)]
pub(crate) fn clamp(v: f64, lo: f64, hi: f64) -> f64 {
    v.max(lo).min(hi)
}

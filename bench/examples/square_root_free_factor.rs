//! A square-root-free factor (LDLᵀ, DAQP's) against the Cholesky factor the
//! generated solver uses, both right-looking and written alike (plain
//! loops), on random positive definite matrices of a 12-variable QP (the
//! size where the generated solver's margin over DAQP is smallest): per
//! pivot, Cholesky's critical path is √p then 1/√p, LDLᵀ's one division.
//! Timed back to back in alternating order. An optional argument factors
//! only the first k rows.
//!
//! `cargo run --release -p cdpr-bench --example square_root_free_factor [-- k]`

#![allow(clippy::needless_range_loop)]

mod common;

use common::Rng;
use std::time::Instant;

const N: usize = 12;
fn spd(rng: &mut Rng) -> [[f64; N]; N] {
    let mut a = [[0.0; N]; N];
    for i in 0..N {
        for j in 0..N {
            a[i][j] = rng.next() - 0.5;
        }
    }
    let mut h = [[0.0; N]; N];
    for i in 0..N {
        for j in 0..N {
            let mut s = 0.0;
            for k in 0..N {
                s += a[i][k] * a[j][k];
            }
            h[i][j] = s + if i == j { 0.5 } else { 0.0 };
        }
    }
    h
}
// right-looking Cholesky, 1 column at a time (chain: sqrt, div)
#[inline(never)]
fn chol(h: &[[f64; N]; N], l: &mut [[f64; N]; N], inv: &mut [f64; N], count: usize) {
    for i in 0..N {
        for j in 0..=i {
            l[i][j] = h[i][j];
        }
    }
    let mut col = [0.0; N];
    for j in 0..count {
        let d = l[j][j].sqrt();
        let r = 1.0 / d;
        l[j][j] = d;
        inv[j] = r;
        for i in j + 1..count {
            let v = l[i][j] * r;
            l[i][j] = v;
            col[i] = v;
        }
        for i in j + 1..count {
            let x = col[i];
            for k in j + 1..=i {
                l[i][k] -= x * col[k];
            }
        }
    }
}
#[inline(never)]
fn ldl(h: &[[f64; N]; N], l: &mut [[f64; N]; N], rd: &mut [f64; N], count: usize) {
    for i in 0..N {
        for j in 0..=i {
            l[i][j] = h[i][j];
        }
    }
    let mut w = [0.0; N];
    for j in 0..count {
        let d = l[j][j];
        let r = 1.0 / d;
        l[j][j] = d;
        rd[j] = r;
        for i in j + 1..count {
            let v = l[i][j];
            w[i] = v;
            l[i][j] = v * r;
        }
        for i in j + 1..count {
            let x = l[i][j];
            for k in j + 1..=i {
                l[i][k] -= x * w[k];
            }
        }
    }
}
fn main() {
    let mut rng = Rng(0x1234567);
    let hs: Vec<_> = (0..3000).map(|_| spd(&mut rng)).collect();
    let mut l = [[0.0; N]; N];
    let mut inv = [0.0; N];
    let count = std::env::args()
        .nth(1)
        .map(|s| s.parse().unwrap())
        .unwrap_or(N);
    for round in 0..3 {
        let mut tc = 0u128;
        let mut tl = 0u128;
        for pass in 0..20 {
            for (k, h) in hs.iter().enumerate() {
                let h = std::hint::black_box(*h);
                if (k + pass) % 2 == 0 {
                    let t = Instant::now();
                    chol(&h, &mut l, &mut inv, count);
                    std::hint::black_box(&l);
                    tc += t.elapsed().as_nanos();
                    let t = Instant::now();
                    ldl(&h, &mut l, &mut inv, count);
                    std::hint::black_box(&l);
                    tl += t.elapsed().as_nanos();
                } else {
                    let t = Instant::now();
                    ldl(&h, &mut l, &mut inv, count);
                    std::hint::black_box(&l);
                    tl += t.elapsed().as_nanos();
                    let t = Instant::now();
                    chol(&h, &mut l, &mut inv, count);
                    std::hint::black_box(&l);
                    tc += t.elapsed().as_nanos();
                }
            }
        }
        let n = 60000.0;
        println!(
            "round {round}: chol {:.1} ns, ldl {:.1} ns, ratio {:.3}",
            tc as f64 / n,
            tl as f64 / n,
            tc as f64 / tl as f64
        );
    }
}

//! Issue 16's Kronecker structure in the QP's solve, measured: H_c =
//! (I ⊗ A)ᵀ S (I ⊗ A) + D ⊗ I_m (A = M⁻¹W of n rows, S = C₁ ⊗ Q_P + C₂ ⊗ Q_V
//! and D = K_U I + k_Δu QᵀQ constant; `codegen/src/emit/prediction.rs`
//! builds H_c this way), so the free block's solve H_FF x = r can go
//! through Woodbury,
//!
//! ```text
//! H_FF⁻¹ = B⁻¹ − B⁻¹ J_Fᵀ (S⁻¹ + J_F B⁻¹ J_Fᵀ)⁻¹ J_F B⁻¹,   B = (D ⊗ I)_FF,  J_F = (I ⊗ A)_{:,F},
//! ```
//!
//! with S⁻¹ known at generation time, B block-diagonal by cable (each
//! block D restricted to the cable's free times, at most h_c × h_c) and an
//! h_c·n system instead of the p free variables'. HRPCable's sizes and
//! weights (m = 8, n = 6, h_c = 3, h_p = 6; A random at its scale, two
//! variables fixed), both forms written alike (plain loops), timed back to
//! back in alternating order; the two answers agree to rounding.
//!
//! `cargo run --release -p cdpr-bench --example kronecker_solve`

#![allow(clippy::needless_range_loop)]

mod common;

use common::Rng;
use std::time::Instant;

const M: usize = 8;
const N: usize = 6;
const HC: usize = 3;
const Q: usize = M * HC;
const R: usize = N * HC;
fn chol_in_place<const K: usize>(a: &mut [[f64; K]; K], k: usize) {
    for j in 0..k {
        let d = a[j][j].sqrt();
        let inv = 1.0 / d;
        a[j][j] = d;
        for i in j + 1..k {
            a[i][j] *= inv;
        }
        for i in j + 1..k {
            let x = a[i][j];
            for c in j + 1..=i {
                a[i][c] -= x * a[c][j];
            }
        }
    }
}
fn chol_solve<const K: usize>(l: &[[f64; K]; K], k: usize, b: &mut [f64; K]) {
    for i in 0..k {
        let mut v = b[i];
        for j in 0..i {
            v -= l[i][j] * b[j];
        }
        b[i] = v / l[i][i];
    }
    for i in (0..k).rev() {
        let mut v = b[i];
        for j in i + 1..k {
            v -= l[j][i] * b[j];
        }
        b[i] = v / l[i][i];
    }
}
struct Case {
    a: [[f64; M]; N],
    h: [[f64; Q]; Q],
    free: [bool; Q],
    r: [f64; Q],
}
#[inline(never)]
fn dense(c: &Case, x: &mut [f64; Q]) {
    let mut idx = [0usize; Q];
    let mut p = 0;
    for i in 0..Q {
        if c.free[i] {
            idx[p] = i;
            p += 1;
        }
    }
    let mut l = [[0.0; Q]; Q];
    for i in 0..p {
        for j in 0..=i {
            l[i][j] = c.h[idx[i]][idx[j]];
        }
    }
    chol_in_place(&mut l, p);
    let mut b = [0.0; Q];
    for i in 0..p {
        b[i] = c.r[idx[i]];
    }
    chol_solve(&l, p, &mut b);
    for i in 0..p {
        x[idx[i]] = b[i];
    }
}
#[inline(never)]
fn woodbury(c: &Case, d: &[[f64; HC]; HC], s_inv: &[[f64; R]; R], x: &mut [f64; Q]) {
    // B⁻¹ per cable: D restricted to the cable's free times, inverted (≤ 3×3, by Cholesky).
    // binv[cable][t][s] (zero where t or s is fixed); variable index = t*M + cable.
    let mut binv = [[[0.0; HC]; HC]; M];
    for cab in 0..M {
        let mut ts = [0usize; HC];
        let mut k = 0;
        for t in 0..HC {
            if c.free[t * M + cab] {
                ts[k] = t;
                k += 1;
            }
        }
        let mut l = [[0.0; HC]; HC];
        for i in 0..k {
            for j in 0..=i {
                l[i][j] = d[ts[i]][ts[j]];
            }
        }
        chol_in_place(&mut l, k);
        for col in 0..k {
            let mut e = [0.0; HC];
            e[col] = 1.0;
            chol_solve(&l, k, &mut e);
            for row in 0..k {
                binv[cab][ts[row]][ts[col]] = e[row];
            }
        }
    }
    // K = S⁻¹ + J_F B⁻¹ J_Fᵀ, block (t, s) = A diag(binv[.][t][s]) Aᵀ.
    let mut k = *s_inv;
    for t in 0..HC {
        for s in 0..=t {
            for i in 0..N {
                for j in 0..N {
                    if t == s && j > i {
                        continue;
                    }
                    let mut v = 0.0;
                    for cab in 0..M {
                        v += c.a[i][cab] * binv[cab][t][s] * c.a[j][cab];
                    }
                    k[t * N + i][s * N + j] += v;
                }
            }
        }
    }
    chol_in_place(&mut k, R);
    // y = B⁻¹ r (fixed entries of r ignored), z = J_F y, solve K w = z, x = y − B⁻¹ J_Fᵀ w.
    let mut y = [0.0; Q];
    for cab in 0..M {
        for t in 0..HC {
            let mut v = 0.0;
            for s in 0..HC {
                v += binv[cab][t][s] * c.r[s * M + cab];
            }
            y[t * M + cab] = v;
        }
    }
    let mut z = [0.0; R];
    for t in 0..HC {
        for i in 0..N {
            let mut v = 0.0;
            for cab in 0..M {
                v += c.a[i][cab] * y[t * M + cab];
            }
            z[t * N + i] = v;
        }
    }
    chol_solve(&k, R, &mut z);
    let mut u = [0.0; Q];
    for t in 0..HC {
        for cab in 0..M {
            let mut v = 0.0;
            for i in 0..N {
                v += c.a[i][cab] * z[t * N + i];
            }
            u[t * M + cab] = v;
        }
    }
    for cab in 0..M {
        for t in 0..HC {
            if !c.free[t * M + cab] {
                continue;
            }
            let mut v = 0.0;
            for s in 0..HC {
                v += binv[cab][t][s] * u[s * M + cab];
            }
            x[t * M + cab] = y[t * M + cab] - v;
        }
    }
}
fn main() {
    let mut rng = Rng(0x9e3779b97f4a7c15);
    // D: K_U I + k_Δu QᵀQ (first differences, h_c = 3), hrpcable's weights.
    let (ku, kdu) = (3.3e-3, 0.3);
    let mut d = [[0.0; HC]; HC];
    for t in 0..HC {
        d[t][t] = ku + kdu * if t + 1 < HC { 2.0 } else { 1.0 };
        if t + 1 < HC {
            d[t][t + 1] = -kdu;
            d[t + 1][t] = -kdu;
        }
    }
    // S = C₁⊗Q_P + C₂⊗Q_V, C₁, C₂ Gram matrices of the prediction's α, β (h_p = 6).
    let dt = 0.01f64;
    let mut c1 = [[0.0; HC]; HC];
    let mut c2 = [[0.0; HC]; HC];
    for kk in 0..6 {
        for j in 0..HC {
            for l in 0..HC {
                let a = |j: usize| {
                    if kk >= j {
                        ((kk - j) as f64 + 0.5) * dt * dt
                    } else {
                        0.0
                    }
                };
                let b = |j: usize| if kk >= j { dt } else { 0.0 };
                c1[j][l] += a(j) * a(l);
                c2[j][l] += b(j) * b(l);
            }
        }
    }
    let qp = [2e7, 2e7, 3.3e7, 2e7, 2e7, 2e7];
    let qv = [1.2e-3, 0.6e-3, 0.6e-3, 0.6e-3, 1.3e-3, 0.6e-3];
    let mut s = [[0.0; R]; R];
    for t in 0..HC {
        for u in 0..HC {
            for i in 0..N {
                s[t * N + i][u * N + i] = c1[t][u] * qp[i] + c2[t][u] * qv[i] * 1e4;
            }
        }
    }
    // S⁻¹ (generation time).
    let mut l = s;
    chol_in_place(&mut l, R);
    let mut s_inv = [[0.0; R]; R];
    for col in 0..R {
        let mut e = [0.0; R];
        e[col] = 1.0;
        chol_solve(&l, R, &mut e);
        for row in 0..R {
            s_inv[row][col] = e[row];
        }
    }
    let cases: Vec<Case> = (0..3000)
        .map(|_| {
            let mut a = [[0.0; M]; N];
            for i in 0..N {
                for j in 0..M {
                    a[i][j] = (rng.next() - 0.5) * 0.1;
                }
            }
            let mut h = [[0.0; Q]; Q];
            for t in 0..HC {
                for u in 0..HC {
                    for ci in 0..M {
                        for cj in 0..M {
                            let mut v = 0.0;
                            for i in 0..N {
                                v += a[i][ci] * s[t * N + i][u * N + i] * a[i][cj];
                            }
                            h[t * M + ci][u * M + cj] = v + if ci == cj { d[t][u] } else { 0.0 };
                        }
                    }
                }
            }
            let mut free = [true; Q];
            for _ in 0..2 {
                free[(rng.next() * Q as f64) as usize % Q] = false;
            }
            let r: [f64; Q] = std::array::from_fn(|_| rng.next() - 0.5);
            Case { a, h, free, r }
        })
        .collect();
    // Agreement.
    let mut worst = 0.0f64;
    for c in &cases[..200] {
        let (mut x1, mut x2) = ([0.0; Q], [0.0; Q]);
        dense(c, &mut x1);
        woodbury(c, &d, &s_inv, &mut x2);
        let scale = x1.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for i in 0..Q {
            worst = worst.max((x1[i] - x2[i]).abs() / scale);
        }
    }
    println!("largest relative difference {worst:.2e}");
    for round in 0..3 {
        let (mut td, mut tw) = (0u128, 0u128);
        for pass in 0..10 {
            for (k, c) in cases.iter().enumerate() {
                let mut x = [0.0; Q];
                // Each solve timed on its own, the two in alternating order.
                let mut timed = |solve: &dyn Fn(&mut [f64; Q])| {
                    let t = Instant::now();
                    solve(&mut x);
                    std::hint::black_box(&x);
                    t.elapsed().as_nanos()
                };
                let c = std::hint::black_box(c);
                let dense_first = (k + pass) % 2 == 0;
                let first = if dense_first {
                    timed(&|x| dense(c, x))
                } else {
                    timed(&|x| woodbury(c, &d, &s_inv, x))
                };
                let second = if dense_first {
                    timed(&|x| woodbury(c, &d, &s_inv, x))
                } else {
                    timed(&|x| dense(c, x))
                };
                let (dense_ns, woodbury_ns) = if dense_first {
                    (first, second)
                } else {
                    (second, first)
                };
                td += dense_ns;
                tw += woodbury_ns;
            }
        }
        println!("round {round}: dense Cholesky of H_FF + solve {:.0} ns, Woodbury {:.0} ns, Woodbury / dense {:.2}", td as f64 / 3e4, tw as f64 / 3e4, tw as f64 / td as f64);
    }
}

//! Emits the discrete model (eq. 3), the condensed prediction (eq. 4) and the
//! QP's Hessian and gradient (eqs. 5-11) in the structure generation time knows.
//!
//! With A = [[I, Δt T],[0, I]] (semi-implicit Euler, `cdpr_reference::discrete`),
//! A^k = [[I, kΔt T],[0, I]], and with B_v = Δt M⁻¹W, P = Δt T B_v (so B = [P; B_v]):
//!
//! ```text
//! A^k B = [(k+1) P; B_v]                  Σ_{i<q} A^i B = [q(q+1)/2 P; q B_v]
//! E_{k,j} = [α_kj P; β_kj B_v]            (integers α, β fixed by k, j, h_c and the move blocking b)
//! D_k y + F_k = [x + kΔt Tν + k(k+1)/2 v_p;  ν + k v_v]
//! ```
//!
//! so with K_Y = diag(w_p, w_v) per step, G_P = Pᵀ diag(w_p) P, G_V = B_vᵀ diag(w_v) B_v:
//!
//! ```text
//! H_c[j,l] = C₁[j,l] G_P + C₂[j,l] G_V + (K_U δ_jl + k_Δu (QᵀQ)_jl) I,   C₁ = Σ_k α_kj α_kl, C₂ = Σ_k β_kj β_kl
//! d_j      = Pᵀ (w_p ∘ Σ_k α_kj e_k^p) + B_vᵀ (w_v ∘ Σ_k β_kj e_k^v) − k_Δu z_j
//! ```
//!
//! with e_k the free response's error against Y_d. This equals the reference's
//! explicit Eᵀ K_Y E (tested to rounding), at a fraction of the work.

use super::tokens::{combo, comment, f, operand, u};
use super::Ctx;
use proc_macro2::TokenStream;
use quote::{format_ident, quote};

/// α_kj and β_kj for k = 1..h_p (index k−1) and j = 0..h_c−1, with each of
/// the first h_c − 1 moves held `blocking` periods: period i's input is move
/// j(i) = min(⌊i/b⌋, h_c − 1) (`cdpr_reference::prediction`), and A^{k−1−i} B =
/// [(k − i) P; B_v], so α_kj = Σ_{i<k, j(i)=j} (k − i) and β_kj counts those
/// periods. With b = 1: α = k − j, β = 1 for j < min(k, h_c − 1), and the last
/// move's q(q+1)/2 and q, q = k − h_c + 1. Integers, so the sums are exact.
pub fn block_coefficients(hp: usize, hc: usize, blocking: usize) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let mut alpha = vec![vec![0.0; hc]; hp];
    let mut beta = vec![vec![0.0; hc]; hp];
    let blocking = blocking.max(1);
    for k in 1..=hp {
        for i in 0..k {
            let j = (i / blocking).min(hc.saturating_sub(1));
            alpha[k - 1][j] += (k - i) as f64;
            beta[k - 1][j] += 1.0;
        }
    }
    (alpha, beta)
}

/// What every block of eqs. 3-11 is emitted from: the sizes, Δt, the
/// weights and the integer block coefficients of E.
struct Blocks<'a> {
    ctx: &'a Ctx<'a>,
    n: usize,
    m: usize,
    hp: usize,
    hc: usize,
    dt: f64,
    /// K_Y's pose and velocity diagonals.
    wp: Vec<f64>,
    wv: Vec<f64>,
    /// α_kj, β_kj ([`block_coefficients`]).
    alpha: Vec<Vec<f64>>,
    beta: Vec<Vec<f64>>,
    /// The first rotation row of the pose (n for planar motion: none).
    rot0: usize,
    /// Whether the state is predicted over a declared delay.
    ahead: bool,
}

impl Blocks<'_> {
    /// Whether some pose is weighted: otherwise the pose errors, their
    /// sums and what only they read (v_p, Tν) are not written at all.
    fn pose_weighted(&self) -> bool {
        self.wp.iter().any(|w| *w != 0.0)
    }

    /// Whether the discrete model reads the pose: the prediction over a
    /// declared delay only (T⁻¹ comes from the pose's `Geometry`, whose sines
    /// and cosines forward kinematics has computed).
    fn model_reads_pose(&self) -> bool {
        self.ahead
    }

    /// Whether some velocity is weighted (the velocity errors and sums).
    fn velocity_weighted(&self) -> bool {
        self.wv.iter().any(|w| *w != 0.0)
    }

    /// Row `row` of T (twist to pose rate) applied to the vector whose entry
    /// k is `of(k)`: the identity on positions, T⁻¹'s rows on rotations.
    fn t_times(&self, row: usize, of: &dyn Fn(usize) -> TokenStream) -> TokenStream {
        if row < self.rot0 {
            of(row)
        } else {
            let a = u(row - 3);
            let terms: Vec<(f64, TokenStream)> = (0..3)
                .filter(|&c| !(row - 3 < 2 && c == 2))
                .map(|c| {
                    let cl = u(c);
                    let v = of(3 + c);
                    (1.0, quote!(t_inv[#a][#cl] * #v))
                })
                .collect();
            combo(0.0, terms)
        }
    }
}

/// Emit `Prediction`, `DiscreteModel`, `mpc_qp` and the functions it calls
/// (`discrete_model`, `condensed_gradient`, `condensed_hessian`): each block
/// of eqs. 3-11 in the order they depend on.
pub fn emit(ctx: &Ctx) -> TokenStream {
    let r = ctx.robot;
    let (n, hp, hc) = (ctx.n, ctx.hp, ctx.hc);
    let (alpha, beta) = block_coefficients(hp, hc, r.mpc.move_blocking);
    let b = Blocks {
        ctx,
        n,
        m: ctx.m,
        hp,
        hc,
        dt: r.mpc.dt,
        wp: r.mpc.state_weights[..n].to_vec(),
        wv: r.mpc.state_weights[n..].to_vec(),
        alpha,
        beta,
        rot0: if ctx.spatial() { 3 } else { n },
        ahead: cdpr_reference::delay_compensation::prediction_periods(r.mpc.dt, &r.drives.timing)
            > 0,
    };
    // Each function of the output is one block of the equations: its
    // emitters, in order, write its body.
    let body = |blocks: &[fn(&Blocks, &mut Vec<TokenStream>)]| {
        let mut body = Vec::new();
        for block in blocks {
            block(&b, &mut body);
        }
        body
    };
    let model = body(&[velocity_rows, state_over_delay, pose_rows]);
    let gradient = body(&[free_response_errors, weighted_error_sums, gradient]);
    let hessian = body(&[gram_matrices, hessian_blocks]);
    let free_velocity = body(&[free_velocity]);
    let functions = [
        functions::discrete_model(&b, &model),
        functions::condensed_gradient(&gradient),
        functions::condensed_hessian(&hessian),
    ];
    let prediction = functions::mpc_qp_and_types(&b, &free_velocity);
    quote! {
        #prediction
        #(#functions)*
    }
}

/// eq. (3): the velocity rows of B and v.
fn velocity_rows(b: &Blocks, body: &mut Vec<TokenStream>) {
    let (n, m) = (b.n, b.m);
    let dtl = f(b.dt);
    body.push(comment(
        "eq. (3): velocity rows of B and v, B_v = Δt M⁻¹W and v_v = Δt M⁻¹(g − Cẋ)",
    ));
    if b.ctx.spatial() {
        body.push(quote!(let t_inv = angle_rate_inverse_at(geometry)?;));
    }
    for row in 0..n {
        let rl = u(row);
        for i in 0..m {
            let il = u(i);
            body.push(quote!(b_v[#rl][#il] = #dtl * per_tension[#rl][#il];));
        }
        body.push(quote!(v_v[#rl] = #dtl * free_accel[#rl];));
    }
}

/// The state the first set-point acts on, over a declared delay (`delay_compensation`).
fn state_over_delay(b: &Blocks, body: &mut Vec<TokenStream>) {
    let (n, m) = (b.n, b.m);
    let dtl = f(b.dt);
    if !b.ahead {
        return;
    }
    body.push(comment("The state the first set-point acts on (delay_compensation): y ← A y + B τ_acting + v, PREDICTION_PERIODS times, the model held at the measured pose"));
    let twist_rows = (0..n).map(|row| {
        let rl = u(row);
        let terms = (0..m).map(|i| {
            let il = u(i);
            quote!(b_v[#rl][#il] * acting[#il])
        });
        quote!(twist[#rl] #(+ #terms)* + v_v[#rl])
    });
    let pose_rows: Vec<_> = (0..n)
        .map(|row| {
            let rl = u(row);
            let rate = b.t_times(row, &|k| {
                let kl = u(k);
                quote!(twist[#kl])
            });
            {
                let rate = operand(rate);
                quote!(pose[#rl] + #dtl * #rate)
            }
        })
        .collect();
    body.push(quote! {
        let (mut pose, mut twist) = (*pose, *twist);
        for _ in 0..PREDICTION_PERIODS {
            twist = [#(#twist_rows),*];
            pose = [#(#pose_rows),*];
        }
    });
}

/// eq. (3): the pose rows of B and v, and Tν.
fn pose_rows(b: &Blocks, body: &mut Vec<TokenStream>) {
    let (n, m) = (b.n, b.m);
    let dtl = f(b.dt);
    body.push(comment("eq. (3): pose rows of B and v, P = Δt T B_v and v_p = Δt T v_v, and Tν (T: twist to pose rate)"));
    for row in 0..n {
        let rl = u(row);
        for i in 0..m {
            let il = u(i);
            let tb = b.t_times(row, &|k| {
                let kl = u(k);
                quote!(b_v[#kl][#il])
            });
            let tb = operand(tb);
            body.push(quote!(p[#rl][#il] = #dtl * #tb;));
        }
        if !b.pose_weighted() {
            continue;
        }
        let tv = b.t_times(row, &|k| {
            let kl = u(k);
            quote!(v_v[#kl])
        });
        let tv = operand(tv);
        body.push(quote!(v_p[#rl] = #dtl * #tv;));
        let tn = b.t_times(row, &|k| {
            let kl = u(k);
            quote!(twist[#kl])
        });
        body.push(quote!(t_nu[#rl] = #tn;));
    }
}

/// eq. (4) with U = 0, minus Y_d: the free response's errors e_k.
fn free_response_errors(b: &Blocks, body: &mut Vec<TokenStream>) {
    let (n, hp, dt) = (b.n, b.hp, b.dt);
    body.push(comment(
        "eq. (4) with U = 0, minus Y_d: the free response's error e_k = D_k y + F_k − y_d,k",
    ));
    for k in 1..=hp {
        let kl = u(k - 1);
        let ep = format_ident!("e_pose_{}", k);
        let ev = format_ident!("e_vel_{}", k);
        let pose_rows = (0..n).map(|row| {
            let rl = u(row);
            if b.wp[row] == 0.0 {
                return quote!(0.0);
            }
            combo(
                0.0,
                vec![
                    (1.0, quote!(pose[#rl])),
                    (k as f64 * dt, quote!(t_nu[#rl])),
                    ((k * (k + 1) / 2) as f64, quote!(v_p[#rl])),
                    (-1.0, quote!(reference[#kl][#rl])),
                ],
            )
        });
        let vel_rows = (0..n).map(|row| {
            let rl = u(row);
            let rs = u(n + row);
            if b.wv[row] == 0.0 {
                return quote!(0.0);
            }
            combo(
                0.0,
                vec![
                    (1.0, quote!(twist[#rl])),
                    (k as f64, quote!(v_v[#rl])),
                    (-1.0, quote!(reference[#kl][#rs])),
                ],
            )
        });
        if b.pose_weighted() {
            body.push(quote!(let #ep: [f64; DOF] = [#(#pose_rows),*];));
        }
        if b.velocity_weighted() {
            body.push(quote!(let #ev: [f64; DOF] = [#(#vel_rows),*];));
        }
    }
}

/// eqs. (5), (11): the K_Y-weighted error sums of each input block.
fn weighted_error_sums(b: &Blocks, body: &mut Vec<TokenStream>) {
    let (n, hp, hc) = (b.n, b.hp, b.hc);
    body.push(comment("eqs. (5), (11): K_Y-weighted error sums of each input block j, Σ_k α_kj e_k^p and Σ_k β_kj e_k^v"));
    for j in 0..hc {
        let sp = format_ident!("s_pose_{}", j);
        let sv = format_ident!("s_vel_{}", j);
        let pose_rows = (0..n).map(|row| {
            let rl = u(row);
            let terms: Vec<(f64, TokenStream)> = (1..=hp)
                .map(|k| {
                    let ep = format_ident!("e_pose_{}", k);
                    (b.alpha[k - 1][j], quote!(#ep[#rl]))
                })
                .collect();
            let sum = combo(0.0, terms);
            let w = f(b.wp[row]);
            if b.wp[row] == 0.0 {
                quote!(0.0)
            } else {
                {
                    let sum = operand(sum);
                    quote!(#w * #sum)
                }
            }
        });
        let vel_rows = (0..n).map(|row| {
            let rl = u(row);
            let terms: Vec<(f64, TokenStream)> = (1..=hp)
                .map(|k| {
                    let ev = format_ident!("e_vel_{}", k);
                    (b.beta[k - 1][j], quote!(#ev[#rl]))
                })
                .collect();
            let sum = combo(0.0, terms);
            let w = f(b.wv[row]);
            if b.wv[row] == 0.0 {
                quote!(0.0)
            } else {
                {
                    let sum = operand(sum);
                    quote!(#w * #sum)
                }
            }
        });
        if b.pose_weighted() {
            body.push(quote!(let #sp: [f64; DOF] = [#(#pose_rows),*];));
        }
        if b.velocity_weighted() {
            body.push(quote!(let #sv: [f64; DOF] = [#(#vel_rows),*];));
        }
    }
}

/// eq. (11): the gradient d.
fn gradient(b: &Blocks, body: &mut Vec<TokenStream>) {
    let (n, m, hc) = (b.n, b.m, b.hc);
    body.push(comment("eq. (11): d = Eᵀ K_Y (D y + F − Y_d) − k_Δu Qᵀ z"));
    let kd = b.ctx.robot.mpc.tension_rate_weight;
    for j in 0..hc {
        let sp = format_ident!("s_pose_{}", j);
        let sv = format_ident!("s_vel_{}", j);
        for i in 0..m {
            let il = u(i);
            let idx = u(j * m + i);
            let mut terms: Vec<(f64, TokenStream)> = Vec::new();
            for row in 0..n {
                let rl = u(row);
                if b.wp[row] != 0.0 {
                    terms.push((1.0, quote!(p[#rl][#il] * #sp[#rl])));
                }
                if b.wv[row] != 0.0 {
                    terms.push((1.0, quote!(b_v[#rl][#il] * #sv[#rl])));
                }
            }
            if j == 0 {
                terms.push((-kd, quote!(previous[#il])));
            }
            let e = combo(0.0, terms);
            body.push(quote!(gradient[#idx] = #e;));
        }
    }
}

/// eq. (11): the Gram matrices G_P and G_V, one line per entry of the upper
/// triangle. As a loop over a weights constant (tried 2026-12-20) it was
/// 0.7 % faster on x86-64 but took 2 KB more stack and 3-4 KiB more .text on
/// a Cortex-M7 (`cdpr report`, HRPCable): unrolled, the entries stay scalars the
/// compiler keeps out of memory.
fn gram_matrices(b: &Blocks, body: &mut Vec<TokenStream>) {
    let (n, m) = (b.n, b.m);
    body.push(comment(
        "eq. (11): Gram matrices G_P = Pᵀ diag(w_p) P and G_V = B_vᵀ diag(w_v) B_v",
    ));
    for a in 0..m {
        for c in a..m {
            let (al, bl) = (u(a), u(c));
            let gp: Vec<(f64, TokenStream)> = (0..n)
                .map(|row| {
                    let rl = u(row);
                    (b.wp[row], quote!(p[#rl][#al] * p[#rl][#bl]))
                })
                .collect();
            let gv: Vec<(f64, TokenStream)> = (0..n)
                .map(|row| {
                    let rl = u(row);
                    (b.wv[row], quote!(b_v[#rl][#al] * b_v[#rl][#bl]))
                })
                .collect();
            let (gp, gv) = (combo(0.0, gp), combo(0.0, gv));
            body.push(quote! {
                g_p[#al][#bl] = #gp;
                g_v[#al][#bl] = #gv;
            });
        }
    }
}

/// eq. (11): H_c block by block, C₁ G_P + C₂ G_V + a constant.
fn hessian_blocks(b: &Blocks, body: &mut Vec<TokenStream>) {
    let (m, hp, hc) = (b.m, b.hp, b.hc);
    let (kd, ku) = (
        b.ctx.robot.mpc.tension_rate_weight,
        b.ctx.robot.mpc.tension_weight,
    );
    let c1 = |j: usize, l: usize| (0..hp).map(|k| b.alpha[k][j] * b.alpha[k][l]).sum::<f64>();
    let c2 = |j: usize, l: usize| (0..hp).map(|k| b.beta[k][j] * b.beta[k][l]).sum::<f64>();
    let qtq = |j: usize, l: usize| -> f64 {
        if j == l {
            if j + 1 < hc {
                2.0
            } else {
                1.0
            }
        } else if j.abs_diff(l) == 1 {
            -1.0
        } else {
            0.0
        }
    };
    body.push(comment(
        "eq. (11): H_c = Eᵀ K_Y E + K_U + k_Δu QᵀQ, block [j, l] = C₁ G_P + C₂ G_V + constant",
    ));
    for j in 0..hc {
        for l in j..hc {
            let diagonal = ku * f64::from(u8::from(j == l)) + kd * qtq(j, l);
            body.push(comment(&format!(
                "block [{j}, {l}]: C₁ = {}, C₂ = {}, K_U δ_jl + k_Δu (QᵀQ)_jl = {} on its diagonal",
                c1(j, l),
                c2(j, l),
                diagonal
            )));
            for a in 0..m {
                let b_start = if j == l { a } else { 0 };
                for c in b_start..m {
                    let (lo, hi) = (a.min(c), a.max(c));
                    let (lol, hil) = (u(lo), u(hi));
                    let constant = if a == c { diagonal } else { 0.0 };
                    let e = combo(
                        constant,
                        vec![
                            (c1(j, l), quote!(g_p[#lol][#hil])),
                            (c2(j, l), quote!(g_v[#lol][#hil])),
                        ],
                    );
                    let (row_index, col_index) = (j * m + a, l * m + c);
                    let (ri, ci) = (u(row_index), u(col_index));
                    if row_index == col_index {
                        body.push(quote!(hessian[#ri][#ci] = #e;));
                    } else {
                        body.push(quote!(set_symmetric(hessian, #ri, #ci, #e);));
                    }
                }
            }
        }
    }
}

/// eq. (3): the velocity rows of A y + v, for ẋ_MPC; with the moves
/// blocked, of A^b y + Σ_{i<b} A^i v = ν + b v_v, the free velocity at the
/// end of the first move (the velocity rows of A^i are [0, I]).
fn free_velocity(b: &Blocks, body: &mut Vec<TokenStream>) {
    let blocking = b.ctx.robot.mpc.move_blocking;
    body.push(if blocking > 1 {
        comment(&format!(
            "eq. (3): velocity rows of A^b y + Σ_{{i<b}} A^i v, b = {blocking}: the free velocity at the end of the first move, for ẋ_MPC"
        ))
    } else {
        comment("eq. (3): velocity rows of A y + v, for ẋ_MPC")
    });
    for row in 0..b.n {
        let rl = u(row);
        let step = scaled_by_blocking(blocking, quote!(v_v[#rl]));
        body.push(quote!(free_velocity[#rl] = twist[#rl] + #step;));
    }
}

/// `term` over the b periods of the first control move: b · (term), or
/// `term` itself with one move per period (the emitted text as it was).
pub(crate) fn scaled_by_blocking(blocking: usize, term: TokenStream) -> TokenStream {
    if blocking > 1 {
        let factor = f(blocking as f64);
        quote!(#factor * #term)
    } else {
        term
    }
}

mod functions;
#[cfg(test)]
mod tests;

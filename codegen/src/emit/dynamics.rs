//! Emits the accelerations the discrete model needs: M⁻¹W and M⁻¹(g − Cẋ)
//! (eqs. 1-2, see `cdpr_reference::dynamics`).
//!
//! With the centre of mass at the platform's reference point, M is block
//! diagonal, diag(m_p I₃, R I Rᵀ), and its inverse diag(I₃/m_p, R I⁻¹ Rᵀ) is
//! written with I⁻¹ as a literal. Otherwise M is formed and factorised (an
//! unrolled Cholesky of the n × n matrix).

use super::tokens::{combo, f, f_alone, u};
use super::Ctx;
use nalgebra::Matrix3;
use proc_macro2::TokenStream;
use quote::quote;

/// Emit `accelerations`.
pub fn emit(ctx: &Ctx) -> TokenStream {
    let r = ctx.robot;
    let centred = r.center_of_mass.norm() == 0.0;
    match (ctx.spatial(), centred) {
        (true, true) => spatial_centred(ctx),
        (true, false) => spatial_offset(ctx),
        (false, true) => planar_centred(ctx),
        (false, false) => planar_offset(ctx),
    }
}

/// `R X Rᵀ` for a literal symmetric X, as a 3×3 array expression.
fn rotate_literal(x: &Matrix3<f64>) -> TokenStream {
    let rows = (0..3).map(|a| {
        let cols = (0..3).map(|b| {
            let mut terms = Vec::new();
            for k in 0..3 {
                for l in 0..3 {
                    let (al, bl, kl, ll) = (u(a), u(b), u(k), u(l));
                    terms.push((x[(k, l)], quote!(r[#al][#kl] * r[#bl][#ll])));
                }
            }
            combo(0.0, terms)
        });
        quote!([#(#cols),*])
    });
    quote!([#(#rows),*])
}

fn signature(_ctx: &Ctx, body: TokenStream) -> TokenStream {
    quote! {
        /// The twist derivative (eq. 1) split as a = M⁻¹W τ + M⁻¹(g − Cẋ): returns
        /// (M⁻¹W, M⁻¹(g − Cẋ)) at the pose whose W and R (or sin, cos) `geometry` holds. None when
        /// M cannot be factorised.
        fn accelerations(
            geometry: &Geometry,
            twist: &[f64; DOF],
        ) -> Option<([[f64; CABLES]; DOF], [f64; DOF])> {
            let w = &geometry.wrench;
            #body
        }
    }
}

fn spatial_centred(ctx: &Ctx) -> TokenStream {
    let r = ctx.robot;
    let inertia = rotate_literal(&r.inertia);
    let inverse = rotate_literal(&r.inertia.try_inverse().unwrap_or_else(Matrix3::zeros));
    let inv_mass = f(1.0 / r.mass);
    let g = r.gravity;
    let (g0, g1, g2) = (f_alone(g[0]), f_alone(g[1]), f_alone(g[2]));
    let columns = (0..ctx.m).map(|i| {
        let i = u(i);
        quote! {
            per_tension[0][#i] = w[0][#i] * #inv_mass;
            per_tension[1][#i] = w[1][#i] * #inv_mass;
            per_tension[2][#i] = w[2][#i] * #inv_mass;
            per_tension[3][#i] = inverse[0][0] * w[3][#i] + inverse[0][1] * w[4][#i] + inverse[0][2] * w[5][#i];
            per_tension[4][#i] = inverse[1][0] * w[3][#i] + inverse[1][1] * w[4][#i] + inverse[1][2] * w[5][#i];
            per_tension[5][#i] = inverse[2][0] * w[3][#i] + inverse[2][1] * w[4][#i] + inverse[2][2] * w[5][#i];
        }
    });
    quote! {
        let r = geometry.rotation;
        __cdpr_comment!("I_c = R I Rᵀ and I_c⁻¹ = R I⁻¹ Rᵀ (I, I⁻¹ literals).");
        let inertia: [[f64; 3]; 3] = #inertia;
        let inverse: [[f64; 3]; 3] = #inverse;
        let omega = [twist[3], twist[4], twist[5]];
        let h_omega = [
            inertia[0][0] * omega[0] + inertia[0][1] * omega[1] + inertia[0][2] * omega[2],
            inertia[1][0] * omega[0] + inertia[1][1] * omega[1] + inertia[1][2] * omega[2],
            inertia[2][0] * omega[0] + inertia[2][1] * omega[1] + inertia[2][2] * omega[2],
        ];
        __cdpr_comment!("C ẋ = [0; ω × I_c ω] and g = [m_p g⃗; 0] for c = 0.");
        let gyro = [
            omega[1] * h_omega[2] - omega[2] * h_omega[1],
            omega[2] * h_omega[0] - omega[0] * h_omega[2],
            omega[0] * h_omega[1] - omega[1] * h_omega[0],
        ];
        let free = [
            #g0,
            #g1,
            #g2,
            -(inverse[0][0] * gyro[0] + inverse[0][1] * gyro[1] + inverse[0][2] * gyro[2]),
            -(inverse[1][0] * gyro[0] + inverse[1][1] * gyro[1] + inverse[1][2] * gyro[2]),
            -(inverse[2][0] * gyro[0] + inverse[2][1] * gyro[1] + inverse[2][2] * gyro[2]),
        ];
        let mut per_tension = [[0.0; CABLES]; 6];
        #(#columns)*
        Some((per_tension, free))
    }
    .pipe(|b| signature(ctx, b))
}

/// Unrolled Cholesky of `mass` (k × k, local) and solves of the columns of `rhs`
/// (an array of `[f64; k]` columns, local, mutable).
fn dense_solve(k: usize) -> TokenStream {
    let mut factor = Vec::new();
    for j in 0..k {
        let jl = u(j);
        let sq = (0..j).map(|p| {
            let pl = u(p);
            quote!(- l[#jl][#pl] * l[#jl][#pl])
        });
        factor.push(quote! {
            let pivot = mass[#jl][#jl] #(#sq)*;
            if !(pivot > 0.0) {
                return None;
            }
            l[#jl][#jl] = libm::sqrt(pivot);
        });
        if j + 1 < k {
            factor.push(quote!(let inv = 1.0 / l[#jl][#jl];));
        }
        for i in (j + 1)..k {
            let il = u(i);
            let prods = (0..j).map(|p| {
                let pl = u(p);
                quote!(- l[#il][#pl] * l[#jl][#pl])
            });
            factor.push(quote!(l[#il][#jl] = (mass[#il][#jl] #(#prods)*) * inv;));
        }
    }
    let forward = (0..k).map(|i| {
        let il = u(i);
        let prods = (0..i).map(|p| {
            let pl = u(p);
            quote!(- l[#il][#pl] * col[#pl])
        });
        quote!(col[#il] = (col[#il] #(#prods)*) / l[#il][#il];)
    });
    let backward = (0..k).rev().map(|i| {
        let il = u(i);
        let prods = ((i + 1)..k).map(|p| {
            let pl = u(p);
            quote!(- l[#pl][#il] * col[#pl])
        });
        quote!(col[#il] = (col[#il] #(#prods)*) / l[#il][#il];)
    });
    let k = u(k);
    quote! {
        let mut l = [[0.0; #k]; #k];
        #(#factor)*
        for col in rhs.iter_mut() {
            #(#forward)*
            #(#backward)*
        }
    }
}

/// Solve M X = [W | g − Cẋ] for the columns; `mass`, `free_force` and `w` are in scope.
fn solve_columns(ctx: &Ctx) -> TokenStream {
    let (n, m) = (ctx.n, ctx.m);
    let solve = dense_solve(n);
    let mut fill = Vec::new();
    let mut unpack = Vec::new();
    for c in 0..m {
        let cl = u(c);
        for r in 0..n {
            let rl = u(r);
            fill.push(quote!(rhs[#cl][#rl] = w[#rl][#cl];));
            unpack.push(quote!(per_tension[#rl][#cl] = rhs[#cl][#rl];));
        }
    }
    let ml = u(m);
    quote! {
        let mut rhs = [[0.0; DOF]; CABLES + 1];
        #(#fill)*
        rhs[#ml] = free_force;
        #solve
        let mut per_tension = [[0.0; CABLES]; DOF];
        #(#unpack)*
        Some((per_tension, rhs[#ml]))
    }
}

fn spatial_offset(ctx: &Ctx) -> TokenStream {
    let rb = ctx.robot;
    let inertia = rotate_literal(&rb.inertia);
    let mass = f(rb.mass);
    let cp = rb.center_of_mass;
    let c_rows = (0..3).map(|a| {
        let al = u(a);
        combo(
            0.0,
            (0..3)
                .map(|k| {
                    let kl = u(k);
                    (cp[k], quote!(r[#al][#kl]))
                })
                .collect(),
        )
    });
    let g = rb.gravity;
    let (g0, g1, g2) = (f(g[0]), f(g[1]), f(g[2]));
    let solve = solve_columns(ctx);
    quote! {
        let r = geometry.rotation;
        let m = #mass;
        let c: [f64; 3] = [#(#c_rows),*];
        let ic: [[f64; 3]; 3] = #inertia;
        __cdpr_comment!("H = I_c + m_p ĉ ĉᵀ = I_c + m_p (|c|² I − c cᵀ).");
        let cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
        let h = [
            [ic[0][0] + m * (cc - c[0] * c[0]), ic[0][1] - m * c[0] * c[1], ic[0][2] - m * c[0] * c[2]],
            [ic[1][0] - m * c[1] * c[0], ic[1][1] + m * (cc - c[1] * c[1]), ic[1][2] - m * c[1] * c[2]],
            [ic[2][0] - m * c[2] * c[0], ic[2][1] - m * c[2] * c[1], ic[2][2] + m * (cc - c[2] * c[2])],
        ];
        __cdpr_comment!("M = [[m_p I, −m_p ĉ], [m_p ĉ, H]] (eq. 2).");
        let mass = [
            [m, 0.0, 0.0, 0.0, m * c[2], -m * c[1]],
            [0.0, m, 0.0, -m * c[2], 0.0, m * c[0]],
            [0.0, 0.0, m, m * c[1], -m * c[0], 0.0],
            [0.0, -m * c[2], m * c[1], h[0][0], h[0][1], h[0][2]],
            [m * c[2], 0.0, -m * c[0], h[1][0], h[1][1], h[1][2]],
            [-m * c[1], m * c[0], 0.0, h[2][0], h[2][1], h[2][2]],
        ];
        let omega = [twist[3], twist[4], twist[5]];
        let wc = [omega[1] * c[2] - omega[2] * c[1], omega[2] * c[0] - omega[0] * c[2], omega[0] * c[1] - omega[1] * c[0]];
        let wwc = [omega[1] * wc[2] - omega[2] * wc[1], omega[2] * wc[0] - omega[0] * wc[2], omega[0] * wc[1] - omega[1] * wc[0]];
        let hw = [
            h[0][0] * omega[0] + h[0][1] * omega[1] + h[0][2] * omega[2],
            h[1][0] * omega[0] + h[1][1] * omega[1] + h[1][2] * omega[2],
            h[2][0] * omega[0] + h[2][1] * omega[1] + h[2][2] * omega[2],
        ];
        let whw = [omega[1] * hw[2] - omega[2] * hw[1], omega[2] * hw[0] - omega[0] * hw[2], omega[0] * hw[1] - omega[1] * hw[0]];
        __cdpr_comment!("g = [m_p g⃗; c × m_p g⃗], C ẋ = [m_p ω×(ω×c); ω×Hω].");
        let weight = [m * #g0, m * #g1, m * #g2];
        let moment = [
            c[1] * weight[2] - c[2] * weight[1],
            c[2] * weight[0] - c[0] * weight[2],
            c[0] * weight[1] - c[1] * weight[0],
        ];
        let free_force = [
            weight[0] - m * wwc[0],
            weight[1] - m * wwc[1],
            weight[2] - m * wwc[2],
            moment[0] - whw[0],
            moment[1] - whw[1],
            moment[2] - whw[2],
        ];
        #solve
    }
    .pipe(|b| signature(ctx, b))
}

fn planar_centred(ctx: &Ctx) -> TokenStream {
    let r = ctx.robot;
    let inv_mass = f(1.0 / r.mass);
    let inv_izz = f(1.0 / r.inertia[(2, 2)]);
    let (g0, g1) = (f_alone(r.gravity[0]), f_alone(r.gravity[1]));
    let columns = (0..ctx.m).map(|i| {
        let i = u(i);
        quote! {
            per_tension[0][#i] = w[0][#i] * #inv_mass;
            per_tension[1][#i] = w[1][#i] * #inv_mass;
            per_tension[2][#i] = w[2][#i] * #inv_izz;
        }
    });
    quote! {
        let _ = (&geometry.sin_cos, twist);
        __cdpr_comment!("M = diag(m_p, m_p, izz), C ẋ = 0 and g = [m_p g⃗; 0] for c = 0.");
        let mut per_tension = [[0.0; CABLES]; 3];
        #(#columns)*
        Some((per_tension, [#g0, #g1, 0.0]))
    }
    .pipe(|b| signature(ctx, b))
}

fn planar_offset(ctx: &Ctx) -> TokenStream {
    let r = ctx.robot;
    let mass = f(r.mass);
    let izz = f(r.inertia[(2, 2)]);
    let (cx, cy) = (r.center_of_mass[0], r.center_of_mass[1]);
    let c0 = combo(0.0, vec![(cx, quote!(co)), (-cy, quote!(si))]);
    let c1 = combo(0.0, vec![(cx, quote!(si)), (cy, quote!(co))]);
    let (g0, g1) = (f(r.gravity[0]), f(r.gravity[1]));
    let solve = solve_columns(ctx);
    quote! {
        let [si, co] = geometry.sin_cos;
        let m = #mass;
        let c = [#c0, #c1];
        let mass = [
            [m, 0.0, -m * c[1]],
            [0.0, m, m * c[0]],
            [-m * c[1], m * c[0], #izz + m * (c[0] * c[0] + c[1] * c[1])],
        ];
        let omega2 = twist[2] * twist[2];
        __cdpr_comment!("g − C ẋ with C ẋ = [−m_p ω² c; 0] and g = [m_p g⃗; m_p (c × g⃗)_z].");
        let free_force = [
            m * #g0 + m * omega2 * c[0],
            m * #g1 + m * omega2 * c[1],
            m * (c[0] * #g1 - c[1] * #g0),
        ];
        #solve
    }
    .pipe(|b| signature(ctx, b))
}

trait Pipe: Sized {
    fn pipe<R>(self, f: impl FnOnce(Self) -> R) -> R {
        f(self)
    }
}
impl Pipe for TokenStream {}

//! Emits R(ψ), the cable vectors, lengths, the wrench matrix W(x), S(ψ) and
//! S(ψ)⁻¹, the length Jacobian ∂l/∂x = −Wᵀ S_x and the twist of pose rates
//! ẋ = S_x ṗ (see `cdpr_reference::kinematics`). `pose_geometry` evaluates a
//! pose once: one set of sines and cosines for its lengths, W, R and S
//! (`Geometry`), which forward kinematics, the length Jacobian, the twist
//! and `accelerations` all read.

use super::tokens::{combo, u};
use super::Ctx;
use proc_macro2::TokenStream;
use quote::{format_ident, quote};

/// Emit the kinematics functions.
pub fn emit(ctx: &Ctx) -> TokenStream {
    let lookups = pose_lookups();
    let kinematics = if ctx.spatial() {
        spatial(ctx)
    } else {
        planar(ctx)
    };
    quote!(#kinematics #lookups)
}

/// `cable_lengths` and `cable_geometry` through `pose_geometry`, the same for
/// every robot: neither is on the step's path (calibration, the hold, the
/// run-time limits' test), so they evaluate the whole pose.
fn pose_lookups() -> TokenStream {
    quote! {
        /// Cable lengths l_i = ‖L_i‖ at `pose`, m.
        fn cable_lengths(pose: &[f64; DOF]) -> [f64; CABLES] {
            let (mut lengths, mut geometry) = ([0.0; CABLES], None);
            pose_geometry(pose, &mut lengths, &mut geometry);
            lengths
        }

        /// The geometry at one pose, None when a cable has no length.
        fn cable_geometry(pose: &[f64; DOF]) -> Option<Geometry> {
            let (mut lengths, mut geometry) = ([0.0; CABLES], None);
            pose_geometry(pose, &mut lengths, &mut geometry);
            geometry
        }

    }
}

fn spatial(ctx: &Ctx) -> TokenStream {
    let rotation = spatial_rotation();
    let vectors = spatial_cable_vectors(ctx);
    let geometry = spatial_geometry(ctx.m);
    let rates = spatial_angle_rates();
    let jacobian = spatial_length_jacobian(ctx.m);
    quote! {
        #rotation
        #vectors
        #geometry
        #rates
        #jacobian
    }
}

/// R(ψ) (roll-pitch-yaw), the same for every spatial robot.
fn spatial_rotation() -> TokenStream {
    quote! {
        /// R(ψ) = Rz(ψ₃)·Ry(ψ₂)·Rx(ψ₁), roll-pitch-yaw about fixed axes, from
        /// sᵢ = sin ψᵢ and cᵢ = cos ψᵢ.
        #[inline(always)]
        fn rotation_of(s1: f64, c1: f64, s2: f64, c2: f64, s3: f64, c3: f64) -> [[f64; 3]; 3] {
            [
                [c3 * c2, c3 * s2 * s1 - s3 * c1, c3 * s2 * c1 + s3 * s1],
                [s3 * c2, s3 * s2 * s1 + c3 * c1, s3 * s2 * c1 - c3 * s1],
                [-s2, c2 * s1, c2 * c1],
            ]
        }

    }
}

/// L_i and R b_i with the robot's A_i and b_i as literals.
fn spatial_cable_vectors(ctx: &Ctx) -> TokenStream {
    let mut vectors = Vec::new();
    let mut names_cable = Vec::new();
    let mut names_arm = Vec::new();
    for (i, cable) in ctx.robot.cables.iter().enumerate() {
        let arm = format_ident!("arm_{}", i);
        let cab = format_ident!("cable_{}", i);
        let arm_rows = (0..3).map(|a| {
            let a_l = u(a);
            combo(
                0.0,
                (0..3)
                    .map(|k| {
                        let k_l = u(k);
                        (cable.platform[k], quote!(r[#a_l][#k_l]))
                    })
                    .collect(),
            )
        });
        let cab_rows = (0..3).map(|a| {
            let a_l = u(a);
            combo(
                cable.frame[a],
                vec![(-1.0, quote!(pose[#a_l])), (-1.0, quote!(#arm[#a_l]))],
            )
        });
        vectors.push(quote! {
            let #arm = [#(#arm_rows),*];
            let #cab = [#(#cab_rows),*];
        });
        names_cable.push(cab);
        names_arm.push(arm);
    }
    quote! {
        /// Cable vectors L_i = A_i − p − R b_i and lever arms R b_i (section II),
        /// with A_i and b_i as literals.
        #[inline(always)]
        fn cable_vectors(pose: &[f64; DOF], r: &[[f64; 3]; 3]) -> ([[f64; 3]; CABLES], [[f64; 3]; CABLES]) {
            #(#vectors)*
            ([#(#names_cable),*], [#(#names_arm),*])
        }

    }
}

/// l(x) and W(x), one column per cable (a failed length gives no W), with
/// R(ψ) and S(ψ) from one evaluation of the angles' sines and cosines.
fn spatial_geometry(m: usize) -> TokenStream {
    let lengths = (0..m).map(|i| {
        let i = u(i);
        quote!(libm::sqrt(cable[#i][0] * cable[#i][0] + cable[#i][1] * cable[#i][1] + cable[#i][2] * cable[#i][2]))
    });
    let columns = (0..m).map(|i| {
        let il = u(i);
        quote! {
            let inv = 1.0 / lengths[#il];
            let unit = [cable[#il][0] * inv, cable[#il][1] * inv, cable[#il][2] * inv];
            wrench[0][#il] = unit[0];
            wrench[1][#il] = unit[1];
            wrench[2][#il] = unit[2];
            wrench[3][#il] = arm[#il][1] * unit[2] - arm[#il][2] * unit[1];
            wrench[4][#il] = arm[#il][2] * unit[0] - arm[#il][0] * unit[2];
            wrench[5][#il] = arm[#il][0] * unit[1] - arm[#il][1] * unit[0];
        }
    });
    quote! {
        /// What the step needs at one pose, from one evaluation of the angles'
        /// sines and cosines: W(x), R(ψ) (for M), and [sin ψ₂, cos ψ₂, sin ψ₃,
        /// cos ψ₃], of which S(ψ) (for ∂l/∂x and the twist) and S(ψ)⁻¹ (for the
        /// prediction's pose rows) are made.
        #[derive(Clone, Copy, Debug)]
        struct Geometry {
            wrench: [[f64; CABLES]; DOF],
            rotation: [[f64; 3]; 3],
            pitch_yaw: [f64; 4],
        }

        /// Inverse kinematics at one pose, into `lengths` and `geometry` (in place:
        /// forward kinematics evaluates each iterate into the evaluation it
        /// keeps): the lengths l_i = ‖L_i‖, and the wrench matrix W(x) (section II),
        /// column i [u_i; (R b_i) × u_i], u_i = L_i / l_i, with R and S; no geometry
        /// when a cable has no length.
        fn pose_geometry(pose: &[f64; DOF], lengths: &mut [f64; CABLES], geometry: &mut Option<Geometry>) {
            let (s1, c1) = (libm::sin(pose[3]), libm::cos(pose[3]));
            let (s2, c2) = (libm::sin(pose[4]), libm::cos(pose[4]));
            let (s3, c3) = (libm::sin(pose[5]), libm::cos(pose[5]));
            let r = rotation_of(s1, c1, s2, c2, s3, c3);
            let (cable, arm) = cable_vectors(pose, &r);
            *lengths = [#(#lengths),*];
            if !lengths.iter().all(|l| *l > MIN_CABLE_LENGTH) {
                *geometry = None;
                return;
            }
            let g = geometry.get_or_insert_with(|| Geometry { wrench: [[0.0; CABLES]; DOF], rotation: [[0.0; 3]; 3], pitch_yaw: [0.0; 4] });
            let wrench = &mut g.wrench;
            #(#columns)*
            g.rotation = r;
            g.pitch_yaw = [s2, c2, s3, c3];
        }

    }
}

/// S(ψ) and S(ψ)⁻¹, the same for every spatial robot.
fn spatial_angle_rates() -> TokenStream {
    quote! {
        /// S(ψ) (footnote 1): ω = S(ψ) dψ/dt.
        #[inline(always)]
        fn angle_rate_map(pose: &[f64; DOF]) -> [[f64; 3]; 3] {
            let (s2, c2) = (libm::sin(pose[4]), libm::cos(pose[4]));
            let (s3, c3) = (libm::sin(pose[5]), libm::cos(pose[5]));
            angle_rate_map_of(s2, c2, s3, c3)
        }

        /// S(ψ) from the sines and cosines of pitch and yaw.
        #[inline(always)]
        fn angle_rate_map_of(s2: f64, c2: f64, s3: f64, c3: f64) -> [[f64; 3]; 3] {
            [[c3 * c2, -s3, 0.0], [s3 * c2, c3, 0.0], [-s2, 0.0, 1.0]]
        }

        /// S(ψ)⁻¹: angle rates from the angular velocity. None at pitch ±90°.
        #[inline(always)]
        fn angle_rate_inverse(pose: &[f64; DOF]) -> Option<[[f64; 3]; 3]> {
            let (s2, c2) = (libm::sin(pose[4]), libm::cos(pose[4]));
            let (s3, c3) = (libm::sin(pose[5]), libm::cos(pose[5]));
            angle_rate_inverse_of(s2, c2, s3, c3)
        }

        /// S(ψ) at the pose of `geometry`.
        #[inline(always)]
        fn angle_rate_map_at(geometry: &Geometry) -> [[f64; 3]; 3] {
            let [s2, c2, s3, c3] = geometry.pitch_yaw;
            angle_rate_map_of(s2, c2, s3, c3)
        }

        /// S(ψ)⁻¹ at the pose of `geometry`. None at pitch ±90°.
        #[inline(always)]
        fn angle_rate_inverse_at(geometry: &Geometry) -> Option<[[f64; 3]; 3]> {
            let [s2, c2, s3, c3] = geometry.pitch_yaw;
            angle_rate_inverse_of(s2, c2, s3, c3)
        }

        /// S(ψ)⁻¹ from the sines and cosines of pitch and yaw. None at pitch ±90°.
        #[inline(always)]
        fn angle_rate_inverse_of(s2: f64, c2: f64, s3: f64, c3: f64) -> Option<[[f64; 3]; 3]> {
            if !(libm::fabs(c2) > 1e-9) {
                return None;
            }
            let k = 1.0 / c2;
            Some([
                [c3 * k, s3 * k, 0.0],
                [-s3, c3, 0.0],
                [c3 * s2 * k, s3 * s2 * k, 1.0],
            ])
        }

    }
}

/// ∂l/∂x, one row per cable.
fn spatial_length_jacobian(m: usize) -> TokenStream {
    let jacobian_rows = (0..m).map(|i| {
        let il = u(i);
        quote! {
            [
                -w[0][#il],
                -w[1][#il],
                -w[2][#il],
                -(w[3][#il] * s[0][0] + w[4][#il] * s[1][0] + w[5][#il] * s[2][0]),
                -(w[3][#il] * s[0][1] + w[4][#il] * s[1][1]),
                -w[5][#il],
            ]
        }
    });
    quote! {
        /// The twist ẋ = S_x ṗ = [ṗ; S(ψ) ψ̇] of the pose rates ṗ at the pose of `geometry`.
        #[inline(always)]
        fn twist_at(geometry: &Geometry, pose_rates: &[f64; DOF]) -> [f64; DOF] {
            let mut twist = *pose_rates;
            let angle_rates = [pose_rates[3], pose_rates[4], pose_rates[5]];
            for (w, row) in twist.iter_mut().skip(3).zip(angle_rate_map_at(geometry).iter()) {
                *w = row[0] * angle_rates[0] + row[1] * angle_rates[1] + row[2] * angle_rates[2];
            }
            twist
        }

        /// ∂l/∂x = −Wᵀ S_x with S_x = diag(I₃, S(ψ)) (m × n), using S's zeros.
        fn length_jacobian(geometry: &Geometry) -> [[f64; DOF]; CABLES] {
            let (w, s) = (&geometry.wrench, angle_rate_map_at(geometry));
            [#(#jacobian_rows),*]
        }
    }
}

fn planar(ctx: &Ctx) -> TokenStream {
    let m = ctx.m;
    let mut vectors = Vec::new();
    let mut names_cable = Vec::new();
    let mut names_arm = Vec::new();
    for (i, cable) in ctx.robot.cables.iter().enumerate() {
        let arm = format_ident!("arm_{}", i);
        let cab = format_ident!("cable_{}", i);
        let (bx, by) = (cable.platform[0], cable.platform[1]);
        let ax = combo(0.0, vec![(bx, quote!(c)), (-by, quote!(s))]);
        let ay = combo(0.0, vec![(bx, quote!(s)), (by, quote!(c))]);
        let cx = combo(
            cable.frame[0],
            vec![(-1.0, quote!(pose[0])), (-1.0, quote!(#arm[0]))],
        );
        let cy = combo(
            cable.frame[1],
            vec![(-1.0, quote!(pose[1])), (-1.0, quote!(#arm[1]))],
        );
        vectors.push(quote! {
            let #arm = [#ax, #ay];
            let #cab = [#cx, #cy];
        });
        names_cable.push(cab);
        names_arm.push(arm);
    }
    let lengths = (0..m)
        .map(|i| {
            let i = u(i);
            quote!(libm::sqrt(cable[#i][0] * cable[#i][0] + cable[#i][1] * cable[#i][1]))
        })
        .collect::<Vec<_>>();
    let columns = (0..m).map(|i| {
        let il = u(i);
        quote! {
            let inv = 1.0 / lengths[#il];
            let unit = [cable[#il][0] * inv, cable[#il][1] * inv];
            wrench[0][#il] = unit[0];
            wrench[1][#il] = unit[1];
            wrench[2][#il] = arm[#il][0] * unit[1] - arm[#il][1] * unit[0];
        }
    });
    let jacobian_rows = (0..m).map(|i| {
        let il = u(i);
        quote!([-w[0][#il], -w[1][#il], -w[2][#il]])
    });
    quote! {
        /// Cable vectors L_i = A_i − p − R b_i and lever arms R b_i (section II),
        /// R the rotation by the pose angle (s, c its sine and cosine), A_i and
        /// b_i as literals.
        #[inline(always)]
        fn cable_vectors(pose: &[f64; DOF], s: f64, c: f64) -> ([[f64; 2]; CABLES], [[f64; 2]; CABLES]) {
            #(#vectors)*
            ([#(#names_cable),*], [#(#names_arm),*])
        }

        /// What the step needs at one pose: W(x) and the sine and cosine of the
        /// pose angle (for M).
        #[derive(Clone, Copy, Debug)]
        struct Geometry {
            wrench: [[f64; CABLES]; DOF],
            sin_cos: [f64; 2],
        }

        /// Inverse kinematics at one pose, into `lengths` and `geometry` (in place:
        /// forward kinematics evaluates each iterate into the evaluation it
        /// keeps): the lengths l_i = ‖L_i‖, and the wrench matrix W(x) (section II),
        /// column i [u_i; (R b_i) × u_i] restricted to fx, fy, mz; no geometry when
        /// a cable has no length.
        fn pose_geometry(pose: &[f64; DOF], lengths: &mut [f64; CABLES], geometry: &mut Option<Geometry>) {
            let (s, c) = (libm::sin(pose[2]), libm::cos(pose[2]));
            let (cable, arm) = cable_vectors(pose, s, c);
            *lengths = [#(#lengths),*];
            if !lengths.iter().all(|l| *l > MIN_CABLE_LENGTH) {
                *geometry = None;
                return;
            }
            let g = geometry.get_or_insert_with(|| Geometry { wrench: [[0.0; CABLES]; DOF], sin_cos: [0.0; 2] });
            let wrench = &mut g.wrench;
            #(#columns)*
            g.sin_cos = [s, c];
        }

        /// The twist of the pose rates: the same for planar motion (S_x = I).
        #[inline(always)]
        fn twist_at(_geometry: &Geometry, pose_rates: &[f64; DOF]) -> [f64; DOF] {
            *pose_rates
        }

        /// ∂l/∂x = −Wᵀ (S_x is the identity for planar motion), m × n.
        fn length_jacobian(geometry: &Geometry) -> [[f64; DOF]; CABLES] {
            let w = &geometry.wrench;
            [#(#jacobian_rows),*]
        }
    }
}

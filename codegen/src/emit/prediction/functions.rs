//! The functions `emit::prediction` writes around its blocks' statements:
//! `Prediction`, `DiscreteModel`, `mpc_qp` (which calls the others),
//! `discrete_model`, `condensed_gradient` and `condensed_hessian`.

use super::Blocks;
use proc_macro2::TokenStream;
use quote::quote;

/// `Prediction`, `DiscreteModel` and `mpc_qp`, which calls the blocks' functions.
pub(super) fn mpc_qp_and_types(b: &Blocks, free_velocity: &[TokenStream]) -> TokenStream {
    // Over a declared delay, the prediction starts from the state the model
    // advances to (it returns it); else from the measured one.
    let (acting_param, acting_arg, state_fields, state) = if b.ahead {
        (
            quote!(acting: &[f64; CABLES],),
            quote!(acting,),
            quote! {
                /// x after the declared delay.
                pose: [f64; DOF],
                /// ν after the declared delay.
                twist: [f64; DOF],
            },
            quote!(let (pose, twist) = (&model.pose, &model.twist);),
        )
    } else {
        (quote!(), quote!(), quote!(), quote!())
    };
    let pose_arg = if b.model_reads_pose() {
        quote!(pose,)
    } else {
        quote!()
    };
    let (geometry_param, geometry_arg) = geometry_parameter(b);
    let prediction = prediction_type();
    // What only the pose errors read, when some pose is weighted.
    let pose_fields = if b.pose_weighted() {
        quote! {
            /// v_p = Δt T v_v.
            v_p: [f64; DOF],
            /// Tν.
            t_nu: [f64; DOF],
        }
    } else {
        quote!()
    };
    quote! {
        #prediction

        /// Eq. (3) at the state the first set-point acts on: the pose rows of
        /// B and v (P = Δt T B_v, v_p = Δt T v_v), the velocity rows' v_v and
        /// Tν; B_v itself is written into the `Prediction`.
        struct DiscreteModel {
            #state_fields
            /// P = Δt T B_v.
            p: [[f64; CABLES]; DOF],
            #pose_fields
            /// v_v = Δt M⁻¹(g − Cẋ).
            v_v: [f64; DOF],
        }

        /// Eqs. 3-11: the discrete model at y = [pose; twist], the condensed
        /// prediction and H_c, d of the QP, in the block structure of A (see the
        /// generator's `emit::prediction`), written into `out` in place (the QP
        /// is kilobytes): every entry of it, whatever it held (None, at a
        /// singular orientation, before any is written).
        fn mpc_qp(
            pose: &[f64; DOF],
            #geometry_param
            twist: &[f64; DOF],
            per_tension: &[[f64; CABLES]; DOF],
            free_accel: &[f64; DOF],
            #acting_param
            reference: &[[f64; STATE_DIM]; PREDICTION_HORIZON],
            previous: &[f64; CABLES],
            out: &mut Prediction,
        ) -> Option<()> {
            let Prediction { hessian, gradient, b_v, free_velocity } = out;
            let model = discrete_model(#pose_arg #geometry_arg twist, per_tension, free_accel, #acting_arg b_v)?;
            #state
            condensed_gradient(pose, twist, &model, b_v, reference, previous, gradient);
            condensed_hessian(&model.p, b_v, hessian);
            let v_v = &model.v_v;
            #(#free_velocity)*
            Some(())
        }
    }
}

/// The pose's `Geometry` as a parameter and argument of `mpc_qp` and
/// `discrete_model` where the model needs T⁻¹ (spatial robots).
pub(super) fn geometry_parameter(b: &Blocks) -> (TokenStream, TokenStream) {
    if b.ctx.spatial() {
        (quote!(geometry: &Geometry,), quote!(geometry,))
    } else {
        (quote!(), quote!())
    }
}

/// `discrete_model`: B_v into the prediction, the rest of eq. (3) returned.
pub(super) fn discrete_model(b: &Blocks, body: &[TokenStream]) -> TokenStream {
    let acting_param = if b.ahead {
        quote!(acting: &[f64; CABLES],)
    } else {
        quote!()
    };
    // Over a declared delay the state advanced to is returned too.
    let state = if b.ahead {
        quote!(pose, twist,)
    } else {
        quote!()
    };
    // Read by Tν and the delay's prediction only.
    let twist = parameter(body, "twist");
    let (pose_locals, pose_fields) = if b.pose_weighted() {
        (
            quote! {
                let mut v_p = [0.0; DOF];
                let mut t_nu = [0.0; DOF];
            },
            quote!(v_p, t_nu,),
        )
    } else {
        (quote!(), quote!())
    };
    let pose_param = if b.model_reads_pose() {
        quote!(pose: &[f64; DOF],)
    } else {
        quote!()
    };
    let (geometry_param, _) = geometry_parameter(b);
    quote! {
        /// Eq. (3): the discrete model at the measured state (advanced over
        /// the declared delay, if any). None at a singular orientation.
        #[inline(always)]
        fn discrete_model(
            #pose_param
            #geometry_param
            #twist: &[f64; DOF],
            per_tension: &[[f64; CABLES]; DOF],
            free_accel: &[f64; DOF],
            #acting_param
            b_v: &mut [[f64; CABLES]; DOF],
        ) -> Option<DiscreteModel> {
            let mut v_v = [0.0; DOF];
            let mut p = [[0.0; CABLES]; DOF];
            #pose_locals
            #(#body)*
            Some(DiscreteModel { #state p, #pose_fields v_v })
        }
    }
}

/// `condensed_gradient`: eqs. (4), (5) and (11)'s d.
pub(super) fn condensed_gradient(body: &[TokenStream]) -> TokenStream {
    // A weight of zero leaves its rows out, and with them what they read.
    let read = fields_read(body, &["p", "v_p", "v_v", "t_nu"]);
    let [pose, twist, b_v, reference, previous] =
        ["pose", "twist", "b_v", "reference", "previous"].map(|name| parameter(body, name));
    quote! {
        /// Eqs. (4), (5), (11): the free response's errors against Y_d from
        /// the state y = [pose; twist], their weighted sums per input block, and d.
        #[inline(always)]
        fn condensed_gradient(
            #pose: &[f64; DOF],
            #twist: &[f64; DOF],
            model: &DiscreteModel,
            #b_v: &[[f64; CABLES]; DOF],
            #reference: &[[f64; STATE_DIM]; PREDICTION_HORIZON],
            #previous: &[f64; CABLES],
            gradient: &mut [f64; QP_SIZE],
        ) {
            let DiscreteModel { #(#read,)* .. } = model;
            #(#body)*
        }
    }
}

/// `condensed_hessian`: the Gram matrices and H_c of eq. (11).
pub(super) fn condensed_hessian(body: &[TokenStream]) -> TokenStream {
    let [p, b_v] = ["p", "b_v"].map(|name| parameter(body, name));
    quote! {
        /// Eq. (11): H_c from the Gram matrices of P and B_v, block by block.
        #[inline(always)]
        fn condensed_hessian(
            #p: &[[f64; CABLES]; DOF],
            #b_v: &[[f64; CABLES]; DOF],
            hessian: &mut [[f64; QP_SIZE]; QP_SIZE],
        ) {
            let mut g_p = [[0.0; CABLES]; CABLES];
            let mut g_v = [[0.0; CABLES]; CABLES];
            #(#body)*
        }
    }
}

/// `Prediction`, the QP and what ẋ_MPC needs, kept by the controller.
fn prediction_type() -> TokenStream {
    quote! {
        /// The MPC's QP at one state, and what ẋ_MPC needs. The controller
        /// keeps one as scratch that each step overwrites whole, so two
        /// compare equal and it prints as `Prediction { .. }`.
        #[derive(Clone, Copy)]
        struct Prediction {
            /// H_c (eq. 11).
            hessian: [[f64; QP_SIZE]; QP_SIZE],
            /// d (eq. 11).
            gradient: [f64; QP_SIZE],
            /// B_v = Δt M⁻¹W, the velocity rows of B.
            b_v: [[f64; CABLES]; DOF],
            /// ν + b v_v: the velocity rows of A^b y + Σ_{i<b} A^i v, the free velocity at the end of the first control move (b = MOVE_BLOCKING periods; with b = 1, of A y + v).
            free_velocity: [f64; DOF],
        }

        impl PartialEq for Prediction {
            fn eq(&self, _: &Self) -> bool {
                true
            }
        }

        impl core::fmt::Debug for Prediction {
            fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
                f.write_str("Prediction { .. }")
            }
        }

        impl Prediction {
            /// All zeros: the controller's before its first step.
            const ZERO: Prediction = Prediction {
                hessian: [[0.0; QP_SIZE]; QP_SIZE],
                gradient: [0.0; QP_SIZE],
                b_v: [[0.0; CABLES]; DOF],
                free_velocity: [0.0; DOF],
            };
        }
    }
}

/// `name` as a parameter of a function whose statements are `body`:
/// `_name` when they never read it (zero weights leave rows out).
fn parameter(body: &[TokenStream], name: &str) -> proc_macro2::Ident {
    let shown = if fields_read(body, &[name]).is_empty() {
        format!("_{name}")
    } else {
        name.to_string()
    };
    proc_macro2::Ident::new(&shown, proc_macro2::Span::call_site())
}

/// Every identifier of `tokens`, in order, through every group.
pub(super) fn identifiers(tokens: TokenStream, out: &mut Vec<String>) {
    for token in tokens {
        match token {
            proc_macro2::TokenTree::Ident(i) => out.push(i.to_string()),
            proc_macro2::TokenTree::Group(g) => identifiers(g.stream(), out),
            _ => {}
        }
    }
}

/// Those of `fields` that `body` names.
fn fields_read(body: &[TokenStream], fields: &[&str]) -> Vec<proc_macro2::Ident> {
    let mut seen = Vec::new();
    for statement in body {
        identifiers(statement.clone(), &mut seen);
    }
    fields
        .iter()
        .filter(|f| seen.iter().any(|name| name == **f))
        .map(|f| proc_macro2::Ident::new(f, proc_macro2::Span::call_site()))
        .collect()
}

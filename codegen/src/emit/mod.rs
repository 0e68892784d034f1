//! Emit: a validated robot becomes one Rust module of straight-line,
//! fixed-size, allocation-free `no_std` code that runs the reference
//! controller's whole control period for that robot alone.
//!
//! One emitter per construct, in the order the module lists them:
//!
//! | module | emits | paper |
//! |---|---|---|
//! | [`items`] | constants, literals of the description, the public types | — |
//! | [`kinematics`] | R(ψ), cable vectors, lengths, W(x), ∂l/∂x | section II |
//! | [`dynamics`] | M⁻¹W and M⁻¹(g − Cẋ) | eqs. 1-2 |
//! | [`prediction`] | the discrete model, the condensed prediction, H_c and d | eqs. 3-11 |
//! | [`cholesky`] | the free block's Cholesky factor, its updates when the working set changes, and the triangular solves | appendix, eq. 12 |
//! | [`active_set`] | the primal active-set QP solver | eqs. 11-13 |
//! | [`least_squares`] | Householder QR (`qr_factor`) and its least-squares solve (`QrFactor::solve`) | appendix |
//! | [`forward_kinematics`] | Gauss-Newton pose from cable lengths | appendix |
//! | [`tension_loop`] | PI + feed-forward motor velocities | section III-B |
//! | [`controller`] | `Controller::new` and `Controller::step` | Fig. 2 |
//! | [`drives`] | `DriveInterface`, unit conversions, `DriveLoop::cycle` and the fault reaction | — |
//! | [`tension_limits`] | `Controller::set_tension_limits` and its hold test | eq. 11 |
//! | [`desired_trajectory`] | the public helpers that build Y_d from poses and pose rates | footnote 1 |
//!
//! What is known at generation time is not computed at run time: the
//! discrete model's A is [[I, Δt T],[0, I]], so every block of E is an
//! integer multiple of one of two n×m matrices and H_c = C₁⊗G_P + C₂⊗G_V +
//! constant, with C₁, C₂ integer tables computed here; zero weights, zero
//! attachment coordinates and a centre of mass at the origin remove their
//! terms; the inverse inertia, the home lengths and the holding tensions are
//! literals.

pub mod active_set;
pub mod cholesky;
pub mod controller;
pub mod desired_trajectory;
pub mod drives;
pub mod dynamics;
pub mod forward_kinematics;
pub mod items;
pub mod kinematics;
pub mod least_squares;
pub mod prediction;
#[cfg(test)]
mod snapshots;
pub mod tension_limits;
pub mod tension_loop;
pub mod tokens;

use cdpr_description::generator::GeneratorOptions;
use cdpr_reference::robot::{Motion, Robot};
use proc_macro2::TokenStream;
use quote::quote;

/// What every emitter needs: the robot and its sizes.
pub struct Ctx<'r> {
    /// The validated robot.
    pub robot: &'r Robot,
    /// n.
    pub n: usize,
    /// m.
    pub m: usize,
    /// h_p.
    pub hp: usize,
    /// h_c.
    pub hc: usize,
    /// m·h_c.
    pub nq: usize,
    /// Emit the QP's O(n²)/O(n³) kernels as fixed-size loops rather than unrolled.
    pub loops: bool,
    /// Where `Bound`, `QpStatus`, `StepStatus` and `TensionLimitsError` are defined.
    pub shared_types: SharedTypes,
}

/// Where a generated module's size-free types (`Bound`, `QpStatus`,
/// `StepStatus`, `TensionLimitsError`) are defined.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SharedTypes {
    /// In the module itself, spliced from `cdpr-types`' source: the module
    /// is self-contained (it depends on `core` and `libm` only), and two
    /// modules have two unrelated `StepStatus` types.
    #[default]
    InModule,
    /// `pub use ::cdpr_types::{...}`: the crate that includes the module
    /// depends on `cdpr-types`, and every module built so, the reference and
    /// the simulator speak the same types.
    CdprTypes,
}

impl<'r> Ctx<'r> {
    /// Sizes of `robot`, its kernels written as `options` say.
    pub fn new(robot: &'r Robot, options: &GeneratorOptions, shared_types: SharedTypes) -> Self {
        Ctx {
            robot,
            n: robot.dof(),
            m: robot.cable_count(),
            hp: robot.mpc.prediction_horizon,
            hc: robot.mpc.control_horizon,
            nq: robot.qp_size(),
            loops: options.kernels.loops(robot.qp_size()),
            shared_types,
        }
    }

    /// Spatial (n = 6) rather than planar.
    pub fn spatial(&self) -> bool {
        self.robot.motion == Motion::Spatial
    }
}

/// Why emission failed (a bug in an emitter: validated robots always emit).
#[derive(Debug, thiserror::Error)]
pub enum EmitError {
    /// The emitted tokens are not a Rust file.
    #[error("the generated code does not parse: {0}")]
    Parse(String),
    /// A value derived from the description is not finite (a limit of
    /// `cdpr_description::limits` is missing or too wide).
    #[error("a generated constant would be {0}, not a finite number")]
    NonFinite(f64),
    /// A robot-independent file of `codegen/src/runtime/` did not splice.
    #[error("a runtime file does not splice: {0}")]
    Runtime(String),
    /// A comment marker survived formatting (it was split over lines).
    #[error("a comment marker was not restored: {0}")]
    Comment(String),
}

/// The generated module of `robot`, formatted, with an `@generated` first
/// line naming `source` (the description's path as the user gave it).
pub fn emit(
    robot: &Robot,
    options: &GeneratorOptions,
    shared_types: SharedTypes,
    source: &str,
) -> Result<String, EmitError> {
    let ctx = Ctx::new(robot, options, shared_types);
    tokens::take_non_finite();
    crate::runtime::take_splice_error();
    let tokens: TokenStream = [
        items::emit(&ctx),
        kinematics::emit(&ctx),
        dynamics::emit(&ctx),
        prediction::emit(&ctx),
        cholesky::emit(&ctx),
        active_set::emit(&ctx),
        least_squares::emit(&ctx),
        forward_kinematics::emit(&ctx),
        tension_loop::emit(&ctx),
        controller::emit(&ctx),
        drives::emit(&ctx),
        tension_limits::emit(&ctx),
        desired_trajectory::emit(&ctx),
    ]
    .into_iter()
    .collect();
    if let Some(v) = tokens::take_non_finite() {
        return Err(EmitError::NonFinite(v));
    }
    if let Some(error) = crate::runtime::take_splice_error() {
        return Err(EmitError::Runtime(error));
    }
    // Generated code is straight-line by design (and rejects NaN with `!(a > b)`):
    // one attribute keeps the lints of the crate that includes it quiet. An
    // `include!`d file cannot carry inner attributes, so the items are a module
    // of their own, re-exported whole.
    let file: syn::File = syn::parse2(quote! {
        pub use self::generated_controller::*;

        /// The controller's items, all public ones re-exported above.
        #[allow(clippy::all, clippy::pedantic, clippy::nursery)]
        mod generated_controller {
            #tokens
        }
    })
    .map_err(|e| EmitError::Parse(e.to_string()))?;
    let body = tokens::space_items(&tokens::restore_comments(&prettyplease::unparse(&file)), 4);
    if let Some(line) = body.lines().find(|l| l.contains(tokens::COMMENT_MARKER)) {
        return Err(EmitError::Comment(line.trim().to_string()));
    }
    // The path is the user's: control characters (a newline would end the
    // comment and start a line of code) are written as escapes.
    let source = cdpr_description::diagnostics::shown_file_name(&source.replace('\\', "/"));
    let text = format!(
        "// @generated by cdpr-codegen from {source}: do not edit; change the description and regenerate.\n\
         // Controller for `{name}`: m = {m} cables, n = {n} DOF, h_p = {hp}, h_c = {hc}, {nq} QP variables.\n\n{body}",
        name = robot.name,
        m = ctx.m,
        n = ctx.n,
        hp = ctx.hp,
        hc = ctx.hc,
        nq = ctx.nq,
    );
    // What is written is what was checked: the final text, comments and all, is Rust.
    syn::parse_file(&text).map_err(|e| EmitError::Parse(e.to_string()))?;
    Ok(text)
}

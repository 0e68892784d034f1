//! The types every cdpr-mpc controller speaks, written once: where a QP
//! variable stands ([`Bound`]), how the QP solve ended ([`QpStatus`]), how a
//! control period went ([`StepStatus`]) and why run-time tension limits were
//! refused ([`TensionLimitsError`]). None depends on a robot's sizes.
//!
//! Their file's text is also the one the generator splices into each
//! generated module (`SOURCE`), so that a module stays
//! self-contained (it depends on `core` and `libm` only) by default. A build
//! that wants one set of types for all its modules, and for the reference
//! implementation and the simulator, asks the generator for modules that
//! `pub use ::cdpr_types::{...}` instead (`cdpr_codegen::Builder::shared_types`);
//! two robots in one firmware then report the same `StepStatus`.
//!
//! ```
//! use cdpr_types::{QpStatus, StepStatus};
//!
//! let status = StepStatus::QpNumericalFailure;
//! assert!(status.is_fault());
//! assert_eq!(StepStatus::from_code(status.code()), Some(status));
//! assert_ne!(QpStatus::Optimal, QpStatus::NumericalFailure { pivot: 3 });
//! ```

#![no_std]
#![forbid(unsafe_code)]

mod shared;

pub use shared::{Bound, QpStatus, StepStatus, TensionLimitsError};

/// The text of the file that defines them, which the generator splices into a
/// self-contained generated module: the same definitions, character for
/// character, as this crate's.
#[doc(hidden)]
pub const SOURCE: &str = include_str!("shared.rs");

//! The `generator:` section: how the controller's code is written, not what
//! it computes (the generator reads it; the model does not).

/// How the generated code factors the QP's free block and solves with it:
/// fully unrolled (every index a literal; the embedded free block is
/// refactored whenever the working set changes), or as fixed-size loops
/// over the gathered free block, whose factor is updated (O(p²)) instead of
/// refactored when a bound is added or dropped; `Auto` unrolls up to
/// [`KernelForm::AUTO_UNROLL_LIMIT`] QP variables. Both take the reference
/// active set's iterates up to rounding.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum KernelForm {
    /// Unrolled up to `AUTO_UNROLL_LIMIT` variables, loops above.
    #[default]
    Auto,
    /// Always unrolled.
    Unrolled,
    /// Always loops.
    Loops,
}

impl KernelForm {
    /// Largest m·h_c that `Auto` unrolls. The unrolled form refactors its
    /// free block at every change of the working set and its code grows as
    /// (m·h_c)³; the loops update the factor in O((m·h_c)²). Replaying a
    /// closed-loop run, the loops are as fast at 4 variables and 3-15 %
    /// faster from 8 up (planar4 at 8 and 12, gantry8 at 16), ~20 % at 24
    /// (BENCHMARKS.md): only the smallest QPs keep the literal-index form.
    pub const AUTO_UNROLL_LIMIT: usize = 4;

    /// Whether a QP of `qp_size` variables gets loops.
    pub fn loops(self, qp_size: usize) -> bool {
        match self {
            KernelForm::Auto => qp_size > Self::AUTO_UNROLL_LIMIT,
            KernelForm::Unrolled => false,
            KernelForm::Loops => true,
        }
    }
}

/// The generator's options of a description (`generator:`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct GeneratorOptions {
    /// `generator.kernels`.
    pub kernels: KernelForm,
}

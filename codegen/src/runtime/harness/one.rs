//! The runtime files at QP size 1 (every loop at its edge).

super::stand_ins!(1);

// The lints the generated module allows on every item (emit::emit), and the
// same files loaded once per size on purpose.
#[allow(clippy::all, clippy::pedantic, clippy::nursery, clippy::duplicate_mod)]
#[path = "../types.rs"]
mod types;
pub(crate) use types::*;
#[allow(clippy::all, clippy::pedantic, clippy::nursery, clippy::duplicate_mod)]
#[path = "../arrays.rs"]
mod arrays;
pub(crate) use arrays::*;
#[allow(clippy::all, clippy::pedantic, clippy::nursery, clippy::duplicate_mod)]
#[path = "../free_factor.rs"]
mod free_factor;
pub(crate) use free_factor::*;
#[allow(clippy::all, clippy::pedantic, clippy::nursery, clippy::duplicate_mod)]
#[path = "../active_set.rs"]
mod active_set;
pub(crate) use active_set::*;

//! The runtime files at QP size 18, where the backward substitution takes two rows per pass.

super::stand_ins!(18);

super::runtime! {
    arrays = "../arrays.rs",
    free_factor = "../free_factor.rs",
    active_set = "../active_set.rs",
}

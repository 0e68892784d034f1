//! The runtime files at QP size 1 (every loop at its edge).

super::stand_ins!(1);

super::runtime! {
    arrays = "../arrays.rs",
    free_factor = "../free_factor.rs",
    active_set = "../active_set.rs",
}

//! The runtime files at QP size 7.

super::stand_ins!(7);

super::runtime! {
    arrays = "../arrays.rs",
    free_factor = "../free_factor.rs",
    active_set = "../active_set.rs",
}

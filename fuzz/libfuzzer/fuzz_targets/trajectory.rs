#![no_main]
//! `cargo fuzz run trajectory`: see `cdpr_fuzz_harness::trajectory`.
libfuzzer_sys::fuzz_target!(|bytes: &[u8]| cdpr_fuzz_harness::trajectory(bytes));

#![no_main]
//! `cargo fuzz run plant`: see `cdpr_fuzz_harness::plant`.
libfuzzer_sys::fuzz_target!(|bytes: &[u8]| cdpr_fuzz_harness::plant(bytes));

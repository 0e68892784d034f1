#![no_main]
//! `cargo fuzz run description`: see `cdpr_fuzz_harness::description`.
libfuzzer_sys::fuzz_target!(|bytes: &[u8]| cdpr_fuzz_harness::description(bytes));

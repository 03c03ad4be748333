#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| impact_fuzz::xcheck_result(data));

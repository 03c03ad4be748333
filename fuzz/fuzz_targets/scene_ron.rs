#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| impact_fuzz::scene_ron(data));

#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| matcap_core::fuzzing::texture_file(data));

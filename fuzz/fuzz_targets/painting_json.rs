#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| matcap_core::fuzzing::painting_json(data));

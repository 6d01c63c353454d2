#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| matcap_core::fuzzing::environment_file(data));

#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| bubblemesh_fuzz::run("node", data));

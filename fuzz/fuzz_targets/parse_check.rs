//! Any bytes, as the program `programs/fuzz.asm`: parse and check must never panic, and
//! their diagnostics must render.
#![no_main]

use libfuzzer_sys::fuzz_target;
use skillasm::diag::{render_json, render_text};
use std::num::NonZeroUsize;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    // Deeply nested inputs are pest's to refuse, not the fuzzer's to time out on.
    pest::set_call_limit(NonZeroUsize::new(5_000_000));
    let result = skillasm::pipeline::check_source(Path::new("programs/fuzz.asm"), data.to_vec());
    let _ = render_text(&result.diagnostics, &result.sources);
    let _ = render_json(&result.diagnostics, &result.sources);
    if result.has_errors() {
        assert!(!result.diagnostics.is_empty());
    }
});

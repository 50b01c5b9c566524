//! cargo-fuzz target `vehicle_loader`: the check is `fuzz_checks::check_vehicle`, shared with the seed
//! replay test `crates/scenario/tests/fuzz_seeds.rs`.

#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

#[allow(dead_code)]
#[path = "../../crates/scenario/tests/fuzz_checks/mod.rs"]
mod fuzz_checks;

fuzz_target!(|data: &[u8]| {
    // Non-UTF-8 input never reaches the loaders (they take text): skip it.
    if let Ok(text) = std::str::from_utf8(data) {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let _loaded = fuzz_checks::check_vehicle(&root, text);
    }
});

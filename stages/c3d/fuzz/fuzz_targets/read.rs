//! Any bytes: the reader (and force-platform processing) returns or errors,
//! never panics, and never allocates beyond what the input can back.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(c) = stance_c3d::C3d::from_bytes(data)
        && let Ok(plates) = c.force_platforms()
    {
        for p in &plates {
            let _ = c.wrenches(p, &Default::default());
        }
        let _ = c.to_bytes();
    }
});

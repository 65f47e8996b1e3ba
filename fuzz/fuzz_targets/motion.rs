//! MCAP bytes to a motion: `Motion::from_bytes` must return a motion or a typed
//! `MotionError`, never panic (nor abort on an allocation).
#![no_main]

use exo_control::Motion;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|bytes: &[u8]| {
    let _ = Motion::from_bytes(bytes, "fuzz.mcap");
});

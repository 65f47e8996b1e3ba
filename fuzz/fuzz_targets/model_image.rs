//! Bytes to a model through the firmware image's model section
//! (`exo_dynamics::model_image::decode`): a model or a typed error, never a panic; a model that
//! decodes must then survive the dynamics at q = 0 (any `Err` is fine, a panic is not) and
//! encode back to the bytes it was read from.
#![no_main]

use exo_dynamics::model_image::{decode, encode};
use exo_dynamics::{aba, crba, rnea, Data};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|bytes: &[u8]| {
    if let Ok((model, used)) = decode(bytes) {
        assert_eq!(encode(&model), bytes[..used]);
        let zero = vec![0.0; model.nv()];
        let mut data = Data::new(&model);
        let _ = crba(&model, &mut data, &zero);
        let _ = rnea(&model, &mut data, &zero, &zero, &zero);
        let _ = aba(&model, &mut data, &zero, &zero, &zero);
    }
});

//! Bytes to a firmware image (`exo_control::image::Image::parse`), then its sections to a model
//! (`exo_dynamics::model_image::decode`) and a plan (`exo_control::plan::image::decode`): each a
//! value or a typed error, never a panic; a model and a plan that decode build a controller or
//! give a typed error. The input is parsed as it is (the checksum refuses almost every
//! mutation) and again with its checksum recomputed, so that the fuzzer reaches the section
//! table and the sections' readers.
#![no_main]

use exo_control::controller::{Controller, ControllerSettings};
use exo_control::image::{Image, Tag};
use exo_dynamics::model_image;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|bytes: &[u8]| {
    let _ = Image::parse(bytes);
    let mut sealed = bytes.to_vec();
    if sealed.len() >= 20 {
        let crc = crc32fast::hash(&sealed[20..]);
        sealed[16..20].copy_from_slice(&crc.to_le_bytes());
    }
    let Ok(image) = Image::parse(&sealed) else { return };
    let model = image.section(Tag::Model).ok().and_then(|s| model_image::decode(s).ok());
    let plan = image.section(Tag::Motion).ok().and_then(|s| exo_control::plan::image::decode(s).ok());
    if let (Some((model, _)), Some((plan, _))) = (model, plan) {
        let _ = Controller::new(&model, &plan, &ControllerSettings::default());
    }
});

//! The firmware image's container (`exo_control::image`): sections come back as written, the
//! exo's model through it bit for bit; every truncation, every flipped bit, a foreign magic,
//! another version and a section table out of its rules are typed errors; parsing allocates
//! nothing.
#![cfg(feature = "std")]

mod common;

use std::path::Path;

use exo_control::image::{Image, ImageError, ImageWriter, Tag, MAGIC, MAX_SECTIONS, VERSION};
use exo_dynamics::model_image;
use exo_dynamics::urdf::Base;
use exo_dynamics::Model;

fn model_bytes() -> Vec<u8> {
    let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/urdf/exo_nominal.urdf");
    model_image::encode(&Model::from_urdf_file(urdf, Base::Floating).expect("URDF"))
}

/// An image of the exo's model and a 13-byte stand-in motion section.
fn image() -> Vec<u8> {
    let mut w = ImageWriter::new();
    w.section(Tag::Model, model_bytes()).section(Tag::Motion, b"motion bytes!".to_vec());
    w.finish().expect("image")
}

/// `bytes` with its checksum recomputed (to reach the checks after it).
fn resealed(mut bytes: Vec<u8>) -> Vec<u8> {
    let crc = crc32fast::hash(&bytes[20..]);
    bytes[16..20].copy_from_slice(&crc.to_le_bytes());
    bytes
}

#[test]
fn sections_come_back_as_written_and_the_model_bit_for_bit() {
    let bytes = image();
    let img = Image::parse(&bytes).expect("parse");
    assert_eq!(img.section(Tag::Model).expect("model"), model_bytes().as_slice());
    assert_eq!(img.section(Tag::Motion).expect("motion"), b"motion bytes!");
    let (model, used) = model_image::decode(img.section(Tag::Model).unwrap()).expect("model");
    assert_eq!(used, model_bytes().len());
    assert_eq!(model_image::encode(&model), model_bytes());
    // Bytes after the declared length (the rest of a flash page) are not read.
    let mut padded = bytes.clone();
    padded.extend_from_slice(&[0xFF; 100]);
    assert_eq!(Image::parse(&padded).expect("parse").bytes(), bytes.as_slice());
    // Only the model: the motion is missing, by name.
    let only = ImageWriter::new().section(Tag::Model, model_bytes()).finish().unwrap();
    assert_eq!(Image::parse(&only).unwrap().section(Tag::Motion), Err(ImageError::Missing(Tag::Motion)));
}

#[test]
fn every_truncation_and_every_flipped_bit_is_refused() {
    let bytes = image();
    for n in 0..bytes.len() {
        assert!(matches!(Image::parse(&bytes[..n]), Err(ImageError::Truncated { .. })), "cut at {n}");
    }
    for at in 0..bytes.len() {
        for bit in 0..8 {
            let mut b = bytes.clone();
            b[at] ^= 1 << bit;
            assert!(Image::parse(&b).is_err(), "bit {bit} of byte {at} flipped and accepted");
        }
    }
}

#[test]
fn foreign_or_other_version_images_are_named() {
    let mut b = image();
    b[..8].copy_from_slice(b"NOTANIMG");
    assert_eq!(Image::parse(&b).unwrap_err(), ImageError::Magic);
    // Version 1 (the knots packed) and a later one.
    for found in [1, VERSION + 1] {
        let mut b = image();
        b[8..12].copy_from_slice(&found.to_le_bytes());
        assert_eq!(Image::parse(&b).unwrap_err(), ImageError::Version { found });
    }
    let b = image();
    assert_eq!(&b[..8], &MAGIC);
}

#[test]
fn a_table_out_of_its_rules_is_refused_with_the_entry() {
    let good = image();
    // Entry k starts at 24 + 12 k: tag, offset, length.
    let patch = |at: usize, v: u32| {
        let mut b = good.clone();
        b[at..at + 4].copy_from_slice(&v.to_le_bytes());
        resealed(b)
    };
    let model_offset = u32::from_le_bytes(good[28..32].try_into().unwrap());
    let cases = [
        (patch(20, MAX_SECTIONS as u32 + 1), 0, "more sections than MAX_SECTIONS"),
        (patch(24, 99), 0, "unknown tag"),
        (patch(36, 1), 1, "a tag twice"),
        (patch(28, model_offset + 4), 0, "section not 8-byte aligned"),
        (patch(28, 8), 0, "section overlaps the table or the one before"),
        (patch(44, u32::MAX), 1, "section past the image's end"),
    ];
    for (bytes, entry, what) in cases {
        assert_eq!(Image::parse(&bytes).unwrap_err(), ImageError::Table { entry, what }, "{what}");
    }
}

#[test]
fn parsing_and_reading_sections_allocate_nothing() {
    let bytes = image();
    let n = common::allocations(|| {
        let img = Image::parse(&bytes).expect("parse");
        img.section(Tag::Model).expect("model").len() + img.section(Tag::Motion).expect("motion").len()
    });
    assert_eq!(n, 0);
}

//! The motion section of a firmware image (`exo_control::plan::image`): both nominal motions'
//! plans come back equal, and a controller built from an image (model and plan sections) gives
//! the host controller's commands bit for bit over each motion's knots; the knots are borrowed
//! from an aligned section and copied from a misaligned one; every truncation and the
//! corruptions a flash can hold are typed errors naming the value.
#![cfg(feature = "std")]

mod common;

use std::borrow::Cow;
use std::path::{Path, PathBuf};

use exo_control::controller::{Controller, ControllerSettings};
use exo_control::image::{Image, ImageWriter, Tag};
use exo_control::motion::Motion;
use exo_control::plan::image::{decode, encode, PlanImageError};
use exo_dynamics::urdf::Base;
use exo_dynamics::{model_image, Model};

use common::replay::{knots, sensors};

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(rel)
}

const MOTIONS: [&str; 2] = ["trajectories/chair_to_stand.mcap", "trajectories/chair_to_crouch_to_stand.mcap"];

fn load(file: &str) -> (Model, Motion) {
    let model = Model::from_urdf_file(repo("assets/urdf/exo_nominal.urdf"), Base::Floating).expect("model");
    (model, Motion::load(repo(file)).expect("motion"))
}

#[test]
fn both_motions_come_back_equal() {
    for file in MOTIONS {
        let plan = load(file).1.plan().expect("plan");
        let bytes = encode(&plan);
        let (back, used) = decode(&bytes).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert_eq!(used, bytes.len(), "{file}");
        assert_eq!(back, plan, "{file}");
        assert_eq!(encode(&back), bytes, "{file}: re-encoded");
        println!("{file}: motion section {} bytes", bytes.len());
    }
}

/// `bytes` copied to an address `off` bytes past a multiple of 8.
fn placed(bytes: &[u8], off: usize) -> (Vec<u8>, usize) {
    let mut buf = vec![0u8; bytes.len() + 16];
    let at = buf.as_ptr().align_offset(8) + off;
    buf[at..at + bytes.len()].copy_from_slice(bytes);
    (buf, at)
}

#[test]
fn knots_are_borrowed_in_place_where_aligned_and_copied_elsewhere() {
    for file in MOTIONS {
        let plan = load(file).1.plan().expect("plan");
        let bytes = encode(&plan);
        for off in [0, 1, 4] {
            let (buf, at) = placed(&bytes, off);
            let (back, used) = decode(&buf[at..at + bytes.len()]).unwrap_or_else(|e| panic!("{file} +{off}: {e}"));
            assert_eq!((used, &back), (bytes.len(), &plan), "{file} +{off}");
            for d in &back.domains {
                assert_eq!(matches!(d.knots, Cow::Borrowed(_)), off == 0, "{file} +{off}");
            }
        }
    }
}

#[test]
fn a_controller_from_the_image_commands_as_the_hosts() {
    for file in MOTIONS {
        let (model, motion) = load(file);
        let plan = motion.plan().expect("plan");
        let mut w = ImageWriter::new();
        w.section(Tag::Model, model_image::encode(&model)).section(Tag::Motion, encode(&plan));
        let bytes = w.finish().expect("image");
        let image = Image::parse(&bytes).expect("parse");
        let (model_fw, _) = model_image::decode(image.section(Tag::Model).expect("model")).expect("model");
        let (plan_fw, _) = decode(image.section(Tag::Motion).expect("motion")).expect("plan");
        let settings = ControllerSettings::default();
        let mut host = Controller::new(&model, &plan, &settings).expect("host controller");
        let mut fw = Controller::new(&model_fw, &plan_fw, &settings).expect("image controller");
        let mut ticks = 0;
        for (_, sitting, k) in knots(&motion) {
            let s = sensors(k, sitting);
            let (a, b) = (host.step(&s, k.t).copied(), fw.step(&s, k.t).copied());
            match (a, b) {
                (Ok(a), Ok(b)) => {
                    let bits = |u: &[f64; 12]| u.map(f64::to_bits);
                    assert_eq!(bits(&a.u), bits(&b.u), "{file} t {}", k.t);
                    assert_eq!((a.phase, a.domain, a.fallback), (b.phase, b.domain, b.fallback), "{file} t {}", k.t);
                }
                (a, b) => assert_eq!(a.is_err(), b.is_err(), "{file} t {}", k.t),
            }
            ticks += 1;
        }
        println!("{file}: {ticks} knots, image {} bytes", bytes.len());
    }
}

#[test]
fn every_truncation_is_a_typed_error() {
    let bytes = encode(&load(MOTIONS[0]).1.plan().expect("plan"));
    // Every cut of the header and the polygons, then every 97th length to the end.
    for n in (0..600).chain((600..bytes.len()).step_by(97)) {
        assert!(matches!(decode(&bytes[..n]), Err(PlanImageError::Truncated { .. })), "cut at {n}");
    }
}

#[test]
fn corrupted_values_are_named() {
    let good = encode(&load(MOTIONS[0]).1.plan().expect("plan"));
    // The header: domains (4), mass and friction (32), then five polygons of a u32 count and
    // their vertices; the first domain follows.
    let mut at = 36;
    for _ in 0..5 {
        let n = u32::from_le_bytes(good[at..at + 4].try_into().unwrap()) as usize;
        at += 4 + 16 * n;
    }
    let d0 = at;
    let nc = good[d0] as usize;
    let knots = (d0 + 1 + nc + 2 + 4).next_multiple_of(8);
    let padding = knots - (d0 + 1 + nc + 2 + 4);
    let nan = f64::NAN.to_le_bytes().to_vec();
    let cases: Vec<(&str, usize, Vec<u8>, &str)> = vec![
        ("no domains", 0, 0u32.to_le_bytes().to_vec(), "domains"),
        ("NaN user mass", 4, nan.clone(), "user mass and friction"),
        ("a negative friction", 12, (-0.5f64).to_le_bytes().to_vec(), "user mass and friction"),
        ("a polygon of two vertices", 36, 2u32.to_le_bytes().to_vec(), "polygon vertices"),
        ("no contacts", d0, vec![0], "contacts"),
        ("contact code 7", d0 + 1, vec![7], "contact"),
        ("guard code 9", d0 + 1 + nc, vec![9], "guard"),
        ("a knot count of one", d0 + 1 + nc + 2, 1u32.to_le_bytes().to_vec(), "knots"),
        ("a NaN in the first knot", knots + 8, nan.clone(), "knot"),
        (
            "the second knot before the first",
            knots + 8 * 52,
            (-1.0f64).to_le_bytes().to_vec(),
            "knot times (not increasing)",
        ),
    ];
    let mut cases = cases;
    if padding > 0 {
        cases.push(("a knot padding byte not zero", knots - 1, vec![1], "knot padding"));
    }
    for (what, at, patch, field) in cases {
        let mut bytes = good.clone();
        bytes[at..at + patch.len()].copy_from_slice(&patch);
        match decode(&bytes) {
            Err(PlanImageError::BadValue { field: f, .. }) => assert_eq!(f, field, "{what}"),
            other => panic!("{what}: {:?}", other.map(|(_, used)| used)),
        }
    }
}

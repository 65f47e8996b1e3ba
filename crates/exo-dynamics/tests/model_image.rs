//! The model section of a firmware image (`exo_dynamics::model_image`): the exo's URDF model
//! and random trees come back from their bytes with the same dynamics bit for bit; every
//! truncation and the corruptions a flash can hold give a typed error naming the value, never a
//! panic.

mod common;

use std::path::Path;

use common::{random_a, random_q, random_tree, random_v, rng, TreeSpec};
use exo_dynamics::model_image::{decode, encode, ModelImageError};
use exo_dynamics::urdf::Base;
use exo_dynamics::{crba, frame_placement, rnea, Data, FrameId, Model};
use rand::Rng;

fn exo() -> Model {
    let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/urdf/exo_nominal.urdf");
    Model::from_urdf_file(urdf, Base::Floating).expect("the nominal URDF")
}

/// Every constant and, at random states, RNEA, CRBA and every frame's placement: equal bits.
fn assert_same(a: &Model, b: &Model, seed: u64) {
    assert_eq!(a.njoints(), b.njoints());
    assert_eq!(a.has_floating_base(), b.has_floating_base());
    assert_eq!(a.joint_names().collect::<Vec<_>>(), b.joint_names().collect::<Vec<_>>());
    assert_eq!(a.gravity(), b.gravity());
    assert_eq!(a.total_mass().to_bits(), b.total_mass().to_bits());
    assert_eq!(a.frames(), b.frames());
    for i in 0..a.njoints() {
        assert_eq!(a.parent(i), b.parent(i), "joint {i}");
        assert_eq!(a.joint(i), b.joint(i), "joint {i}");
        assert_eq!(a.placement(i), b.placement(i), "joint {i}");
        assert_eq!(a.inertia(i), b.inertia(i), "joint {i}");
    }
    for k in 0..a.nv() {
        assert_eq!(a.limits(k), b.limits(k), "limits {k}");
    }
    let (mut da, mut db) = (Data::new(a), Data::new(b));
    let mut r = rng(seed);
    for _ in 0..20 {
        let (q, v, acc) = (random_q(&mut r, a), random_v(&mut r, a), random_a(&mut r, a));
        let ta = rnea(a, &mut da, &q, &v, &acc).expect("rnea").clone();
        assert_eq!(ta, *rnea(b, &mut db, &q, &v, &acc).expect("rnea"));
        let ma = crba(a, &mut da, &q).expect("crba").clone();
        assert_eq!(ma, *crba(b, &mut db, &q).expect("crba"));
        for f in 0..a.frames().len() {
            let pa = frame_placement(a, &mut da, &q, FrameId(f)).expect("frame");
            assert_eq!(pa, frame_placement(b, &mut db, &q, FrameId(f)).expect("frame"));
        }
    }
}

#[test]
fn the_exo_model_comes_back_bit_for_bit() {
    let model = exo();
    let bytes = encode(&model);
    let (back, used) = decode(&bytes).expect("decode");
    assert_eq!(used, bytes.len());
    assert_same(&model, &back, 1);
    assert_eq!(encode(&back), bytes, "re-encoding gives the same bytes");
    // Trailing bytes (the image's next section) are not read.
    let mut longer = bytes.clone();
    longer.extend_from_slice(&[0xAB; 16]);
    assert_eq!(decode(&longer).expect("decode").1, bytes.len());
    println!("exo_nominal: {} bytes, {} joints, {} frames", bytes.len(), model.njoints(), model.frames().len());
}

#[test]
fn random_trees_come_back_bit_for_bit() {
    for seed in 0..40 {
        let tree = random_tree(&mut rng(seed), &TreeSpec::new(seed % 2 == 0));
        let (back, _) = decode(&encode(&tree.model)).unwrap_or_else(|e| panic!("seed {seed}: {e}"));
        assert_same(&tree.model, &back, seed);
    }
}

#[test]
fn every_truncation_is_a_typed_error() {
    let bytes = encode(&exo());
    for n in 0..bytes.len() {
        match decode(&bytes[..n]) {
            Err(ModelImageError::Truncated { offset, .. }) => assert!(offset <= n, "cut at {n}: offset {offset}"),
            other => panic!("cut at {n}: {:?}", other.map(|(_, used)| used)),
        }
    }
}

/// The byte offset of joint `i`'s record (after the universe) in the exo's section.
fn joint_offset(bytes: &[u8], i: usize) -> usize {
    let mut at = 4 + 4 + 1 + 24 + 104;
    for _ in 1..i {
        at += 4 + 1 + 24 + 96 + 32 + 104;
        let n = u16::from_le_bytes([bytes[at], bytes[at + 1]]) as usize;
        at += 2 + n;
    }
    at
}

#[test]
fn corrupted_values_are_named() {
    let good = encode(&exo());
    let j7 = joint_offset(&good, 7);
    let nan = f64::NAN.to_le_bytes();
    let cases: Vec<(&str, usize, Vec<u8>, &str)> = vec![
        ("no joints", 0, 0u32.to_le_bytes().to_vec(), "joints"),
        ("a million joints", 0, 1_000_000u32.to_le_bytes().to_vec(), "joints"),
        ("floating flag 2", 8, vec![2], "floating_base"),
        ("NaN gravity", 9, nan.to_vec(), "gravity"),
        ("a parent after its child", j7, 7u32.to_le_bytes().to_vec(), "parent"),
        ("joint kind 9", j7 + 4, vec![9], "kind"),
        ("a non-unit axis", j7 + 5, 2.0f64.to_le_bytes().to_vec(), "axis"),
        ("a sheared rotation", j7 + 29, 0.5f64.to_le_bytes().to_vec(), "placement rotation"),
        ("NaN lower limit", j7 + 29 + 96, nan.to_vec(), "limits"),
        ("negative mass", j7 + 29 + 96 + 32, (-1.0f64).to_le_bytes().to_vec(), "inertia"),
        ("an inertia with a negative moment", j7 + 29 + 96 + 32 + 32, (-1.0f64).to_le_bytes().to_vec(), "inertia"),
        ("a name that is not UTF-8", j7 + 29 + 96 + 32 + 104 + 2, vec![0xFF], "name"),
    ];
    for (what, at, patch, field) in cases {
        let mut bytes = good.clone();
        bytes[at..at + patch.len()].copy_from_slice(&patch);
        match decode(&bytes) {
            Err(ModelImageError::BadValue { field: f, .. }) => assert_eq!(f, field, "{what}"),
            other => panic!("{what}: {:?}", other.map(|(_, used)| used)),
        }
    }
}

#[test]
fn random_corruptions_never_panic() {
    let good = encode(&exo());
    let mut r = rng(7);
    let mut rejected = 0;
    for _ in 0..2000 {
        let mut bytes = good.clone();
        for _ in 0..r.random_range(1..4) {
            let at = r.random_range(0..bytes.len());
            bytes[at] = r.random();
        }
        match decode(&bytes) {
            Err(e) => {
                rejected += 1;
                assert!(!e.to_string().is_empty());
            }
            // A flip that leaves a valid model (a name's letter, a mantissa bit): it must run.
            Ok((m, _)) => {
                let mut d = Data::new(&m);
                let q = vec![0.0; m.nq()];
                let _ = crba(&m, &mut d, &q);
            }
        }
    }
    assert!(rejected > 0);
}

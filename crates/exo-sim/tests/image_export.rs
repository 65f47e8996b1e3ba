//! `exo-sim export-image`: the image of a committed motion parses, its model and plan are the
//! motion's own (bit for bit), the command prints its sizes; a missing motion file or a model
//! that is not the motion's is a clear error naming the file.

use std::path::{Path, PathBuf};
use std::process::Command;

use exo_control::image::{Image, Tag};
use exo_control::Motion;
use exo_dynamics::urdf::Base;
use exo_dynamics::{model_image, Model};
use exo_sim::image_export::{image_of, ExportError};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn the_image_holds_the_motion_and_its_model() {
    let file = root().join("trajectories/chair_to_crouch_to_stand.mcap");
    let (bytes, summary) = image_of(&root(), &file).expect("image");
    let image = Image::parse(&bytes).expect("parse");
    let motion = Motion::load(&file).expect("motion");
    let model = Model::from_urdf_file(root().join(&motion.meta.urdf.file), Base::Floating).expect("model");
    let section = image.section(Tag::Model).expect("model section");
    assert_eq!(section, model_image::encode(&model).as_slice());
    let (plan, _) = exo_control::plan::image::decode(image.section(Tag::Motion).expect("motion")).expect("plan");
    assert_eq!(plan, motion.plan().expect("plan"));
    assert_eq!(summary.bytes, bytes.len());
    assert_eq!((summary.domains, summary.model_bytes), (3, section.len()));
    assert_eq!(summary.knots, motion.domains.iter().map(|d| d.knots.len()).sum::<usize>());
}

#[test]
fn the_command_writes_the_image_and_prints_its_sizes() {
    let out = std::env::temp_dir().join(format!("exo_image_{}/chair_to_stand.img", std::process::id()));
    let motion = root().join("trajectories/chair_to_stand.mcap");
    let run = Command::new(env!("CARGO_BIN_EXE_exo-sim"))
        .args(["export-image", "--motion"])
        .arg(&motion)
        .arg("--out")
        .arg(&out)
        .output()
        .expect("exo-sim runs");
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let written = std::fs::read(&out).expect("image written");
    assert_eq!(written, image_of(&root(), &motion).expect("image").0);
    let printed: serde_json::Value = serde_json::from_slice(&run.stdout).expect("JSON");
    assert_eq!(printed["bytes"], written.len());
    std::fs::remove_dir_all(out.parent().expect("dir")).expect("clean up");
}

#[test]
fn bad_input_names_the_file() {
    let missing = root().join("trajectories/no_such_motion.mcap");
    let err = image_of(&root(), &missing).unwrap_err();
    assert!(matches!(err, ExportError::Motion(_)), "{err:?}");
    assert!(err.to_string().contains("no_such_motion.mcap"), "{err}");
    // A root whose URDF is not the motion's: the hash check refuses it.
    let elsewhere = std::env::temp_dir().join(format!("exo_image_root_{}", std::process::id()));
    let urdf = elsewhere.join("assets/urdf/exo_nominal.urdf");
    std::fs::create_dir_all(urdf.parent().expect("dir")).expect("dir");
    std::fs::write(&urdf, b"<robot name=\"other\"/>").expect("write");
    let err = image_of(&elsewhere, &root().join("trajectories/chair_to_stand.mcap")).unwrap_err();
    assert!(err.to_string().contains("exo_nominal.urdf"), "{err}");
    std::fs::remove_dir_all(&elsewhere).expect("clean up");
    let run = Command::new(env!("CARGO_BIN_EXE_exo-sim"))
        .args(["export-image", "--motion"])
        .arg(&missing)
        .args(["--out", "unused.img"])
        .output()
        .expect("exo-sim runs");
    assert_eq!(run.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&run.stderr).contains("no_such_motion.mcap"));
}

//! `animation.gif`: a short run's GIF decodes with one frame a 1/25 s of the run, each
//! 4/100 s long; a frame drawn at the motion's seated pose puts the feet, the seat point and the
//! CoM at the pixels exo-dynamics' kinematics predicts; a motion's knots animate through its
//! domains; a ghost lies under the figure; a run that diverges keeps sane axes.

use std::path::{Path, PathBuf};

use exo_dynamics::urdf::Base;
use exo_dynamics::{center_of_mass, frame_placement, Data, Model};
use exo_sim::closed_loop::{simulate, RunSettings};
use exo_sim::outputs::animation::frame::{self, Scene, Shot, COM, GHOST_RIGHT, LEFT, RIGHT, SEAT_POINT};
use exo_sim::outputs::animation::skeleton::Skeleton;
use exo_sim::outputs::animation::track::Track;
use exo_sim::outputs::animation::view::{Bounds, Layout};
use exo_sim::outputs::animation::{self, frame_samples, Frames, DELAY, FPS};
use exo_sim::scenario::Scenario;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn frame_k_shows_the_sample_nearest_k_over_25_s() {
    let t: Vec<f64> = (1..=1000).map(|k| k as f64 * 1e-3).collect();
    let frames = frame_samples(&t);
    // 0.001 .. 1.000 s: frames at 0.001 + k / 25 for k = 0..=24.
    assert_eq!(frames.len(), 25);
    for (k, &i) in frames.iter().enumerate() {
        assert!((t[i] - (0.001 + k as f64 / 25.0)).abs() < 0.5e-3 + 1e-12, "frame {k}: sample {i}");
    }
    assert!(frame_samples(&[]).is_empty());
}

#[test]
fn a_short_runs_gif_decodes_with_a_frame_every_25th_of_a_second() {
    let scenario = Scenario { duration: Some(0.5), ..Scenario::default() };
    let run = simulate(&root(), &scenario, &RunSettings::default(), &mut |_| {}).expect("simulation");
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("animation");
    std::fs::create_dir_all(&dir).expect("dir");
    let path = dir.join("animation.gif");
    let made = animation::write(&run, None, &path).expect("animation");
    let (first, last) = (run.samples[0].t, run.samples[run.samples.len() - 1].t);
    let expected = ((last - first) * FPS as f64 + 1e-9).floor() as usize + 1;
    assert_eq!(made.frames, expected);
    assert_eq!(DELAY, 4);

    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::Indexed);
    let mut decoder = options.read_info(std::fs::File::open(&path).expect("gif")).expect("a GIF header");
    assert_eq!((decoder.width() as u32, decoder.height() as u32), made.size);
    let mut frames = 0;
    while let Some(f) = decoder.read_next_frame().expect("a frame") {
        assert_eq!(f.delay, DELAY, "frame {frames}");
        assert!(f.left as u32 + f.width as u32 <= made.size.0 && f.top as u32 + f.height as u32 <= made.size.1);
        if frames == 0 {
            assert_eq!((f.width as u32, f.height as u32), made.size, "the first frame is whole");
        }
        frames += 1;
    }
    assert_eq!(frames, expected);
    let bytes = std::fs::metadata(&path).expect("size").len();
    assert!(bytes < 1_000_000, "{bytes} bytes");
}

/// The RGB colour of pixel `p` of a `w`-wide buffer.
fn at(rgb: &[u8], w: u32, p: (i32, i32)) -> (u8, u8, u8) {
    let k = 3 * (p.1 as usize * w as usize + p.0 as usize);
    (rgb[k], rgb[k + 1], rgb[k + 2])
}

#[test]
fn a_seated_frame_puts_the_feet_seat_point_and_com_where_the_kinematics_does() {
    let model = Model::from_urdf_file(root().join("assets/urdf/exo_nominal.urdf"), Base::Floating).expect("model");
    let motion = exo_control::Motion::load(root().join("trajectories/chair_to_stand.mcap")).expect("motion");
    let q = motion.domains[0].knots[0].q;
    let mut data = Data::new(&model);
    let pose = Skeleton::new(&model).expect("frames").pose(&model, &mut data, &q).expect("pose");
    let mut fk = Data::new(&model);
    let mut world = |name: &str| {
        let id = model.frame_id(name).expect(name);
        let p = frame_placement(&model, &mut fk, &q, id).expect("placement").translation;
        [p.x, p.y, p.z]
    };
    let com = center_of_mass(&model, &mut data, &q).expect("com");
    let com = [com.x, com.y, com.z];
    let seat = world("sitting_point");
    // A small frame: 1.9 m of height in about 250 px.
    let bounds = Bounds::of(pose.points().chain([com])).expect("finite").grown(0.05);
    let layout = Layout::fit(&bounds, (320, 280), 0, 0);
    let scene = Scene {
        layout,
        chair_height: seat[2],
        seat_x: (seat[0] - 0.2, seat[0] + 0.3),
        seat_y: (seat[1] - 0.25, seat[1] + 0.25),
        polygons: Vec::new(),
        newtons_per_m: 2500.0,
        ghost: false,
        text: false,
    };
    let shot = Shot {
        t: 0.0,
        stage: "stage: sitting",
        pose: Some(&pose),
        ghost: None,
        com,
        zmp: [seat[0], 0.0],
        forces: [[0.0; 3]; 3],
        polygon: 0,
    };
    let (w, h) = layout.size;
    let mut rgb = vec![0u8; 3 * (w * h) as usize];
    frame::draw(&mut rgb, &scene, &shot).expect("frame");

    let (side, front) = (layout.side, layout.front);
    let far = |a: (i32, i32), b: (i32, i32)| (a.0 - b.0).abs().max((a.1 - b.1).abs()) > 12;
    assert!(far(side.pixel(com), side.pixel(seat)), "the CoM and the seat point apart in the side view");
    assert_eq!(at(&rgb, w, side.pixel(com)), COM, "CoM, side view");
    assert_eq!(at(&rgb, w, front.pixel(com)), COM, "CoM, front view");
    assert_eq!(at(&rgb, w, side.pixel(seat)), SEAT_POINT, "seat point, side view");
    // The feet: the side view from the right shows the right sole in front; the front view
    // the left foot's outer corner on the right, the right foot's on the left.
    assert_eq!(at(&rgb, w, side.pixel(world("r_sole_fr"))), RIGHT, "right toe, side view");
    assert_eq!(at(&rgb, w, side.pixel(world("r_sole_rr"))), RIGHT, "right heel, side view");
    let (l_out, r_out) = (front.pixel(world("l_sole_fl")), front.pixel(world("r_sole_fr")));
    assert!(l_out.0 > r_out.0, "the front view shows the body's left on the right");
    assert_eq!(at(&rgb, w, l_out), LEFT, "left foot, front view");
    assert_eq!(at(&rgb, w, r_out), RIGHT, "right foot, front view");
    assert_eq!(at(&rgb, w, (1, 1)), (255, 255, 255), "the background");
}

/// Decodes the GIF at `path`: its size and each frame's delay.
fn decode(path: &Path) -> ((u32, u32), Vec<u16>) {
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::Indexed);
    let mut decoder = options.read_info(std::fs::File::open(path).expect("gif")).expect("a GIF header");
    let size = (decoder.width() as u32, decoder.height() as u32);
    let mut delays = Vec::new();
    while let Some(f) = decoder.read_next_frame().expect("a frame") {
        delays.push(f.delay);
    }
    (size, delays)
}

#[test]
fn a_motions_knots_animate_at_25_frames_a_second_through_its_domains() {
    let motion = exo_control::Motion::load(root().join("trajectories/chair_to_stand.mcap")).expect("motion");
    let track = Track::of_motion(&motion, &root());
    let first = &motion.domains[0].knots[0];
    let last = motion.domains.last().and_then(|d| d.knots.last()).expect("knots");
    assert_eq!(track.moments.len(), ((last.t - first.t) * FPS as f64 + 1e-9).floor() as usize + 1);
    // Frame 0 is the first knot; a frame at a knot's time is that knot; between knots the mean.
    assert_eq!(track.moments[0].q, first.q);
    assert_eq!(track.moments[0].stage, "domain: sitting");
    assert_eq!(track.seat, Some(motion.meta.chair_point_m));
    for (i, d) in motion.domains.iter().enumerate() {
        assert_eq!(track.polygons[i], motion.meta.support_polygons.zmp(d.zmp_polygon));
    }
    let standing = &motion.domains[1];
    let m = track.moments.iter().find(|m| m.t > standing.t_start + 0.1).expect("a standing frame");
    assert_eq!((m.polygon, m.stage.as_str()), (1, "domain: standing"));
    let (a, b) =
        standing.knots.windows(2).map(|w| (&w[0], &w[1])).find(|(a, b)| a.t <= m.t && m.t < b.t).expect("knots");
    let w = (m.t - a.t) / (b.t - a.t);
    for n in 0..18 {
        assert!((m.q[n] - (a.q[n] + w * (b.q[n] - a.q[n]))).abs() < 1e-12, "q[{n}]");
    }
    // The forces: the knot's right-foot wrench first, the chair's only while seated.
    assert_eq!(track.moments[0].forces[0], [first.wrench[0], first.wrench[1], first.wrench[2]]);
    assert_eq!(track.moments[0].forces[2], [first.wrench[12], first.wrench[13], first.wrench[14]]);
    assert_eq!(m.forces[2], [0.0; 3]);

    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("animation_motion");
    std::fs::create_dir_all(&dir).expect("dir");
    let path = dir.join("motion.gif");
    let made = animation::write_motion(&motion, &root(), &path).expect("animation");
    let (size, delays) = decode(&path);
    assert_eq!((size, delays.len(), made.ghost), (made.size, track.moments.len(), false));
    assert!(delays.iter().all(|&d| d == DELAY));
}

#[test]
fn a_ghost_is_drawn_underneath_the_figure() {
    let motion = exo_control::Motion::load(root().join("trajectories/chair_to_stand.mcap")).expect("motion");
    let track = Track::of_motion(&motion, &root());
    let model = Model::from_urdf_file(root().join("assets/urdf/exo_nominal.urdf"), Base::Floating).expect("model");
    let skeleton = Skeleton::new(&model).expect("frames");
    let mut data = Data::new(&model);
    let pose = skeleton.pose(&model, &mut data, &track.moments[0].q).expect("pose");
    let mut behind = track.moments[0].q;
    behind[0] -= 0.15;
    let ghost = skeleton.pose(&model, &mut data, &behind).expect("pose");
    let frames = Frames::of(&track, None).expect("frames");
    let scene = Scene { ghost: true, ..frames.scene.clone() };
    let (w, h) = scene.layout.size;
    let side = scene.layout.side;
    let draw = |g: &exo_sim::outputs::animation::skeleton::Pose| {
        let shot = Shot {
            t: 0.0,
            stage: "stage: sitting",
            pose: Some(&pose),
            ghost: Some(g),
            com: track.moments[0].com,
            // Out of the views: no marker near the heels.
            zmp: [100.0, 100.0],
            forces: [[0.0; 3]; 3],
            polygon: 0,
        };
        let mut rgb = vec![0u8; 3 * (w * h) as usize];
        frame::draw(&mut rgb, &scene, &shot).expect("frame");
        rgb
    };
    // The right heel: the ghost's 15 cm behind in its light red; the figure's own over a
    // ghost at the same pose.
    let heel = |p: &exo_sim::outputs::animation::skeleton::Pose| side.pixel(p.soles[0][2]);
    assert_eq!(at(&draw(&ghost), w, heel(&ghost)), GHOST_RIGHT, "the ghost's heel");
    assert_eq!(at(&draw(&ghost), w, heel(&pose)), RIGHT, "the figure's heel beside it");
    assert_eq!(at(&draw(&pose), w, heel(&pose)), RIGHT, "the figure over a ghost in the same place");
}

#[test]
fn a_diverged_run_keeps_its_axes_and_draws_no_figure_where_it_is_not_finite() {
    let motion = exo_control::Motion::load(root().join("trajectories/chair_to_stand.mcap")).expect("motion");
    let track = Track::of_motion(&motion, &root());
    let sane = Frames::of(&track, None).expect("frames").scene.layout;
    let mut wild = track.clone();
    let n = wild.moments.len();
    for (k, m) in wild.moments.iter_mut().enumerate().skip(n / 2) {
        m.forces[0] = [1e40, 0.0, -1e40];
        m.com[2] = 1e6 * k as f64;
        if k > 3 * n / 4 {
            m.q[2] = f64::NAN;
        }
    }
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("animation_diverged");
    std::fs::create_dir_all(&dir).expect("dir");
    let path = dir.join("diverged.gif");
    let made = animation::write_track(&wild, None, &path).expect("animation");
    let (size, delays) = decode(&path);
    assert_eq!((size, delays.len()), (made.size, n));
    // The axes ignore the forces and stop at the limit about the seat (2.5 m up): the figure
    // keeps at least half its scale.
    let layout = Frames::of(&wild, None).expect("frames").scene.layout;
    assert!(layout.side.scale > 0.5 * sane.side.scale, "{} against {} px/m", layout.side.scale, sane.side.scale);
}

//! `animation.gif`: the run as a person watches it. The exo-system's figure from the plant's
//! model at each frame's q ([`skeleton`]), the chair at the run's height with its seat point,
//! side and front views at one scale on axes fitted once to the whole run ([`view`]), the
//! ZMP, the CoM, the stage's support polygon and the contact forces ([`frame`]), the stage
//! and the time in the caption; [`FPS`] frames a second at real speed (frame k shows the
//! sample nearest k / FPS s after the first), encoded with a fixed palette ([`encode`]).
//! The same pictures animate a motion's nominal knots ([`write_motion`]); a rapier run can
//! carry the ideal plant's run of its scenario as a ghost drawn underneath ([`write()`]). What
//! each frame shows comes from a [`track::Track`].

pub mod encode;
pub mod frame;
pub mod skeleton;
pub mod track;
pub mod view;

use std::fs::File;
use std::io::{BufWriter, Write as _};
use std::path::Path;

use exo_control::Motion;
use exo_dynamics::urdf::{Base, UrdfError};
use exo_dynamics::{Data, Model};

use super::WriteError;
use crate::closed_loop::Run;
use frame::{Scene, Shot};
use skeleton::{Pose, Skeleton};
use track::{Moment, Track};
use view::{Bounds, Layout};

/// Frames a second.
pub const FPS: u32 = 25;
/// A frame's delay in the GIF, hundredths of a second (1 / [`FPS`]).
pub const DELAY: u16 = (100 / FPS) as u16;
/// The largest picture, px (the views' scale is the largest that fits).
pub const MAX_SIZE: (u32, u32) = (760, 470);
/// The narrowest picture, px (the caption's width).
pub const MIN_WIDTH: u32 = 640;
/// The caption band, px.
pub const CAPTION: u32 = 44;
/// Newtons a metre of force arrow.
pub const NEWTONS_PER_M: f64 = 2500.0;
/// The seat's extent about the sitting point at the start: behind, in front (x) and its half
/// width (y), m. Drawn only; the plant's chair is the point contact.
const SEAT: (f64, f64, f64) = (0.20, 0.30, 0.25);
/// Room around the run's extent, m.
const MARGIN: f64 = 0.05;
/// The most the axes show about the seat point: behind, in front (x), either side (y), and
/// of the world's z, below and above the ground, m; a run that diverges leaves them (clipped)
/// instead of shrinking the figure.
const LIMIT: (f64, f64, f64, f64, f64) = (1.5, 2.0, 1.0, 0.5, 2.5);

/// The indices of the samples the frames show: frame k the sample nearest `t[0] + k / FPS`,
/// up to the last sample's time (`t` increasing).
pub fn frame_samples(t: &[f64]) -> Vec<usize> {
    let (Some(&first), Some(&last)) = (t.first(), t.last()) else { return Vec::new() };
    let frames = ((last - first) * FPS as f64 + 1e-9).floor().max(0.0) as usize + 1;
    (0..frames)
        .map(|k| {
            let target = first + k as f64 / FPS as f64;
            let i = t.partition_point(|&x| x < target).min(t.len() - 1);
            if i > 0 && (target - t[i - 1]) <= (t[i] - target) {
                i - 1
            } else {
                i
            }
        })
        .collect()
}

/// What [`write()`] made.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Animation {
    /// Frames.
    pub frames: usize,
    /// Width, height, px.
    pub size: (u32, u32),
    /// Whether a ghost was drawn.
    pub ghost: bool,
}

/// One frame before drawing: its moment, the figure (`None`: its state is not finite) and the
/// ghost's figure at the same time.
struct Picture<'t> {
    moment: &'t Moment,
    pose: Option<Pose>,
    ghost: Option<Pose>,
}

/// The pictures of a track before drawing: the scene and each frame's figures.
pub struct Frames<'t> {
    /// What stays the same.
    pub scene: Scene,
    pictures: Vec<Picture<'t>>,
    /// What every frame shares, drawn once (RGB).
    still: Vec<u8>,
}

/// The figures of `track`'s moments; `Err` names the URDF when its model cannot be read (a
/// missing file as [`WriteError::Io`]).
fn poses_of(track: &Track) -> Result<Vec<Option<Pose>>, WriteError> {
    let err = |m: String| WriteError::Animation(format!("{}: {m}", track.urdf.display()));
    let model = Model::from_urdf_file(&track.urdf, Base::Floating).map_err(|e| match e {
        UrdfError::Io { source, .. } => WriteError::Io { path: track.urdf.clone(), source },
        e => err(e.to_string()),
    })?;
    let skeleton = Skeleton::new(&model).map_err(|name| err(format!("no frame `{name}`")))?;
    let mut data = Data::new(&model);
    Ok(track
        .moments
        .iter()
        .map(|m| {
            skeleton.pose(&model, &mut data, &m.q).ok().filter(|p| p.points().all(|x| x.iter().all(|v| v.is_finite())))
        })
        .collect())
}

impl<'t> Frames<'t> {
    /// The frames of `track`, with `ghost`'s figure (the frame nearest in time, within half a
    /// frame) drawn underneath each.
    pub fn of(track: &'t Track, ghost: Option<&Track>) -> Result<Frames<'t>, WriteError> {
        let poses = poses_of(track)?;
        let mut ghosts: Vec<Option<Pose>> = match ghost {
            Some(g) => {
                let theirs = poses_of(g)?;
                track
                    .moments
                    .iter()
                    .map(|m| {
                        let k = g.moments.iter().position(|o| (o.t - m.t).abs() <= 0.5 / FPS as f64)?;
                        theirs[k].clone()
                    })
                    .collect()
            }
            None => vec![None; track.moments.len()],
        };
        let seat = track.seat.or_else(|| poses.iter().flatten().next().map(|p| p.sitting_point)).unwrap_or([0.0; 3]);
        let seat_x = (seat[0] - SEAT.0, seat[0] + SEAT.1);
        let seat_y = (seat[1] - SEAT.2, seat[1] + SEAT.2);
        // Fixed axes: the figures, CoM and ZMP of every frame, the chair and the ground, within
        // LIMIT of the seat. Not the force arrows: a diverged run's forces would stretch the
        // axes to the limit; an arrow that leaves the view is clipped.
        let chair = [[seat_x.0, seat_y.0, 0.0], [seat_x.1, seat_y.1, track.chair_height]];
        let figures = track.moments.iter().zip(&poses).filter_map(|(m, p)| p.as_ref().map(|p| (m, p)));
        let points =
            figures.flat_map(|(m, p)| p.points().chain([m.com, [m.zmp[0], m.zmp[1], 0.0]]).collect::<Vec<_>>());
        let ghost_points = ghosts.iter().flatten().flat_map(|p| p.points().collect::<Vec<_>>());
        let polygon_points = track.polygons.iter().flatten().map(|v| [v[0], v[1], 0.0]);
        let finite = |p: &[f64; 3]| p.iter().all(|v| v.is_finite());
        let all = points.chain(ghost_points).chain(chair).chain(polygon_points).filter(finite);
        let limit = Bounds {
            min: [seat[0] - LIMIT.0, seat[1] - LIMIT.2, -LIMIT.3],
            max: [seat[0] + LIMIT.1, seat[1] + LIMIT.2, LIMIT.4],
        };
        let bounds = Bounds::of(all)
            .ok_or_else(|| WriteError::Animation("nothing to draw: no frame is finite".into()))?
            .within(&limit)
            .grown(MARGIN);
        let bounds = Bounds { min: [bounds.min[0], bounds.min[1], bounds.min[2].min(-MARGIN)], ..bounds };
        let layout = Layout::fit(&bounds, MAX_SIZE, MIN_WIDTH, CAPTION);
        let scene = Scene {
            layout,
            chair_height: track.chair_height,
            seat_x,
            seat_y,
            polygons: track.polygons.clone(),
            newtons_per_m: NEWTONS_PER_M,
            ghost: ghost.is_some(),
            text: super::plots::font_registered(),
        };
        let (w, h) = scene.layout.size;
        let mut still = vec![255u8; 3 * w as usize * h as usize];
        frame::draw_still(&mut still, &scene).map_err(|m| WriteError::Animation(format!("the still picture: {m}")))?;
        let pictures = track
            .moments
            .iter()
            .zip(poses)
            .zip(ghosts.drain(..))
            .map(|((moment, pose), ghost)| Picture { moment, pose, ghost })
            .collect();
        Ok(Frames { scene, pictures, still })
    }

    /// Frames.
    pub fn len(&self) -> usize {
        self.pictures.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.pictures.is_empty()
    }

    /// The picture of frame `k` (RGB, `scene.layout.size`).
    pub fn draw(&self, k: usize) -> Result<Vec<u8>, WriteError> {
        let mut rgb = self.still.clone();
        if let Some(p) = self.pictures.get(k) {
            let m = p.moment;
            let shot = Shot {
                t: m.t,
                stage: &m.stage,
                pose: p.pose.as_ref(),
                ghost: p.ghost.as_ref(),
                com: m.com,
                zmp: m.zmp,
                forces: m.forces,
                polygon: m.polygon,
            };
            frame::draw_moving(&mut rgb, &self.scene, &shot)
                .map_err(|m| WriteError::Animation(format!("frame {k}: {m}")))?;
        }
        Ok(rgb)
    }
}

/// Writes the animation of `track` (with `ghost` underneath) to `path`.
pub fn write_track(track: &Track, ghost: Option<&Track>, path: &Path) -> Result<Animation, WriteError> {
    let frames = Frames::of(track, ghost)?;
    let size = frames.scene.layout.size;
    let file = File::create(path).map_err(|source| WriteError::Io { path: path.to_path_buf(), source })?;
    let palette = encode::Palette::new(&frame::PALETTE);
    let count = frames.len();
    let mut out = encode::write_gif(BufWriter::new(file), size, &palette, DELAY, count, |k| frames.draw(k))?;
    out.flush().map_err(|source| WriteError::Io { path: path.to_path_buf(), source })?;
    Ok(Animation { frames: count, size, ghost: ghost.is_some() })
}

/// Writes the animation of `run` to `path`; with `ghost` (the ideal plant's run of a rapier
/// run's scenario) its figure is drawn underneath, lighter.
pub fn write(run: &Run, ghost: Option<&Run>, path: &Path) -> Result<Animation, WriteError> {
    write_track(&Track::of_run(run), ghost.map(Track::of_run).as_ref(), path)
}

/// Writes the animation of `motion`'s nominal knots to `path` (its model and the chair of its
/// meta read under `root`, the repository).
pub fn write_motion(motion: &Motion, root: &Path, path: &Path) -> Result<Animation, WriteError> {
    write_track(&Track::of_motion(motion, root), None, path)
}

//! What an animation shows before anything is drawn: a [`Track`], one [`Moment`] a frame (the
//! time, the caption's stage, q, the CoM, the ZMP, the contact forces and which support
//! polygon), with the model, the chair and the polygons. It comes from a closed-loop run
//! ([`Track::of_run`]: frame k the sample nearest k / [`FPS`] s) or from a motion's nominal
//! knots ([`Track::of_motion`]: the knots interpolated linearly at the frame times, for the
//! picture only).

use std::path::{Path, PathBuf};

use exo_control::contact::Contact;
use exo_control::controller::{support_polygon, Phase};
use exo_control::motion::{Domain, Knot};
use exo_control::plan::ZmpPolygon;
use exo_control::Motion;

use super::frame::stage_name;
use super::{frame_samples, FPS};
use crate::closed_loop::{Run, Sample};
use crate::plants::ContactSet;

/// One frame's state.
#[derive(Debug, Clone, PartialEq)]
pub struct Moment {
    /// Time, s.
    pub t: f64,
    /// The caption's stage, e.g. `stage: stand 1`.
    pub stage: String,
    /// Generalised coordinates.
    pub q: [f64; 18],
    /// Centre of mass, m.
    pub com: [f64; 3],
    /// ZMP (x, y), m.
    pub zmp: [f64; 2],
    /// The forces at the right sole, the left sole and the sitting point (world axes, N; the
    /// chair's zero off the chair).
    pub forces: [[f64; 3]; 3],
    /// The index in [`Track::polygons`] of the support polygon drawn.
    pub polygon: usize,
}

/// The frames of one animation and what they share.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    /// The URDF the figure is drawn from.
    pub urdf: PathBuf,
    /// The seat's top, m.
    pub chair_height: f64,
    /// The sitting point on the seat (`None`: the first frame's).
    pub seat: Option<[f64; 3]>,
    /// The support polygons the moments name (x, y vertices).
    pub polygons: Vec<Vec<[f64; 2]>>,
    /// One a frame, [`FPS`] a second.
    pub moments: Vec<Moment>,
}

impl Track {
    /// A closed-loop run: the plant's model, the run's chair, SP_both while sitting and in
    /// stand 1 and SP_feet after (the controller's polygons), the controller's stage.
    pub fn of_run(run: &Run) -> Track {
        let meta = &run.motion.meta;
        let polygons =
            [ZmpPolygon::SpBothOpt, ZmpPolygon::SpFeetOpt].map(|p| support_polygon(&meta.support_polygons, p).to_vec());
        let times: Vec<f64> = run.samples.iter().map(|s| s.t).collect();
        let moments = frame_samples(&times)
            .into_iter()
            .map(|i| {
                let s = &run.samples[i];
                let polygon = usize::from(!matches!(s.phase, Phase::Sitting | Phase::Stand1));
                Moment {
                    t: s.t,
                    stage: format!("stage: {}", stage_name(s.phase)),
                    q: s.q,
                    com: s.com,
                    zmp: s.zmp,
                    forces: sample_forces(s),
                    polygon,
                }
            })
            .collect();
        Track {
            urdf: run.plant_urdf.clone(),
            chair_height: run.chair_height,
            seat: None,
            polygons: polygons.into(),
            moments,
        }
    }

    /// A motion's nominal knots: its model (under `root`), the chair and sitting point of its
    /// meta, each domain's own ZMP polygon and name; frames from its first knot to its last.
    pub fn of_motion(motion: &Motion, root: &Path) -> Track {
        let meta = &motion.meta;
        let polygons: Vec<Vec<[f64; 2]>> =
            motion.domains.iter().map(|d| meta.support_polygons.zmp(d.zmp_polygon).to_vec()).collect();
        let knots: Vec<(usize, &Knot)> =
            motion.domains.iter().enumerate().flat_map(|(i, d)| d.knots.iter().map(move |k| (i, k))).collect();
        let times: Vec<f64> = knots.iter().map(|(_, k)| k.t).collect();
        let count = match (times.first(), times.last()) {
            (Some(&a), Some(&b)) => ((b - a) * FPS as f64 + 1e-9).floor().max(0.0) as usize + 1,
            _ => 0,
        };
        let moments = (0..count)
            .map(|f| {
                let t = times[0] + f as f64 / FPS as f64;
                // The knots either side of t: the last at or before it and the next.
                let j = times.partition_point(|&x| x <= t);
                let (a, b) = (knots[j.saturating_sub(1)], knots[j.min(knots.len() - 1)]);
                let span = b.1.t - a.1.t;
                let w = if span > 0.0 { ((t - a.1.t) / span).clamp(0.0, 1.0) } else { 0.0 };
                let (i, domain) = (a.0, &motion.domains[a.0]);
                let mix = |x: f64, y: f64| x + w * (y - x);
                let (fa, fb) = (knot_forces(&motion.domains[a.0], a.1), knot_forces(&motion.domains[b.0], b.1));
                Moment {
                    t,
                    stage: format!("domain: {}", domain.name.replace('_', " ")),
                    q: std::array::from_fn(|n| mix(a.1.q[n], b.1.q[n])),
                    com: std::array::from_fn(|n| mix(a.1.com[n], b.1.com[n])),
                    zmp: std::array::from_fn(|n| mix(a.1.zmp[n], b.1.zmp[n])),
                    forces: std::array::from_fn(|c| std::array::from_fn(|n| mix(fa[c][n], fb[c][n]))),
                    polygon: i,
                }
            })
            .collect();
        Track {
            urdf: root.join(&meta.urdf.file),
            chair_height: meta.chair_height_m,
            seat: Some(meta.chair_point_m),
            polygons,
            moments,
        }
    }
}

/// A sample's forces at the right sole, the left sole and the sitting point (the chair's only
/// while seated).
fn sample_forces(s: &Sample) -> [[f64; 3]; 3] {
    let g = &s.gamma;
    let chair = if s.contacts == ContactSet::Sitting { [g[12], g[13], g[14]] } else { [0.0; 3] };
    [[g[0], g[1], g[2]], [g[6], g[7], g[8]], chair]
}

/// A knot's forces in the same order, from its domain's contact wrenches.
fn knot_forces(domain: &Domain, knot: &Knot) -> [[f64; 3]; 3] {
    let mut out = [[0.0; 3]; 3];
    let mut at = 0;
    for c in &domain.contacts {
        let k = match c {
            Contact::RightFoot => 0,
            Contact::LeftFoot => 1,
            Contact::Chair => 2,
        };
        if let Some(w) = knot.wrench.get(at..at + 3) {
            out[k].copy_from_slice(w);
        }
        at += c.dim();
    }
    out
}

//! One picture of the animation: the chair and its seat, the ground, the stage's support
//! polygon (its x extent in the side view, its y extent in the front view, as a band on the
//! ground line), a ghost figure if any (lighter, underneath), the exo-system's figure, the
//! contact forces as arrows, the ZMP and the CoM, under a caption with the time and the
//! stage. Drawn with plotters into an RGB buffer, in the colours of [`PALETTE`] (text is
//! antialiased in its greys); everything is clipped to its view.

use exo_control::controller::Phase;
use plotters::prelude::*;

use super::skeleton::{Limb, Pose, Side};
use super::view::{Layout, View};

/// Every colour a frame uses (the GIF's palette): white, nine greys to black for text, then
/// the figure's colours.
pub const PALETTE: [(u8, u8, u8); 21] = [
    (255, 255, 255),
    (224, 224, 224),
    (192, 192, 192),
    (160, 160, 160),
    (128, 128, 128),
    (96, 96, 96),
    (64, 64, 64),
    (32, 32, 32),
    (0, 0, 0),
    LEFT,
    RIGHT,
    CENTRE,
    CHAIR,
    SEAT_POINT,
    COM,
    ZMP,
    POLYGON,
    FORCE,
    GHOST_LEFT,
    GHOST_RIGHT,
    GHOST_CENTRE,
];
/// The left side (blue).
pub const LEFT: (u8, u8, u8) = (31, 119, 180);
/// The right side (red).
pub const RIGHT: (u8, u8, u8) = (214, 39, 40);
/// Torso, bars, head (dark grey).
pub const CENTRE: (u8, u8, u8) = (70, 70, 70);
/// The chair (brown).
pub const CHAIR: (u8, u8, u8) = (196, 156, 118);
/// The sitting point (purple).
pub const SEAT_POINT: (u8, u8, u8) = (148, 103, 189);
/// The centre of mass (orange).
pub const COM: (u8, u8, u8) = (255, 127, 14);
/// The ZMP (green).
pub const ZMP: (u8, u8, u8) = (0, 140, 0);
/// The support polygon's band (light green).
pub const POLYGON: (u8, u8, u8) = (160, 220, 160);
/// Contact forces (magenta).
pub const FORCE: (u8, u8, u8) = (220, 0, 180);
/// The ghost's left side (light blue).
pub const GHOST_LEFT: (u8, u8, u8) = (170, 200, 235);
/// The ghost's right side (light red).
pub const GHOST_RIGHT: (u8, u8, u8) = (245, 170, 170);
/// The ghost's torso (light grey).
pub const GHOST_CENTRE: (u8, u8, u8) = (200, 200, 200);

/// What stays the same over a run.
#[derive(Debug, Clone)]
pub struct Scene {
    /// The picture's geometry.
    pub layout: Layout,
    /// The seat's top height, m.
    pub chair_height: f64,
    /// The seat's x extent and half width in y, m.
    pub seat_x: (f64, f64),
    /// The seat's y extent, m.
    pub seat_y: (f64, f64),
    /// The support polygons a shot can name (x, y vertices).
    pub polygons: Vec<Vec<[f64; 2]>>,
    /// Newtons a metre of arrow.
    pub newtons_per_m: f64,
    /// Whether the shots carry a ghost (the legend names it).
    pub ghost: bool,
    /// Whether text can be drawn (a font was found).
    pub text: bool,
}

/// What one frame shows.
#[derive(Debug, Clone)]
pub struct Shot<'a> {
    /// Time, s.
    pub t: f64,
    /// The caption's stage (`stage: stand 1`, `domain: sitting`).
    pub stage: &'a str,
    /// The figure (`None`: the state is not finite; the caption says so).
    pub pose: Option<&'a Pose>,
    /// The ghost's figure, drawn underneath.
    pub ghost: Option<&'a Pose>,
    /// The centre of mass, m.
    pub com: [f64; 3],
    /// The ZMP (x, y), m.
    pub zmp: [f64; 2],
    /// The forces at the right sole, the left sole and the sitting point (world axes, N;
    /// the chair's zero when standing).
    pub forces: [[f64; 3]; 3],
    /// The index in [`Scene::polygons`] of the stage's support polygon.
    pub polygon: usize,
}

/// The stage's name as the report writes it.
pub fn stage_name(phase: Phase) -> &'static str {
    match phase {
        Phase::Sitting => "sitting",
        Phase::Stand1 => "stand 1",
        Phase::Stand2 => "stand 2",
        Phase::Stopping => "stopping",
    }
}

fn rgb(c: (u8, u8, u8)) -> RGBColor {
    RGBColor(c.0, c.1, c.2)
}

type Area<'b> = DrawingArea<BitMapBackend<'b>, plotters::coord::Shift>;

/// Draws `shot` into `buffer` (RGB, `scene.layout.size`): [`draw_still`], then [`draw_moving`].
pub fn draw(buffer: &mut [u8], scene: &Scene, shot: &Shot) -> Result<(), String> {
    draw_still(buffer, scene)?;
    draw_moving(buffer, scene, shot)
}

/// Draws what every frame shares into `buffer`: the background, the ground, the chair, the
/// legend and the views' names.
pub fn draw_still(buffer: &mut [u8], scene: &Scene) -> Result<(), String> {
    let area = BitMapBackend::with_buffer(buffer, scene.layout.size).into_drawing_area();
    area.fill(&WHITE).map_err(|e| e.to_string())?;
    for view in [scene.layout.side, scene.layout.front] {
        still_view(&area, scene, &view).map_err(|e| e.to_string())?;
    }
    if scene.text {
        legend(&area, scene).map_err(|e| e.to_string())?;
    }
    area.present().map_err(|e| e.to_string())
}

/// Draws what moves over a [`draw_still`] picture in `buffer`.
pub fn draw_moving(buffer: &mut [u8], scene: &Scene, shot: &Shot) -> Result<(), String> {
    let area = BitMapBackend::with_buffer(buffer, scene.layout.size).into_drawing_area();
    for view in [scene.layout.side, scene.layout.front] {
        moving_view(&area, scene, shot, &view).map_err(|e| e.to_string())?;
    }
    if scene.text {
        let missing = if shot.pose.is_none() { "    (state not finite)" } else { "" };
        let title = format!("t = {:.2} s    {}{missing}", shot.t, shot.stage);
        area.draw(&Text::new(title, (8, 4), ("sans-serif", 17.0).into_font().color(&BLACK)))
            .map_err(|e| e.to_string())?;
    }
    area.present().map_err(|e| e.to_string())
}

type DrawResult = Result<(), DrawingAreaErrorKind<<BitMapBackend<'static> as DrawingBackend>::ErrorType>>;

/// A world point on the ground of `view` at `v` along its axis, height `z`.
fn on(view: &View, v: f64, z: f64) -> [f64; 3] {
    if view.axis == 0 {
        [v, 0.0, z]
    } else {
        [0.0, v, z]
    }
}

/// Segment `a`-`b` clipped to `view`.
fn line(area: &Area, view: &View, a: [f64; 3], b: [f64; 3], c: (u8, u8, u8), w: u32) -> DrawResult {
    match view.segment(a, b) {
        Some((p, q)) => area.draw(&PathElement::new(vec![p, q], rgb(c).stroke_width(w))),
        None => Ok(()),
    }
}

fn still_view(area: &Area, scene: &Scene, view: &View) -> DrawResult {
    let (lo, hi) = view.range;
    line(area, view, on(view, lo, 0.0), on(view, hi, 0.0), PALETTE[6], 1)?;
    let (s0, s1) = if view.axis == 0 { scene.seat_x } else { scene.seat_y };
    let z = scene.chair_height;
    area.draw(&Rectangle::new([view.pixel(on(view, s0, z)), view.pixel(on(view, s1, z - 0.04))], rgb(CHAIR).filled()))?;
    for leg in [s0 + 0.02, s1 - 0.02] {
        line(area, view, on(view, leg, z - 0.04), on(view, leg, 0.0), CHAIR, 3)?;
    }
    Ok(())
}

/// How a figure is drawn: its colours (left, right, centre) and line widths (legs and torso,
/// arms, soles; px).
struct Pen {
    colours: [(u8, u8, u8); 3],
    widths: (u32, u32, u32),
}

/// The run's figure.
const FIGURE: Pen = Pen { colours: [LEFT, RIGHT, CENTRE], widths: (4, 2, 3) };
/// The ghost: lighter and wider, so that where it agrees with the figure it shows as a halo
/// around it and where it does not it stands apart.
const GHOST: Pen = Pen { colours: [GHOST_LEFT, GHOST_RIGHT, GHOST_CENTRE], widths: (10, 6, 8) };

/// The figure of `pose` with `pen`: the far side first (the left leg in the side view from
/// the right), the torso last (the arms hang beside it); each sole's outline with round
/// corners.
fn figure(area: &Area, view: &View, pose: &Pose, pen: &Pen) -> DrawResult {
    let (body, arm, sole_width) = pen.widths;
    for (k, side) in [Side::Left, Side::Right, Side::Centre].into_iter().enumerate() {
        let colour = pen.colours[k];
        for (a, b, _, limb) in pose.segments.iter().filter(|s| s.2 == side) {
            line(area, view, *a, *b, colour, if *limb == Limb::Arm { arm } else { body })?;
        }
        let sole = match side {
            Side::Right => &pose.soles[0],
            Side::Left => &pose.soles[1],
            Side::Centre => continue,
        };
        for c in 0..4 {
            line(area, view, sole[c], sole[(c + 1) % 4], colour, sole_width)?;
        }
        // Round corners: a thick line leaves its end pixels open.
        for c in sole.iter().filter_map(|c| view.marker(*c)) {
            area.draw(&Circle::new(c, sole_width as i32 / 2 + 1, rgb(colour).filled()))?;
        }
    }
    Ok(())
}

fn moving_view(area: &Area, scene: &Scene, shot: &Shot, view: &View) -> DrawResult {
    let h = view.axis;
    // The stage's support polygon: its extent along this view's axis, below the ground line.
    if let Some(polygon) = scene.polygons.get(shot.polygon) {
        if let (Some(a), Some(b)) =
            (polygon.iter().map(|v| v[h]).reduce(f64::min), polygon.iter().map(|v| v[h]).reduce(f64::max))
        {
            let (p, q) = (view.pixel(on(view, a, 0.0)), view.pixel(on(view, b, 0.0)));
            area.draw(&Rectangle::new([(p.0, p.1 + 2), (q.0, q.1 + 7)], rgb(POLYGON).filled()))?;
        }
    }
    if let Some(ghost) = shot.ghost {
        figure(area, view, ghost, &GHOST)?;
    }
    let Some(pose) = shot.pose else { return Ok(()) };
    figure(area, view, pose, &FIGURE)?;
    // Contact forces.
    let origins = [pose.sole_centres[0], pose.sole_centres[1], pose.sitting_point];
    for (o, f) in origins.iter().zip(&shot.forces) {
        let tip = [0, 1, 2].map(|i| o[i] + f[i] / scene.newtons_per_m);
        if let Some((a, b)) = view.segment(*o, tip) {
            arrow(area, a, b)?;
        }
    }
    // Seat point, ZMP, CoM.
    if let Some(p) = view.marker(pose.sitting_point) {
        area.draw(&Circle::new(p, 5, rgb(SEAT_POINT).filled()))?;
    }
    if let Some((zx, zy)) = view.marker([shot.zmp[0], shot.zmp[1], 0.0]) {
        area.draw(&Polygon::new(vec![(zx, zy - 9), (zx - 6, zy + 2), (zx + 6, zy + 2)], rgb(ZMP).filled()))?;
    }
    if let Some(c) = view.marker(shot.com) {
        area.draw(&Circle::new(c, 7, rgb(COM).filled()))?;
        area.draw(&Circle::new(c, 7, BLACK.stroke_width(1)))?;
    }
    Ok(())
}

/// An arrow from `a` to `b` (pixels); nothing below 3 px.
fn arrow(area: &Area, a: (i32, i32), b: (i32, i32)) -> DrawResult {
    let (dx, dy) = ((b.0 - a.0) as f64, (b.1 - a.1) as f64);
    let n = dx.hypot(dy);
    if n < 3.0 {
        return Ok(());
    }
    let (ux, uy) = (dx / n, dy / n);
    let head = 9.0_f64.min(n);
    let base = (b.0 as f64 - ux * head, b.1 as f64 - uy * head);
    let wing = |s: f64| ((base.0 - uy * s * 5.0).round() as i32, (base.1 + ux * s * 5.0).round() as i32);
    area.draw(&PathElement::new(vec![a, (base.0.round() as i32, base.1.round() as i32)], rgb(FORCE).stroke_width(2)))?;
    area.draw(&Polygon::new(vec![b, wing(1.0), wing(-1.0)], rgb(FORCE).filled()))
}

fn legend(area: &Area, scene: &Scene) -> DrawResult {
    let l = &scene.layout;
    let font = |size: f64, c: (u8, u8, u8)| ("sans-serif", size).into_font().color(&rgb(c));
    let forces = format!("\u{2192} forces, {:.0} N per m", scene.newtons_per_m);
    let legend: [(&str, (u8, u8, u8)); 7] = [
        ("left", LEFT),
        ("right", RIGHT),
        ("\u{25cf} CoM", COM),
        ("\u{25b2} ZMP", ZMP),
        ("\u{25ac} support polygon", ZMP),
        ("\u{25cf} seat point", SEAT_POINT),
        (&forces, FORCE),
    ];
    let mut x = 8;
    for (label, c) in legend {
        let style = font(13.0, c);
        let width = area.estimate_text_size(label, &style).map_or(7 * label.len() as u32, |s| s.0);
        area.draw(&Text::new(label, (x, 24), style))?;
        x += 12 + width as i32;
    }
    if scene.ghost {
        // Right of the caption's first row: the ghost's swatch and name.
        let (swatch, name) = (font(13.0, GHOST_RIGHT), font(13.0, (64, 64, 64)));
        let text = " the ideal plant's run (wide, light)";
        let sw = area.estimate_text_size("\u{25ac}\u{25ac}", &swatch).map_or(20, |s| s.0) as i32;
        let tw = area.estimate_text_size(text, &name).map_or(7 * text.len() as u32, |s| s.0) as i32;
        let x = l.size.0 as i32 - 8 - tw - sw;
        area.draw(&Text::new("\u{25ac}\u{25ac}", (x, 6), swatch))?;
        area.draw(&Text::new(text, (x + sw, 6), name))?;
    }
    let label_row = l.caption as i32 + 1;
    area.draw(&Text::new("side (from the right)", (l.side.left, label_row), font(12.0, (96, 96, 96))))?;
    area.draw(&Text::new("front", (l.front.left, label_row), font(12.0, (96, 96, 96))))?;
    Ok(())
}

//! The exo's solids, link by link: fixed boxes and cylinders, and the ones whose size or
//! place follows the user's (the adjustable thigh and shank, the ankle's height).

use crate::exo_lengths::{lengths, SoleSize};
use crate::parameter_file::{Beam, LimbMotor, ParameterFile};
use crate::solids::{solid_box, solid_cylinder, Solid, Vec3};

/// The torso's: the back unit (frame, battery, electronics) and the pelvis frame.
pub(crate) fn torso_solids(p: &ParameterFile) -> Vec<Solid> {
    [&p.exo.torso.back_unit, &p.exo.torso.pelvis_frame]
        .into_iter()
        .map(|b| solid_box(b.mass_kg, b.box_m, b.centre_m, &b.material))
        .collect()
}

/// A centre given for the left leg, on the leg `side` (+1 left, -1 right).
fn mirrored(c: Vec3, side: f64) -> Vec3 {
    [c[0], side * c[1], c[2]]
}

/// A box along the link's axis, from its joint down `length`.
fn beam(b: &Beam, length: f64) -> Solid {
    let [dx, dy] = b.section_m;
    solid_box(b.mass_kg, [dx, dy, length], [0.0, 0.0, -0.5 * length], &b.material)
}

/// A cylinder on the link's axis, `down_fraction` of the link's `length` below its joint.
fn motor(m: &LimbMotor, length: f64) -> Solid {
    solid_cylinder(m.mass_kg, m.radius_m, m.length_m, m.axis, [0.0, 0.0, -m.down_fraction * length], &m.material)
}

/// The solids of each exo link of one leg (`side` +1 left, -1 right), in LEG's order.
pub(crate) fn exo_leg_links(p: &ParameterFile, height: f64, side: f64, sole: SoleSize) -> [Vec<Solid>; 6] {
    let l = lengths(p, height);
    let e = &p.exo;
    let t = p.geometry.sole_thickness_m;
    let bracket = &e.hip_frontal_link.bracket;
    let hip_motor = &e.hip_transverse_link.motor;
    let cross = &e.ankle_link.cross;
    let plate = &e.foot.sole_plate;
    let upright = &e.foot.upright;
    let [ux, uy] = upright.section_m;
    [
        vec![solid_box(bracket.mass_kg, bracket.box_m, mirrored(bracket.centre_m, side), &bracket.material)],
        vec![solid_cylinder(
            hip_motor.mass_kg,
            hip_motor.radius_m,
            hip_motor.length_m,
            hip_motor.axis,
            mirrored(hip_motor.centre_m, side),
            &hip_motor.material,
        )],
        vec![beam(&e.thigh.beam, l.thigh), motor(&e.thigh.motor, l.thigh)],
        vec![beam(&e.shank.beam, l.shank), motor(&e.shank.motor, l.shank)],
        vec![solid_box(cross.mass_kg, cross.box_m, mirrored(cross.centre_m, side), &cross.material)],
        vec![
            solid_box(
                plate.mass_kg,
                [sole.length, sole.width, t],
                [sole.ahead, 0.0, -l.ankle + 0.5 * t],
                &plate.material,
            ),
            solid_box(upright.mass_kg, [ux, uy, l.ankle - t], [0.0, 0.0, -0.5 * (l.ankle - t)], &upright.material),
        ],
    ]
}

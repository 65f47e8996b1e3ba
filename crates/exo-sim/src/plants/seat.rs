//! The chair's seat, as both plants see it: a level rectangle whose top is at the chair height
//! and whose front edge is a fixed distance ahead of where the person sits. The rapier plant
//! collides with it as a box; the ideal plant touches down on it (a plastic impact) when the
//! `sitting_point` comes down onto it after lift-off, so a controlled descent can end seated.

use nalgebra::Vector3;

/// Depth of the seat (x), m.
pub const SEAT_DEPTH: f64 = 0.5;
/// Width of the seat (y, centred on y = 0), m.
pub const SEAT_WIDTH: f64 = 0.6;
/// Thickness of the seat box (its top is at the chair height), m.
pub const SEAT_THICKNESS: f64 = 0.05;
/// How far the seat's front edge is ahead of the sitting point of the motion's first knot, m:
/// the chair-to-stand motion sits 0.2 m behind the edge, its heels 0.11 m in front of it
/// (DESIGN.md's chair is at least 0.10 m behind the heels).
pub const SEAT_FRONT_AHEAD_M: f64 = 0.2;

/// The seat's top surface, world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Seat {
    /// Height of the top above the ground, m.
    pub top_z: f64,
    /// World x of the front edge, m; the seat extends [`SEAT_DEPTH`] behind it.
    pub front_x: f64,
}

impl Seat {
    /// The seat with its top at `top_z` whose front edge is [`SEAT_FRONT_AHEAD_M`] ahead of
    /// the sitting point `x` of the motion's seated start.
    pub fn ahead_of(sitting_x: f64, top_z: f64) -> Seat {
        Seat { top_z, front_x: sitting_x + SEAT_FRONT_AHEAD_M }
    }

    /// How far `p` is above the top, m (negative below it).
    pub fn gap(&self, p: &Vector3<f64>) -> f64 {
        p.z - self.top_z
    }

    /// Whether `p` is over the seat (its x and y inside the top's rectangle) and not below
    /// the seat box's bottom.
    pub fn is_over(&self, p: &Vector3<f64>) -> bool {
        let over = p.x <= self.front_x && p.x >= self.front_x - SEAT_DEPTH && p.y.abs() <= 0.5 * SEAT_WIDTH;
        over && self.gap(p) > -SEAT_THICKNESS
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_point_is_over_the_seat_only_inside_its_rectangle_and_above_its_bottom() {
        let seat = Seat::ahead_of(-0.444, 0.6);
        assert!((seat.front_x - -0.244).abs() < 1e-15);
        assert!(seat.is_over(&Vector3::new(-0.444, 0.0, 0.59)));
        assert!(!seat.is_over(&Vector3::new(-0.2, 0.0, 0.59)), "ahead of the front edge");
        assert!(!seat.is_over(&Vector3::new(-0.8, 0.0, 0.59)), "behind the back");
        assert!(!seat.is_over(&Vector3::new(-0.444, 0.31, 0.59)), "beside it");
        assert!(!seat.is_over(&Vector3::new(-0.444, 0.0, 0.54)), "below the box");
        assert!((seat.gap(&Vector3::new(0.0, 0.0, 0.65)) - 0.05).abs() < 1e-15);
    }
}

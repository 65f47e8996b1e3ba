//! The world -> pixel map of the animation: a side view (x-z, seen from the right: x forward
//! to the right) and a front view (y-z, seen from in front: the body's left on the right),
//! side by side at one scale, below a caption. The axes are fitted once to a run's extent;
//! what lies outside a view is clipped to it ([`View::segment`], [`View::marker`]), so a run
//! that diverges draws nothing across the other view and no huge pixel coordinates reach
//! the rasteriser.

/// An axis-aligned box of the world, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// Smallest x, y, z.
    pub min: [f64; 3],
    /// Largest x, y, z.
    pub max: [f64; 3],
}

impl Bounds {
    /// The smallest box holding `points` (`None` if there are none or one is not finite).
    pub fn of(points: impl IntoIterator<Item = [f64; 3]>) -> Option<Bounds> {
        let mut b = Bounds { min: [f64::INFINITY; 3], max: [f64::NEG_INFINITY; 3] };
        let mut any = false;
        for p in points {
            if p.iter().any(|v| !v.is_finite()) {
                return None;
            }
            for i in 0..3 {
                b.min[i] = b.min[i].min(p[i]);
                b.max[i] = b.max[i].max(p[i]);
            }
            any = true;
        }
        any.then_some(b)
    }

    /// The box grown by `margin` on every side.
    pub fn grown(&self, margin: f64) -> Bounds {
        Bounds { min: self.min.map(|v| v - margin), max: self.max.map(|v| v + margin) }
    }

    /// The part of this box inside `limit` (each axis clamped to `limit`'s range).
    pub fn within(&self, limit: &Bounds) -> Bounds {
        let mut b = *self;
        for i in 0..3 {
            b.min[i] = self.min[i].clamp(limit.min[i], limit.max[i]);
            b.max[i] = self.max[i].clamp(limit.min[i], limit.max[i]);
        }
        b
    }
}

/// One view: world axis `axis` (0: x, 1: y) to the right, z up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// The world axis drawn horizontally.
    pub axis: usize,
    /// The pixel column of `range.0`.
    pub left: i32,
    /// The pixel row of `z_max`.
    pub top: i32,
    /// The horizontal world range shown, m.
    pub range: (f64, f64),
    /// The highest z shown, m.
    pub z_max: f64,
    /// The lowest z shown, m.
    pub z_min: f64,
    /// Pixels a metre.
    pub scale: f64,
}

impl View {
    /// The pixel (column, row) of world point `p` (rounded to the nearest pixel).
    pub fn pixel(&self, p: [f64; 3]) -> (i32, i32) {
        let (x, y) = self.exact(p);
        (x.round() as i32, y.round() as i32)
    }

    /// The unrounded pixel coordinates of `p`.
    fn exact(&self, p: [f64; 3]) -> (f64, f64) {
        (
            self.left as f64 + (p[self.axis] - self.range.0) * self.scale,
            self.top as f64 + (self.z_max - p[2]) * self.scale,
        )
    }

    /// The view's pixel rectangle, (left, top, right, bottom).
    fn rect(&self) -> (f64, f64, f64, f64) {
        let (l, t) = (self.left as f64, self.top as f64);
        (l, t, l + (self.range.1 - self.range.0) * self.scale, t + (self.z_max - self.z_min) * self.scale)
    }

    /// The pixel of `p` if it lies in the view (`None` outside it or not finite).
    pub fn marker(&self, p: [f64; 3]) -> Option<(i32, i32)> {
        let (x, y) = self.exact(p);
        let (l, t, r, b) = self.rect();
        (x >= l && x <= r && y >= t && y <= b).then(|| (x.round() as i32, y.round() as i32))
    }

    /// The pixels of segment `a`-`b` clipped to the view (Liang-Barsky); `None` if no part of
    /// it lies inside or a point is not finite.
    pub fn segment(&self, a: [f64; 3], b: [f64; 3]) -> Option<((i32, i32), (i32, i32))> {
        let (p, q) = (self.exact(a), self.exact(b));
        if ![p.0, p.1, q.0, q.1].iter().all(|v| v.is_finite()) {
            return None;
        }
        let (l, t, r, bottom) = self.rect();
        let (dx, dy) = (q.0 - p.0, q.1 - p.1);
        let (mut s0, mut s1) = (0.0_f64, 1.0_f64);
        for (den, num) in [(-dx, p.0 - l), (dx, r - p.0), (-dy, p.1 - t), (dy, bottom - p.1)] {
            if den == 0.0 {
                if num < 0.0 {
                    return None;
                }
            } else {
                let s = num / den;
                if den < 0.0 {
                    s0 = s0.max(s);
                } else {
                    s1 = s1.min(s);
                }
            }
        }
        let at = |s: f64| ((p.0 + s * dx).round() as i32, (p.1 + s * dy).round() as i32);
        (s0 <= s1).then(|| (at(s0), at(s1)))
    }

    /// The view's width in pixels.
    pub fn width(&self) -> i32 {
        ((self.range.1 - self.range.0) * self.scale).round() as i32
    }
}

/// The whole picture: its size, the caption's height and the two views.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Layout {
    /// Width, height, px.
    pub size: (u32, u32),
    /// The caption band at the top, px.
    pub caption: u32,
    /// x-z.
    pub side: View,
    /// y-z.
    pub front: View,
}

/// Pixels between the views and around them.
const GAP: i32 = 16;

impl Layout {
    /// The largest scale that fits `bounds` into `max_size` below a `caption` band, both
    /// views at that one scale; a picture narrower than `min_width` widens the side view's
    /// range equally at both ends (room for the caption).
    pub fn fit(bounds: &Bounds, max_size: (u32, u32), min_width: u32, caption: u32) -> Layout {
        let span = |i: usize| (bounds.max[i] - bounds.min[i]).max(1e-3);
        let free_w = (max_size.0 as f64 - 3.0 * GAP as f64).max(1.0);
        let free_h = (max_size.1 as f64 - caption as f64 - 2.0 * GAP as f64).max(1.0);
        let scale = (free_w / (span(0) + span(1))).min(free_h / span(2));
        let top = caption as i32 + GAP;
        let short = (min_width as f64 - 3.0 * GAP as f64 - (span(0) + span(1)) * scale).max(0.0) / scale;
        let side = View {
            axis: 0,
            left: GAP,
            top,
            range: (bounds.min[0] - short / 2.0, bounds.max[0] + short / 2.0),
            z_max: bounds.max[2],
            z_min: bounds.min[2],
            scale,
        };
        let front = View { axis: 1, left: 2 * GAP + side.width(), range: (bounds.min[1], bounds.max[1]), ..side };
        let width = (front.left + front.width() + GAP) as u32;
        let height = (top + (span(2) * scale).round() as i32 + GAP) as u32;
        Layout { size: (width, height), caption, side, front }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_box_maps_to_its_panels_corners_at_one_scale() {
        let b = Bounds { min: [-0.5, -0.3, 0.0], max: [0.5, 0.3, 1.6] };
        let l = Layout::fit(&b, (800, 440), 0, 40);
        // Height-limited: (440 - 40 - 32) px over 1.6 m.
        assert!((l.side.scale - 368.0 / 1.6).abs() < 1e-9);
        assert_eq!(l.side.pixel([-0.5, 0.0, 1.6]), (GAP, 40 + GAP));
        assert_eq!(l.side.pixel([0.5, 0.0, 0.0]), (GAP + 230, 40 + GAP + 368));
        assert_eq!(l.front.pixel([0.0, -0.3, 0.0]), (2 * GAP + 230, 40 + GAP + 368));
        assert_eq!(l.size, ((3 * GAP + 230 + 138) as u32, 440));
        // Widened to 600 px: the side view gains (600 - 416) / 230 m, half at each end.
        let wide = Layout::fit(&b, (800, 440), 600, 40);
        assert_eq!(wide.size.0, 600);
        assert_eq!(wide.side.pixel([-0.5 - 0.4, 0.0, 1.6]), (GAP, 40 + GAP));
        assert_eq!(wide.front.pixel([0.0, -0.3, 0.0]).0, 600 - GAP - 138);
    }

    #[test]
    fn segments_and_markers_are_clipped_to_their_view() {
        let b = Bounds { min: [-0.5, -0.3, 0.0], max: [0.5, 0.3, 1.6] };
        let side = Layout::fit(&b, (800, 440), 0, 40).side;
        // Inside: unchanged.
        let (a, c) = ([-0.2, 0.0, 0.4], [0.3, 0.0, 1.2]);
        assert_eq!(side.segment(a, c), Some((side.pixel(a), side.pixel(c))));
        // Through the top edge, far beyond it: cut at z = 1.6.
        let (p, q) = side.segment([0.0, 0.0, 0.8], [0.0, 0.0, 1e12]).expect("inside part");
        assert_eq!((p, q), (side.pixel([0.0, 0.0, 0.8]), side.pixel([0.0, 0.0, 1.6])));
        // Wholly outside, or not finite: nothing.
        assert_eq!(side.segment([2.0, 0.0, 0.1], [3.0, 0.0, 0.2]), None);
        assert_eq!(side.segment([0.0, 0.0, f64::NAN], [0.0, 0.0, 0.2]), None);
        assert_eq!(side.marker([0.0, 0.0, 0.8]), Some(side.pixel([0.0, 0.0, 0.8])));
        assert_eq!(side.marker([0.0, 0.0, -0.1]), None);
        // A box clamped into a limit.
        let limit = Bounds { min: [-1.0; 3], max: [1.0; 3] };
        let wild = Bounds { min: [-1e9, -0.2, 0.0], max: [0.4, 1e40, 0.5] };
        assert_eq!(wild.within(&limit), Bounds { min: [-1.0, -0.2, 0.0], max: [0.4, 1.0, 0.5] });
    }
}

//! Every tick's torques of one side (QEMU) against the other's (the host).
//!
//! The error of a tick and joint is |Δu| / max(1 N m, |u|), u the host's: relative for large
//! torques, absolute (N m) near zero, where a relative error means nothing.

use crate::record::TickOutput;

/// The torque floor of the relative error, N m.
pub const TORQUE_FLOOR_NM: f64 = 1.0;

/// What the comparison found.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Comparison {
    /// The ticks both sides ran.
    pub ticks: usize,
    /// The ticks the host ran that the target did not (a run cut short), or the other way.
    pub missing: usize,
    /// The largest error over ticks and joints (NaN-safe: a NaN on either side counts as
    /// infinite).
    pub max_rel_torque_error: f64,
    /// Where it is: tick, joint.
    pub worst: (usize, usize),
    /// The ticks whose stage, line of defence, domain or error flag differ.
    pub status_mismatches: usize,
    /// The first of them.
    pub first_status_mismatch: Option<usize>,
    /// The ticks whose step failed on either side.
    pub step_errors: usize,
    /// The ticks whose torques are bit for bit the host's.
    pub identical_ticks: usize,
}

impl Comparison {
    /// Both sides agree within `tolerance` on every tick, none failed and none is missing.
    pub fn passes(&self, tolerance: f64) -> bool {
        self.missing == 0
            && self.status_mismatches == 0
            && self.step_errors == 0
            && self.ticks > 0
            && self.max_rel_torque_error <= tolerance
    }
}

/// The error of one torque.
pub fn torque_error(host: f64, target: f64) -> f64 {
    let e = (target - host).abs() / host.abs().max(TORQUE_FLOOR_NM);
    if e.is_nan() {
        f64::INFINITY
    } else {
        e
    }
}

/// Compares the target's ticks with the host's, tick by tick.
pub fn compare(host: &[TickOutput], target: &[TickOutput]) -> Comparison {
    let mut c = Comparison { missing: host.len().abs_diff(target.len()), ..Comparison::default() };
    for (i, (h, t)) in host.iter().zip(target).enumerate() {
        c.ticks += 1;
        let mut identical = true;
        for (j, (&a, &b)) in h.u.iter().zip(&t.u).enumerate() {
            let e = torque_error(a, b);
            identical &= a.to_bits() == b.to_bits();
            if e > c.max_rel_torque_error {
                c.max_rel_torque_error = e;
                c.worst = (i, j);
            }
        }
        c.identical_ticks += usize::from(identical);
        if (h.step_error, h.phase, h.fallback, h.domain) != (t.step_error, t.phase, t.fallback, t.domain) {
            c.status_mismatches += 1;
            c.first_status_mismatch.get_or_insert(i);
        }
        c.step_errors += usize::from(h.step_error || t.step_error);
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ticks() -> [TickOutput; 3] {
        let t = |k: f64| TickOutput {
            u: core::array::from_fn(|j| k * 10.0 - j as f64 * 3.0),
            step_error: false,
            phase: 0,
            fallback: 0,
            domain: 0,
            instructions: 0,
        };
        [t(0.0), t(1.0), t(2.0)]
    }

    #[test]
    fn equal_sides_pass() {
        let h = ticks();
        let c = compare(&h, &h);
        assert!(c.passes(1e-9), "{c:?}");
        assert_eq!((c.ticks, c.identical_ticks, c.max_rel_torque_error), (3, 3, 0.0));
    }

    #[test]
    fn a_perturbed_torque_is_caught_where_it_is() {
        let h = ticks();
        let mut t = h;
        // 20 N m on tick 2, joint 0: relative 1e-8 of it.
        t[2].u[0] *= 1.0 + 1e-8;
        let c = compare(&h, &t);
        assert!(!c.passes(1e-9), "{c:?}");
        assert_eq!(c.worst, (2, 0));
        assert!((c.max_rel_torque_error - 1e-8).abs() < 1e-12, "{c:?}");
        // Near zero the floor makes it absolute: 2e-9 N m on a zero torque.
        let mut t = h;
        t[0].u[0] = 2e-9;
        assert!(!compare(&h, &t).passes(1e-9));
        assert!(compare(&h, &t).passes(3e-9));
    }

    #[test]
    fn nan_missing_ticks_and_statuses_fail() {
        let h = ticks();
        let mut t = h;
        t[1].u[5] = f64::NAN;
        assert_eq!(compare(&h, &t).max_rel_torque_error, f64::INFINITY);
        assert_eq!(compare(&h, &h[..2]).missing, 1);
        assert!(!compare(&h, &h[..2]).passes(1e-9));
        let mut t = h;
        t[1].fallback = 1;
        let c = compare(&h, &t);
        assert_eq!((c.status_mismatches, c.first_status_mismatch), (1, Some(1)));
        assert!(!c.passes(1e-9));
        let mut t = h;
        t[0].step_error = true;
        assert!(!compare(&t, &t).passes(1e-9));
    }
}

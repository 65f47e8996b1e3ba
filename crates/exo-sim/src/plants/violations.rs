//! Contact-force violations (eq. 7, 9-11) of the ideal plant: its contacts are bilateral, so
//! a foot pulling the ground (Fz < 0) or a force outside the linear friction cone is not
//! acted on, only recorded here for the metrics.
//!
//! Per sample (each evaluation the plant checks: the start of a tick and every substep's
//! end): a foot's Fz < 0; |Fx| or |Fy| > mu Fz / sqrt(2) (eq. 9-10; the excess in N), for the
//! feet (mu_feet) and, while sitting, the chair (mu_chair); |Mz| > gamma Fz for the feet
//! (eq. 11; the excess in N m).

use crate::plants::wrenches::Wrenches;
use exo_control::plan::Friction;

/// The worst violations seen over a span of samples, and how many samples had each.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Violations {
    /// Samples checked.
    pub samples: u64,
    /// The smallest vertical force of a foot, N (+inf before any sample).
    pub min_foot_fz_n: f64,
    /// Samples with a foot's Fz < 0.
    pub foot_lift_off_samples: u64,
    /// Of those, samples while sitting (the seat carrying the person).
    pub foot_lift_off_seated_samples: u64,
    /// The largest friction-cone excess of a foot, `[x, y]`, N.
    pub friction_feet_n: [f64; 2],
    /// Samples with a foot outside its friction cone.
    pub friction_feet_samples: u64,
    /// The largest friction-cone excess of the chair, `[x, y]`, N.
    pub friction_chair_n: [f64; 2],
    /// Samples with the chair force outside its friction cone.
    pub friction_chair_samples: u64,
    /// The largest torsional excess |Mz| - gamma Fz of a foot, N m.
    pub torsion_feet_nm: f64,
    /// Samples with a foot beyond its torsional limit.
    pub torsion_feet_samples: u64,
}

impl Default for Violations {
    fn default() -> Self {
        Self {
            samples: 0,
            min_foot_fz_n: f64::INFINITY,
            foot_lift_off_samples: 0,
            foot_lift_off_seated_samples: 0,
            friction_feet_n: [0.0; 2],
            friction_feet_samples: 0,
            friction_chair_n: [0.0; 2],
            friction_chair_samples: 0,
            torsion_feet_nm: 0.0,
            torsion_feet_samples: 0,
        }
    }
}

impl Violations {
    /// Whether any sample violated anything.
    pub fn any(&self) -> bool {
        self.foot_lift_off_samples
            + self.friction_feet_samples
            + self.friction_chair_samples
            + self.torsion_feet_samples
            > 0
    }

    /// Checks one set of wrenches.
    pub fn check(&mut self, w: &Wrenches, friction: &Friction) {
        self.samples += 1;
        let cone = |mu: f64, f: &[f64]| {
            let bound = mu * f[2] / core::f64::consts::SQRT_2;
            [f[0].abs() - bound, f[1].abs() - bound]
        };
        if w.contacts.feet() {
            let (mut lift, mut slip, mut twist) = (false, false, false);
            for f in [w.right_foot(), w.left_foot()] {
                self.min_foot_fz_n = self.min_foot_fz_n.min(f[2]);
                lift |= f[2] < 0.0;
                slip |= record_excess(&mut self.friction_feet_n, cone(friction.mu_feet, &f));
                let t = f[5].abs() - friction.gamma_feet_m * f[2];
                if t > 0.0 {
                    twist = true;
                    self.torsion_feet_nm = self.torsion_feet_nm.max(t);
                }
            }
            self.foot_lift_off_samples += u64::from(lift);
            self.foot_lift_off_seated_samples += u64::from(lift && w.contacts.chair());
            self.friction_feet_samples += u64::from(slip);
            self.torsion_feet_samples += u64::from(twist);
        }
        if w.contacts.chair() {
            let slip = record_excess(&mut self.friction_chair_n, cone(friction.mu_chair, &w.chair()));
            self.friction_chair_samples += u64::from(slip);
        }
    }

    /// Folds `other` (a later span) into this one.
    pub fn merge(&mut self, other: &Violations) {
        self.samples += other.samples;
        self.min_foot_fz_n = self.min_foot_fz_n.min(other.min_foot_fz_n);
        self.foot_lift_off_samples += other.foot_lift_off_samples;
        self.foot_lift_off_seated_samples += other.foot_lift_off_seated_samples;
        self.friction_chair_samples += other.friction_chair_samples;
        self.friction_feet_samples += other.friction_feet_samples;
        self.torsion_feet_samples += other.torsion_feet_samples;
        self.torsion_feet_nm = self.torsion_feet_nm.max(other.torsion_feet_nm);
        for k in 0..2 {
            self.friction_feet_n[k] = self.friction_feet_n[k].max(other.friction_feet_n[k]);
            self.friction_chair_n[k] = self.friction_chair_n[k].max(other.friction_chair_n[k]);
        }
    }
}

/// Keeps the largest positive excess per axis; whether any was positive.
fn record_excess(worst: &mut [f64; 2], excess: [f64; 2]) -> bool {
    let mut any = false;
    for (w, e) in worst.iter_mut().zip(excess) {
        if e > 0.0 {
            any = true;
            *w = w.max(e);
        }
    }
    any
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plants::wrenches::{ContactSet, GAMMA_LEN};

    #[test]
    fn a_foot_pulling_is_counted_and_marked_seated_only_while_sitting() {
        let friction = Friction { mu_feet: 0.9, mu_chair: 0.5, gamma_feet_m: 0.02 };
        let mut gamma = [0.0; GAMMA_LEN];
        (gamma[2], gamma[8], gamma[14]) = (300.0, -5.0, 400.0);
        let mut v = Violations::default();
        v.check(&Wrenches { gamma, contacts: ContactSet::Sitting }, &friction);
        v.check(&Wrenches { gamma, contacts: ContactSet::Standing }, &friction);
        gamma[8] = 5.0;
        v.check(&Wrenches { gamma, contacts: ContactSet::Sitting }, &friction);
        assert_eq!((v.samples, v.foot_lift_off_samples, v.foot_lift_off_seated_samples), (3, 2, 1));
        assert_eq!(v.min_foot_fz_n, -5.0);
        let mut merged = Violations::default();
        merged.merge(&v);
        merged.merge(&v);
        assert_eq!((merged.foot_lift_off_samples, merged.foot_lift_off_seated_samples), (4, 2));
    }
}

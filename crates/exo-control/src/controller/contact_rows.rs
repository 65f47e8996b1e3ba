//! The inequality rows of eq. 34 that act on the contact wrenches: unilateral contact
//! (Fz >= 0), friction pyramids (eq. 9-10), torsional friction (eq. 11), each foot's own centre
//! of pressure in its sole (not in the paper) and the ZMP in a support polygon (eq. 12-14), all
//! linear and homogeneous in (Gamma, zeta_world):
//! `S Gamma + W zeta_world <= 0`. With Gamma = G0 + Gx x and zeta_world = R zeta they become
//! rows in x (see [`super::DomainController`]).
//!
//! Per foot (wrench `[Fx, Fy, Fz, Mx, My, Mz]` at the sole centre, world axes), 6 rows:
//! `+-Fx - mu/sqrt(2) Fz <= 0`, `+-Fy - mu/sqrt(2) Fz <= 0`, `+-Mz - gamma Fz <= 0`. The chair
//! (force `[Fx, Fy, Fz]` at the sitting point), 4 rows: the same without torsion, with
//! mu_chair. Unilateral contact, `Fz >= 0`, is not a row of its own: the two friction rows of an
//! axis add up to `-2 mu/sqrt(2) Fz <= 0` (mu > 0), so it holds whenever they do (a redundant
//! row costs the interior-point method a slack and a dual for nothing: one step of the tick
//! budget, benches/README.md).
//!
//! A foot's CoP (DESIGN.md's wrench at the sole centre, turned into sole axes by the sole's
//! rotation R: f_s = R^T f, m_s = R^T m) is `(-m_s,y / f_s,z, m_s,x / f_s,z)`; in its
//! [`SoleRectangle`] `[x0, x1] x [y0, y1]` it is 4 rows, `-m_s,y - x1 f_s,z <= 0`,
//! `m_s,y + x0 f_s,z <= 0`, `m_s,x - y1 f_s,z <= 0`, `-m_s,x + y0 f_s,z <= 0`, rewritten each
//! tick with R. The ZMP of all the contacts alone lets a foot pull (its CoP behind its heel
//! while the chair carries the rest): a real foot then rolls.
//!
//! ZMP (DESIGN.md, trajectories/README.md): the total force f and moment n about the world
//! origin of the feet's and chair's wrenches and of the user's force at the torso top;
//! P = (-n_y / f_z, n_x / f_z). A polygon edge is a half-plane `a . P <= b`; multiplied
//! through by f_z (> 0 whenever any row here holds strictly) it is
//! `-a_x n_y + a_y n_x - b f_z <= 0`, linear in the wrenches: a force F at p contributes
//! `(-a_x p_z) F_x + (-a_y p_z) F_y + (a_x p_x + a_y p_y - b) F_z`, a moment M contributes
//! `a_y M_x - a_x M_y`.

use nalgebra::{SMatrix, Vector3};

use super::elimination::{ContactElimination, NC_MAX};
use super::error::ControlError;
use super::sole::SoleRectangle;
use crate::contact::Contact;
use crate::zmp::WrenchSum;

/// The most vertices a support polygon may have.
pub const MAX_POLYGON_VERTICES: usize = 16;
/// The most wrench rows: two feet, the chair and the polygon's edges.
pub const MAX_WRENCH_ROWS: usize = 2 * FOOT_ROWS + CHAIR_ROWS + MAX_POLYGON_VERTICES;
/// Rows per foot: friction (4), torsion (2), CoP (4).
pub const FOOT_ROWS: usize = FOOT_FRICTION_ROWS + COP_ROWS;
/// A foot's friction and torsion rows.
const FOOT_FRICTION_ROWS: usize = 6;
/// A foot's CoP rows.
const COP_ROWS: usize = 4;
/// Rows of the chair.
pub const CHAIR_ROWS: usize = 4;

/// A convex polygon as half-planes `a . P <= b` (one per edge, a the outward normal).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HalfPlanes {
    n: usize,
    a: [[f64; 2]; MAX_POLYGON_VERTICES],
    b: [f64; MAX_POLYGON_VERTICES],
}

impl HalfPlanes {
    /// The half-planes of a convex polygon given by its vertices `[x, y]`, counter-clockwise
    /// (3 to [`MAX_POLYGON_VERTICES`], finite, strictly convex: every turn strictly left).
    pub fn from_polygon(vertices: &[[f64; 2]]) -> Result<Self, ControlError> {
        let n = vertices.len();
        if !(3..=MAX_POLYGON_VERTICES).contains(&n) {
            return Err(ControlError::Polygon { problem: "needs 3 to 16 vertices" });
        }
        if vertices.iter().flatten().any(|v| !v.is_finite()) {
            return Err(ControlError::Polygon { problem: "a vertex is not finite" });
        }
        let mut hp = HalfPlanes { n, a: [[0.0; 2]; MAX_POLYGON_VERTICES], b: [0.0; MAX_POLYGON_VERTICES] };
        for i in 0..n {
            let (p, q, r) = (vertices[i], vertices[(i + 1) % n], vertices[(i + 2) % n]);
            let e = [q[0] - p[0], q[1] - p[1]];
            let f = [r[0] - q[0], r[1] - q[1]];
            if e[0] * f[1] - e[1] * f[0] <= 0.0 {
                return Err(ControlError::Polygon { problem: "not strictly convex and counter-clockwise" });
            }
            // libm's square root is correctly rounded, as std's: the same bits on every build.
            let len = crate::sqrt::sqrt(e[0] * e[0] + e[1] * e[1]);
            // Inside is on the left of each edge: outward normal (e_y, -e_x) / |e|.
            let a = [e[1] / len, -e[0] / len];
            hp.a[i] = a;
            hp.b[i] = a[0] * p[0] + a[1] * p[1];
        }
        Ok(hp)
    }

    /// Number of half-planes (edges).
    pub fn len(&self) -> usize {
        self.n
    }

    /// Always false (a polygon has at least 3 edges).
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Edge `i`'s `(a, b)`.
    pub fn edge(&self, i: usize) -> Option<([f64; 2], f64)> {
        (i < self.n).then(|| (self.a[i], self.b[i]))
    }

    /// The largest `a . p - b` over the edges: <= 0 inside, the distance outside an edge.
    pub fn violation(&self, p: [f64; 2]) -> f64 {
        (0..self.n).map(|i| self.a[i][0] * p[0] + self.a[i][1] * p[1] - self.b[i]).fold(f64::NEG_INFINITY, f64::max)
    }
}

/// The wrench rows `S Gamma + W zeta_world <= 0` of one domain (module docs).
#[derive(Debug, Clone)]
pub struct ContactRows {
    m: usize,
    /// First CoP row (4 a foot, in Gamma order), then the ZMP rows.
    cop_start: usize,
    /// First ZMP row.
    zmp_start: usize,
    /// The right and left soles' CoP regions.
    soles: [SoleRectangle; 2],
    polygon: HalfPlanes,
    s: SMatrix<f64, MAX_WRENCH_ROWS, NC_MAX>,
    w: SMatrix<f64, MAX_WRENCH_ROWS, 3>,
}

/// What one domain's [`ContactRows`] are made of (checked): the friction and torsion
/// coefficients, the soles' CoP regions, the ZMP polygon, and whether the rows are dropped
/// ([`ContactRows::clear`]). The stages of a motion keep theirs and rebuild one [`ContactRows`]
/// from it when they start ([`ContactRows::rebuild`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct RowsSpec {
    mu_feet: f64,
    mu_chair: f64,
    gamma: f64,
    soles: [SoleRectangle; 2],
    polygon: HalfPlanes,
    cleared: bool,
}

impl RowsSpec {
    /// The rows of [`ContactRows::new`]'s arguments, dropped when `cleared`.
    pub(crate) fn new(
        mu_feet: f64,
        mu_chair: f64,
        gamma: f64,
        soles: [SoleRectangle; 2],
        polygon: HalfPlanes,
        cleared: bool,
    ) -> Result<Self, ControlError> {
        for (field, v) in [("mu_feet", mu_feet), ("mu_chair", mu_chair), ("gamma_feet_m", gamma)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(ControlError::BadSetting { field });
            }
        }
        Ok(RowsSpec { mu_feet, mu_chair, gamma, soles, polygon, cleared })
    }
}

impl ContactRows {
    /// The rows for `elim`'s contacts with friction coefficients `mu_feet`, `mu_chair`, the
    /// torsional coefficient `gamma` (m), the right and left feet's CoP regions `soles` and the
    /// ZMP polygon `polygon`.
    pub fn new(
        elim: &ContactElimination,
        mu_feet: f64,
        mu_chair: f64,
        gamma: f64,
        soles: [SoleRectangle; 2],
        polygon: HalfPlanes,
    ) -> Result<Self, ControlError> {
        let spec = RowsSpec::new(mu_feet, mu_chair, gamma, soles, polygon, false)?;
        let mut rows = ContactRows::empty();
        rows.rebuild(elim, &spec);
        Ok(rows)
    }

    /// No rows, to be rebuilt ([`ContactRows::rebuild`]).
    pub(crate) fn empty() -> Self {
        let polygon = HalfPlanes { n: 0, a: [[0.0; 2]; MAX_POLYGON_VERTICES], b: [0.0; MAX_POLYGON_VERTICES] };
        let soles = [SoleRectangle { x: [0.0; 2], y: [0.0; 2] }; 2];
        ContactRows { m: 0, cop_start: 0, zmp_start: 0, soles, polygon, s: SMatrix::zeros(), w: SMatrix::zeros() }
    }

    /// Makes these the rows of `spec` for `elim`'s contacts, as [`ContactRows::new`] (and
    /// [`ContactRows::clear`]) make them. Allocation-free.
    pub(crate) fn rebuild(&mut self, elim: &ContactElimination, spec: &RowsSpec) {
        let RowsSpec { mu_feet, mu_chair, gamma, soles, polygon, cleared } = *spec;
        (self.soles, self.polygon) = (soles, polygon);
        self.s.as_mut_slice().fill(0.0);
        self.w.as_mut_slice().fill(0.0);
        let mut r = 0;
        for k in 0..elim.contacts().len() {
            let Some((contact, o, _)) = elim.contact(k) else { continue };
            let (fx, fy, fz) = (o, o + 1, o + 2);
            let mu = if contact == Contact::Chair { mu_chair } else { mu_feet } / core::f64::consts::SQRT_2;
            for (i, (axis, sign)) in [(fx, 1.0), (fx, -1.0), (fy, 1.0), (fy, -1.0)].into_iter().enumerate() {
                self.s[(r + i, axis)] = sign;
                self.s[(r + i, fz)] = -mu;
            }
            r += 4;
            if contact != Contact::Chair {
                let mz = o + 5;
                for sign in [1.0, -1.0] {
                    self.s[(r, mz)] = sign;
                    self.s[(r, fz)] = -gamma;
                    r += 1;
                }
            }
        }
        self.cop_start = r;
        let feet = elim.contacts().filter(|&c| c != Contact::Chair).count();
        self.zmp_start = r + COP_ROWS * feet;
        self.m = self.zmp_start + polygon.len();
        self.update(elim);
        if cleared {
            self.clear();
        }
    }

    /// Rewrites the CoP rows for the soles' current rotations and the ZMP rows for the current
    /// contact and torso-top positions (the friction rows are constant). Allocation-free.
    pub fn update(&mut self, elim: &ContactElimination) {
        if self.m == 0 {
            return; // cleared
        }
        let mut r = self.cop_start;
        for k in 0..elim.contacts().len() {
            let Some((contact, o, _)) = elim.contact(k) else { continue };
            let sole = match contact {
                Contact::RightFoot => self.soles[0],
                Contact::LeftFoot => self.soles[1],
                Contact::Chair => continue,
            };
            let Some(rot) = elim.contact_rotation(k) else { continue };
            // m_s,x = R[:, 0] . m, m_s,y = R[:, 1] . m, f_s,z = R[:, 2] . f.
            let rows: [([f64; 2], f64); COP_ROWS] = [
                ([0.0, -1.0], -sole.x[1]),
                ([0.0, 1.0], sole.x[0]),
                ([1.0, 0.0], -sole.y[1]),
                ([-1.0, 0.0], sole.y[0]),
            ];
            for (i, (m_coef, fz_coef)) in rows.into_iter().enumerate() {
                for a in 0..3 {
                    self.s[(r + i, o + a)] = fz_coef * rot[(a, 2)];
                    self.s[(r + i, o + 3 + a)] = m_coef[0] * rot[(a, 0)] + m_coef[1] * rot[(a, 1)];
                }
            }
            r += COP_ROWS;
        }
        for e in 0..self.polygon.len() {
            let r = self.zmp_start + e;
            let Some((a, b)) = self.polygon.edge(e) else { continue };
            for c in 0..NC_MAX {
                self.s[(r, c)] = 0.0;
            }
            let force = |p: &Vector3<f64>| [-a[0] * p.z, -a[1] * p.z, a[0] * p.x + a[1] * p.y - b];
            for k in 0..elim.contacts().len() {
                let Some((contact, o, p)) = elim.contact(k) else { continue };
                for (i, f) in force(&p).into_iter().enumerate() {
                    self.s[(r, o + i)] = f;
                }
                if contact != Contact::Chair {
                    self.s[(r, o + 3)] = a[1];
                    self.s[(r, o + 4)] = -a[0];
                }
            }
            for (i, f) in force(elim.torso_top_position()).into_iter().enumerate() {
                self.w[(r, i)] = f;
            }
        }
    }

    /// Drops every row (the baseline controller of Section VIII keeps no contact constraint).
    pub fn clear(&mut self) {
        self.m = 0;
        self.cop_start = 0;
        self.zmp_start = 0;
        self.polygon.n = 0;
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.m
    }

    /// True when there are no rows (only after [`ContactRows::clear`]).
    pub fn is_empty(&self) -> bool {
        self.m == 0
    }

    /// The first CoP row: 4 a foot in Gamma order (module docs), the ZMP rows after them.
    pub fn cop_start(&self) -> usize {
        self.cop_start
    }

    /// The first ZMP row.
    pub fn zmp_start(&self) -> usize {
        self.zmp_start
    }

    /// S: the rows' coefficients on Gamma (padded to [`MAX_WRENCH_ROWS`] x 15).
    pub fn gamma_coefficients(&self) -> &SMatrix<f64, MAX_WRENCH_ROWS, NC_MAX> {
        &self.s
    }

    /// W: the rows' coefficients on zeta_world (padded).
    pub fn zeta_coefficients(&self) -> &SMatrix<f64, MAX_WRENCH_ROWS, 3> {
        &self.w
    }

    /// The support polygon.
    pub fn polygon(&self) -> &HalfPlanes {
        &self.polygon
    }
}

/// The ZMP (eq. 12-14) of the wrenches `gamma` (Gamma order of `elim`'s contacts) and the user
/// force `zeta_world` at the torso top, about the world origin: `(-n_y / f_z, n_x / f_z)`, or
/// `None` when the total vertical force is not positive.
pub fn zmp(elim: &ContactElimination, gamma: &[f64], zeta_world: &Vector3<f64>) -> Option<[f64; 2]> {
    let mut sum = WrenchSum::new();
    sum.add_force(elim.torso_top_position(), zeta_world);
    for k in 0..elim.contacts().len() {
        let (contact, o, p) = elim.contact(k)?;
        let force = Vector3::new(*gamma.get(o)?, *gamma.get(o + 1)?, *gamma.get(o + 2)?);
        if contact == Contact::Chair {
            sum.add_force(&p, &force);
        } else {
            sum.add_wrench(&p, &force, &Vector3::new(*gamma.get(o + 3)?, *gamma.get(o + 4)?, *gamma.get(o + 5)?));
        }
    }
    sum.zmp()
}

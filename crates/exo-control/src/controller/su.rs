//! [`SuDomain`]: the SU controller of one domain (Section VI-A, eq. 33-34).
//!
//! ```text
//! minimise   ||u - u*(t)||^2 + alpha ||zeta - zeta*(t)||^2                      (eq. 34)
//! over       x = [u (12); zeta (3)]   (zeta in torso axes, at the torso top)
//! subject to J_h (a0 + Ax x) + Jdot_h qdot = Y = d2h_d - Kd ydot - Kp y         (eq. 33, ny rows)
//!            S (G0 + Gx x) + W R zeta <= 0   (Fz >= 0, friction, torsion, ZMP; contact_rows)
//!            -u_max <= u <= u_max            (Table 8 maximum)
//!            0 <= (R zeta)_x, (R zeta)_z <= m_user g,  |(R zeta)_y| <= zeta_lateral_max
//! ```
//!
//! with Gamma(x) = G0 + Gx x and qddot(x) = a0 + Ax x from [`ContactElimination`]. The user-force
//! bounds are Table 10's, in the spatial (world) frame as the optimisation states them (DESIGN.md:
//! y component zero, x and z between 0 and the user's weight); the zero y component is relaxed
//! to a small band ([`SuSettings::zeta_lateral_max_n`], default 1 N) so that no two inequality
//! rows pinch the feasible set to a face (an interior-point method needs an interior).
//!
//! u*, zeta* (torso axes, the knots' `zeta_torso`) are interpolated linearly in t between the
//! domain's knots (the files' `feedforward_interpolation`) and held beyond its first and last
//! knot. alpha defaults to 1: u in N m and zeta in N weigh the same (the paper gives no value;
//! "a large alpha keeps zeta near zeta*").
//!
//! The QP's pattern is fixed at construction: the equality rows and the wrench rows are dense
//! over x (Gx is dense in general), the torque bounds one entry a row, the user-force rows three
//! (over zeta). Sizes for the committed chair-to-stand (4-vertex polygons): sitting 3 equality
//! rows, 19 + 4 + 24 + 6 = 53 inequality rows; standing 6 and 14 + 4 + 24 + 6 = 48.
//!
//! A failed solve is [`ControlError::NotSolved`] for now. TODO: the fallback of the issue (the
//! paper's re-solve with u*, zeta* replaced by the last output; then a slack on the equality
//! rows) belongs to the supervisor step.

use exo_dynamics::Model;
use nalgebra::{SMatrix, SVector, Vector3};

use super::contact_rows::{zmp, ContactRows, HalfPlanes, MAX_WRENCH_ROWS};
use super::elimination::{ContactElimination, NC_MAX, NU, NV, NX};
use super::error::{check_finite, ControlError};
use crate::bezier::BezierOutputs;
use crate::motion::{Domain, Meta};
use crate::outputs::{DesiredOutputs, OutputTerms, TrackingError, TrackingGains, VirtualConstraints, MAX_OUTPUTS};
use crate::qp::{Qp, QpData, QpPattern, QpSettings, QpStatus};

/// Table 8's maximum torques (N m; the paper's "N" read as N m), in joint order
/// (`EXO_JOINT_ORDER[6..]`: left hip frontal, transverse, sagittal, knee, ankle sagittal, Henke,
/// then the right leg). The same values as `assets/urdf/limits.json`'s `torque_max_nm`.
pub const TABLE8_TORQUE_MAX_NM: [f64; NU] =
    [350.0, 180.0, 219.0, 219.0, 192.0, 90.0, 350.0, 180.0, 219.0, 219.0, 192.0, 90.0];

/// Torque-bound rows (two a joint).
const TORQUE_ROWS: usize = 2 * NU;
/// User-force rows (two a world axis).
const ZETA_ROWS: usize = 6;

/// Settings of an [`SuDomain`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SuSettings {
    /// The gains of eq. 18 (default: Kp 100, Kd 20 on every output).
    pub gains: TrackingGains,
    /// The user-force weight alpha of eq. 34 (default 1; > 0).
    pub alpha: f64,
    /// Torque bounds |u_i| <= `torque_max_nm[i]` (default [`TABLE8_TORQUE_MAX_NM`]; > 0).
    pub torque_max_nm: [f64; NU],
    /// Half-width of the band the world-y user force is kept in, N (default 1; > 0).
    pub zeta_lateral_max_n: f64,
    /// The QP solver's settings (default [`QpSettings::default`]).
    pub qp: QpSettings,
}

impl Default for SuSettings {
    fn default() -> Self {
        SuSettings {
            gains: TrackingGains::default(),
            alpha: 1.0,
            torque_max_nm: TABLE8_TORQUE_MAX_NM,
            zeta_lateral_max_n: 1.0,
            qp: QpSettings::default(),
        }
    }
}

/// What one tick of the SU controller returns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SuCommand {
    /// Joint torques, N m (joint order).
    pub u: [f64; NU],
    /// The user force the controller expects, torso axes, N.
    pub zeta: [f64; 3],
    /// The contact wrenches Gamma(x), Gamma order, world axes (nc entries, zero-padded to 15).
    pub gamma: [f64; NC_MAX],
    /// The ZMP of these wrenches and the user force, world x, y, m (NaN if their total vertical
    /// force is not positive).
    pub zmp: [f64; 2],
    /// y = h0(q) - h_d(t) (ny entries, zero-padded).
    pub y: [f64; MAX_OUTPUTS],
    /// ydot (ny entries, zero-padded).
    pub ydot: [f64; MAX_OUTPUTS],
    /// The QP's status ([`QpStatus::Solved`] or [`QpStatus::AlmostSolved`]).
    pub status: QpStatus,
    /// Interior-point iterations.
    pub iterations: u32,
}

impl SuCommand {
    fn empty() -> Self {
        SuCommand {
            u: [0.0; NU],
            zeta: [0.0; 3],
            gamma: [0.0; NC_MAX],
            zmp: [f64::NAN; 2],
            y: [0.0; MAX_OUTPUTS],
            ydot: [0.0; MAX_OUTPUTS],
            status: QpStatus::Unsolved,
            iterations: 0,
        }
    }
}

/// One feedforward knot: t, u*, zeta* (torso axes).
#[derive(Debug, Clone, Copy)]
struct Feedforward {
    t: f64,
    u: [f64; NU],
    zeta: [f64; 3],
}

/// Everything but the solver: the per-tick terms and the QP's values in its pattern's order.
#[derive(Debug, Clone)]
struct Assembly {
    model: Model,
    elim: ContactElimination,
    rows: ContactRows,
    vc: VirtualConstraints,
    bezier: BezierOutputs,
    terms: OutputTerms,
    desired: DesiredOutputs,
    tracking: TrackingError,
    gains: TrackingGains,
    alpha: f64,
    torque_max: [f64; NU],
    weight: f64,
    lateral: f64,
    feedforward: Vec<Feedforward>,
    ny: usize,
    /// The Y imposed at the last assembly (ny, padded).
    y_cmd: [f64; MAX_OUTPUTS],
    p: Vec<f64>,
    q: Vec<f64>,
    a_eq: Vec<f64>,
    b_eq: Vec<f64>,
    a_in: Vec<f64>,
    b_in: Vec<f64>,
}

/// The SU controller of one domain: built once ([`SuDomain::new`], all allocation), then
/// [`SuDomain::step`] every tick (no allocation of exo's own, no panic).
///
/// `t` is the motion's time (the domain's Bezier runs over its own `t_start`, `duration`).
pub struct SuDomain {
    asm: Assembly,
    qp: Qp,
    pattern: QpPattern,
    command: SuCommand,
    qddot: SVector<f64, NV>,
}

impl core::fmt::Debug for SuDomain {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("SuDomain")
            .field("ny", &self.asm.ny)
            .field("nc", &self.asm.elim.nc())
            .field("m_in", &self.pattern.m_in())
            .field("command", &self.command)
            .finish_non_exhaustive()
    }
}

impl SuDomain {
    /// The controller of `domain` (its contacts, virtual constraints, Bezier fit, ZMP polygon
    /// and knots) of a motion with `meta` (friction, support polygons, user) on `model` (the
    /// 18-coordinate exo model; cloned). The QP is set up on the domain's first knot.
    pub fn new(model: &Model, domain: &Domain, meta: &Meta, settings: &SuSettings) -> Result<SuDomain, ControlError> {
        if !(settings.alpha.is_finite() && settings.alpha > 0.0) {
            return Err(ControlError::BadSetting { field: "alpha" });
        }
        if settings.torque_max_nm.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
            return Err(ControlError::BadSetting { field: "torque_max_nm" });
        }
        if !(settings.zeta_lateral_max_n.is_finite() && settings.zeta_lateral_max_n > 0.0) {
            return Err(ControlError::BadSetting { field: "zeta_lateral_max_n" });
        }
        let weight = meta.user.mass_kg * model.gravity().norm();
        if !(weight.is_finite() && weight > 0.0) {
            return Err(ControlError::BadSetting { field: "user.mass_kg" });
        }
        let first = domain.knots.first().ok_or(ControlError::NoKnots)?;
        let elim = ContactElimination::new(model, &domain.contacts)?;
        let polygon = HalfPlanes::from_polygon(meta.support_polygons.zmp(domain.zmp_polygon))?;
        let f = &meta.friction;
        let rows = ContactRows::new(&elim, f.mu_feet, f.mu_chair, f.gamma_feet_m, polygon)?;
        let vc = VirtualConstraints::from_domain(domain)?;
        let bezier = BezierOutputs::from_domain(domain)?;
        let ny = vc.ny();
        if bezier.ny() != ny {
            return Err(ControlError::Outputs(crate::outputs::OutputError::OutputsDiffer {
                arg: "bezier",
                expected: ny,
                got: bezier.ny(),
            }));
        }
        settings.gains.validate(ny)?;
        let feedforward: Vec<Feedforward> =
            domain.knots.iter().map(|k| Feedforward { t: k.t, u: k.u, zeta: k.zeta_torso }).collect();
        let m_wr = rows.len();
        let m_in = m_wr + TORQUE_ROWS + ZETA_ROWS;
        let pattern = pattern(ny, m_wr);
        let mut asm = Assembly {
            model: model.clone(),
            elim,
            rows,
            vc,
            bezier,
            terms: OutputTerms::new(),
            desired: DesiredOutputs::new(),
            tracking: TrackingError::new(),
            gains: settings.gains,
            alpha: settings.alpha,
            torque_max: settings.torque_max_nm,
            weight,
            lateral: settings.zeta_lateral_max_n,
            feedforward,
            ny,
            y_cmd: [0.0; MAX_OUTPUTS],
            p: vec![0.0; NX],
            q: vec![0.0; NX],
            a_eq: vec![0.0; pattern.nnz_a_eq()],
            b_eq: vec![0.0; ny],
            a_in: vec![0.0; pattern.nnz_a_in()],
            b_in: vec![0.0; m_in],
        };
        asm.assemble(first.t, &first.q, &first.qdot, None)?;
        let qp = Qp::new(&pattern, &asm.data(), &settings.qp)?;
        Ok(SuDomain { asm, qp, pattern, command: SuCommand::empty(), qddot: SVector::zeros() })
    }

    /// One tick at time `t` (motion time, s) and state (q, qdot) (18 each, finite): assemble
    /// the QP of eq. 34, solve it, return the command. Allocation-free (but for Clarabel's own
    /// allocation in its solve); never panics. A non-finite or mis-sized input is an error
    /// before anything is computed; an unsolved QP is [`ControlError::NotSolved`].
    pub fn step(&mut self, t: f64, q: &[f64], qdot: &[f64]) -> Result<&SuCommand, ControlError> {
        self.run(t, q, qdot, None)
    }

    /// As [`SuDomain::step`], but imposing the output acceleration `command` (ny entries) in
    /// place of Y = d2h_d - Kd ydot - Kp y (y and ydot are still evaluated and reported): for
    /// tests that separate the formulation from the Bezier fit, and for callers with their own
    /// output law.
    pub fn step_with_output_acceleration(
        &mut self,
        t: f64,
        q: &[f64],
        qdot: &[f64],
        command: &[f64],
    ) -> Result<&SuCommand, ControlError> {
        check_finite("command", command, self.asm.ny)?;
        self.run(t, q, qdot, Some(command))
    }

    fn run(&mut self, t: f64, q: &[f64], qdot: &[f64], command: Option<&[f64]>) -> Result<&SuCommand, ControlError> {
        if !t.is_finite() {
            return Err(ControlError::NonFinite { arg: "t", index: 0 });
        }
        check_finite("q", q, NV)?;
        check_finite("qdot", qdot, NV)?;
        self.asm.assemble(t, q, qdot, command)?;
        self.qp.update(&self.asm.data())?;
        let sol = self.qp.solve()?;
        let mut x = SVector::<f64, NX>::zeros();
        x.as_mut_slice().copy_from_slice(sol.x);
        let (status, iterations) = (sol.status, sol.iterations);
        let asm = &self.asm;
        let gamma = asm.elim.gamma(&x);
        self.qddot = asm.elim.qddot(&x);
        let c = &mut self.command;
        c.u.copy_from_slice(&x.as_slice()[..NU]);
        c.zeta.copy_from_slice(&x.as_slice()[NU..]);
        c.gamma.copy_from_slice(gamma.as_slice());
        let zeta_world = asm.elim.torso_rotation() * Vector3::new(c.zeta[0], c.zeta[1], c.zeta[2]);
        c.zmp = zmp(&asm.elim, gamma.as_slice(), &zeta_world).unwrap_or([f64::NAN; 2]);
        c.y = [0.0; MAX_OUTPUTS];
        c.ydot = [0.0; MAX_OUTPUTS];
        c.y[..asm.ny].copy_from_slice(asm.tracking.y());
        c.ydot[..asm.ny].copy_from_slice(asm.tracking.ydot());
        c.status = status;
        c.iterations = iterations;
        Ok(&self.command)
    }

    /// The last command.
    pub fn command(&self) -> &SuCommand {
        &self.command
    }

    /// The accelerations qddot(x) the last solution implies (eq. 1-2 with its u, zeta).
    pub fn expected_qddot(&self) -> &SVector<f64, NV> {
        &self.qddot
    }

    /// The output acceleration Y the last tick imposed (ny).
    pub fn output_acceleration(&self) -> &[f64] {
        &self.asm.y_cmd[..self.asm.ny]
    }

    /// The outputs evaluated at the last tick's state: h0, J_h, Jdot_h qdot.
    pub fn output_terms(&self) -> &OutputTerms {
        &self.asm.terms
    }

    /// The dynamics terms and the elimination at the last tick's state.
    pub fn elimination(&self) -> &ContactElimination {
        &self.asm.elim
    }

    /// The wrench rows of the last tick.
    pub fn contact_rows(&self) -> &ContactRows {
        &self.asm.rows
    }

    /// The interpolated feedforward (u*, zeta*) at `t`.
    pub fn feedforward(&self, t: f64) -> ([f64; NU], [f64; 3]) {
        self.asm.feedforward(t)
    }

    /// The QP's fixed pattern (its sizes and nonzeros).
    pub fn pattern(&self) -> &QpPattern {
        &self.pattern
    }

    /// Number of outputs ny.
    pub fn ny(&self) -> usize {
        self.asm.ny
    }
}

/// The pattern: P diagonal; A_eq dense (ny x 15); A_in: `m_wr` dense wrench rows, then the torque
/// bounds (one entry each), then the user-force rows (over zeta's 3 columns). Values row-major.
fn pattern(ny: usize, m_wr: usize) -> QpPattern {
    let torque = (0..TORQUE_ROWS).map(move |r| (m_wr + r, r / 2));
    let zeta = (0..ZETA_ROWS).flat_map(move |r| (0..3).map(move |c| (m_wr + TORQUE_ROWS + r, NU + c)));
    let a_in: Vec<(usize, usize)> = QpPattern::dense_entries(m_wr, NX).into_iter().chain(torque).chain(zeta).collect();
    QpPattern::new(NX, ny, m_wr + TORQUE_ROWS + ZETA_ROWS)
        .with_p_diagonal()
        .with_a_eq(QpPattern::dense_entries(ny, NX))
        .with_a_in(a_in)
}

impl Assembly {
    fn data(&self) -> QpData<'_> {
        QpData { p: &self.p, q: &self.q, a_eq: &self.a_eq, b_eq: &self.b_eq, a_in: &self.a_in, b_in: &self.b_in }
    }

    /// u*(t), zeta*(t): linear between the knots, held outside them.
    fn feedforward(&self, t: f64) -> ([f64; NU], [f64; 3]) {
        let ff = &self.feedforward;
        let i = ff.partition_point(|k| k.t <= t);
        let (k0, k1) = match (i.checked_sub(1).and_then(|j| ff.get(j)), ff.get(i)) {
            (Some(a), Some(b)) => (a, b),
            (Some(a), None) => (a, a),
            (None, Some(b)) => (b, b),
            (None, None) => return ([0.0; NU], [0.0; 3]),
        };
        let span = k1.t - k0.t;
        let s = if span > 0.0 { ((t - k0.t) / span).clamp(0.0, 1.0) } else { 0.0 };
        let mut u = [0.0; NU];
        let mut zeta = [0.0; 3];
        for (i, v) in u.iter_mut().enumerate() {
            *v = k0.u[i] + s * (k1.u[i] - k0.u[i]);
        }
        for (i, v) in zeta.iter_mut().enumerate() {
            *v = k0.zeta[i] + s * (k1.zeta[i] - k0.zeta[i]);
        }
        (u, zeta)
    }

    /// Every value of the QP at (t, q, qdot) (inputs checked by the caller).
    fn assemble(&mut self, t: f64, q: &[f64], qdot: &[f64], command: Option<&[f64]>) -> Result<(), ControlError> {
        self.elim.update(&self.model, q, qdot)?;
        self.rows.update(&self.elim);
        self.vc.evaluate(q, qdot, &mut self.terms)?;
        self.bezier.evaluate(t, &mut self.desired)?;
        self.tracking.update(&self.terms, &self.desired, &self.gains)?;
        let ny = self.ny;
        match command {
            Some(c) => self.y_cmd[..ny].copy_from_slice(c),
            None => self.y_cmd[..ny].copy_from_slice(self.tracking.command()),
        }

        // Cost: 1/2 x' P x + q' x = 1/2 (|u - u*|^2 + alpha |zeta - zeta*|^2) + const.
        let (u_ff, zeta_ff) = self.feedforward(t);
        for (i, u) in u_ff.into_iter().enumerate() {
            self.p[i] = 1.0;
            self.q[i] = -u;
        }
        for (i, z) in zeta_ff.into_iter().enumerate() {
            self.p[NU + i] = self.alpha;
            self.q[NU + i] = -self.alpha * z;
        }

        // Equality rows: J_h Ax x = Y - Jdot_h qdot - J_h a0.
        let jh = self.terms.jacobian_padded();
        let a_eq: SMatrix<f64, MAX_OUTPUTS, NX> = jh * self.elim.qddot_x();
        let jh_a0 = jh * self.elim.qddot0();
        for r in 0..ny {
            for c in 0..NX {
                self.a_eq[r * NX + c] = a_eq[(r, c)];
            }
            self.b_eq[r] = self.y_cmd[r] - self.terms.jdot_qdot()[r] - jh_a0[r];
        }

        // Wrench rows: (S Gx + [0, W R]) x <= -S G0.
        let s = self.rows.gamma_coefficients();
        let rot = self.elim.torso_rotation();
        let a_wr: SMatrix<f64, MAX_WRENCH_ROWS, NX> = s * self.elim.gamma_x();
        let w_r: SMatrix<f64, MAX_WRENCH_ROWS, 3> = self.rows.zeta_coefficients() * rot;
        let b_wr = -(s * self.elim.gamma0());
        let m_wr = self.rows.len();
        for r in 0..m_wr {
            for c in 0..NX {
                let zeta_part = if c >= NU { w_r[(r, c - NU)] } else { 0.0 };
                self.a_in[r * NX + c] = a_wr[(r, c)] + zeta_part;
            }
            self.b_in[r] = b_wr[r];
        }

        // Torque bounds.
        let base = m_wr * NX;
        for i in 0..NU {
            self.a_in[base + 2 * i] = 1.0;
            self.a_in[base + 2 * i + 1] = -1.0;
            self.b_in[m_wr + 2 * i] = self.torque_max[i];
            self.b_in[m_wr + 2 * i + 1] = self.torque_max[i];
        }

        // User force, world axes: zeta_world_i = R.row(i) zeta.
        let base = base + TORQUE_ROWS;
        let row0 = m_wr + TORQUE_ROWS;
        let bounds = [(0, self.weight, 0.0), (1, self.lateral, self.lateral), (2, self.weight, 0.0)];
        for (k, (axis, upper, lower)) in bounds.into_iter().enumerate() {
            for c in 0..3 {
                self.a_in[base + (2 * k) * 3 + c] = rot[(axis, c)];
                self.a_in[base + (2 * k + 1) * 3 + c] = -rot[(axis, c)];
            }
            self.b_in[row0 + 2 * k] = upper;
            self.b_in[row0 + 2 * k + 1] = lower;
        }
        Ok(())
    }
}

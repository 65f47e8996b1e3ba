//! [`Workspace`]: what a domain controller's tick writes and reads back within the tick, held
//! once for all the stages of a motion (one stage runs a tick): the model, the contact
//! elimination with its dynamics workspace (which the outputs' terms share), the outputs'
//! terms and the QP's values. Each stage takes the prefixes of the value buffers its pattern
//! needs; the buffers are sized, while the stages are built, to the largest.

use alloc::boxed::Box;
use alloc::vec::Vec;
use core::ops::Range;
use core::ptr::addr_of_mut;

use exo_dynamics::Model;

use super::super::contact_rows::{ContactRows, RowsSpec};
use super::super::elimination::{ContactElimination, ContactLayout, NU};
use super::super::error::ControlError;
use crate::contact::Contact;
use crate::outputs::{DesiredOutputs, OutputTerms, TrackingError, MAX_OUTPUTS};
use crate::qp::QpPattern;

/// The per-tick state and values of the live stage (module docs).
#[derive(Debug, Clone)]
pub(crate) struct Workspace {
    /// The controller's model (the one copy).
    pub model: Model,
    pub elim: ContactElimination,
    /// The live stage's wrench rows.
    pub rows: ContactRows,
    pub terms: OutputTerms,
    pub desired: DesiredOutputs,
    pub tracking: TrackingError,
    /// The Y imposed at the last assembly (ny, padded).
    pub y_cmd: [f64; MAX_OUTPUTS],
    /// The law's cost reference (u*, zeta*; zeros for SP) at the last assembly.
    pub law_reference: ([f64; NU], [f64; 3]),
    /// The full QP's values over x, in its pattern's order.
    pub p: Vec<f64>,
    pub q: Vec<f64>,
    pub a_eq: Vec<f64>,
    pub b_eq: Vec<f64>,
    pub a_in: Vec<f64>,
    pub b_in: Vec<f64>,
    /// The soft-equality QP's P (dense upper triangle, row by row) and q.
    pub p_soft: Vec<f64>,
    pub q_soft: Vec<f64>,
    /// The reduced QP's values, as solved.
    pub p_z: Vec<f64>,
    pub q_z: Vec<f64>,
    pub a_z: Vec<f64>,
    pub b_z: Vec<f64>,
    /// The reduction's scratch: the full A_in, dense row-major, zero off the live pattern.
    pub a_full: Vec<f64>,
    /// The live stage's reduced QP pattern (what its law's solver solves); at a switch, first
    /// the scratch of the soft-equality QP's pattern.
    pub pattern: QpPattern,
}

/// The lengths of one stage's value buffers.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Lengths {
    pub p: usize,
    pub a_eq: usize,
    pub b_eq: usize,
    pub a_in: usize,
    pub b_in: usize,
    pub p_soft: usize,
    pub p_z: usize,
    pub q_z: usize,
    pub a_z: usize,
    pub a_full: usize,
}

impl Workspace {
    /// The workspace of `model` (cloned), its elimination laid out for `contacts`; empty value
    /// buffers ([`Workspace::fit`] sizes them). Built in place on the heap: its 32 kB (on the
    /// Cortex-M7) never pass through the stack, whose high-water mark at construction is part of
    /// a firmware's RAM.
    pub(super) fn new(model: &Model, contacts: &[Contact]) -> Result<Box<Self>, ControlError> {
        let layout = ContactLayout::new(model, contacts)?;
        // Every field is named here, so a field added to `Workspace` and not written below does
        // not compile.
        let _all_written = |w: &Workspace| {
            let Workspace {
                model: _,
                elim: _,
                rows: _,
                terms: _,
                desired: _,
                tracking: _,
                y_cmd: _,
                law_reference: _,
                p: _,
                q: _,
                a_eq: _,
                b_eq: _,
                a_in: _,
                b_in: _,
                p_soft: _,
                q_soft: _,
                p_z: _,
                q_z: _,
                a_z: _,
                b_z: _,
                a_full: _,
                pattern: _,
            } = w;
        };
        let mut ws = Box::<Self>::new_uninit();
        let p = ws.as_mut_ptr();
        // SAFETY: `p` points to the box's memory, sized and aligned for a `Workspace`; each of its
        // fields is written exactly once below (the literal in `Workspace`'s field order), and
        // only then is the box taken as initialised.
        unsafe {
            addr_of_mut!((*p).model).write(model.clone());
            ContactElimination::write_in_place(addr_of_mut!((*p).elim), model, layout);
            addr_of_mut!((*p).rows).write(ContactRows::empty());
            addr_of_mut!((*p).terms).write(OutputTerms::new());
            addr_of_mut!((*p).desired).write(DesiredOutputs::new());
            addr_of_mut!((*p).tracking).write(TrackingError::new());
            addr_of_mut!((*p).y_cmd).write([0.0; MAX_OUTPUTS]);
            addr_of_mut!((*p).law_reference).write(([0.0; NU], [0.0; 3]));
            for v in [
                addr_of_mut!((*p).p),
                addr_of_mut!((*p).q),
                addr_of_mut!((*p).a_eq),
                addr_of_mut!((*p).b_eq),
                addr_of_mut!((*p).a_in),
                addr_of_mut!((*p).b_in),
                addr_of_mut!((*p).p_soft),
                addr_of_mut!((*p).q_soft),
                addr_of_mut!((*p).p_z),
                addr_of_mut!((*p).q_z),
                addr_of_mut!((*p).a_z),
                addr_of_mut!((*p).b_z),
                addr_of_mut!((*p).a_full),
            ] {
                v.write(Vec::new());
            }
            addr_of_mut!((*p).pattern).write(QpPattern::new(0, 0, 0));
            Ok(ws.assume_init())
        }
    }

    /// Grows the buffers to hold a stage of lengths `n` (allocates: for the set-up).
    pub(super) fn fit(&mut self, n: &Lengths) {
        let grow = |v: &mut Vec<f64>, len: usize| {
            if v.len() < len {
                v.resize(len, 0.0);
            }
        };
        grow(&mut self.p, n.p);
        grow(&mut self.q, n.p);
        grow(&mut self.a_eq, n.a_eq);
        grow(&mut self.b_eq, n.b_eq);
        grow(&mut self.a_in, n.a_in);
        grow(&mut self.b_in, n.b_in);
        grow(&mut self.p_soft, n.p_soft);
        grow(&mut self.q_soft, n.p);
        grow(&mut self.p_z, n.p_z);
        grow(&mut self.q_z, n.q_z);
        grow(&mut self.a_z, n.a_z);
        grow(&mut self.b_z, n.b_in);
        grow(&mut self.a_full, n.a_full);
    }

    /// Makes the workspace the one of a stage with contacts `layout` and wrench rows `rows`:
    /// the elimination takes its layout, the rows are rebuilt and the reduction's scratch is
    /// cleared (zero off the stage's pattern): all of it, or (`scratch`, the stage's
    /// reduction's `Reduction::scratch`) the part its reduction reads.
    /// Allocation-free.
    pub(super) fn activate(&mut self, layout: ContactLayout, rows: &RowsSpec, scratch: Option<Range<usize>>) {
        self.elim.set_layout(layout);
        self.rows.rebuild(&self.elim, rows);
        let len = self.a_full.len();
        let part = scratch.map_or(0..len, |r| r.start.min(len)..r.end.min(len));
        self.a_full[part].fill(0.0);
    }
}

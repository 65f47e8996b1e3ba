//! A [`Plan`] as bytes, the motion section of a firmware image ([`crate::image`]): [`encode`]
//! writes every value the controller is built from, [`decode`] builds the same plan back from a
//! byte slice (flash), bit for bit, checking each value as the MCAP loader does.
//!
//! The knots (most of a motion's bytes) are read in place: on a little-endian target, where
//! they lie 8-byte aligned in memory (an image in flash, whose sections start on multiples of
//! 8), the plan borrows them from the slice, checked but not copied; elsewhere (a misaligned
//! copy of an image, a big-endian host) they are copied out, the same values. The rest of the
//! plan (contacts, outputs, Bezier fits, polygons: 3-5 kB) is decoded onto the heap.
//!
//! Layout, little-endian, unaligned but for the knots (each other value is copied out):
//! - `u32` domains (1..=[`MAX_DOMAINS`]), `f64` user mass, `f64 x 3` friction (mu feet, mu
//!   chair, gamma feet), the five support polygons in [`SupportPolygon::ALL`]'s order, each a
//!   `u32` vertex count (3..=[`MAX_VERTICES`]) and its `[x, y]` pairs;
//! - per domain: `u8` contacts (1..=3) and their codes (0 right foot, 1 left foot, 2 chair),
//!   `u8` guard (0 chair Fz = 0, 1 ZMP in the feet polygon, 2 end), `u8` ZMP polygon (0
//!   sp_both_opt, 1 sp_feet_opt), `u32` knots (2..=[`MAX_KNOTS`]), zero bytes to the next
//!   multiple of 8 from the section's start, the knots of 52 `f64` each (t, q 18, qdot 18, u 12,
//!   zeta 3: a [`PlanKnot`]'s bytes), the virtual constraints (`u8` outputs, their H0 rows of 18 `f64`,
//!   `u16` quadratic terms of `u8` row, `u8` i, `u8` j, `f64` coefficient) and the Bezier fit
//!   (`u8` rows, `u8` coefficients a row, `f64` start, `f64` duration, the coefficients row by
//!   row).

use alloc::borrow::Cow;
use alloc::vec::Vec;
use core::fmt;
use core::mem::{align_of, size_of};

use exo_dynamics::{EXO_NQ, EXO_NU};

use super::{DomainPlan, Friction, Guard, Plan, PlanKnot, SupportPolygon, SupportPolygons, ZmpPolygon};
use crate::bezier::BezierOutputs;
use crate::contact::Contact;
use crate::outputs::{QuadraticTerm, VirtualConstraints};

/// The most domains, vertices of a polygon and knots of a domain a decoded plan may have:
/// bounds on what a corrupted count could make [`decode`] allocate.
pub const MAX_DOMAINS: usize = 8;
/// See [`MAX_DOMAINS`].
pub const MAX_VERTICES: usize = 64;
/// See [`MAX_DOMAINS`].
pub const MAX_KNOTS: usize = 4096;
/// `f64` values of one knot.
const KNOT_VALUES: usize = 1 + 2 * EXO_NQ + EXO_NU + 3;
/// The knots' alignment from the section's start.
const KNOT_ALIGN: usize = 8;
const _: () = assert!(size_of::<PlanKnot>() == 8 * KNOT_VALUES && align_of::<PlanKnot>() <= KNOT_ALIGN);

/// Why bytes are not a plan; `offset` is where in the section the reader stood.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlanImageError {
    /// The section ends before the value.
    Truncated {
        /// The value being read.
        field: &'static str,
        /// Its byte offset.
        offset: usize,
    },
    /// A value is out of its range (a count, a code, a non-finite number, knots not increasing,
    /// virtual constraints or a Bezier fit the outputs layer refuses).
    BadValue {
        /// The value.
        field: &'static str,
        /// The domain it belongs to (0 for the plan's own values).
        domain: usize,
        /// Its byte offset.
        offset: usize,
    },
}

impl fmt::Display for PlanImageError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PlanImageError::Truncated { field, offset } => {
                write!(f, "motion section: truncated at byte {offset} (reading {field})")
            }
            PlanImageError::BadValue { field, domain, offset } => {
                write!(f, "motion section: bad {field} of domain {domain} at byte {offset}")
            }
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for PlanImageError {}

fn polygon(p: &SupportPolygons, which: SupportPolygon) -> &[[f64; 2]] {
    match which {
        SupportPolygon::SpBoth => &p.sp_both,
        SupportPolygon::SpBothOpt => &p.sp_both_opt,
        SupportPolygon::SpFeet => &p.sp_feet,
        SupportPolygon::SpFeetOpt => &p.sp_feet_opt,
        SupportPolygon::SpFeetSs => &p.sp_feet_ss,
    }
}

fn contact_code(c: Contact) -> u8 {
    match c {
        Contact::RightFoot => 0,
        Contact::LeftFoot => 1,
        Contact::Chair => 2,
    }
}

fn guard_code(g: Guard) -> u8 {
    match g {
        Guard::ChairFzZero => 0,
        Guard::ZmpInFeetPolygon => 1,
        Guard::End => 2,
    }
}

fn zmp_code(z: ZmpPolygon) -> u8 {
    match z {
        ZmpPolygon::SpBothOpt => 0,
        ZmpPolygon::SpFeetOpt => 1,
    }
}

/// `plan` as bytes (the layout above).
pub fn encode(plan: &Plan) -> Vec<u8> {
    let mut out = Vec::new();
    let f64s = |out: &mut Vec<u8>, xs: &[f64]| xs.iter().for_each(|x| out.extend_from_slice(&x.to_le_bytes()));
    out.extend_from_slice(&(plan.domains.len() as u32).to_le_bytes());
    let fr = plan.friction;
    f64s(&mut out, &[plan.user_mass_kg, fr.mu_feet, fr.mu_chair, fr.gamma_feet_m]);
    for which in SupportPolygon::ALL {
        let p = polygon(&plan.support_polygons, which);
        out.extend_from_slice(&(p.len() as u32).to_le_bytes());
        p.iter().for_each(|v| f64s(&mut out, v));
    }
    for d in &plan.domains {
        out.push(d.contacts.len() as u8);
        out.extend(d.contacts.iter().map(|c| contact_code(*c)));
        out.push(guard_code(d.guard));
        out.push(zmp_code(d.zmp_polygon));
        out.extend_from_slice(&(d.knots.len() as u32).to_le_bytes());
        out.resize(out.len().next_multiple_of(KNOT_ALIGN), 0);
        for k in d.knots.iter() {
            f64s(&mut out, &[k.t]);
            f64s(&mut out, &k.q);
            f64s(&mut out, &k.qdot);
            f64s(&mut out, &k.u);
            f64s(&mut out, &k.zeta_torso);
        }
        let vc = &d.virtual_constraints;
        out.push(vc.ny() as u8);
        let h0 = vc.h0_padded();
        for r in 0..vc.ny() {
            let row: Vec<f64> = (0..EXO_NQ).map(|c| h0[(r, c)]).collect();
            f64s(&mut out, &row);
        }
        out.extend_from_slice(&(vc.quadratic_terms().len() as u16).to_le_bytes());
        for t in vc.quadratic_terms() {
            out.extend_from_slice(&[t.row as u8, t.i as u8, t.j as u8]);
            f64s(&mut out, &[t.coef]);
        }
        let b = &d.bezier;
        out.push(b.ny() as u8);
        out.push((b.degree() + 1) as u8);
        f64s(&mut out, &[b.t_start(), b.duration()]);
        for r in 0..b.ny() {
            f64s(&mut out, b.nominal_coefficients(r));
        }
    }
    out
}

/// The plan in `bytes` and the number of bytes it took (the rest is not read).
pub fn decode(bytes: &[u8]) -> Result<(Plan<'_>, usize), PlanImageError> {
    let mut r = Reader { bytes, at: 0, domain: 0 };
    let n = r.u32("domains")? as usize;
    if n == 0 || n > MAX_DOMAINS {
        return Err(r.bad("domains"));
    }
    let [user_mass_kg, mu_feet, mu_chair, gamma_feet_m] = r.finite::<4>("user mass and friction")?;
    if !(user_mass_kg > 0.0 && mu_feet > 0.0 && mu_chair > 0.0 && gamma_feet_m > 0.0) {
        return Err(r.bad("user mass and friction"));
    }
    let mut polygons: [Vec<[f64; 2]>; 5] = Default::default();
    for p in &mut polygons {
        let nv = r.u32("polygon vertices")? as usize;
        if !(3..=MAX_VERTICES).contains(&nv) {
            return Err(r.bad("polygon vertices"));
        }
        p.reserve_exact(nv);
        for _ in 0..nv {
            p.push(r.finite::<2>("polygon vertex")?);
        }
    }
    let [sp_both, sp_both_opt, sp_feet, sp_feet_opt, sp_feet_ss] = polygons;
    let support_polygons = SupportPolygons { sp_both, sp_both_opt, sp_feet, sp_feet_opt, sp_feet_ss };
    let mut domains = Vec::with_capacity(n);
    for i in 0..n {
        r.domain = i;
        domains.push(r.domain()?);
    }
    if domains.last().map(|d| d.guard) != Some(Guard::End)
        || domains.iter().rev().skip(1).any(|d| d.guard == Guard::End)
    {
        return Err(PlanImageError::BadValue { field: "guard", domain: n - 1, offset: r.at });
    }
    let friction = Friction { mu_feet, mu_chair, gamma_feet_m };
    Ok((Plan { domains, user_mass_kg, friction, support_polygons }, r.at))
}

/// A cursor over the section.
struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
    /// The domain being read.
    domain: usize,
}

impl<'a> Reader<'a> {
    fn array<const N: usize>(&mut self, field: &'static str) -> Result<[u8; N], PlanImageError> {
        let s = self
            .at
            .checked_add(N)
            .and_then(|end| self.bytes.get(self.at..end))
            .ok_or(PlanImageError::Truncated { field, offset: self.at })?;
        let mut out = [0u8; N];
        out.copy_from_slice(s);
        self.at += N;
        Ok(out)
    }

    fn bad(&self, field: &'static str) -> PlanImageError {
        PlanImageError::BadValue { field, domain: self.domain, offset: self.at }
    }

    fn u8(&mut self, field: &'static str) -> Result<u8, PlanImageError> {
        Ok(u8::from_le_bytes(self.array::<1>(field)?))
    }

    fn u32(&mut self, field: &'static str) -> Result<u32, PlanImageError> {
        Ok(u32::from_le_bytes(self.array::<4>(field)?))
    }

    fn finite<const N: usize>(&mut self, field: &'static str) -> Result<[f64; N], PlanImageError> {
        let mut out = [0.0; N];
        for x in &mut out {
            *x = f64::from_le_bytes(self.array::<8>(field)?);
        }
        if out.iter().all(|x| x.is_finite()) {
            Ok(out)
        } else {
            Err(self.bad(field))
        }
    }

    fn domain(&mut self) -> Result<DomainPlan<'a>, PlanImageError> {
        let nc = self.u8("contacts")? as usize;
        if !(1..=3).contains(&nc) {
            return Err(self.bad("contacts"));
        }
        let mut contacts = Vec::with_capacity(nc);
        for _ in 0..nc {
            contacts.push(match self.u8("contact")? {
                0 => Contact::RightFoot,
                1 => Contact::LeftFoot,
                2 => Contact::Chair,
                _ => return Err(self.bad("contact")),
            });
        }
        let guard = match self.u8("guard")? {
            0 => Guard::ChairFzZero,
            1 => Guard::ZmpInFeetPolygon,
            2 => Guard::End,
            _ => return Err(self.bad("guard")),
        };
        let zmp_polygon = match self.u8("zmp polygon")? {
            0 => ZmpPolygon::SpBothOpt,
            1 => ZmpPolygon::SpFeetOpt,
            _ => return Err(self.bad("zmp polygon")),
        };
        let nk = self.u32("knots")? as usize;
        if !(2..=MAX_KNOTS).contains(&nk) {
            return Err(self.bad("knots"));
        }
        while !self.at.is_multiple_of(KNOT_ALIGN) {
            if self.u8("knot padding")? != 0 {
                return Err(self.bad("knot padding"));
            }
        }
        let knots = self.knots(nk)?;
        let virtual_constraints = self.virtual_constraints()?;
        let bezier = self.bezier()?;
        Ok(DomainPlan { contacts, guard, zmp_polygon, knots, virtual_constraints, bezier })
    }

    /// `n` knots at the cursor: borrowed where their bytes are [`PlanKnot`]s in place, copied
    /// out otherwise (module docs); each finite, their times increasing.
    fn knots(&mut self, n: usize) -> Result<Cow<'a, [PlanKnot]>, PlanImageError> {
        let start = self.at;
        let bytes: &'a [u8] = self.bytes;
        let raw = n
            .checked_mul(size_of::<PlanKnot>())
            .and_then(|len| bytes.get(start..start.checked_add(len)?))
            .ok_or(PlanImageError::Truncated { field: "knot", offset: start })?;
        // SAFETY: `PlanKnot` is `repr(C)` of 52 `f64` with no padding (the assertion by
        // `KNOT_ALIGN`), and every bit pattern is an `f64`: any aligned run of its size in `raw`
        // is a valid `PlanKnot`. `align_to` puts only aligned, whole values in the middle part.
        let (head, in_place, _) = unsafe { raw.align_to::<PlanKnot>() };
        let knots = if cfg!(target_endian = "little") && head.is_empty() && in_place.len() == n {
            Cow::Borrowed(in_place)
        } else {
            let mut copied = Vec::with_capacity(n);
            for _ in 0..n {
                copied.push(self.knot()?);
            }
            self.at = start;
            Cow::Owned(copied)
        };
        for (i, k) in knots.iter().enumerate() {
            self.at = start + i * size_of::<PlanKnot>();
            let values = [&[k.t][..], &k.q, &k.qdot, &k.u, &k.zeta_torso];
            if !values.iter().all(|v| v.iter().all(|x| x.is_finite())) {
                return Err(self.bad("knot"));
            }
            if i > 0 && knots.get(i - 1).is_some_and(|last| k.t <= last.t) {
                return Err(self.bad("knot times (not increasing)"));
            }
        }
        self.at = start + raw.len();
        Ok(knots)
    }

    /// One knot copied out of the bytes at the cursor (its values' finiteness unchecked).
    fn knot(&mut self) -> Result<PlanKnot, PlanImageError> {
        let mut v = [0.0; KNOT_VALUES];
        for x in &mut v {
            *x = f64::from_le_bytes(self.array::<8>("knot")?);
        }
        let mut k = PlanKnot { t: v[0], q: [0.0; EXO_NQ], qdot: [0.0; EXO_NQ], u: [0.0; EXO_NU], zeta_torso: [0.0; 3] };
        k.q.copy_from_slice(&v[1..1 + EXO_NQ]);
        k.qdot.copy_from_slice(&v[1 + EXO_NQ..1 + 2 * EXO_NQ]);
        k.u.copy_from_slice(&v[1 + 2 * EXO_NQ..1 + 2 * EXO_NQ + EXO_NU]);
        k.zeta_torso.copy_from_slice(&v[1 + 2 * EXO_NQ + EXO_NU..]);
        Ok(k)
    }

    fn virtual_constraints(&mut self) -> Result<VirtualConstraints, PlanImageError> {
        let ny = self.u8("outputs")? as usize;
        if ny == 0 || ny > crate::outputs::MAX_OUTPUTS {
            return Err(self.bad("outputs"));
        }
        let mut h0 = [[0.0; EXO_NQ]; crate::outputs::MAX_OUTPUTS];
        for row in h0.iter_mut().take(ny) {
            *row = self.finite::<EXO_NQ>("H0")?;
        }
        let nt = u16::from_le_bytes(self.array::<2>("quadratic terms")?) as usize;
        if nt > crate::outputs::MAX_QUADRATIC_TERMS {
            return Err(self.bad("quadratic terms"));
        }
        let mut terms = Vec::with_capacity(nt);
        for _ in 0..nt {
            let [row, i, j] = self.array::<3>("quadratic term")?;
            let [coef] = self.finite::<1>("quadratic term")?;
            terms.push(QuadraticTerm { row: row.into(), i: i.into(), j: j.into(), coef });
        }
        VirtualConstraints::new(h0.get(..ny).unwrap_or(&[]), &terms).map_err(|_| self.bad("virtual constraints"))
    }

    fn bezier(&mut self) -> Result<BezierOutputs, PlanImageError> {
        let ny = self.u8("bezier rows")? as usize;
        let nc = self.u8("bezier coefficients")? as usize;
        if ny == 0 || ny > crate::outputs::MAX_OUTPUTS || nc > crate::bezier::MAX_BEZIER_DEGREE + 1 {
            return Err(self.bad("bezier size"));
        }
        let [t_start, duration] = self.finite::<2>("bezier times")?;
        let mut rows = [[0.0; crate::bezier::MAX_BEZIER_DEGREE + 1]; crate::outputs::MAX_OUTPUTS];
        for row in rows.iter_mut().take(ny) {
            for c in row.iter_mut().take(nc) {
                let [x] = self.finite::<1>("bezier coefficient")?;
                *c = x;
            }
        }
        let slices: Vec<&[f64]> = rows.iter().take(ny).map(|r| r.get(..nc).unwrap_or(&[])).collect();
        BezierOutputs::new(&slices, t_start, duration).map_err(|_| self.bad("bezier"))
    }
}

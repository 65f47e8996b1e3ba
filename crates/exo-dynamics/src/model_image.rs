//! A [`Model`] as bytes, the model section of a firmware image: [`encode`] writes every
//! constant the algorithms read, [`decode`] builds the same model back from a byte slice
//! (flash) without reading past it, so that firmware gets the host's model bit for bit.
//!
//! Layout, little-endian, no padding (the reader copies each value out of the slice, so the
//! bytes need no alignment):
//! - `u32` joints (the universe included), `u32` frames, `u8` floating base (0 or 1),
//!   `f64 x 3` gravity, `f64 x 13` the inertia welded to the universe (a fixed base's root;
//!   the dynamics leave it out, the model keeps it);
//! - each joint after the universe: `u32` parent, `u8` kind (0 revolute, 1 prismatic),
//!   `f64 x 3` unit axis, `f64 x 12` placement (rotation column-major, translation),
//!   `f64 x 4` limits (lower, upper, effort, velocity; infinities allowed), `f64 x 13` body
//!   inertia (mass, com, the 3 x 3 rotational inertia column-major), its name;
//! - each frame: `u32` parent joint, `f64 x 12` placement, `f64` link mass, its name;
//! - a name: `u16` length, then that many bytes of UTF-8.

use alloc::vec::Vec;
use core::fmt;

use nalgebra::{Matrix3, Vector3};

use crate::joint::{Joint, JointKind};
use crate::model::{is_symmetric_psd, JointLimits, Model, ModelBuilder};
use crate::spatial::{Inertia, Se3};

/// The most joints (the universe included) and frames a decoded model may have: bounds on
/// what a corrupted count could make [`decode`] allocate.
pub const MAX_JOINTS: usize = 64;
/// See [`MAX_JOINTS`].
pub const MAX_FRAMES: usize = 256;

/// Why bytes are not a model; `offset` is where in the section the reader stood.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModelImageError {
    /// The section ends before the value.
    Truncated {
        /// The value being read.
        field: &'static str,
        /// Its byte offset.
        offset: usize,
    },
    /// A value is out of its range (a count, a parent, a kind, a non-unit axis, a non-finite
    /// number where one is needed, an inertia that is not positive semi-definite, a name that is
    /// not UTF-8).
    BadValue {
        /// The value.
        field: &'static str,
        /// The joint or frame it belongs to (0 for the header).
        index: usize,
        /// Its byte offset.
        offset: usize,
    },
}

impl fmt::Display for ModelImageError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ModelImageError::Truncated { field, offset } => {
                write!(f, "model section: truncated at byte {offset} (reading {field})")
            }
            ModelImageError::BadValue { field, index, offset } => {
                write!(f, "model section: bad {field} of entry {index} at byte {offset}")
            }
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for ModelImageError {}

/// `model` as bytes (the layout above).
pub fn encode(model: &Model) -> Vec<u8> {
    let mut out = Vec::new();
    let put_u32 = |out: &mut Vec<u8>, x: usize| out.extend_from_slice(&(x as u32).to_le_bytes());
    let put_f64s = |out: &mut Vec<u8>, xs: &[f64]| xs.iter().for_each(|x| out.extend_from_slice(&x.to_le_bytes()));
    let put_name = |out: &mut Vec<u8>, name: &str| {
        out.extend_from_slice(&(name.len() as u16).to_le_bytes());
        out.extend_from_slice(name.as_bytes());
    };
    let put_se3 = |out: &mut Vec<u8>, p: &Se3| {
        put_f64s(out, p.rotation.as_slice());
        put_f64s(out, p.translation.as_slice());
    };
    put_u32(&mut out, model.tree.len());
    put_u32(&mut out, model.frames.len());
    out.push(u8::from(model.floating_base));
    put_f64s(&mut out, model.gravity.as_slice());
    let put_inertia = |out: &mut Vec<u8>, i: &Inertia| {
        put_f64s(out, &[i.mass]);
        put_f64s(out, i.com.as_slice());
        put_f64s(out, i.inertia.as_slice());
    };
    if let Some(universe) = model.tree.first() {
        put_inertia(&mut out, &universe.inertia);
    }
    for ((e, name), limits) in model.tree.iter().zip(&model.names).zip(&model.limits).skip(1) {
        put_u32(&mut out, e.parent);
        out.push(match e.joint.kind() {
            JointKind::Revolute => 0,
            JointKind::Prismatic => 1,
        });
        put_f64s(&mut out, e.joint.axis().as_slice());
        put_se3(&mut out, &e.placement);
        put_f64s(&mut out, &[limits.lower, limits.upper, limits.effort, limits.velocity]);
        put_inertia(&mut out, &e.inertia);
        put_name(&mut out, name);
    }
    for f in &model.frames {
        put_u32(&mut out, f.parent);
        put_se3(&mut out, &f.placement);
        put_f64s(&mut out, &[f.mass]);
        put_name(&mut out, &f.name);
    }
    out
}

/// The model in `bytes` and the number of bytes it took (the rest is not read).
pub fn decode(bytes: &[u8]) -> Result<(Model, usize), ModelImageError> {
    let mut r = Reader { bytes, at: 0, index: 0 };
    let njoints = r.count("joints", 1, MAX_JOINTS)?;
    let nframes = r.count("frames", 0, MAX_FRAMES)?;
    let floating = match r.u8("floating_base")? {
        0 => false,
        1 => true,
        _ => return Err(r.bad("floating_base")),
    };
    let gravity = Vector3::from(r.finite::<3>("gravity")?);
    let mut b = ModelBuilder::new();
    b.gravity(gravity);
    let universe = r.inertia()?;
    b.set_inertia(0, universe).map_err(|_| r.bad("inertia"))?;
    for i in 1..njoints {
        r.index = i;
        let parent = r.u32("parent")? as usize;
        if parent >= i {
            return Err(r.bad("parent"));
        }
        let kind = match r.u8("kind")? {
            0 => JointKind::Revolute,
            1 => JointKind::Prismatic,
            _ => return Err(r.bad("kind")),
        };
        let axis = Vector3::from(r.finite::<3>("axis")?);
        let joint = Joint::unit(kind, axis).ok_or_else(|| r.bad("axis"))?;
        let placement = r.se3()?;
        let [lower, upper, effort, velocity] = r.f64s::<4>("limits")?;
        if lower.is_nan() || upper.is_nan() || effort.is_nan() || velocity.is_nan() || lower > upper {
            return Err(r.bad("limits"));
        }
        let inertia = r.inertia()?;
        let name = r.name()?;
        let limits = JointLimits { lower, upper, effort, velocity };
        b.add_joint(parent, name, joint, placement, limits).map_err(|_| r.bad("parent"))?;
        b.set_inertia(i, inertia).map_err(|_| r.bad("inertia"))?;
    }
    for k in 0..nframes {
        r.index = k;
        let parent = r.u32("frame parent")? as usize;
        if parent >= njoints {
            return Err(r.bad("frame parent"));
        }
        let placement = r.se3()?;
        let [mass] = r.finite::<1>("frame mass")?;
        let name = r.name()?;
        b.add_link_frame(name, parent, placement, mass).map_err(|_| r.bad("frame parent"))?;
    }
    if floating && !b.starts_with_floating_base() {
        return Err(ModelImageError::BadValue { field: "floating_base", index: 0, offset: 8 });
    }
    b.mark_floating_base(floating);
    Ok((b.build(), r.at))
}

/// A cursor over the section.
struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
    /// The joint or frame being read.
    index: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize, field: &'static str) -> Result<&'a [u8], ModelImageError> {
        let end = self.at.checked_add(n).filter(|e| *e <= self.bytes.len());
        let out = end
            .and_then(|e| self.bytes.get(self.at..e))
            .ok_or(ModelImageError::Truncated { field, offset: self.at })?;
        self.at += n;
        Ok(out)
    }

    fn array<const N: usize>(&mut self, field: &'static str) -> Result<[u8; N], ModelImageError> {
        let s = self.take(N, field)?;
        let mut out = [0u8; N];
        out.copy_from_slice(s);
        Ok(out)
    }

    fn bad(&self, field: &'static str) -> ModelImageError {
        ModelImageError::BadValue { field, index: self.index, offset: self.at }
    }

    fn u8(&mut self, field: &'static str) -> Result<u8, ModelImageError> {
        Ok(self.array::<1>(field)?[0])
    }

    fn u32(&mut self, field: &'static str) -> Result<u32, ModelImageError> {
        Ok(u32::from_le_bytes(self.array::<4>(field)?))
    }

    fn count(&mut self, field: &'static str, min: usize, max: usize) -> Result<usize, ModelImageError> {
        let n = self.u32(field)? as usize;
        if n < min || n > max {
            return Err(self.bad(field));
        }
        Ok(n)
    }

    fn f64s<const N: usize>(&mut self, field: &'static str) -> Result<[f64; N], ModelImageError> {
        let mut out = [0.0; N];
        for x in &mut out {
            *x = f64::from_le_bytes(self.array::<8>(field)?);
        }
        Ok(out)
    }

    fn finite<const N: usize>(&mut self, field: &'static str) -> Result<[f64; N], ModelImageError> {
        let out = self.f64s::<N>(field)?;
        if out.iter().all(|x| x.is_finite()) {
            Ok(out)
        } else {
            Err(self.bad(field))
        }
    }

    fn se3(&mut self) -> Result<Se3, ModelImageError> {
        let rotation = Matrix3::from_column_slice(&self.finite::<9>("placement rotation")?);
        let translation = Vector3::from(self.finite::<3>("placement translation")?);
        // A rotation to round-off: R^T R = I.
        let err = (rotation.transpose() * rotation - Matrix3::identity()).abs().max();
        if err.is_nan() || err >= 1e-9 {
            return Err(self.bad("placement rotation"));
        }
        Ok(Se3 { rotation, translation })
    }

    fn inertia(&mut self) -> Result<Inertia, ModelImageError> {
        let [mass] = self.finite::<1>("mass")?;
        let com = Vector3::from(self.finite::<3>("com")?);
        let rot = Matrix3::from_column_slice(&self.finite::<9>("inertia")?);
        if mass < 0.0 || !is_symmetric_psd(&rot) {
            return Err(self.bad("inertia"));
        }
        Ok(Inertia::new(mass, com, rot))
    }

    fn name(&mut self) -> Result<&'a str, ModelImageError> {
        let n = u16::from_le_bytes(self.array::<2>("name length")?) as usize;
        let s = self.take(n, "name")?;
        core::str::from_utf8(s).map_err(|_| self.bad("name"))
    }
}

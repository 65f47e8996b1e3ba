//! Uniform solids (boxes, cylinders) and their union into one rigid body.
//!
//! Every operation is written in generate.py's order (the same products and sums, left to
//! right, `powf` where it uses `**`), so that both generators print the same digits.

use crate::parameter_file::LinkAxis;

/// A 3-vector in link axes.
pub type Vec3 = [f64; 3];
/// A 3x3 matrix, rows first.
pub type Mat3 = [[f64; 3]; 3];

/// A rigid body's mass (kg), CoM (link frame, m) and inertia about its CoM (link axes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertial {
    /// Mass.
    pub mass: f64,
    /// Centre of mass.
    pub com: Vec3,
    /// Inertia about the CoM.
    pub inertia: Mat3,
}

/// The shape a visual draws.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// Edges along x, y, z.
    Box(Vec3),
    /// Radius and length (URDF cylinders lie along their local z).
    Cylinder {
        /// Radius.
        radius: f64,
        /// Length.
        length: f64,
    },
}

/// One solid of an exo link: its own inertial and how it is drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct Solid {
    /// Mass, centre and inertia about the centre.
    pub inertial: Inertial,
    /// The drawn shape.
    pub shape: Shape,
    /// Roll, pitch, yaw turning the shape onto its place.
    pub rpy: Vec3,
    /// A material name.
    pub material: String,
}

/// A diagonal matrix.
pub fn diag(a: f64, b: f64, c: f64) -> Mat3 {
    [[a, 0.0, 0.0], [0.0, b, 0.0], [0.0, 0.0, c]]
}

/// A uniform box of mass `m`, edges `size` along the link axes, centred at `centre`.
pub fn solid_box(m: f64, size: Vec3, centre: Vec3, material: &str) -> Solid {
    let [dx, dy, dz] = size;
    let k = m / 12.0;
    let inertia = diag(k * (dy * dy + dz * dz), k * (dx * dx + dz * dz), k * (dx * dx + dy * dy));
    Solid {
        inertial: Inertial { mass: m, com: centre, inertia },
        shape: Shape::Box(size),
        rpy: [0.0; 3],
        material: material.to_string(),
    }
}

/// A uniform solid cylinder of mass `m`, symmetry axis along `axis`, centred at `centre`.
pub fn solid_cylinder(m: f64, radius: f64, length: f64, axis: LinkAxis, centre: Vec3, material: &str) -> Solid {
    let along = 0.5 * m * radius * radius;
    let across = m * (3.0 * radius * radius + length * length) / 12.0;
    let (inertia, rpy) = match axis {
        LinkAxis::X => (diag(along, across, across), [0.0, std::f64::consts::FRAC_PI_2, 0.0]),
        LinkAxis::Y => (diag(across, along, across), [std::f64::consts::FRAC_PI_2, 0.0, 0.0]),
        LinkAxis::Z => (diag(across, across, along), [0.0; 3]),
    };
    Solid {
        inertial: Inertial { mass: m, com: centre, inertia },
        shape: Shape::Cylinder { radius, length },
        rpy,
        material: material.to_string(),
    }
}

/// The union of `parts` as one body: total mass, combined CoM, inertia about it
/// (parallel-axis theorem).
pub fn combine(parts: &[Inertial]) -> Inertial {
    let mass = parts.iter().fold(0.0, |acc, p| acc + p.mass);
    let first = |k: usize| parts.iter().fold(0.0, |acc, p| acc + p.mass * p.com[k]);
    let inv = 1.0 / mass;
    let com = [inv * first(0), inv * first(1), inv * first(2)];
    let mut inertia = [[0.0; 3]; 3];
    for p in parts {
        let d = [p.com[0] - com[0], p.com[1] - com[1], p.com[2] - com[2]];
        let dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        for (i, row) in inertia.iter_mut().enumerate() {
            for (j, entry) in row.iter_mut().enumerate() {
                let shift = p.mass * ((if i == j { dd } else { 0.0 }) - d[i] * d[j]);
                *entry += p.inertia[i][j] + shift;
            }
        }
    }
    Inertial { mass, com, inertia }
}

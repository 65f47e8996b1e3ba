//! The value checks of a parameter file that parsed: every number finite, masses and lengths
//! positive, ratios fractions, the users plausible, the leg the generator's, the masses
//! summing to their stated totals. The first failure is returned, naming its field.

use crate::error::ParametersError;
use crate::parameter_file::{
    AxisSpec, Beam, BoxSolid, CylinderSolid, LimbMotor, ParameterFile, Segment, FORMAT_VERSION, LEG,
};

/// Sums that must hold (exo mass, de Leva mass fractions) hold to this.
const SUM_TOLERANCE: f64 = 1e-9;

/// Checks `file`, read from `path`.
pub fn validate(path: &str, file: &ParameterFile) -> Result<(), ParametersError> {
    let c = Checker { path };
    if file.format_version != FORMAT_VERSION {
        return Err(ParametersError::FormatVersion {
            path: path.to_string(),
            found: file.format_version,
            expected: FORMAT_VERSION,
        });
    }
    let users = &file.users;
    c.range("users.plausible_mass_kg", users.plausible_mass_kg)?;
    c.range("users.plausible_height_m", users.plausible_height_m)?;
    if users.table.is_empty() {
        return Err(c.value("users.table", "[]", "lists no user"));
    }
    for (i, u) in users.table.iter().enumerate() {
        c.within(&format!("users.table[{i}].mass_kg"), u.mass_kg, users.plausible_mass_kg)?;
        c.within(&format!("users.table[{i}].height_m"), u.height_m, users.plausible_height_m)?;
        c.name(&format!("users.table[{i}].stem"), &u.stem)?;
    }
    c.name("users.sampled.stem", &users.sampled.stem)?;

    let joints = &file.joints;
    if joints.leg.len() != LEG.len() {
        return Err(c.value("joints.leg", &joints.leg.len().to_string(), "must list the 6 leg joints"));
    }
    for (i, (j, (name, child))) in joints.leg.iter().zip(LEG).enumerate() {
        let at = format!("joints.leg[{i}]");
        if j.name != name {
            return Err(c.value(&format!("{at}.name"), &j.name, "not the leg joint of this place (DESIGN.md q order)"));
        }
        if j.child_link != child {
            return Err(c.value(&format!("{at}.child_link"), &j.child_link, "not the link this joint moves"));
        }
        match j.axis_left {
            AxisSpec::Xyz(a) => {
                c.finite3(&format!("{at}.axis_left.xyz"), a)?;
                let norm = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
                if (norm - 1.0).abs() > 1e-12 {
                    return Err(c.value(&format!("{at}.axis_left.xyz"), &format!("{a:?}"), "not a unit vector"));
                }
            }
            AxisSpec::SagittalPlaneDeg(deg) => c.finite(&format!("{at}.axis_left.sagittal_plane_deg"), deg)?,
        }
        c.finite(&format!("{at}.opt_lower_deg"), j.opt_lower_deg)?;
        c.finite(&format!("{at}.opt_upper_deg"), j.opt_upper_deg)?;
        if j.opt_lower_deg >= j.opt_upper_deg {
            return Err(c.value(
                &format!("{at}.opt_upper_deg"),
                &j.opt_upper_deg.to_string(),
                "not above opt_lower_deg",
            ));
        }
        c.positive(&format!("{at}.torque_max_nm"), j.torque_max_nm)?;
        c.positive(&format!("{at}.torque_nominal_nm"), j.torque_nominal_nm)?;
    }
    c.non_negative("joints.hardware_margin_deg", joints.hardware_margin_deg)?;
    c.positive("joints.velocity_limit_rad_s", joints.velocity_limit_rad_s)?;

    let g = &file.geometry;
    c.positive("geometry.hip_half_width_m", g.hip_half_width_m)?;
    c.positive("geometry.sole_thickness_m", g.sole_thickness_m)?;
    for (field, v) in [
        ("geometry.thigh_ratio", g.thigh_ratio),
        ("geometry.shank_ratio", g.shank_ratio),
        ("geometry.ankle_ratio", g.ankle_ratio),
        ("geometry.shoulder_height_ratio", g.shoulder_height_ratio),
        ("geometry.shoulder_width_ratio", g.shoulder_width_ratio),
        ("geometry.user_heel_behind_ankle", g.user_heel_behind_ankle),
        ("geometry.user_foot_com_drop", g.user_foot_com_drop),
    ] {
        c.fraction(field, v)?;
    }
    let pelvis = g.thigh_ratio + g.shank_ratio + g.ankle_ratio;
    if pelvis >= g.shoulder_height_ratio {
        return Err(c.value(
            "geometry.shoulder_height_ratio",
            &g.shoulder_height_ratio.to_string(),
            "not above the pelvis (thigh + shank + ankle ratios)",
        ));
    }

    let sole = &file.sole;
    c.positive("sole.length_m", sole.length_m)?;
    c.positive("sole.width_m", sole.width_m)?;
    if !users.table.iter().any(|u| u.stem == sole.centre_under_user) {
        return Err(c.value("sole.centre_under_user", &sole.centre_under_user, "names no user of users.table"));
    }
    if sole.centre_iterations == 0 {
        return Err(c.value("sole.centre_iterations", "0", "must be at least 1"));
    }
    if sole.centre_decimals > 9 {
        return Err(c.value(
            "sole.centre_decimals",
            &sole.centre_decimals.to_string(),
            "more than 9 decimals of a metre",
        ));
    }
    c.finite3("frames.sitting_point_m", file.frames.sitting_point_m)?;
    c.finite3("frames.imu_m", file.frames.imu_m)?;

    let dl = &file.de_leva;
    c.positive("de_leva.stature_m", dl.stature_m)?;
    let s = &dl.segments;
    let segments = [
        ("head", &s.head, 1.0),
        ("trunk", &s.trunk, 1.0),
        ("upper_arm", &s.upper_arm, 2.0),
        ("forearm", &s.forearm, 2.0),
        ("hand", &s.hand, 2.0),
        ("thigh", &s.thigh, 2.0),
        ("shank", &s.shank, 2.0),
        ("foot", &s.foot, 2.0),
    ];
    let mut fractions = 0.0;
    for (name, seg, count) in segments {
        c.segment(&format!("de_leva.segments.{name}"), seg)?;
        fractions += count * seg.mass_fraction;
    }
    if (fractions - 1.0).abs() > SUM_TOLERANCE {
        return Err(c.value(
            "de_leva.segments",
            &fractions.to_string(),
            "mass fractions (limbs twice) do not sum to 1",
        ));
    }

    let materials = &file.materials;
    for (i, m) in materials.iter().enumerate() {
        c.name(&format!("materials[{i}].name"), &m.name)?;
        if materials[..i].iter().any(|o| o.name == m.name) {
            return Err(c.value(&format!("materials[{i}].name"), &m.name, "named twice"));
        }
    }
    let exo = &file.exo;
    let known = |field: &str, name: &str| {
        if materials.iter().any(|m| m.name == name) {
            Ok(())
        } else {
            Err(c.value(field, name, "names no material of materials"))
        }
    };
    for (at, b) in [
        ("exo.torso.back_unit", &exo.torso.back_unit),
        ("exo.torso.pelvis_frame", &exo.torso.pelvis_frame),
        ("exo.hip_frontal_link.bracket", &exo.hip_frontal_link.bracket),
        ("exo.ankle_link.cross", &exo.ankle_link.cross),
    ] {
        c.box_solid(at, b)?;
        known(&format!("{at}.material"), &b.material)?;
    }
    c.cylinder("exo.hip_transverse_link.motor", &exo.hip_transverse_link.motor)?;
    known("exo.hip_transverse_link.motor.material", &exo.hip_transverse_link.motor.material)?;
    for (at, beam) in [
        ("exo.thigh.beam", &exo.thigh.beam),
        ("exo.shank.beam", &exo.shank.beam),
        ("exo.foot.upright", &exo.foot.upright),
    ] {
        c.beam(at, beam)?;
        known(&format!("{at}.material"), &beam.material)?;
    }
    for (at, motor) in [("exo.thigh.motor", &exo.thigh.motor), ("exo.shank.motor", &exo.shank.motor)] {
        c.limb_motor(at, motor)?;
        known(&format!("{at}.material"), &motor.material)?;
    }
    c.positive("exo.foot.sole_plate.mass_kg", exo.foot.sole_plate.mass_kg)?;
    known("exo.foot.sole_plate.material", &exo.foot.sole_plate.material)?;
    c.positive("exo.mass_kg", exo.mass_kg)?;
    let leg = exo.hip_frontal_link.bracket.mass_kg
        + exo.hip_transverse_link.motor.mass_kg
        + exo.thigh.beam.mass_kg
        + exo.thigh.motor.mass_kg
        + exo.shank.beam.mass_kg
        + exo.shank.motor.mass_kg
        + exo.ankle_link.cross.mass_kg
        + exo.foot.sole_plate.mass_kg
        + exo.foot.upright.mass_kg;
    let total = exo.torso.back_unit.mass_kg + exo.torso.pelvis_frame.mass_kg + 2.0 * leg;
    if (total - exo.mass_kg).abs() > SUM_TOLERANCE {
        return Err(c.value(
            "exo.mass_kg",
            &exo.mass_kg.to_string(),
            "not the sum of the exo's solids (torso + 2 legs)",
        ));
    }
    Ok(())
}

/// Builds the errors of one file.
struct Checker<'a> {
    path: &'a str,
}

impl Checker<'_> {
    fn value(&self, field: &str, value: &str, problem: &'static str) -> ParametersError {
        ParametersError::Value {
            path: self.path.to_string(),
            field: field.to_string(),
            value: value.to_string(),
            problem,
        }
    }

    fn finite(&self, field: &str, v: f64) -> Result<(), ParametersError> {
        if v.is_finite() {
            Ok(())
        } else {
            Err(self.value(field, &v.to_string(), "not a finite number"))
        }
    }

    fn finite3(&self, field: &str, v: [f64; 3]) -> Result<(), ParametersError> {
        for (k, x) in v.into_iter().enumerate() {
            self.finite(&format!("{field}[{k}]"), x)?;
        }
        Ok(())
    }

    fn positive(&self, field: &str, v: f64) -> Result<(), ParametersError> {
        self.finite(field, v)?;
        if v > 0.0 {
            Ok(())
        } else {
            Err(self.value(field, &v.to_string(), "must be positive"))
        }
    }

    fn non_negative(&self, field: &str, v: f64) -> Result<(), ParametersError> {
        self.finite(field, v)?;
        if v >= 0.0 {
            Ok(())
        } else {
            Err(self.value(field, &v.to_string(), "must not be negative"))
        }
    }

    fn fraction(&self, field: &str, v: f64) -> Result<(), ParametersError> {
        self.positive(field, v)?;
        if v < 1.0 {
            Ok(())
        } else {
            Err(self.value(field, &v.to_string(), "must be a fraction, below 1"))
        }
    }

    fn range(&self, field: &str, r: [f64; 2]) -> Result<(), ParametersError> {
        self.positive(&format!("{field}[0]"), r[0])?;
        self.positive(&format!("{field}[1]"), r[1])?;
        if r[0] < r[1] {
            Ok(())
        } else {
            Err(self.value(field, &format!("{r:?}"), "low end not below the high end"))
        }
    }

    fn within(&self, field: &str, v: f64, r: [f64; 2]) -> Result<(), ParametersError> {
        self.finite(field, v)?;
        if r[0] <= v && v <= r[1] {
            Ok(())
        } else {
            Err(self.value(field, &v.to_string(), "outside the plausible range of the users block"))
        }
    }

    fn name(&self, field: &str, name: &str) -> Result<(), ParametersError> {
        if !name.is_empty() && name.chars().all(|ch| ch.is_ascii_alphanumeric() || ch == '_') {
            Ok(())
        } else {
            Err(self.value(field, name, "not a name of letters, digits and '_'"))
        }
    }

    fn segment(&self, at: &str, s: &Segment) -> Result<(), ParametersError> {
        self.fraction(&format!("{at}.mass_fraction"), s.mass_fraction)?;
        self.positive(&format!("{at}.length_m"), s.length_m)?;
        self.fraction(&format!("{at}.com_fraction"), s.com_fraction)?;
        self.fraction(&format!("{at}.r_sagittal"), s.r_sagittal)?;
        self.fraction(&format!("{at}.r_transverse"), s.r_transverse)?;
        self.fraction(&format!("{at}.r_longitudinal"), s.r_longitudinal)
    }

    fn box_solid(&self, at: &str, b: &BoxSolid) -> Result<(), ParametersError> {
        self.positive(&format!("{at}.mass_kg"), b.mass_kg)?;
        for (k, x) in b.box_m.into_iter().enumerate() {
            self.positive(&format!("{at}.box_m[{k}]"), x)?;
        }
        self.finite3(&format!("{at}.centre_m"), b.centre_m)
    }

    fn cylinder(&self, at: &str, cyl: &CylinderSolid) -> Result<(), ParametersError> {
        self.positive(&format!("{at}.mass_kg"), cyl.mass_kg)?;
        self.positive(&format!("{at}.radius_m"), cyl.radius_m)?;
        self.positive(&format!("{at}.length_m"), cyl.length_m)?;
        self.finite3(&format!("{at}.centre_m"), cyl.centre_m)
    }

    fn beam(&self, at: &str, b: &Beam) -> Result<(), ParametersError> {
        self.positive(&format!("{at}.mass_kg"), b.mass_kg)?;
        self.positive(&format!("{at}.section_m[0]"), b.section_m[0])?;
        self.positive(&format!("{at}.section_m[1]"), b.section_m[1])
    }

    fn limb_motor(&self, at: &str, m: &LimbMotor) -> Result<(), ParametersError> {
        self.positive(&format!("{at}.mass_kg"), m.mass_kg)?;
        self.positive(&format!("{at}.radius_m"), m.radius_m)?;
        self.positive(&format!("{at}.length_m"), m.length_m)?;
        self.fraction(&format!("{at}.down_fraction"), m.down_fraction)
    }
}

//! The upright stance q = 0 (every joint rotation the identity): the whole-body CoM over the
//! ground, and the sole centre placed under the nominal user's (assets/README.md, "The feet").

use crate::exo_lengths::SoleSize;
use crate::model_tree::{build, round_decimals, Item, ModelTree};
use crate::parameter_file::ParameterFile;
use crate::solids::Vec3;
use std::collections::HashMap;

/// The stance's total mass (kg), the CoM (x, y from the pelvis centre, z above the ground,
/// m) and the pelvis height (m). generate.py's `standing_summary`.
pub fn standing_summary(tree: &ModelTree) -> (f64, Vec3, f64) {
    let mut origin: HashMap<&str, Vec3> = HashMap::new();
    for item in &tree.items {
        if let Item::Joint(j) = item {
            let at = origin.get(j.parent.as_str()).copied().unwrap_or([0.0; 3]);
            origin.insert(&j.child, [at[0] + j.xyz[0], at[1] + j.xyz[1], at[2] + j.xyz[2]]);
        }
    }
    let ground = origin.get("l_sole").map_or(0.0, |o| o[2]);
    let mut total = 0.0;
    let mut first = [0.0; 3];
    for item in &tree.items {
        if let Item::Link(link) = item {
            let Some(ine) = link.inertial else { continue };
            let o = origin.get(link.name.as_str()).copied().unwrap_or([0.0; 3]);
            total += ine.mass;
            for k in 0..3 {
                first[k] += ine.mass * (o[k] + ine.com[k]);
            }
        }
    }
    let inv = 1.0 / total;
    let com = [inv * first[0], inv * first[1], inv * first[2]];
    (total, [com[0], com[1], com[2] - ground], -ground)
}

/// The sole centre's offset ahead of the ankle that puts it under the standing CoM of the
/// user `sole.centre_under_user`, iterated `centre_iterations` times to its fixed point (the
/// plate's own mass moves with it) and rounded to `centre_decimals`. generate.py's
/// `centred_sole_ahead`; the file is valid, so that user exists.
pub fn centred_sole_ahead(p: &ParameterFile) -> f64 {
    let rule = &p.sole;
    let Some(user) = p.users.table.iter().find(|u| u.stem == rule.centre_under_user) else {
        return 0.0;
    };
    let mut ahead = 0.0;
    for _ in 0..rule.centre_iterations {
        let sole = SoleSize { length: rule.length_m, width: rule.width_m, ahead };
        let (_, com, _) = standing_summary(&build(p, &user.stem, user.mass_kg, user.height_m, sole));
        ahead = com[0];
    }
    round_decimals(ahead, rule.centre_decimals)
}

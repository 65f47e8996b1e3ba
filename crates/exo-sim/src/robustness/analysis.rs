//! What the study's runs add up to: the ranges of operability (Table 3, Table 2), the baseline
//! comparison of Section VIII, the paper's conclusions checked one by one on our model, and
//! the `robustness.json` document (its fields: README.md, "Robustness study").

use serde::Serialize;
use serde_json::{json, Map, Value};

use super::cases::{Objectives, Test, TABLE1_USERS};
use super::{CaseRun, Study};
use crate::metrics::{Summary, JOINT_TOLERANCE_DEG};
use crate::scenario::MotionChoice;

/// A closed interval of chair heights, m.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Interval {
    /// Lowest, m.
    pub min: f64,
    /// Highest, m.
    pub max: f64,
}

/// Table 3's range of operability of one motion.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HeightRange {
    /// The heights tested (with the nominal), m.
    pub tested: Vec<f64>,
    /// The contiguous heights about the nominal whose joints stay within Table 7 (to
    /// [`JOINT_TOLERANCE_DEG`]); None if the nominal itself does not.
    pub by_joint_bounds: Option<Interval>,
    /// The contiguous heights about the nominal that succeed.
    pub by_success: Option<Interval>,
    /// Heights whose joints leave the bounds.
    pub joint_violations: Vec<f64>,
    /// Heights that fail the success rule.
    pub failures: Vec<f64>,
}

/// One run of the Section VIII comparison.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BaselineCell {
    /// Worst foot friction-cone excess, N (the paper's "force violation at the feet").
    pub feet_friction_n: f64,
    /// Worst foot torsion excess, N m.
    pub feet_torsion_nm: f64,
    /// Worst chair friction-cone excess, N.
    pub chair_friction_n: f64,
    /// Largest |torso pitch acceleration|, deg/s^2.
    pub max_abs_pitch_acc_deg_s2: f64,
    /// The success rule's verdict.
    pub success: bool,
    /// What failed.
    pub failures: Vec<String>,
}

/// Whether one of the paper's conclusions holds on our model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// It holds.
    Reproduced,
    /// It does not.
    NotReproduced,
    /// The study did not run the cases it needs (a reduced selection or one motion).
    NotTested,
}

/// One of the paper's conclusions and what our runs say.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Conclusion {
    /// Short key.
    pub key: &'static str,
    /// The paper's claim.
    pub claim: &'static str,
    /// Our verdict.
    pub verdict: Verdict,
    /// The figures it rests on.
    pub evidence: String,
}

fn height_key(h: f64) -> String {
    format!("{h:.2}")
}

/// Table 3's range for `motion` (the nominal case of Table 2 stands in for the nominal height).
pub fn chair_range(study: &Study, motion: MotionChoice) -> Option<HeightRange> {
    let mut points: Vec<(f64, &Summary)> =
        study.of(motion, Test::ChairHeight).map(|r| (r.summary.chair_height_m, &r.summary)).collect();
    if points.is_empty() {
        return None;
    }
    let nominal = study.case(motion, Test::Users, "nominal").map(|r| &r.summary);
    let nominal_h = nominal.map(|s| s.chair_height_m);
    if let (Some(s), Some(h)) = (nominal, nominal_h) {
        if !points.iter().any(|(x, _)| height_key(*x) == height_key(h)) {
            points.push((h, s));
        }
    }
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    let joints_ok = |s: &Summary| s.violations.joint_deg <= JOINT_TOLERANCE_DEG;
    let around = |ok: &dyn Fn(&Summary) -> bool| -> Option<Interval> {
        let centre = match nominal_h {
            Some(h) => points.iter().position(|(x, _)| height_key(*x) == height_key(h))?,
            None => points.iter().position(|(_, s)| ok(s))?,
        };
        if !ok(points[centre].1) {
            return None;
        }
        let (mut lo, mut hi) = (centre, centre);
        while lo > 0 && ok(points[lo - 1].1) {
            lo -= 1;
        }
        while hi + 1 < points.len() && ok(points[hi + 1].1) {
            hi += 1;
        }
        Some(Interval { min: points[lo].0, max: points[hi].0 })
    };
    Some(HeightRange {
        tested: points.iter().map(|p| p.0).collect(),
        by_joint_bounds: around(&joints_ok),
        by_success: around(&|s: &Summary| s.success),
        joint_violations: points.iter().filter(|p| !joints_ok(p.1)).map(|p| p.0).collect(),
        failures: points.iter().filter(|p| !p.1.success).map(|p| p.0).collect(),
    })
}

/// The Table 1 user masses (kg) that succeed and that fail for `motion`.
pub fn user_masses(study: &Study, motion: MotionChoice) -> (Vec<f64>, Vec<f64>) {
    let (mut ok, mut failed) = (Vec::new(), Vec::new());
    for (name, mass) in TABLE1_USERS {
        if let Some(r) = study.case(motion, Test::Users, name) {
            if r.summary.success {
                ok.push(mass)
            } else {
                failed.push(mass)
            }
        }
    }
    (ok, failed)
}

/// A run's Section VIII figures.
pub fn baseline_cell(s: &Summary) -> BaselineCell {
    BaselineCell {
        feet_friction_n: s.violations.friction_feet_n.max().max(0.0),
        feet_torsion_nm: s.violations.torsion_feet_nm.max(0.0),
        chair_friction_n: s.violations.friction_chair_n.max().max(0.0),
        max_abs_pitch_acc_deg_s2: s.max_pitch_acc_deg_s2.abs().max(s.min_pitch_acc_deg_s2.abs()),
        success: s.success,
        failures: s.failures.clone(),
    }
}

/// Section VIII's runs of `motion`: objectives (`lit1`, `lit2`, `ours` under the baseline,
/// `ours_su`) -> case -> cell.
pub fn baseline(study: &Study, motion: MotionChoice) -> Vec<(String, Vec<(String, BaselineCell)>)> {
    let mut out: Vec<(String, Vec<(String, BaselineCell)>)> = Vec::new();
    for r in study.of(motion, Test::Baseline) {
        let Some((objectives, case)) = r.case.key.split_once('/') else { continue };
        let cell = (case.to_string(), baseline_cell(&r.summary));
        match out.iter_mut().find(|(o, _)| o == objectives) {
            Some((_, cells)) => cells.push(cell),
            None => out.push((objectives.to_string(), vec![cell])),
        }
    }
    out
}

fn successes<'a>(runs: impl Iterator<Item = &'a CaseRun>) -> (usize, usize, Vec<String>) {
    let (mut ok, mut n, mut failed) = (0, 0, Vec::new());
    for r in runs {
        n += 1;
        if r.summary.success {
            ok += 1;
        } else {
            failed.push(r.case.key.clone());
        }
    }
    (ok, n, failed)
}

fn verdict(tested: bool, holds: bool) -> Verdict {
    match (tested, holds) {
        (false, _) => Verdict::NotTested,
        (true, true) => Verdict::Reproduced,
        (true, false) => Verdict::NotReproduced,
    }
}

/// The paper's conclusions (Sections VI-C, VII, VIII), each checked on the study's runs.
pub fn conclusions(study: &Study) -> Vec<Conclusion> {
    use MotionChoice::{ChairToCrouchToStand as Crouch, ChairToStand as C2s};
    let both = study.options.motions.contains(&C2s) && study.options.motions.contains(&Crouch);
    let full = study.options.selection == super::cases::Selection::Full;
    let mut out = Vec::new();

    // Table 2: weight variations.
    let (c_ok, c_fail) = user_masses(study, C2s);
    let (k_ok, k_fail) = user_masses(study, Crouch);
    out.push(Conclusion {
        key: "users",
        claim: "Both motions handle weight variations equally: the same users fail (the paper: only the \
                lightest, User 1, 54 kg; Section VII-B)",
        verdict: verdict(both && full, c_fail == k_fail),
        evidence: format!(
            "users that succeed (kg): chair-to-stand {c_ok:?}, crouch {k_ok:?}; that fail: {c_fail:?}, {k_fail:?}"
        ),
    });

    // Table 3: chair heights.
    let width = |m| {
        chair_range(study, m).map(|r| {
            let n = r.tested.len() - r.failures.len();
            (n, r.by_success, r.by_joint_bounds)
        })
    };
    let (wc, wk) = (width(C2s), width(Crouch));
    let holds = matches!((&wc, &wk), (Some(a), Some(b)) if a.0 > b.0);
    out.push(Conclusion {
        key: "chair_height",
        claim: "Chair-to-stand handles chair-height variations better than chair-to-crouch-to-stand \
                (joint bounds: 0.49-0.75 m against 0.45-0.67 m; Section VII-C)",
        verdict: verdict(both && full, holds),
        evidence: format!(
            "heights that succeed: chair-to-stand {}, crouch {}; range by success {}, {}; by joint bounds {}, {}",
            wc.as_ref().map_or(0, |w| w.0),
            wk.as_ref().map_or(0, |w| w.0),
            interval(wc.as_ref().and_then(|w| w.1)),
            interval(wk.as_ref().and_then(|w| w.1)),
            interval(wc.as_ref().and_then(|w| w.2)),
            interval(wk.as_ref().and_then(|w| w.2)),
        ),
    });

    // Table 4: zero user force.
    let zero: Vec<(&str, bool)> = [C2s, Crouch]
        .iter()
        .filter_map(|&m| study.case(m, Test::ZeroUserForce, "zero").map(|r| (m.name(), r.summary.success)))
        .collect();
    out.push(Conclusion {
        key: "zero_user_force",
        claim: "Both motions stand up with zero user force although the controller expects it (Section VII-D)",
        verdict: verdict(zero.len() == 2, zero.iter().all(|z| z.1)),
        evidence: zero
            .iter()
            .map(|(m, ok)| format!("{m}: {}", if *ok { "success" } else { "failed" }))
            .collect::<Vec<_>>()
            .join(", "),
    });

    // Table 5: spasticity.
    let (sc, nc, fc) = successes(study.of(C2s, Test::Spasticity));
    let (sk, nk, fk) = successes(study.of(Crouch, Test::Spasticity));
    out.push(Conclusion {
        key: "spasticity",
        claim: "Chair-to-crouch-to-stand handles knee spasticity better: chair-to-stand fails the left and \
                both-knee cases on foot slip (Section VII-E)",
        verdict: verdict(both && full, sk > sc),
        evidence: format!("successes: chair-to-stand {sc}/{nc} (failed {fc:?}), crouch {sk}/{nk} (failed {fk:?})"),
    });

    // Table 6: torque asymmetry, without the all-motor case.
    let partial = |m| study.of(m, Test::TorqueDeficiency).filter(|r| r.case.key != "right");
    let (tc, ntc, ftc) = successes(partial(C2s));
    let (tk, ntk, ftk) = successes(partial(Crouch));
    out.push(Conclusion {
        key: "torque_deficiency",
        claim: "Chair-to-crouch-to-stand handles torque asymmetry better (the knee and knee-hip cases; \
                chair-to-stand slips a foot with the knee deficiency; Section VII-F)",
        verdict: verdict(both && full, tk > tc),
        evidence: format!(
            "successes without the all-right-motors case: chair-to-stand {tc}/{ntc} (failed {ftc:?}), \
             crouch {tk}/{ntk} (failed {ftk:?})"
        ),
    });

    // Section VIII, chair-to-stand (the paper's): contacts at 0.62 m, pitch over the cases, users.
    let cell = |key: &str| study.case(C2s, Test::Baseline, key).map(|r| baseline_cell(&r.summary));
    let contact = |c: &BaselineCell| c.feet_friction_n.max(c.feet_torsion_nm).max(c.chair_friction_n);
    let at = |o: &str| cell(&format!("{o}/0.62")).map(|c| contact(&c));
    let (l1, l2, ours, su) = (at("lit1"), at("lit2"), at("ours"), at("ours_su"));
    let tested = l1.is_some() && l2.is_some() && ours.is_some() && su.is_some();
    let v = |x: Option<f64>| x.unwrap_or(f64::NAN);
    let su_feet = cell("ours_su/0.62").map_or(f64::NAN, |c| c.feet_friction_n.max(c.feet_torsion_nm));
    out.push(Conclusion {
        key: "baseline_contacts",
        claim: "Under the baseline controller our objectives violate the contacts less than the literature's \
                at a 0.62 m chair (paper: feet 134 N, 174 N against 8 N), and not at all at the feet under SU \
                (Section VIII)",
        verdict: verdict(tested, v(ours) < v(l1).min(v(l2)) && su_feet <= 1e-3),
        evidence: format!(
            "chair-to-stand at 0.62 m, worst contact excess (feet friction, feet torsion or chair friction, N or \
             N m): lit1 {:.1}, lit2 {:.1}, ours (baseline) {:.1}, ours (SU) {:.1} with {:.3} at the feet",
            v(l1),
            v(l2),
            v(ours),
            v(su),
            su_feet
        ),
    });
    let cases = ["0.60", "0.62", "user1", "user2", "user3"];
    let median_pitch = |o: &str| {
        let mut p: Vec<f64> =
            cases.iter().filter_map(|k| cell(&format!("{o}/{k}"))).map(|c| c.max_abs_pitch_acc_deg_s2).collect();
        p.sort_by(f64::total_cmp);
        (p.len() == cases.len()).then(|| p[p.len() / 2])
    };
    let (p1, p2, po) = (median_pitch("lit1"), median_pitch("lit2"), median_pitch("ours"));
    out.push(Conclusion {
        key: "baseline_pitch",
        claim: "Under the same baseline controller our objectives give a lower torso pitch acceleration than \
                the literature's (Section VIII)",
        verdict: verdict(full && p1.is_some() && p2.is_some() && po.is_some(), v(po) < v(p1).min(v(p2))),
        evidence: format!(
            "chair-to-stand, median over 0.60 m, 0.62 m and Users 1-3 of the largest |pitch acceleration| \
             (deg/s²): lit1 {:.0}, lit2 {:.0}, ours (baseline) {:.0}",
            v(p1),
            v(p2),
            v(po)
        ),
    });
    let users = ["user1", "user2", "user3"];
    let succeeded = |o: &str| {
        users.iter().filter(|u| cell(&format!("{o}/{u}")).is_some_and(|c| c.success)).copied().collect::<Vec<_>>()
    };
    let (s1, s2, su_users) = (succeeded("lit1"), succeeded("lit2"), succeeded("ours_su"));
    out.push(Conclusion {
        key: "baseline_users",
        claim: "The literature's objectives stand none of Users 1-3 up; ours do stand some (paper: User 3) \
                (Section VIII)",
        verdict: verdict(full, s1.is_empty() && s2.is_empty() && !su_users.is_empty()),
        evidence: format!(
            "chair-to-stand, users that succeed: lit1 {s1:?}, lit2 {s2:?}, ours (baseline) {:?}, ours (SU) {su_users:?}",
            succeeded("ours")
        ),
    });

    // Section VI-C.
    let st: Vec<(&str, f64)> = study.stability.iter().map(|(m, s)| (m.name(), s.max_real_part)).collect();
    out.push(Conclusion {
        key: "stability",
        claim: "SP's equilibrium is locally exponentially stable for both motions: every eigenvalue of the \
                linearisation has a negative real part (Section VI-C)",
        verdict: verdict(st.len() == 2, st.iter().all(|s| s.1 < 0.0)),
        evidence: st.iter().map(|(m, r)| format!("{m}: max real part {r:.3}")).collect::<Vec<_>>().join(", "),
    });
    out
}

/// `0.49-0.75 m` or `none`.
pub fn interval(i: Option<Interval>) -> String {
    i.map_or("none".into(), |i| format!("{:.2}-{:.2} m", i.min, i.max))
}

/// The `robustness.json` document (fields: README.md, "Robustness study").
pub fn json(study: &Study) -> Value {
    let mut runs = Map::new();
    for test in Test::ALL {
        let mut by_motion = Map::new();
        for &m in &study.options.motions {
            let cases: Map<String, Value> = study
                .of(m, test)
                .map(|r| (r.case.key.clone(), serde_json::to_value(&r.summary).unwrap_or(Value::Null)))
                .collect();
            if !cases.is_empty() {
                by_motion.insert(m.name().into(), Value::Object(cases));
            }
        }
        runs.insert(test.key().into(), Value::Object(by_motion));
    }
    let mut ranges = Map::new();
    let mut baselines = Map::new();
    let mut stability = Map::new();
    for &m in &study.options.motions {
        let (ok, failed) = user_masses(study, m);
        ranges.insert(
            m.name().into(),
            json!({
                "chair_height_m": chair_range(study, m),
                "user_mass_kg": { "succeed": ok, "fail": failed },
            }),
        );
        let b: Map<String, Value> = baseline(study, m)
            .into_iter()
            .map(|(o, cells)| {
                let cells: Map<String, Value> =
                    cells.into_iter().map(|(k, c)| (k, serde_json::to_value(c).unwrap_or(Value::Null))).collect();
                (o, Value::Object(cells))
            })
            .collect();
        baselines.insert(m.name().into(), Value::Object(b));
        if let Some(s) = study.stability.get(&m) {
            stability.insert(m.name().into(), serde_json::to_value(s).unwrap_or(Value::Null));
        }
    }
    json!({
        "study": {
            "selection": format!("{:?}", study.options.selection).to_lowercase(),
            "motions": study.options.motions.iter().map(|m| m.name()).collect::<Vec<_>>(),
            "cases": study.runs.len(),
            "simulated_runs": study.simulated,
            "threads": study.threads,
            "wall_s": study.wall_s,
            "objectives": [Objectives::Lit1.key(), Objectives::Lit2.key(), Objectives::Ours.key()],
        },
        "runs": runs,
        "ranges": ranges,
        "baseline": baselines,
        "stability": stability,
        "conclusions": conclusions(study),
    })
}

//! How the report splits a campaign's runs: the cells of chair height x user mass, and each
//! factor's bins. The tables of `REPORT.md` and its plots read the same bins.

use super::Row;

/// The chair-height step of the success map, m.
pub const CHAIR_STEP: f64 = 0.05;
/// The user-mass step of the success map, kg.
pub const MASS_STEP: f64 = 10.0;
/// Bins of a numeric factor with many values.
const FACTOR_BINS: usize = 5;
/// A factor with at most this many distinct values gets a bin for each.
const MAX_DISTINCT: usize = 6;
/// A factor whose least value holds this share of the runs (a fault off in most runs) gets a
/// bin of its own for that value.
const OFF_SHARE: f64 = 0.25;

/// A numeric factor: its name and its value in a row (NaN where the row has none).
pub type Number = (&'static str, fn(&Row) -> f64);
/// A word factor: its name and its value in a row.
pub type Word = (&'static str, fn(&Row) -> String);

/// The numeric factors the report splits by.
pub const NUMBERS: [Number; 10] = [
    ("user_mass_kg", |r| r.case.user_mass_kg),
    ("user_height_m", |r| r.case.user_height_m),
    ("chair_height_m", |r| r.case.chair_height_m),
    ("user_force_scale", |r| r.case.user_force_scale),
    ("spasticity_nm", |r| r.case.spasticity_nm),
    ("torque_deficiency", |r| r.case.torque_deficiency),
    ("imu_noise_deg", |r| r.case.imu_noise_deg),
    ("latency_ticks", |r| f64::from(r.case.latency_ticks)),
    ("mu_feet", |r| r.case.mu_feet.unwrap_or(f64::NAN)),
    ("mu_chair", |r| r.case.mu_chair.unwrap_or(f64::NAN)),
];

/// The word factors the report splits by.
pub const WORDS: [Word; 2] =
    [("plan.controller_user", |r| controller_user(r).to_string()), ("plant", |r| r.case.plant.clone())];

/// The library user a run's controller was fitted to (its summary's `plan.controller_user`).
pub fn controller_user(row: &Row) -> &str {
    row.metrics.get("plan.controller_user").and_then(|v| v.as_str()).unwrap_or("-")
}

/// One bin of a factor: its label and its runs.
#[derive(Debug, Clone)]
pub struct Bin<'a> {
    /// What values it holds (`0.45-0.51`, `= 0`, `ideal`).
    pub label: String,
    /// Its runs.
    pub rows: Vec<&'a Row>,
}

/// Every factor's bins, in the report's order: (factor, bins); a factor no run has is left out.
pub fn factor_bins(rows: &[Row]) -> Vec<(&'static str, Vec<Bin<'_>>)> {
    let mut out: Vec<(&'static str, Vec<Bin<'_>>)> = NUMBERS
        .iter()
        .map(|(name, value)| (*name, number_bins(rows, *value)))
        .filter(|(_, bins)| !bins.is_empty())
        .collect();
    for (name, value) in WORDS {
        let mut words: Vec<String> = rows.iter().map(value).collect();
        words.sort();
        words.dedup();
        let bins = words
            .into_iter()
            .map(|w| Bin { rows: rows.iter().filter(|r| value(r) == w).collect(), label: w })
            .collect::<Vec<_>>();
        if !bins.is_empty() {
            out.push((name, bins));
        }
    }
    out
}

/// The bins of a numeric factor: a bin a value where it takes few; else its least value alone
/// where that holds [`OFF_SHARE`] of the runs, and equal-width bins over the rest.
fn number_bins(rows: &[Row], value: fn(&Row) -> f64) -> Vec<Bin<'_>> {
    let known: Vec<&Row> = rows.iter().filter(|r| value(r).is_finite()).collect();
    let mut xs: Vec<f64> = known.iter().map(|r| value(r)).collect();
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    if xs.len() <= MAX_DISTINCT {
        return xs
            .iter()
            .map(|&x| Bin { label: format!("{x}"), rows: known.iter().copied().filter(|r| value(r) == x).collect() })
            .collect();
    }
    let least = xs[0];
    let (off, rest): (Vec<&Row>, Vec<&Row>) = known.iter().copied().partition(|r| value(r) == least);
    let mut bins = Vec::new();
    let rest = if off.len() as f64 >= OFF_SHARE * known.len() as f64 {
        bins.push(Bin { label: format!("= {least}"), rows: off });
        rest
    } else {
        known
    };
    let (lo, hi) =
        rest.iter().map(|r| value(r)).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
    let width = (hi - lo) / FACTOR_BINS as f64;
    let digits = decimals(width);
    for i in 0..FACTOR_BINS {
        let (a, b) = (lo + width * i as f64, lo + width * (i + 1) as f64);
        let rows = rest.iter().copied().filter(|r| bin_of(value(r), lo, width, FACTOR_BINS) == Some(i)).collect();
        bins.push(Bin { label: format!("{a:.digits$}–{b:.digits$}"), rows });
    }
    bins
}

/// Decimals that tell bins of `width` apart (two significant digits of the width).
fn decimals(width: f64) -> usize {
    if width.is_finite() && width > 0.0 {
        (1.0 - width.log10().floor()).clamp(0.0, 6.0) as usize
    } else {
        3
    }
}

/// The bin of `x` among `n` bins of `width` from `lo` (the last one closed).
fn bin_of(x: f64, lo: f64, width: f64, n: usize) -> Option<usize> {
    if width.is_nan() || width <= 0.0 {
        return (x == lo).then_some(0);
    }
    let i = ((x - lo) / width).floor();
    if i < 0.0 {
        None
    } else {
        Some((i as usize).min(n - 1)).filter(|_| x <= lo + width * n as f64)
    }
}

/// The success map's grid: the edges of its chair-height and user-mass bins (multiples of
/// [`CHAIR_STEP`] and [`MASS_STEP`] around the runs' values), and each cell's (successes,
/// runs), by chair bin then mass bin.
#[derive(Debug, Clone, PartialEq)]
pub struct SuccessMap {
    /// Chair-height bin edges, m.
    pub chair_edges: Vec<f64>,
    /// User-mass bin edges, kg.
    pub mass_edges: Vec<f64>,
    /// (successes, runs) of each cell: `cells[chair][mass]`.
    pub cells: Vec<Vec<(usize, usize)>>,
}

impl SuccessMap {
    /// The map of `rows`; `success` names the outcome counted.
    pub fn of(rows: &[Row], success: &str) -> SuccessMap {
        let chair_edges = edges(rows.iter().map(|r| r.case.chair_height_m), CHAIR_STEP);
        let mass_edges = edges(rows.iter().map(|r| r.case.user_mass_kg), MASS_STEP);
        let mut cells = vec![vec![(0, 0); mass_edges.len().saturating_sub(1)]; chair_edges.len().saturating_sub(1)];
        for r in rows {
            let c = bin_of(r.case.chair_height_m, chair_edges[0], CHAIR_STEP, cells.len());
            let m = bin_of(r.case.user_mass_kg, mass_edges[0], MASS_STEP, mass_edges.len() - 1);
            if let (Some(c), Some(m)) = (c, m) {
                let cell = &mut cells[c][m];
                cell.0 += usize::from(r.outcome == success);
                cell.1 += 1;
            }
        }
        SuccessMap { chair_edges, mass_edges, cells }
    }
}

/// Edges at multiples of `step` from below the least of `xs` to above the largest (one bin where
/// there are no values).
fn edges(xs: impl Iterator<Item = f64>, step: f64) -> Vec<f64> {
    let (lo, hi) =
        xs.filter(|x| x.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
    if lo > hi {
        return vec![0.0, step];
    }
    // Rounded to the step's grid, so 0.45 stays an edge despite its binary value.
    let first = (lo / step + 1e-9).floor();
    let last = ((hi / step - 1e-9).ceil()).max(first + 1.0);
    (first as i64..=last as i64).map(|k| k as f64 * step).collect()
}

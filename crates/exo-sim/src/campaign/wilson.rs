//! The Wilson score interval of a success rate (Wilson 1927): unlike the normal
//! approximation it stays inside [0, 1] and is honest at rates near 1, where a device's
//! success rate lives.

/// z of a two-sided 95 % interval.
pub const Z95: f64 = 1.959_963_984_540_054;

/// The interval (low, high) of `successes` out of `runs` at the normal quantile `z`
/// (`None` without runs).
pub fn wilson(successes: u64, runs: u64, z: f64) -> Option<(f64, f64)> {
    if runs == 0 || successes > runs {
        return None;
    }
    let n = runs as f64;
    let p = successes as f64 / n;
    let z2 = z * z;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = z / (1.0 + z2 / n) * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    Some(((centre - half).max(0.0), (centre + half).min(1.0)))
}

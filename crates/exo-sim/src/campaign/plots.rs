//! The PNGs of a campaign's `REPORT.md`: success over chair height x user mass (a binned map,
//! each cell coloured by its success rate and labelled with it and its count), and the failure
//! modes by factor (for each factor, the outcome shares stacked over its bins). Both read the
//! bins of the report's tables ([`super::bins`]). Drawn only where a font is found (as the
//! run's plots, [`crate::outputs::plots`]).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::bins::{factor_bins, Bin, SuccessMap};
use super::{Outcome, Row};
use crate::outputs::plots::{color, font_registered, GREY};

/// The success map's file name.
pub const SUCCESS_MAP_PNG: &str = "success_map.png";
/// The failure modes' file name.
pub const FAILURE_MODES_PNG: &str = "failure_modes.png";
/// Panels a row of the failure modes' grid.
const COLUMNS: usize = 3;

/// The report's PNGs, by file name in its directory (`None`: not drawn).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Plots {
    /// Success over chair height x user mass.
    pub success_map: Option<String>,
    /// The outcome shares over each factor's bins.
    pub failure_modes: Option<String>,
}

/// Draws both PNGs of `rows` into `dir` (none without a font or without runs).
pub fn draw(dir: &Path, rows: &[Row]) -> std::io::Result<Plots> {
    if !font_registered() || rows.is_empty() {
        return Ok(Plots::default());
    }
    let err = |name: &'static str| move |e: String| std::io::Error::other(format!("{}: {e}", dir.join(name).display()));
    success_map(&dir.join(SUCCESS_MAP_PNG), rows).map_err(err(SUCCESS_MAP_PNG))?;
    failure_modes(&dir.join(FAILURE_MODES_PNG), rows).map_err(err(FAILURE_MODES_PNG))?;
    Ok(Plots { success_map: Some(SUCCESS_MAP_PNG.into()), failure_modes: Some(FAILURE_MODES_PNG.into()) })
}

/// An outcome's colour, each its own: success green, fell red, error grey, the others series
/// colours.
pub fn outcome_color(o: Outcome) -> RGBColor {
    match o {
        Outcome::Success => RGBColor(44, 160, 44),
        Outcome::Stood => color(1),
        Outcome::AbortedSeated => color(4),
        Outcome::AbortedStanding => color(5),
        Outcome::Fell => RGBColor(214, 39, 40),
        Outcome::Unfinished => color(0),
        Outcome::Error => GREY,
    }
}

/// A success rate's colour: red (0) through yellow (0.5) to green (1).
fn rate_color(rate: f64) -> RGBColor {
    let lerp = |a: u8, b: u8, t: f64| (f64::from(a) + (f64::from(b) - f64::from(a)) * t).round() as u8;
    let (from, to, t) = if rate < 0.5 {
        ((214, 39, 40), (255, 221, 87), rate / 0.5)
    } else {
        ((255, 221, 87), (44, 160, 44), (rate - 0.5) / 0.5)
    };
    RGBColor(lerp(from.0, to.0, t), lerp(from.1, to.1, t), lerp(from.2, to.2, t))
}

fn success_map(path: &Path, rows: &[Row]) -> Result<(), String> {
    let map = SuccessMap::of(rows, Outcome::Success.name());
    let root = BitMapBackend::new(path, (900, 700)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let (m0, m1) = (map.mass_edges[0], map.mass_edges[map.mass_edges.len() - 1]);
    let (c0, c1) = (map.chair_edges[0], map.chair_edges[map.chair_edges.len() - 1]);
    let mut chart = ChartBuilder::on(&root)
        .caption("Success by chair height and user mass (rate, successes/runs)", ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(m0..m1, c0..c1)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("user mass (kg)")
        .y_desc("chair height (m)")
        .label_style(("sans-serif", 15))
        .x_labels(map.mass_edges.len())
        .y_labels(map.chair_edges.len())
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_label_formatter(&|v| format!("{v:.2}"))
        .draw()
        .map_err(|e| e.to_string())?;
    for (c, cells) in map.cells.iter().enumerate() {
        for (m, &(ok, n)) in cells.iter().enumerate() {
            let (x0, x1) = (map.mass_edges[m], map.mass_edges[m + 1]);
            let (y0, y1) = (map.chair_edges[c], map.chair_edges[c + 1]);
            let fill = if n == 0 { RGBColor(245, 245, 245) } else { rate_color(ok as f64 / n as f64) };
            chart.draw_series([Rectangle::new([(x0, y0), (x1, y1)], fill.filled())]).map_err(|e| e.to_string())?;
            chart
                .draw_series([Rectangle::new([(x0, y0), (x1, y1)], WHITE.stroke_width(2))])
                .map_err(|e| e.to_string())?;
            let label = if n == 0 { "no runs".to_string() } else { format!("{:.0} %", 100.0 * ok as f64 / n as f64) };
            let centre = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
            let style = ("sans-serif", 16).into_font().color(&BLACK).pos(Pos::new(HPos::Center, VPos::Bottom));
            chart.draw_series([Text::new(label, centre, style)]).map_err(|e| e.to_string())?;
            if n > 0 {
                let style = ("sans-serif", 15).into_font().color(&BLACK).pos(Pos::new(HPos::Center, VPos::Top));
                chart.draw_series([Text::new(format!("{ok}/{n}"), centre, style)]).map_err(|e| e.to_string())?;
            }
        }
    }
    root.present().map_err(|e| e.to_string())
}

fn failure_modes(path: &Path, rows: &[Row]) -> Result<(), String> {
    let factors = factor_bins(rows);
    let grid_rows = factors.len().div_ceil(COLUMNS).max(1);
    let root = BitMapBackend::new(path, (1350, 60 + 300 * grid_rows as u32)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let root = root
        .titled("Outcomes by factor: the share of each outcome in each bin (its runs on top)", ("sans-serif", 20))
        .map_err(|e| e.to_string())?;
    let (legend, panels) = root.split_vertically(30);
    let mut x = 10;
    for o in Outcome::ALL {
        legend.draw(&Rectangle::new([(x, 8), (x + 16, 24)], outcome_color(o).filled())).map_err(|e| e.to_string())?;
        legend.draw(&Text::new(o.name(), (x + 22, 8), ("sans-serif", 15))).map_err(|e| e.to_string())?;
        x += 40 + 9 * o.name().len() as i32;
    }
    for (panel, (name, bins)) in panels.split_evenly((grid_rows, COLUMNS)).iter().zip(&factors) {
        stacked(panel, name, bins)?;
    }
    root.present().map_err(|e| e.to_string())
}

/// One factor's panel: a bar a bin, its outcome shares stacked, its count under it.
fn stacked<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, name: &str, bins: &[Bin]) -> Result<(), String> {
    let msg = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let n = bins.len() as f64;
    let mut chart = ChartBuilder::on(area)
        .caption(name, ("sans-serif", 15))
        .margin(6)
        .x_label_area_size(48)
        .y_label_area_size(40)
        .build_cartesian_2d(-0.5..n - 0.5, 0.0..1.08)
        .map_err(msg)?;
    let label = |v: &f64| {
        let i = v.round();
        if (v - i).abs() > 1e-6 || i < 0.0 || i >= n {
            return String::new();
        }
        bins[i as usize].label.clone()
    };
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(bins.len())
        .x_label_formatter(&label)
        .y_labels(5)
        .y_label_formatter(&|v| format!("{:.0}%", 100.0 * v))
        .label_style(("sans-serif", 11))
        .draw()
        .map_err(msg)?;
    for (i, bin) in bins.iter().enumerate() {
        let total = bin.rows.len();
        let count = Text::new(
            format!("{total}"),
            (i as f64, 1.01),
            ("sans-serif", 11).into_font().color(&BLACK).pos(Pos::new(HPos::Center, VPos::Bottom)),
        );
        chart.draw_series([count]).map_err(msg)?;
        if total == 0 {
            continue;
        }
        let mut base = 0.0;
        for o in Outcome::ALL {
            let share = bin.rows.iter().filter(|r| r.outcome == o.name()).count() as f64 / total as f64;
            if share > 0.0 {
                let x = i as f64;
                let bar = Rectangle::new([(x - 0.38, base), (x + 0.38, base + share)], outcome_color(o).filled());
                chart.draw_series([bar]).map_err(msg)?;
                base += share;
            }
        }
    }
    Ok(())
}

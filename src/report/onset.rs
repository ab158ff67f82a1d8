//! The report of an onset map: `onset.svg` (Fig. 3's plane with the base map's chaotic
//! points faint, the Melnikov curve, each column's bracket of gamma_f as a bar per
//! partition, and gamma_a), the tables of [`super::onset_findings`], and each column's
//! basins by well.

use super::chart::{px, Mark};
use super::onset_findings::{markdown, onset_csv, values_csv, OnsetFindings};
use super::plane::{Plane, STICK_SLIP};
use crate::experiment::basin::{BasinPart, Partition};
use crate::experiment::onset::{self, Bracket};
use crate::experiment::{Figure, Kind};
use crate::manifest::basin::BasinConfig;
use crate::record::schema::PointMsg;
use std::fmt::Write;

/// The wells' bar and the attractors' bar, and the faint chaotic points of the map.
const WELL_BAR: &str = "#e6550d";
const ATTRACTOR_BAR: &str = "#1f77b4";
const FAINT: &str = "#c9d3f2";

/// How far a partition's bar sits from its column, in pixels.
const OFFSET: f64 = 5.0;

/// An open triangle at `(x, y)` pointing up (`up`) or down: the onset lies beyond the scan.
fn beyond(p: &mut Plane, x: f64, y: f64, up: bool, colour: &str) {
    let s = if up { -1.0 } else { 1.0 };
    let _ = writeln!(
        p.out(),
        r#"<path d="M{} {} L{} {} L{} {} Z" fill="white" stroke="{colour}" stroke-width="1.5"/>"#,
        px(x),
        px(y + s * 10.0),
        px(x - 4.5),
        px(y + s * 2.0),
        px(x + 4.5),
        px(y + s * 2.0)
    );
}

fn bar(p: &mut Plane, v: f64, b: &Bracket, dx: f64, colour: &str, bottom: f64, top: f64) {
    let x = p.sx(v) + dx;
    match b.onset.as_str() {
        onset::BRACKET => {
            let (low, high) = (p.sy(b.gamma_f_low), p.sy(b.gamma_f_high));
            let _ = writeln!(
                p.out(),
                r#"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{colour}" stroke-width="4"/>"#,
                px(x),
                px(low),
                px(x),
                px(high)
            );
        }
        onset::BELOW_RANGE => {
            let y = p.sy(bottom);
            beyond(p, x, y, false, colour);
        }
        _ => {
            let y = p.sy(top);
            beyond(p, x, y, true, colour);
        }
    }
}

/// `onset.svg`.
pub fn svg(
    fig: &Figure<impl Kind>,
    c: &BasinConfig,
    f: &OnsetFindings,
    map: Option<&[PointMsg]>,
) -> String {
    let o_cfg = c.onset.as_ref().expect("an onset map");
    let m = &c.dynamics.model;
    let cusp = crate::melnikov::cusp(m);
    let vmax = (1.1 * cusp * 10.0).ceil() / 10.0;
    let top_gamma = f
        .columns
        .iter()
        .map(|col| o_cfg.ratio.max * col.gamma_c)
        .fold(0.0, f64::max);
    let gmax = (1.15 * top_gamma * 10.0).ceil() / 10.0;
    let (w, plot_h) = (760.0, 600.0);
    let subtitle = format!(
        "{} columns x {} values from {} to {} γc; bars: the bracket [last smooth, first fractal] of γf by both witnesses",
        f.columns.len(),
        o_cfg.ratio.n,
        o_cfg.ratio.min,
        o_cfg.ratio.max
    );
    let mut p = Plane::at(
        0.0,
        0.0,
        "onset",
        (w, plot_h),
        (vmax, gmax),
        &fig.title,
        &subtitle,
    );
    if let Some(points) = map {
        p.dots(points.iter().filter(|q| q.chaotic), FAINT, 1.6);
    }
    p.melnikov(m);
    // Every scanned value, as a small grey tick.
    let _ = writeln!(p.out(), r##"<g stroke="#888" stroke-width="1">"##);
    for col in &f.columns {
        for &g in &col.gamma {
            let (x, y) = (p.sx(col.v_star), p.sy(g));
            let _ = writeln!(
                p.out(),
                r#"<line x1="{}" y1="{}" x2="{}" y2="{}"/>"#,
                px(x - 2.0),
                px(y),
                px(x + 2.0),
                px(y)
            );
        }
    }
    let _ = writeln!(p.out(), "</g>");
    for col in &f.columns {
        let (bottom, top) = (
            col.gamma.first().copied().unwrap_or(0.0),
            col.gamma.last().copied().unwrap_or(0.0),
        );
        bar(
            &mut p, col.v_star, &col.wells, -OFFSET, WELL_BAR, bottom, top,
        );
        bar(
            &mut p,
            col.v_star,
            &col.attractors,
            OFFSET,
            ATTRACTOR_BAR,
            bottom,
            top,
        );
        if col.aperiodic {
            let (x, y) = (p.sx(col.v_star), p.sy(col.gamma_a));
            let _ = writeln!(p.out(), "{}", Mark::Diamond("black").draw(x, y));
        }
    }
    p.page(&legend(map.is_some()))
}

/// The legend's entries (the page adds the Melnikov curve's); `backdrop` says whether the
/// base map's points are drawn.
fn legend(backdrop: bool) -> Vec<(Mark<'static>, String)> {
    let backdrop = if backdrop {
        (
            Mark::Dot(FAINT),
            "the base map's chaotic points (wandering trajectories), faint",
        )
    } else {
        (
            Mark::Dot(STICK_SLIP),
            "the base map's record is not there: run the base manifest to see its chaotic points",
        )
    };
    [
        (Mark::Line(WELL_BAR, 4.0), "well partition: γf bracket (open triangle up: no onset in the scan; down: fractal from its first value)"),
        (Mark::Line(ATTRACTOR_BAR, 4.0), "attractor partition: γf bracket"),
        (Mark::Diamond("black"), "γa: the first aperiodic attractor of the column"),
        (Mark::Line("#888", 1.0), "the scanned values of γ"),
        backdrop,
    ]
    .into_iter()
    .map(|(m, s)| (m, s.to_string()))
    .collect()
}

/// Each column's value drawn in `wells.svg`: its first well-fractal value, or its last.
pub fn drawn_values(c: &BasinConfig, parts: &[BasinPart]) -> Vec<BasinPart> {
    let n = c.onset.as_ref().map_or(1, |o| o.ratio.n);
    parts
        .chunks(n)
        .filter_map(|column| {
            column
                .iter()
                .find(|b| onset::fractal(b, Partition::Wells))
                .or(column.last())
                .cloned()
        })
        .collect()
}

/// The files of an onset map's report; `map` is the base map's points, when its verified
/// record is there.
pub fn render(
    fig: &Figure<impl Kind>,
    c: &BasinConfig,
    parts: &[BasinPart],
    key: &str,
    map: Option<&[PointMsg]>,
) -> Vec<(String, Vec<u8>)> {
    let f = OnsetFindings::of(c, parts);
    let drawn = drawn_values(c, parts);
    vec![
        ("onset.svg".into(), svg(fig, c, &f, map).into_bytes()),
        ("onset.csv".into(), onset_csv(&f)),
        ("onset_values.csv".into(), values_csv(c, parts)),
        (
            "uncertainty.csv".into(),
            super::basin_findings::uncertainty_csv(parts),
        ),
        ("attractors.csv".into(), super::basin::attractors_csv(parts)),
        (
            "wells.svg".into(),
            super::basin::basins_svg(fig, c, &drawn, Partition::Wells).into_bytes(),
        ),
        (
            "report.md".into(),
            markdown(fig, c, parts, key).into_bytes(),
        ),
    ]
}

//! The period of every map point: `period.svg` (the plane coloured by period, with the
//! Melnikov curve) and the report's section (points per period, and how the periods sit
//! against the wandering verdict).

use super::chart::Mark;
use super::plane::Plane;
use crate::classify::Class;
use crate::record::schema::PointMsg;
use crate::record::Recorded;
use std::collections::BTreeMap;
use std::fmt::Write;

/// The figure's file name.
pub const SVG: &str = "period.svg";

/// Colours by period, 1 to 8; aperiodic points are dark, points that are neither regular
/// nor chaotic are left blank.
const COLOURS: [&str; 8] = [
    "#c6dbef", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf", "#bcbd22",
];
const APERIODIC: &str = "#222222";

fn valid(p: &PointMsg) -> bool {
    matches!(p.class, Class::Regular | Class::Chaotic)
}

fn label(period: u64) -> String {
    match period {
        0 => "aperiodic".into(),
        1 => "period 1".into(),
        p => format!("period {p}"),
    }
}

/// Points per period (valid points only), in period order with aperiodic last.
fn counts(points: &[PointMsg]) -> Vec<(u64, usize, usize)> {
    let mut by: BTreeMap<u64, (usize, usize)> = BTreeMap::new();
    for p in points.iter().filter(|p| valid(p)) {
        let e = by
            .entry(if p.period == 0 { u64::MAX } else { p.period })
            .or_default();
        if p.chaotic {
            e.1 += 1;
        } else {
            e.0 += 1;
        }
    }
    by.into_iter()
        .map(|(k, (r, c))| (if k == u64::MAX { 0 } else { k }, r, c))
        .collect()
}

/// `period.svg`.
pub fn svg(title: &str, rec: &Recorded) -> String {
    let cfg = &rec.config;
    let g = cfg.grid();
    let subtitle = format!(
        "period of each point's attractor from its Poincaré section (p <= {}, within {} of the amplitude)",
        cfg.period.p_max, cfg.period.tolerance
    );
    let mut p = Plane::new(
        760.0,
        640.0,
        g.v_star.max,
        g.gamma.max,
        &format!("{title}: period"),
        &subtitle,
    );
    let cell = (
        g.v_star.max / g.v_star.n as f64,
        g.gamma.max / g.gamma.n as f64,
    );
    let mut legend = Vec::new();
    for (period, regular, chaotic) in counts(&rec.points) {
        let fill = match period {
            0 => APERIODIC,
            k => COLOURS[(k as usize - 1) % COLOURS.len()],
        };
        p.cells(
            rec.points.iter().filter(|q| valid(q) && q.period == period),
            fill,
            cell,
        );
        legend.push((
            Mark::Square(fill),
            format!("{} ({})", label(period), regular + chaotic),
        ));
    }
    p.melnikov(&cfg.model);
    p.page(&legend)
}

/// The report's section on periods.
pub fn section(rec: &Recorded) -> String {
    let cfg = &rec.config;
    let mut o = String::new();
    let _ = writeln!(o, "\n## The period of each point's attractor\n");
    let _ = writeln!(
        o,
        "From the reference's Poincaré section (x and v at t = 2 pi m / omega over the observed window): the smallest p <= {} whose section repeats after p points within {} of the amplitude, in x and in v, over the second half of the section; aperiodic when none does (docs/numerics.md §7). [{}]({}) draws it.\n",
        cfg.period.p_max,
        cfg.period.tolerance,
        SVG,
        SVG
    );
    let _ = writeln!(o, "| period | points | regular | chaotic by wandering |");
    let _ = writeln!(o, "|---|---|---|---|");
    let rows = counts(&rec.points);
    for (period, regular, chaotic) in &rows {
        let _ = writeln!(
            o,
            "| {} | {} | {regular} | {chaotic} |",
            label(*period),
            regular + chaotic
        );
    }
    let periodic_chaotic: usize = rows.iter().filter(|r| r.0 > 0).map(|r| r.2).sum();
    let aperiodic_regular: usize = rows.iter().filter(|r| r.0 == 0).map(|r| r.1).sum();
    let chaotic: usize = rows.iter().map(|r| r.2).sum();
    let _ = writeln!(
        o,
        "\n{periodic_chaotic} of the {chaotic} points chaotic by wandering have a periodic reference: their sensitivity is to the start (the neighbour settles on another attractor), not chaotic motion of the reference. {aperiodic_regular} regular points have an aperiodic section: quasi-periodic, still settling, or of a period above {}.",
        cfg.period.p_max
    );
    o
}

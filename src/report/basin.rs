//! The report of a `basin` manifest, from its verified record alone: `basins.svg` and
//! `wells.svg` (the drawn basins, starts coloured by attractor and by well),
//! `uncertainty.svg` (both partitions' uncertainty exponents along a sweep), `basins.csv`,
//! `attractors.csv`, `uncertainty.csv` and `report.md`.

use super::basin_findings::{chaotic_onset, gamma_c, period_text, value_text};
use super::chart::{self, range_of, Axes, Chart, Mark};
use super::coord;
use super::plane::MELNIKOV;
use crate::basin::UNSETTLED;
use crate::experiment::basin::{BasinPart, Partition, WELL_LABELS};
use crate::experiment::{Figure, Kind};
use crate::manifest::basin::BasinConfig;
use std::fmt::Write;

const PALETTE: [&str; 10] = [
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
    "#bcbd22", "#17becf",
];
const UNBOUNDED: &str = "#ffffff";
/// Starts that had not settled: a colour no attractor gets.
const UNSETTLED_SHADE: &str = "#000000";

/// The wells' colours (right, left, crossing), apart from the attractors' so that the two
/// figures are not read as one.
const WELL_COLOURS: [&str; 3] = ["#e6550d", "#3182bd", "#31a354"];

fn colour(id: u64) -> &'static str {
    if id == 0 {
        UNBOUNDED
    } else {
        PALETTE[(id as usize - 1) % PALETTE.len()]
    }
}

/// The labels a partition's figure shows: `(label, colour, legend line)`.
fn legend(b: &BasinPart, partition: Partition) -> Vec<(u32, &'static str, String)> {
    match partition {
        Partition::Attractors => (0..b.attractors.id.len())
            .map(|k| {
                let id = b.attractors.id[k];
                (id as u32, colour(id), describe(b, k))
            })
            .collect(),
        Partition::Wells => {
            let n = b.wells.len().max(1) as f64;
            WELL_LABELS
                .iter()
                .zip(WELL_COLOURS)
                .zip(&b.attractors.well_grid_starts)
                .map(|((&(label, name), colour), &count)| {
                    let line = format!("{name}: {:.1}%", 100.0 * count as f64 / n);
                    (label, colour, line)
                })
                .collect()
        }
    }
}

/// One line per attractor: `1: period 1, right well, 48.2%`.
fn describe(b: &BasinPart, k: usize) -> String {
    let a = &b.attractors;
    format!(
        "{}: {}, {} well{}{}",
        a.id[k],
        period_text(a.period[k]),
        a.well[k],
        if a.sticks[k] { ", sticks" } else { "" },
        if a.drawn {
            format!(", {:.1}%", 100.0 * a.share[k])
        } else {
            String::new()
        }
    )
}

/// A value's legend: its first five attractors, how many more, and the unsettled and
/// unbounded starts when there are any.
fn legend_marks(
    c: &BasinConfig,
    b: &BasinPart,
    partition: Partition,
) -> Vec<(Mark<'static>, String)> {
    let entries = legend(b, partition);
    let labels = b.labels(partition);
    let mut marks: Vec<(Mark, String)> = entries
        .iter()
        .take(5)
        .map(|(_, fill, line)| (Mark::Square(fill), line.clone()))
        .collect();
    if entries.len() > 5 {
        marks.push((
            Mark::Blank,
            format!("and {} more (attractors.csv)", entries.len() - 5),
        ));
    }
    if labels.contains(&UNSETTLED) {
        marks.push((
            Mark::Square(UNSETTLED_SHADE),
            format!("not settled by t = {}", coord(c.settle.t_max())),
        ));
    }
    if labels.contains(&0) {
        marks.push((Mark::Square(UNBOUNDED), "left the bounds".into()));
    }
    marks
}

/// The drawn basins of one partition: `basins.svg` by attractor, `wells.svg` by well.
pub fn basins_svg(
    fig: &Figure<impl Kind>,
    c: &BasinConfig,
    parts: &[BasinPart],
    partition: Partition,
) -> String {
    let drawn: Vec<&BasinPart> = parts.iter().filter(|b| b.attractors.drawn).collect();
    let cols = drawn.len().clamp(1, 3);
    let rows = drawn.len().div_ceil(cols).max(1);
    let marks: Vec<Vec<(Mark, String)>> = drawn
        .iter()
        .map(|b| legend_marks(c, b, partition))
        .collect();
    // Room below each panel for the longest legend, an entry a row.
    let most = marks.iter().map(Vec::len).max().unwrap_or(0);
    let (pw, ph, legend_h) = (520.0, 440.0, 17.0 * most as f64 + 12.0);
    let (w, h) = (pw * cols as f64, 50.0 + (ph + legend_h) * rows as f64);
    let title = match partition {
        Partition::Attractors => fig.title.clone(),
        Partition::Wells => format!("{}: the well each start ends in", fig.title),
    };
    let mut o = chart::page(w, h, &title);
    let s = &c.starts;
    for (n, b) in drawn.iter().enumerate() {
        let (x0, y0) = (
            pw * (n % cols) as f64,
            40.0 + (ph + legend_h) * (n / cols) as f64,
        );
        let axes = Axes {
            x: (s.x.min, s.x.max),
            y: (s.v.min, s.v.max),
            x_label: "x0",
            y_label: "v0",
        };
        let mut ch = Chart::new(
            (x0, y0),
            (pw, ph),
            &axes,
            &value_text(c, b),
            &format!("basin{n}"),
        );
        let entries = legend(b, partition);
        let mut shades: Vec<&str> = vec![UNBOUNDED];
        shades.extend(entries.iter().map(|e| e.1));
        shades.push(UNSETTLED_SHADE);
        let shade_of = |id: u32| {
            if id == UNSETTLED {
                entries.len() + 1
            } else {
                entries.iter().position(|e| e.0 == id).map_or(0, |i| i + 1)
            }
        };
        let labels = b.labels(partition);
        let cells: Vec<(usize, usize, usize)> = labels
            .iter()
            .enumerate()
            .map(|(i, &id)| (i % s.x.n, i / s.x.n, shade_of(id)))
            .collect();
        ch.cells(s.x.n, s.v.n, &cells, &shades);
        let a = &b.attractors;
        let pts: Vec<(f64, f64)> = a
            .point_x
            .iter()
            .copied()
            .zip(a.point_v.iter().copied())
            .collect();
        ch.dots(&pts, "#000", 2.5);
        o.push_str(&ch.finish());
        // One entry a row: each names an attractor in full.
        for (n, mark) in marks[n].iter().enumerate() {
            chart::legend(
                &mut o,
                (x0 + 60.0, y0 + ph + 17.0 * n as f64),
                pw - 80.0,
                std::slice::from_ref(mark),
            );
        }
    }
    let _ = writeln!(o, "</svg>");
    o
}

/// The colours of the two partitions' exponents.
const ATTRACTORS: &str = "#1f4fd6";
const WELLS: &str = "#e6550d";

pub fn uncertainty_svg(fig: &Figure<impl Kind>, c: &BasinConfig, parts: &[BasinPart]) -> String {
    let s = c
        .sweep
        .as_ref()
        .expect("an exponent figure is drawn for a sweep");
    let (w, chart_h) = (720.0, 480.0);
    let entries = [
        (
            Mark::Line(ATTRACTORS, 1.5),
            "by attractor, with its 95% interval".to_string(),
        ),
        (
            Mark::Line(WELLS, 1.5),
            "by well, with its 95% interval".to_string(),
        ),
        (Mark::Line("#999", 1.0), "1: a smooth boundary".to_string()),
        (
            Mark::Line(MELNIKOV, 1.5),
            "γc, the Melnikov threshold".to_string(),
        ),
        (
            Mark::Line("#333", 1.5),
            "the first aperiodic attractor".to_string(),
        ),
    ];
    let h = 40.0 + chart_h + chart::legend_height(w - 80.0, &entries);
    let mut o = chart::page(w, h, &format!("{}: uncertainty exponent", fig.title));
    let fits = |p: Partition| -> Vec<_> {
        parts
            .iter()
            .filter_map(|b| b.fit(p))
            .filter(|u| u.fitted)
            .collect()
    };
    let y = range_of(
        Partition::ALL
            .iter()
            .flat_map(|&p| fits(p))
            .flat_map(|u| [u.interval_low, u.interval_high])
            .chain([0.0, 1.2]),
    );
    let axes = Axes {
        // Padded, so that the first and last values' marks are drawn whole.
        x: chart::padded(s.min, s.max),
        y,
        x_label: s.parameter.as_str(),
        y_label: "uncertainty exponent",
    };
    let mut ch = Chart::new((0.0, 40.0), (w, chart_h), &axes, "", "uncertainty");
    ch.line(&[(s.min, 1.0), (s.max, 1.0)], "#999", 1.0);
    // The wells' points a little to the right, so that equal intervals do not hide.
    let shift = 0.006 * (s.max - s.min);
    for (p, stroke, dx) in [
        (Partition::Attractors, ATTRACTORS, 0.0),
        (Partition::Wells, WELLS, shift),
    ] {
        let fits = fits(p);
        for u in &fits {
            ch.line(
                &[
                    (u.value + dx, u.interval_low),
                    (u.value + dx, u.interval_high),
                ],
                stroke,
                1.5,
            );
        }
        let pts: Vec<(f64, f64)> = fits
            .iter()
            .map(|u| (u.value + dx, u.uncertainty_exponent))
            .collect();
        ch.line(&pts, stroke, 1.0);
        ch.dots(&pts, stroke, 3.5);
    }
    if let Some(g) = gamma_c(c) {
        ch.mark_x(g, MELNIKOV, &format!("γc = {g:.3}"));
    }
    if let Some(v) = chaotic_onset(parts) {
        ch.mark_x(v, "#333", "");
    }
    o.push_str(&ch.finish());
    chart::legend(&mut o, (60.0, 40.0 + chart_h - 4.0), w - 80.0, &entries);
    let _ = writeln!(o, "</svg>");
    o
}

pub fn basins_csv(c: &BasinConfig, parts: &[BasinPart]) -> Vec<u8> {
    let mut o = String::from("k,value,i,j,x0,v0,attractor,well,well_partition\n");
    let s = &c.starts;
    for b in parts.iter().filter(|b| b.attractors.drawn) {
        let a = &b.attractors;
        for (n, (&id, &ends)) in b.grid.iter().zip(&b.wells).enumerate() {
            let outside = |id: u32| {
                if id == UNSETTLED {
                    "unsettled"
                } else {
                    "unbounded"
                }
            };
            let well = match a.id.iter().position(|&x| x == id as u64) {
                Some(k) => a.well[k].as_str(),
                None => outside(id),
            };
            let ends = WELL_LABELS
                .iter()
                .find(|w| w.0 == ends)
                .map_or(outside(ends), |w| w.1);
            let id: i64 = if id == UNSETTLED { -1 } else { id as i64 };
            let (x0, v0) = s.start(n);
            let _ = writeln!(
                o,
                "{},{},{},{},{x0},{v0},{id},{well},{ends}",
                a.k,
                coord(a.value),
                n % s.x.n,
                n / s.x.n
            );
        }
    }
    o.into_bytes()
}

pub fn attractors_csv(parts: &[BasinPart]) -> Vec<u8> {
    let mut o = String::from(
        "k,value,v_star,gamma,attractor,period,well,sticks,grid_starts,grid_share,x,v\n",
    );
    for b in parts {
        let a = &b.attractors;
        for k in 0..a.id.len() {
            let first = a.point_attractor.iter().position(|&p| p == a.id[k]);
            let (x, v) = first.map_or((String::new(), String::new()), |i| {
                (a.point_x[i].to_string(), a.point_v[i].to_string())
            });
            let _ = writeln!(
                o,
                "{},{},{},{},{},{},{},{},{},{},{x},{v}",
                a.k,
                coord(a.value),
                coord(a.v_star),
                coord(a.gamma),
                a.id[k],
                a.period[k],
                a.well[k],
                u8::from(a.sticks[k]),
                a.grid_starts[k],
                a.share[k]
            );
        }
    }
    o.into_bytes()
}

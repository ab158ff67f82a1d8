//! The report of an `orbit` manifest: the orbit diagram of each sweep as a density plot
//! (section points per cell, shaded), the wandering verdict of the sweep from the initial
//! state as a strip, and the Melnikov threshold marked on a gamma sweep.

use super::chart::{self, range_of, Axes, Chart};
use super::coord;
use super::svg::{SLIP_SLIP, STICK_SLIP};
use crate::classify::Class;
use crate::experiment::orbit::{OrbitMsg, Sweep};
use crate::experiment::{Figure, Kind};
use crate::manifest::kinds::{OrbitConfig, Parameter};
use std::fmt::Write;

/// Rows of the density raster.
const ROWS: usize = 240;
/// Greys for 1, 2-3, 4-7 and 8 or more section points in a cell.
const SHADES: [&str; 4] = ["#b0b0b0", "#707070", "#383838", "#000000"];
const REGULAR: &str = "#e4e4e4";
const OTHER: &str = "#d62728";

fn shade(count: usize) -> usize {
    match count {
        0 | 1 => 0,
        2..=3 => 1,
        4..=7 => 2,
        _ => 3,
    }
}

/// The values of one sweep, ordered by `k`.
pub fn sweep(values: &[OrbitMsg], s: Sweep) -> Vec<&OrbitMsg> {
    let mut v: Vec<&OrbitMsg> = values.iter().filter(|m| m.sweep == s.as_str()).collect();
    v.sort_by_key(|m| m.k);
    v
}

fn label(c: &OrbitConfig) -> &str {
    match c.sweep.parameter {
        Parameter::VStar => "v*",
        Parameter::Gamma => "γ",
        other => other.as_str(),
    }
}

fn verdict_colour(m: &OrbitMsg) -> &'static str {
    match m.class {
        Some(Class::Chaotic) if m.stick_fraction > 0.0 => STICK_SLIP,
        Some(Class::Chaotic) => SLIP_SLIP,
        Some(Class::Regular) => REGULAR,
        _ => OTHER,
    }
}

fn fixed(c: &OrbitConfig) -> String {
    let mut parts = Vec::new();
    if c.sweep.parameter != Parameter::VStar {
        parts.push(format!("v* = {}", coord(c.at.v_star.unwrap_or(0.0))));
    }
    if c.sweep.parameter != Parameter::Gamma {
        parts.push(format!("γ = {}", coord(c.at.gamma.unwrap_or(0.0))));
    }
    parts.join(", ")
}

/// The Melnikov threshold at the sweep's belt speed, for a sweep of gamma.
pub fn gamma_c(c: &OrbitConfig) -> Option<f64> {
    c.gamma_c()
}

pub fn svg(fig: &Figure<impl Kind>, c: &OrbitConfig, values: &[OrbitMsg]) -> String {
    let (w, ph) = (1000.0, 300.0);
    let h = 50.0 + 3.0 * ph + 30.0;
    let mut o = chart::page(w, h, &fig.title);
    let x_range = range_of(values.iter().flat_map(|m| m.x.iter().copied()));
    let n = c.sweep.n;
    let axes = Axes {
        x: (c.sweep.min, c.sweep.max),
        y: x_range,
        x_label: label(c),
        y_label: "x at t = 2πm/ω",
    };
    for (row, s) in Sweep::ALL.into_iter().enumerate() {
        let vs = sweep(values, s);
        let title = match s {
            Sweep::Initial => format!(
                "every value from the initial state ({}); strip: wandering verdict",
                fixed(c)
            ),
            Sweep::Up => format!(
                "sweep up: each value from the last section point of the one before ({})",
                fixed(c)
            ),
            Sweep::Down => format!(
                "sweep down: each value from the last section point of the one after ({})",
                fixed(c)
            ),
        };
        let mut ch = Chart::new(
            (0.0, 50.0 + row as f64 * ph),
            (w, ph),
            &axes,
            &title,
            &format!("orbit-{row}"),
        );
        let mut counts = std::collections::BTreeMap::new();
        for m in &vs {
            let col = (m.k - 1) as usize;
            for &x in &m.x {
                let r = ((x - x_range.0) / (x_range.1 - x_range.0) * ROWS as f64).floor();
                if r.is_finite() && r >= 0.0 && (r as usize) < ROWS {
                    *counts.entry((col, r as usize)).or_insert(0usize) += 1;
                }
            }
        }
        let cells: Vec<(usize, usize, usize)> = counts
            .into_iter()
            .map(|((c, r), k)| (c, r, shade(k)))
            .collect();
        ch.cells(n, ROWS, &cells, &SHADES);
        if s == Sweep::Initial {
            let colours: Vec<&str> = vs.iter().map(|m| verdict_colour(m)).collect();
            ch.strip(&colours, "verdict");
        }
        if let Some(g) = gamma_c(c) {
            ch.mark_x(g, "#d62728", &format!("Melnikov γc = {g:.4}"));
        }
        o.push_str(&ch.finish());
    }
    let _ = writeln!(
        o,
        "{}",
        chart::caption(
            20.0,
            h - 10.0,
            w - 40.0,
            "shade: 1, 2-3, 4-7, 8+ section points per cell; strip: chaotic stick-slip (blue), chaotic slip-slip (orange), regular (light grey), left the bounds (red)"
        )
    );
    let _ = writeln!(o, "</svg>");
    o
}

/// Distinct section values of `m`, to 1e-4: 1 for a period-1 orbit, about the number of
/// section points for chaos.
pub fn distinct(m: &OrbitMsg) -> usize {
    let mut xs: Vec<i64> = m.x.iter().map(|x| (x * 1e4).round() as i64).collect();
    xs.sort_unstable();
    xs.dedup();
    xs.len()
}

/// The range `[min, max]` of a section, if it has points.
fn span(m: &OrbitMsg) -> Option<(f64, f64)> {
    (!m.x.is_empty()).then(|| {
        m.x.iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            })
    })
}

/// Whether two sections lie on different attractors, told by the gap between their ranges
/// (more than 1e-3): robust to a slow approach to a cycle, blind to attractors that overlap
/// in x.
pub fn apart(a: &OrbitMsg, b: &OrbitMsg) -> bool {
    match (span(a), span(b)) {
        (Some((la, ha)), Some((lb, hb))) => la.max(lb) - ha.min(hb) > 1e-3,
        _ => false,
    }
}

pub fn csv(values: &[OrbitMsg]) -> Vec<u8> {
    let mut o = String::from(
        "sweep,k,value,class,amplitude,stick_fraction,restarted,start_x,start_v,section_points,distinct_x,x_min,x_max,period\n",
    );
    for s in Sweep::ALL {
        for m in sweep(values, s) {
            let (lo, hi) =
                m.x.iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                        (a.min(x), b.max(x))
                    });
            let _ = writeln!(
                o,
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                m.sweep,
                m.k,
                coord(m.value),
                m.class.map_or("", Class::as_str),
                m.amplitude,
                m.stick_fraction,
                m.restarted,
                m.start_x,
                m.start_v,
                m.x.len(),
                distinct(m),
                if m.x.is_empty() {
                    String::new()
                } else {
                    lo.to_string()
                },
                if m.x.is_empty() {
                    String::new()
                } else {
                    hi.to_string()
                },
                m.period
            );
        }
    }
    o.into_bytes()
}

pub fn markdown(
    fig: &Figure<impl Kind>,
    c: &OrbitConfig,
    values: &[OrbitMsg],
    svg_name: &str,
    key: &str,
) -> String {
    let mut o = super::heading::heading(fig, svg_name);
    let it = &c.dynamics.integration;
    let _ = writeln!(
        o,
        "{} values of {} in ({}, {}] at {}; {}. Each value's section is x at t = 2πm/ω over the observed window.\n",
        c.sweep.n,
        label(c),
        coord(c.sweep.min),
        coord(c.sweep.max),
        fixed(c),
        super::heading::settings(it)
    );
    let init = sweep(values, Sweep::Initial);
    let count = |class: Class| init.iter().filter(|m| m.class == Some(class)).count();
    let chaotic = count(Class::Chaotic);
    let stick = init
        .iter()
        .filter(|m| m.class == Some(Class::Chaotic) && m.stick_fraction > 0.0)
        .count();
    let _ = writeln!(o, "## From the initial state\n");
    let _ = writeln!(
        o,
        "| chaotic | stick-slip | slip-slip | regular | other |\n|---|---|---|---|---|\n| {chaotic} | {stick} | {} | {} | {} |\n",
        chaotic - stick,
        count(Class::Regular),
        init.len() - chaotic - count(Class::Regular)
    );
    if let Some(g) = gamma_c(c) {
        let above = init.iter().filter(|m| m.value > g).count();
        let chaotic_above = init
            .iter()
            .filter(|m| m.value > g && m.class == Some(Class::Chaotic))
            .count();
        let _ = writeln!(
            o,
            "The Melnikov threshold at this belt speed is γc = {g:.6}: {chaotic_above} of the {above} values above it and {} of the {} below it are chaotic.\n",
            chaotic - chaotic_above,
            init.len() - above
        );
    }
    o.push_str(&periods(values, c));
    let _ = writeln!(o, "## Hysteresis\n");
    let up = sweep(values, Sweep::Up);
    let down = sweep(values, Sweep::Down);
    let differ = up.iter().zip(&down).filter(|(a, b)| apart(a, b)).count();
    let restarts = |v: &[&OrbitMsg]| v.iter().filter(|m| m.restarted).count();
    let _ = writeln!(
        o,
        "The sweeps up and down start each value from the previous value's last section point (forcing phase 0, like t = 0). At {differ} of {} values they end on different attractors: the ranges [min x, max x] of their sections are more than 1e-3 apart (attractors that overlap in x are not counted). There the attractor reached depends on the way the sweep came. Restarts from the initial state after a trajectory left the bounds: {} up, {} down.\n",
        c.sweep.n,
        restarts(&up),
        restarts(&down)
    );
    let _ = writeln!(o, "Per value: `orbit.csv`. Record key `{key}`.");
    o
}

/// Periodic windows of each sweep: maximal runs of values with the same period p > 1.
fn periods(values: &[OrbitMsg], c: &OrbitConfig) -> String {
    let mut o = String::from("## Periods\n\n");
    let _ = writeln!(
        o,
        "The period of the attractor at each value, read from its section as a map reads it (p <= {}, within {} of the amplitude, docs/numerics.md §7; `period` in `orbit.csv`).\n",
        c.dynamics.period.p_max, c.dynamics.period.tolerance
    );
    let _ = writeln!(
        o,
        "| sweep | period 1 | period 2-{} | aperiodic | windows of period > 1 (at least 3 values) |\n|---|---|---|---|---|",
        c.dynamics.period.p_max
    );
    for s in Sweep::ALL {
        let v = sweep(values, s);
        let ones = v.iter().filter(|m| m.period == 1).count();
        let zeros = v.iter().filter(|m| m.period == 0).count();
        let mut windows = Vec::new();
        let mut i = 0;
        while i < v.len() {
            let mut j = i;
            while j + 1 < v.len() && v[j + 1].period == v[i].period {
                j += 1;
            }
            if v[i].period > 1 && j - i + 1 >= 3 {
                let (a, b) = (v[i].value.min(v[j].value), v[i].value.max(v[j].value));
                windows.push(format!(
                    "period {} for {} in [{}, {}] ({} values)",
                    v[i].period,
                    label(c),
                    coord(a),
                    coord(b),
                    j - i + 1
                ));
            }
            i = j + 1;
        }
        let shown = windows.len().min(6);
        let mut text = windows[..shown].join("; ");
        if windows.len() > shown {
            text.push_str(&format!("; and {} more", windows.len() - shown));
        }
        let _ = writeln!(
            o,
            "| {} | {ones} | {} | {zeros} | {} |",
            s.as_str(),
            v.len() - ones - zeros,
            if text.is_empty() { "none".into() } else { text }
        );
    }
    o.push('\n');
    o
}

//! The report of a `friction` manifest: the paper's Fig. 2, the sampled law as CSV, and
//! where the law turns.

use super::chart::{self, range_of, Axes, Chart};
use super::coord;
use crate::experiment::friction::{law, turning_speed, FrictionMsg};
use crate::experiment::{Figure, Kind};
use crate::manifest::kinds::FrictionConfig;
use std::fmt::Write;

const CURVE: &str = "#1f4fd6";

pub fn svg(fig: &Figure<impl Kind>, c: &FrictionConfig, f: &FrictionMsg) -> String {
    let (w, h) = (640.0, 540.0);
    let mut o = chart::page(w, h, &fig.title);
    let t_range = range_of(f.t.iter().copied().chain([f.jump_min, f.jump_max]));
    let axes = Axes {
        x: (c.y.min, c.y.max),
        y: t_range,
        x_label: "y = v − v*",
        y_label: "T(y)",
    };
    let mut ch = Chart::new((0.0, 40.0), (w, h - 64.0), &axes, &law_text(c), "friction");
    ch.line(&[(c.y.min, 0.0), (c.y.max, 0.0)], "#bbb", 1.0);
    ch.line(&[(0.0, t_range.0), (0.0, t_range.1)], "#bbb", 1.0);
    // Each branch on its own, so that no line is drawn across the jump.
    let branch = |keep: fn(f64) -> bool| -> Vec<(f64, f64)> {
        f.y.iter()
            .zip(&f.t)
            .filter(|(y, _)| keep(**y))
            .map(|(&y, &t)| (y, t))
            .collect()
    };
    ch.line(&branch(|y| y < 0.0), CURVE, 2.0);
    ch.line(&branch(|y| y > 0.0), CURVE, 2.0);
    ch.line(&[(0.0, f.jump_min), (0.0, f.jump_max)], CURVE, 3.0);
    if let Some(ym) = turning_speed(&c.friction) {
        let m = law(&c.friction);
        let turns: Vec<(f64, f64)> = [-ym, ym]
            .into_iter()
            .filter(|y| (c.y.min..=c.y.max).contains(y))
            .map(|y| (y, m.friction(y)))
            .collect();
        ch.dots(&turns, "#d62728", 4.0);
    }
    o.push_str(&ch.finish());
    let _ = writeln!(
        o,
        "{}",
        chart::caption(
            20.0,
            h - 8.0,
            w - 40.0,
            "the segment at y = 0 is the set [−T0, T0] a sticking mass can get; red dots: dT/dy = 0"
        )
    );
    let _ = writeln!(o, "</svg>");
    o
}

fn law_text(c: &FrictionConfig) -> String {
    let f = &c.friction;
    format!(
        "T(y) = T0 sgn(y) − α y + β y³, T0 = {}, α = {}, β = {}",
        coord(f.t0),
        coord(f.alpha),
        coord(f.beta)
    )
}

pub fn csv(f: &FrictionMsg) -> Vec<u8> {
    let mut o = String::from("y,T\n");
    for (y, t) in f.y.iter().zip(&f.t) {
        let _ = writeln!(o, "{y},{t}");
    }
    o.into_bytes()
}

/// Sample indices where the sampled slope changes sign (away from the jump).
fn slope_changes(f: &FrictionMsg) -> Vec<usize> {
    (1..f.y.len().saturating_sub(1))
        .filter(|&k| f.y[k - 1] * f.y[k + 1] > 0.0 && f.y[k] != 0.0)
        .filter(|&k| (f.t[k] - f.t[k - 1]) * (f.t[k + 1] - f.t[k]) < 0.0)
        .collect()
}

pub fn markdown(
    fig: &Figure<impl Kind>,
    c: &FrictionConfig,
    f: &FrictionMsg,
    svg_name: &str,
    key: &str,
) -> String {
    let fr = &c.friction;
    let mut o = super::heading::heading(fig, svg_name);
    let _ = writeln!(
        o,
        "{}, sampled at {} values of y in [{}, {}]. At y = 0 the law is the set [−T0, T0] = [{}, {}]: the paper draws it as a vertical segment, and a sticking mass gets any force in it.\n",
        law_text(c),
        c.y.n,
        coord(c.y.min),
        coord(c.y.max),
        coord(f.jump_min),
        coord(f.jump_max)
    );
    let _ = writeln!(o, "## Where the law turns\n");
    match turning_speed(fr) {
        Some(ym) => {
            let m = law(fr);
            let _ = writeln!(
                o,
                "dT/dy = −α + 3β y² vanishes at y = ±√(α/(3β)) = ±{:.6}. The branch y > 0 falls from T0 to a minimum T({:.6}) = T0 − 2αy/3 = {:.6} and rises after it (the falling branch that feeds the oscillation); the branch y < 0 mirrors it with a maximum T({:.6}) = {:.6}.\n",
                ym,
                ym,
                m.friction(ym),
                -ym,
                m.friction(-ym)
            );
        }
        None => {
            let _ = writeln!(
                o,
                "α/β ≤ 0 (or β = 0): dT/dy does not change sign on either branch; the law has no falling branch that turns.\n"
            );
        }
    }
    let _ = writeln!(o, "In the samples:\n");
    let _ = writeln!(o, "| where | y | T(y) |\n|---|---|---|");
    for k in slope_changes(f) {
        let _ = writeln!(o, "| slope changes sign | {:.6} | {:.6} |", f.y[k], f.t[k]);
    }
    for (what, side) in [("y < 0", -1.0), ("y > 0", 1.0)] {
        let branch: Vec<(f64, f64)> =
            f.y.iter()
                .zip(&f.t)
                .filter(|(y, _)| **y * side > 0.0)
                .map(|(&y, &t)| (y, t))
                .collect();
        let min = branch.iter().copied().min_by(|a, b| a.1.total_cmp(&b.1));
        let max = branch.iter().copied().max_by(|a, b| a.1.total_cmp(&b.1));
        if let (Some(lo), Some(hi)) = (min, max) {
            let _ = writeln!(o, "| smallest T on {what} | {:.6} | {:.6} |", lo.0, lo.1);
            let _ = writeln!(o, "| largest T on {what} | {:.6} | {:.6} |", hi.0, hi.1);
        }
    }
    let _ = writeln!(o, "\nRecord key `{key}`.");
    o
}

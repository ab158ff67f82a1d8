//! The report of a `portrait` manifest: for each point, the phase portrait and x(t) of the
//! observed window, the separation of the two trajectories against the wandering
//! threshold, and the Poincaré section, as one SVG with a row of panels per point.

use super::chart::{self, range_of, Axes, Chart};
use super::chart::{esc, px};
use super::coord;
use super::svg::STICK_SLIP;
use crate::classify::Class;
use crate::experiment::portrait::Portrait;
use crate::experiment::{Figure, Kind};
use crate::manifest::kinds::PortraitConfig;
use std::fmt::Write;

const NEIGHBOUR: &str = "#ff7f0e";
const THRESHOLD: &str = "#d62728";

fn verdict(p: &Portrait) -> String {
    let s = &p.summary;
    let kind = match (s.class, s.stick_fraction > 0.0) {
        (Class::Chaotic, true) => "chaotic, stick-slip".to_string(),
        (Class::Chaotic, false) => "chaotic, slip-slip".to_string(),
        (c, _) => c.to_string(),
    };
    let t_star = if s.t_star >= 0.0 {
        format!(", t* = {}", coord(s.t_star))
    } else {
        String::new()
    };
    format!(
        "{}: v* = {}, γ = {}{} — {kind}{t_star}, sticks {:.1}% of the window",
        s.label,
        coord(s.v_star),
        coord(s.gamma),
        if s.i > 0 {
            format!(" (node {}, {})", s.i, s.j)
        } else {
            String::new()
        },
        100.0 * s.stick_fraction
    )
}

pub fn svg(fig: &Figure<impl Kind>, c: &PortraitConfig, points: &[Portrait]) -> String {
    let (pw, ph, head) = (300.0, 240.0, 22.0);
    let w = 4.0 * pw;
    let h = 40.0 + points.len() as f64 * (ph + head) + 24.0;
    let mut o = chart::page(w, h, &fig.title);
    let t0 = c.dynamics.integration.t_transient;
    for (n, p) in points.iter().enumerate() {
        let y0 = 40.0 + n as f64 * (ph + head);
        let _ = writeln!(
            o,
            r#"<text x="14" y="{}" font-size="13">{}</text>"#,
            px(y0 + 15.0),
            esc(&verdict(p))
        );
        let seen: Vec<_> = p.trajectory.iter().filter(|s| s.observed).collect();
        let xv: Vec<(f64, f64)> = seen.iter().map(|s| (s.x, s.v)).collect();
        let xs = range_of(seen.iter().map(|s| s.x).chain(p.section.x.iter().copied()));
        let vs = range_of(seen.iter().map(|s| s.v).chain(p.section.v.iter().copied()));
        let t_end = c.dynamics.integration.t_end;
        // Panel k of this point's row.
        let panel = |k: usize, axes: Axes, title: &str| {
            let at = (k as f64 * pw, y0 + head);
            Chart::new(at, (pw, ph), &axes, title, &format!("p{n}-{k}"))
        };

        let mut ch = panel(
            0,
            Axes {
                x: xs,
                y: vs,
                x_label: "x",
                y_label: "v",
            },
            "phase portrait (observed window)",
        );
        ch.line(&xv, STICK_SLIP, 0.8);
        o.push_str(&ch.finish());

        let xt: Vec<(f64, f64)> = seen.iter().map(|s| (s.t, s.x)).collect();
        let mut ch = panel(
            1,
            Axes {
                x: (t0, t_end),
                y: xs,
                x_label: "t",
                y_label: "x",
            },
            "x(t)",
        );
        ch.line(&xt, STICK_SLIP, 0.8);
        o.push_str(&ch.finish());

        let sep: Vec<(f64, f64)> = p.trajectory.iter().map(|s| (s.t, s.separation)).collect();
        let top = p
            .trajectory
            .iter()
            .map(|s| s.separation)
            .fold(p.summary.threshold, f64::max);
        let mut ch = panel(
            2,
            Axes {
                x: (0.0, t_end),
                y: (0.0, 1.05 * top.max(1e-12)),
                x_label: "t",
                y_label: "|x − x̃|",
            },
            "separation and threshold αA",
        );
        ch.line(&sep, NEIGHBOUR, 0.8);
        ch.line(
            &[(t0, p.summary.threshold), (t_end, p.summary.threshold)],
            THRESHOLD,
            1.5,
        );
        ch.mark_x(t0, "#555", "transient ends");
        o.push_str(&ch.finish());

        let sec: Vec<(f64, f64)> = p
            .section
            .x
            .iter()
            .zip(&p.section.v)
            .map(|(&x, &v)| (x, v))
            .collect();
        let mut ch = panel(
            3,
            Axes {
                x: xs,
                y: vs,
                x_label: "x",
                y_label: "v",
            },
            &format!("Poincaré section ({} points)", sec.len()),
        );
        ch.dots(&sec, STICK_SLIP, 2.0);
        o.push_str(&ch.finish());
    }
    let _ = writeln!(
        o,
        "{}",
        chart::caption(
            14.0,
            h - 8.0,
            w - 28.0,
            "blue: reference trajectory; orange: |x − x̃| of the neighbour started δ·A away; red: the wandering threshold αA (chaotic once the separation crosses it after the transient)"
        )
    );
    let _ = writeln!(o, "</svg>");
    o
}

pub fn csv(points: &[Portrait]) -> Vec<u8> {
    let mut o = String::from("point,label,v_star,gamma,i,j,class,amplitude,threshold,t_star,stick_fraction,stick_episodes,section_points,period\n");
    for p in points {
        let s = &p.summary;
        let _ = writeln!(
            o,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            s.point,
            s.label.replace(',', ";"),
            coord(s.v_star),
            coord(s.gamma),
            s.i,
            s.j,
            s.class,
            s.amplitude,
            s.threshold,
            if s.t_star >= 0.0 {
                s.t_star.to_string()
            } else {
                String::new()
            },
            s.stick_fraction,
            s.stick_episodes,
            p.section.x.len(),
            s.period
        );
    }
    o.into_bytes()
}

pub fn markdown(
    fig: &Figure<impl Kind>,
    c: &PortraitConfig,
    points: &[Portrait],
    svg_name: &str,
    key: &str,
) -> String {
    let mut o = super::heading::heading(fig, svg_name);
    let it = &c.dynamics.integration;
    let _ = writeln!(
        o,
        "{}, every {}th sample drawn.\n",
        super::heading::settings(it),
        c.decimate
    );
    let _ = writeln!(o, "| point | v* | γ | node | verdict | t* | amplitude A | stick share | stick episodes | section points | period |\n|---|---|---|---|---|---|---|---|---|---|---|");
    for p in points {
        let s = &p.summary;
        let _ = writeln!(
            o,
            "| {} | {} | {} | {} | {}{} | {} | {:.6} | {:.2}% | {} | {} | {} |",
            s.label,
            coord(s.v_star),
            coord(s.gamma),
            if s.i > 0 {
                format!("({}, {})", s.i, s.j)
            } else {
                "–".into()
            },
            s.class,
            match (s.class, s.stick_fraction > 0.0) {
                (Class::Chaotic, true) => ", stick-slip",
                (Class::Chaotic, false) => ", slip-slip",
                _ => "",
            },
            if s.t_star >= 0.0 {
                coord(s.t_star)
            } else {
                "–".into()
            },
            s.amplitude,
            100.0 * s.stick_fraction,
            s.stick_episodes,
            p.section.x.len(),
            if s.period == 0 {
                "aperiodic".to_string()
            } else {
                s.period.to_string()
            }
        );
    }
    let _ = writeln!(o, "\nPer point: `points.csv`. Record key `{key}`.");
    o
}

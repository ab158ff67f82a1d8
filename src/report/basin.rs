//! The report of a `basin` manifest, from its verified record alone: `basins.svg` (the
//! drawn basins, starts coloured by attractor), `uncertainty.svg` (the uncertainty exponent
//! along a sweep), `basins.csv`, `attractors.csv`, `uncertainty.csv` and `report.md`.

use super::chart::{range_of, Axes, Chart};
use super::coord;
use super::svg::{esc, px, titled_page};
use crate::experiment::basin::BasinPart;
use crate::manifest::basin::BasinConfig;
use crate::manifest::Figure;
use crate::melnikov;
use std::fmt::Write;

const PALETTE: [&str; 10] = [
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
    "#bcbd22", "#17becf",
];
const UNBOUNDED: &str = "#ffffff";

fn colour(id: u64) -> &'static str {
    if id == 0 {
        UNBOUNDED
    } else {
        PALETTE[(id as usize - 1) % PALETTE.len()]
    }
}

fn period_text(p: u64) -> String {
    if p == 0 {
        "aperiodic".into()
    } else {
        format!("period {p}")
    }
}

/// What the value is called in text: `gamma = 0.74` (or the fixed point without a sweep).
fn value_text(c: &BasinConfig, b: &BasinPart) -> String {
    let a = &b.attractors;
    match &c.sweep {
        Some(s) => format!("{} = {}", s.parameter, coord(a.value)),
        None => format!("v* = {}, γ = {}", coord(a.v_star), coord(a.gamma)),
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

pub fn basins_svg(fig: &Figure, c: &BasinConfig, parts: &[BasinPart]) -> String {
    let drawn: Vec<&BasinPart> = parts.iter().filter(|b| b.attractors.drawn).collect();
    let cols = drawn.len().clamp(1, 3);
    let rows = drawn.len().div_ceil(cols).max(1);
    let (pw, ph, legend) = (520.0, 440.0, 110.0);
    let (w, h) = (pw * cols as f64, 50.0 + (ph + legend) * rows as f64);
    let mut o = titled_page(w, h, &fig.title);
    let s = &c.starts;
    for (n, b) in drawn.iter().enumerate() {
        let (x0, y0) = (
            pw * (n % cols) as f64,
            40.0 + (ph + legend) * (n / cols) as f64,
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
        let ids = &b.attractors.id;
        let mut shades: Vec<&str> = vec![UNBOUNDED];
        shades.extend(ids.iter().map(|&id| colour(id)));
        let cells: Vec<(usize, usize, usize)> = b
            .grid
            .iter()
            .enumerate()
            .map(|(i, &id)| (i % s.x.n, i / s.x.n, id as usize))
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
        let mut y = y0 + ph + 4.0;
        for (k, &id) in ids.iter().enumerate().take(5) {
            let _ = writeln!(
                o,
                r##"<rect x="{}" y="{}" width="10" height="10" fill="{}" stroke="#333"/><text x="{}" y="{}" font-size="12">{}</text>"##,
                px(x0 + 70.0),
                px(y),
                colour(id),
                px(x0 + 86.0),
                px(y + 9.5),
                esc(&describe(b, k))
            );
            y += 16.0;
        }
        if ids.len() > 5 {
            let _ = writeln!(
                o,
                r#"<text x="{}" y="{}" font-size="12">and {} more (attractors.csv)</text>"#,
                px(x0 + 86.0),
                px(y + 9.5),
                ids.len() - 5
            );
            y += 16.0;
        }
        if b.grid.contains(&0) {
            let _ = writeln!(
                o,
                r##"<rect x="{}" y="{}" width="10" height="10" fill="{UNBOUNDED}" stroke="#333"/><text x="{}" y="{}" font-size="12">left the bounds</text>"##,
                px(x0 + 70.0),
                px(y),
                px(x0 + 86.0),
                px(y + 9.5)
            );
        }
    }
    let _ = writeln!(o, "</svg>");
    o
}

/// The Melnikov gamma_c of a gamma sweep.
fn gamma_c(c: &BasinConfig) -> Option<f64> {
    let s = c.sweep.as_ref()?;
    (s.parameter == "gamma")
        .then(|| melnikov::gamma_c(&c.dynamics.model, c.at.v_star.unwrap_or(0.0)))
}

/// The first value at which an aperiodic attractor is found.
fn chaotic_onset(parts: &[BasinPart]) -> Option<f64> {
    parts
        .iter()
        .find(|b| b.attractors.period.contains(&0))
        .map(|b| b.attractors.value)
}

/// The value from which on every exponent's interval lies below 1.
fn fractal_from(parts: &[BasinPart]) -> Option<f64> {
    let fits: Vec<_> = parts
        .iter()
        .filter_map(|b| b.uncertainty.as_ref())
        .collect();
    let below = |u: &&crate::experiment::basin::UncertaintyMsg| u.fitted && u.interval_high < 1.0;
    let tail = fits.iter().rev().take_while(|u| below(u)).count();
    (tail > 0).then(|| fits[fits.len() - tail].value)
}

/// The first value whose exponent's interval lies below 1.
fn fractal_onset(parts: &[BasinPart]) -> Option<f64> {
    parts
        .iter()
        .filter_map(|b| b.uncertainty.as_ref())
        .find(|u| u.fitted && u.interval_high < 1.0)
        .map(|u| u.value)
}

pub fn uncertainty_svg(fig: &Figure, c: &BasinConfig, parts: &[BasinPart]) -> String {
    let s = c
        .sweep
        .as_ref()
        .expect("an exponent figure is drawn for a sweep");
    let (w, h) = (720.0, 520.0);
    let mut o = titled_page(w, h, &format!("{}: uncertainty exponent", fig.title));
    let fits: Vec<_> = parts
        .iter()
        .filter_map(|b| b.uncertainty.as_ref())
        .filter(|u| u.fitted)
        .collect();
    let y = range_of(
        fits.iter()
            .flat_map(|u| [u.interval_low, u.interval_high])
            .chain([0.0, 1.2]),
    );
    let axes = Axes {
        x: (s.min, s.max),
        y,
        x_label: &s.parameter,
        y_label: "uncertainty exponent",
    };
    let mut ch = Chart::new(
        (0.0, 40.0),
        (w, h - 40.0),
        &axes,
        "the exponent and its 95% bootstrap interval (1: a smooth boundary, below 1: a fractal one); red: Melnikov γc, black: first aperiodic attractor",
        "uncertainty",
    );
    ch.line(&[(s.min, 1.0), (s.max, 1.0)], "#999", 1.0);
    for u in &fits {
        ch.line(
            &[(u.value, u.interval_low), (u.value, u.interval_high)],
            "#1f4fd6",
            1.5,
        );
    }
    let pts: Vec<(f64, f64)> = fits
        .iter()
        .map(|u| (u.value, u.uncertainty_exponent))
        .collect();
    ch.line(&pts, "#1f4fd6", 1.0);
    ch.dots(&pts, "#1f4fd6", 3.5);
    if let Some(g) = gamma_c(c) {
        ch.mark_x(g, "#d62728", &format!("γc = {g:.3}"));
    }
    if let Some(v) = chaotic_onset(parts) {
        ch.mark_x(v, "#333", "");
    }
    o.push_str(&ch.finish());
    let _ = writeln!(o, "</svg>");
    o
}

pub fn basins_csv(c: &BasinConfig, parts: &[BasinPart]) -> Vec<u8> {
    let mut o = String::from("k,value,i,j,x0,v0,attractor,well\n");
    let s = &c.starts;
    for b in parts.iter().filter(|b| b.attractors.drawn) {
        let a = &b.attractors;
        for (n, &id) in b.grid.iter().enumerate() {
            let well = match a.id.iter().position(|&x| x == id as u64) {
                Some(k) => a.well[k].as_str(),
                None => "unbounded",
            };
            let (x0, v0) = s.start(n);
            let _ = writeln!(
                o,
                "{},{},{},{},{x0},{v0},{id},{well}",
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

pub fn uncertainty_csv(parts: &[BasinPart]) -> Vec<u8> {
    let mut o = String::from(
        "k,value,v_star,gamma,starts,uncertainty_exponent,interval_low,interval_high,boundary_dimension,epsilons_used,uncertain_per_epsilon\n",
    );
    for u in parts.iter().filter_map(|b| b.uncertainty.as_ref()) {
        let used: Vec<String> = u
            .epsilons
            .iter()
            .zip(&u.used)
            .filter(|(_, &used)| used)
            .map(|(e, _)| e.to_string())
            .collect();
        let counts: Vec<String> = u.uncertain.iter().map(|c| c.to_string()).collect();
        let num = |x: f64| {
            if u.fitted {
                x.to_string()
            } else {
                String::new()
            }
        };
        let _ = writeln!(
            o,
            "{},{},{},{},{},{},{},{},{},{},{}",
            u.k,
            coord(u.value),
            coord(u.v_star),
            coord(u.gamma),
            u.starts,
            num(u.uncertainty_exponent),
            num(u.interval_low),
            num(u.interval_high),
            num(u.boundary_dimension),
            used.join(" "),
            counts.join(" ")
        );
    }
    o.into_bytes()
}

pub fn markdown(fig: &Figure, c: &BasinConfig, parts: &[BasinPart], key: &str) -> String {
    let mut o = super::heading::heading(fig, "basins.svg");
    let s = &c.starts;
    let _ = writeln!(
        o,
        "{} x {} starts at cell centres of x0 in [{}, {}], v0 in [{}, {}]; each integrated to t = {} ({}), its attractor read from its Poincaré section over the last {} forcing periods: periodic with the same section points within {} of the larger of its amplitude and a tenth of the box, or aperiodic and in the same well (docs/basins.md).\n",
        s.x.n,
        s.v.n,
        coord(s.x.min),
        coord(s.x.max),
        coord(s.v.min),
        coord(s.v.max),
        coord(c.settle.t_end),
        c.dynamics.integration.method,
        c.settle.periods,
        c.settle.tolerance
    );
    for b in parts.iter().filter(|b| b.attractors.drawn) {
        let a = &b.attractors;
        let _ = writeln!(o, "## Basins at {}\n", value_text(c, b));
        let _ = writeln!(o, "| attractor | period | well | sticks | share of the starts | a section point (x, v) |\n|---|---|---|---|---|---|");
        for k in 0..a.id.len() {
            let first = a.point_attractor.iter().position(|&p| p == a.id[k]);
            let _ = writeln!(
                o,
                "| {} | {} | {} | {} | {:.2}% | {} |",
                a.id[k],
                period_text(a.period[k]),
                a.well[k],
                if a.sticks[k] { "yes" } else { "no" },
                100.0 * a.share[k],
                first.map_or(String::new(), |i| format!(
                    "({:.4}, {:.4})",
                    a.point_x[i], a.point_v[i]
                ))
            );
        }
        let grid_unbounded = b.grid.iter().filter(|&&g| g == 0).count();
        let _ = writeln!(
            o,
            "\n{} of the {} starts left the bounds.\n",
            grid_unbounded,
            b.grid.len()
        );
    }
    if let Some(u0) = &c.uncertainty {
        let _ = writeln!(o, "## Final-state sensitivity\n");
        let _ = writeln!(
            o,
            "{} random starts in the box (seed {}); a start is uncertain at epsilon when x0 - epsilon or x0 + epsilon ends on another attractor. The uncertainty exponent is the slope of ln f against ln epsilon over the epsilons with at least 20 uncertain starts, with a 95% bootstrap interval over the starts; d = 2 - exponent is the dimension of the basin boundary.\n",
            u0.starts, u0.seed
        );
        let _ = writeln!(o, "| value | uncertainty exponent | 95% interval | boundary dimension d | epsilons used | attractors found |\n|---|---|---|---|---|---|");
        for b in parts {
            let Some(u) = &b.uncertainty else { continue };
            let used = u.used.iter().filter(|&&x| x).count();
            let _ = writeln!(
                o,
                "| {} | {} | {} | {} | {used} of {} | {} |",
                value_text(c, b),
                if u.fitted {
                    format!("{:.3}", u.uncertainty_exponent)
                } else {
                    "–".into()
                },
                if u.fitted {
                    format!("[{:.3}, {:.3}]", u.interval_low, u.interval_high)
                } else {
                    "–".into()
                },
                if u.fitted {
                    format!("{:.3}", u.boundary_dimension)
                } else {
                    "–".into()
                },
                u.epsilons.len(),
                b.attractors.id.len()
            );
        }
        if c.sweep.is_some() {
            let _ = writeln!(o, "\n![uncertainty exponent](uncertainty.svg)\n");
            let fractal = fractal_onset(parts);
            let chaotic = chaotic_onset(parts);
            let name = c.sweep.as_ref().map_or("", |s| s.parameter.as_str());
            let mut line = match fractal {
                Some(v) => format!(
                    "The exponent's interval first lies below 1 (a fractal boundary) at {name} = {}",
                    coord(v)
                ),
                None => "The exponent's interval never lies wholly below 1 along this sweep".into(),
            };
            if let Some(v) = fractal_from(parts) {
                line.push_str(&format!(
                    ", and it stays below 1 from {name} = {} on",
                    coord(v)
                ));
            }
            if let Some(g) = gamma_c(c) {
                line.push_str(&format!("; the Melnikov threshold is γc = {g:.4}"));
            }
            match chaotic {
                Some(v) => line.push_str(&format!(
                    "; an aperiodic (chaotic) attractor is first found at {}",
                    coord(v)
                )),
                None => line.push_str("; no aperiodic attractor is found"),
            }
            line.push('.');
            let _ = writeln!(o, "{line}\n");
        }
    }
    let steps = (c.settle.t_end / c.dynamics.integration.step).round() as u64;
    let grid = (c.draw.len() * s.len()) as u64;
    let probes = c.uncertainty.as_ref().map_or(0, |u| {
        (u.starts * (1 + 2 * u.epsilons.len()) * c.values()) as u64
    });
    let _ = writeln!(
        o,
        "Cost: {grid} trajectories for the basins drawn and {probes} for the uncertainty exponent (each start and its two neighbours at every epsilon, at every value), {steps} steps each; `stickslip run` prints the seconds.\n"
    );
    let _ = writeln!(
        o,
        "Per start: `basins.csv`; per attractor: `attractors.csv`{}. Record key `{key}`.",
        if c.uncertainty.is_some() {
            "; per value: `uncertainty.csv`"
        } else {
            ""
        }
    );
    o
}

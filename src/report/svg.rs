//! The figure: chaotic points as dots over the (v_star, gamma) plane with the Melnikov
//! threshold and the cusp, scaled like the paper's Fig. 3.
//!
//! Written as plain SVG text rather than through a plotting crate: the bytes must not
//! depend on the fonts or the platform of the machine (the report is compared byte for
//! byte in CI), and the figure needs only dots, a polyline and text.

use super::{coord, summary};
use crate::manifest::Manifest;
use crate::melnikov;
use crate::record::Recorded;
use std::fmt::Write;

const W: f64 = 760.0;
const H: f64 = 600.0;
const LEFT: f64 = 80.0;
const RIGHT: f64 = 30.0;
const TOP: f64 = 60.0;
const BOTTOM: f64 = 70.0;

/// Round to 0.01 px so the text stays short and stable.
fn px(x: f64) -> String {
    coord((x * 100.0).round() / 100.0)
}

/// Tick spacing giving about 6 to 12 ticks over `max`.
fn tick_step(max: f64) -> f64 {
    let raw = max / 8.0;
    let p = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * p)
        .find(|&s| s >= raw)
        .unwrap_or(10.0 * p)
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

pub fn figure(manifest: &Manifest, rec: &Recorded) -> String {
    let cfg = &rec.config;
    let g = cfg.grid();
    let (vmax, gmax) = (g.v_star.max, g.gamma.max);
    let (pw, ph) = (W - LEFT - RIGHT, H - TOP - BOTTOM);
    let sx = |v: f64| LEFT + v / vmax * pw;
    let sy = |y: f64| TOP + ph - y / gmax * ph;
    let s = summary(&rec.points);
    let mut o = String::new();
    let _ = writeln!(
        o,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" viewBox="0 0 {W} {H}" font-family="sans-serif" font-size="13">"#
    );
    let _ = writeln!(o, r#"<rect width="{W}" height="{H}" fill="white"/>"#);
    let _ = writeln!(
        o,
        r#"<text x="{}" y="24" text-anchor="middle" font-size="15">{}</text>"#,
        px(W / 2.0),
        esc(&manifest.title)
    );
    let _ = writeln!(
        o,
        r##"<text x="{}" y="44" text-anchor="middle" font-size="11" fill="#444">a={} b={} alpha={} beta={} T0={} omega={} eps={} (eps: project reconstruction), x(0)={} v(0)={}; {} x {} grid, {} chaotic</text>"##,
        px(W / 2.0),
        cfg.model.a,
        cfg.model.b,
        cfg.model.alpha,
        cfg.model.beta,
        cfg.model.t0,
        cfg.model.omega,
        cfg.model.epsilon,
        cfg.initial.x,
        cfg.initial.v,
        g.v_star.n,
        g.gamma.n,
        s.chaotic
    );
    let _ = writeln!(
        o,
        r#"<defs><clipPath id="plot"><rect x="{LEFT}" y="{TOP}" width="{}" height="{}"/></clipPath></defs>"#,
        px(pw),
        px(ph)
    );
    let _ = writeln!(
        o,
        r##"<rect x="{LEFT}" y="{TOP}" width="{}" height="{}" fill="none" stroke="#000"/>"##,
        px(pw),
        px(ph)
    );

    // Ticks and labels.
    for (axis_max, is_x) in [(vmax, true), (gmax, false)] {
        let step = tick_step(axis_max);
        let mut k = 0;
        loop {
            let val = step * k as f64;
            if val > axis_max * (1.0 + 1e-9) {
                break;
            }
            if is_x {
                let x = px(sx(val));
                let _ = writeln!(
                    o,
                    r##"<line x1="{x}" y1="{}" x2="{x}" y2="{}" stroke="#000"/>"##,
                    px(TOP + ph),
                    px(TOP + ph + 5.0)
                );
                let _ = writeln!(
                    o,
                    r#"<text x="{x}" y="{}" text-anchor="middle">{}</text>"#,
                    px(TOP + ph + 20.0),
                    coord(val)
                );
            } else {
                let y = px(sy(val));
                let _ = writeln!(
                    o,
                    r##"<line x1="{}" y1="{y}" x2="{LEFT}" y2="{y}" stroke="#000"/>"##,
                    px(LEFT - 5.0)
                );
                let _ = writeln!(
                    o,
                    r#"<text x="{}" y="{}" text-anchor="end">{}</text>"#,
                    px(LEFT - 8.0),
                    px(sy(val) + 4.0),
                    coord(val)
                );
            }
            k += 1;
        }
    }
    let _ = writeln!(
        o,
        r#"<text x="{}" y="{}" text-anchor="middle" font-size="15">v*</text>"#,
        px(LEFT + pw / 2.0),
        px(H - 25.0)
    );
    let _ = writeln!(
        o,
        r#"<text x="22" y="{}" text-anchor="middle" font-size="15" transform="rotate(-90 22 {})">γ</text>"#,
        px(TOP + ph / 2.0),
        px(TOP + ph / 2.0)
    );

    // Points.
    let r = (0.28 * pw / g.v_star.n as f64).clamp(0.8, 4.0);
    let _ = writeln!(o, r##"<g clip-path="url(#plot)" fill="#1f4fd6">"##);
    for p in rec.points.iter().filter(|p| p.chaotic) {
        let _ = writeln!(
            o,
            r#"<circle cx="{}" cy="{}" r="{}"/>"#,
            px(sx(p.v_star)),
            px(sy(p.gamma)),
            px(r)
        );
    }
    let _ = writeln!(o, "</g>");
    if s.unbounded > 0 {
        let _ = writeln!(o, r##"<g clip-path="url(#plot)" fill="#999">"##);
        for p in rec.points.iter().filter(|p| p.class == "unbounded") {
            let _ = writeln!(
                o,
                r#"<rect x="{}" y="{}" width="{}" height="{}"/>"#,
                px(sx(p.v_star) - r),
                px(sy(p.gamma) - r),
                px(2.0 * r),
                px(2.0 * r)
            );
        }
        let _ = writeln!(o, "</g>");
    }

    // Melnikov threshold, sampled finely and with the cusp itself.
    let cusp = melnikov::cusp(&cfg.model);
    let vs = melnikov::curve_speeds(&cfg.model, vmax, 600);
    let pts: Vec<String> = vs
        .iter()
        .map(|&v| format!("{},{}", px(sx(v)), px(sy(melnikov::gamma_c(&cfg.model, v)))))
        .collect();
    let _ = writeln!(
        o,
        r##"<polyline clip-path="url(#plot)" fill="none" stroke="#d62728" stroke-width="2" points="{}"/>"##,
        pts.join(" ")
    );
    if cusp < vmax {
        let x = px(sx(cusp));
        let _ = writeln!(
            o,
            r##"<line x1="{x}" y1="{TOP}" x2="{x}" y2="{}" stroke="#555" stroke-dasharray="5,4"/>"##,
            px(TOP + ph)
        );
        let _ = writeln!(
            o,
            r##"<text x="{}" y="{}" font-size="12" fill="#333">cusp v* = a/√(2b) ≈ {:.3}</text>"##,
            px(sx(cusp) + 5.0),
            px(TOP + 16.0),
            cusp
        );
    }

    // Legend.
    // Bottom right: below the threshold and past the cusp, where the paper's map is empty.
    let lx = LEFT + pw - 250.0;
    let ly = TOP + ph - 34.0;
    let _ = writeln!(
        o,
        r##"<rect x="{}" y="{}" width="250" height="40" fill="white" fill-opacity="0.85" stroke="#999"/>"##,
        px(lx - 6.0),
        px(ly - 14.0)
    );
    let _ = writeln!(
        o,
        r##"<circle cx="{}" cy="{}" r="3" fill="#1f4fd6"/><text x="{}" y="{}">chaotic (wandering trajectories)</text>"##,
        px(lx + 4.0),
        px(ly - 4.0),
        px(lx + 14.0),
        px(ly)
    );
    let _ = writeln!(
        o,
        r##"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="#d62728" stroke-width="2"/><text x="{}" y="{}">Melnikov threshold γc(v*)</text>"##,
        px(lx - 2.0),
        px(ly + 14.0),
        px(lx + 10.0),
        px(ly + 14.0),
        px(lx + 14.0),
        px(ly + 18.0)
    );
    let _ = writeln!(o, "</svg>");
    o
}

//! The figure: chaotic points as dots over the (v_star, gamma) plane with the Melnikov
//! threshold and the cusp, scaled like the paper's Fig. 3.
//!
//! Written as plain SVG text rather than through a plotting crate: the bytes must not
//! depend on the fonts or the platform of the machine (the report is compared byte for
//! byte in CI), and the figure needs only dots, a polyline and text.

use super::{coord, summary};
use crate::manifest::Manifest;
use crate::melnikov;
use crate::model::Model;
use crate::record::{schema::PointMsg, Recorded};
use std::fmt::Write;

const LEFT: f64 = 80.0;
const RIGHT: f64 = 30.0;
const TOP: f64 = 60.0;
const BOTTOM: f64 = 70.0;

/// Colours of the point classes, shared by every figure.
pub const STICK_SLIP: &str = "#1f4fd6";
pub const SLIP_SLIP: &str = "#ff7f0e";
const MELNIKOV: &str = "#d62728";

/// Round to 0.01 px so the text stays short and stable.
pub(super) fn px(x: f64) -> String {
    coord((x * 100.0).round() / 100.0)
}

/// Tick spacing giving about 6 to 12 ticks over `max`.
pub(super) fn tick_step(max: f64) -> f64 {
    let raw = max / 8.0;
    let p = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * p)
        .find(|&s| s >= raw)
        .unwrap_or(10.0 * p)
}

pub(super) fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// A (v_star, gamma) plane of `w` x `h` pixels: the frame, its scales, and the text
/// being written.
struct Plane {
    w: f64,
    h: f64,
    vmax: f64,
    gmax: f64,
    clip: String,
    o: String,
}

impl Plane {
    /// Open the SVG with a title, a subtitle, axes, ticks and labels.
    fn new(w: f64, h: f64, vmax: f64, gmax: f64, title: &str, subtitle: &str) -> Plane {
        Plane::at(0.0, 0.0, "plot", (w, h), (vmax, gmax), title, subtitle)
    }

    /// A plane placed at `(x, y)` inside another SVG (a panel), clipped by the clip path
    /// `clip` (unique within the file).
    fn at(
        x: f64,
        y: f64,
        clip: &str,
        (w, h): (f64, f64),
        (vmax, gmax): (f64, f64),
        title: &str,
        subtitle: &str,
    ) -> Plane {
        let mut p = Plane {
            w,
            h,
            vmax,
            gmax,
            clip: clip.to_string(),
            o: String::new(),
        };
        let (pw, ph) = (p.pw(), p.ph());
        let o = &mut p.o;
        let _ = writeln!(
            o,
            r#"<svg xmlns="http://www.w3.org/2000/svg" x="{}" y="{}" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="13">"#,
            px(x),
            px(y)
        );
        let _ = writeln!(o, r#"<rect width="{w}" height="{h}" fill="white"/>"#);
        let _ = writeln!(
            o,
            r#"<text x="{}" y="24" text-anchor="middle" font-size="15">{}</text>"#,
            px(w / 2.0),
            esc(title)
        );
        let _ = writeln!(
            o,
            r##"<text x="{}" y="44" text-anchor="middle" font-size="10" fill="#444">{}</text>"##,
            px(w / 2.0),
            esc(subtitle)
        );
        let _ = writeln!(
            o,
            r#"<defs><clipPath id="{clip}"><rect x="{LEFT}" y="{TOP}" width="{}" height="{}"/></clipPath></defs>"#,
            px(pw),
            px(ph)
        );
        let _ = writeln!(
            o,
            r##"<rect x="{LEFT}" y="{TOP}" width="{}" height="{}" fill="none" stroke="#000"/>"##,
            px(pw),
            px(ph)
        );
        p.ticks();
        p
    }

    fn pw(&self) -> f64 {
        self.w - LEFT - RIGHT
    }

    fn ph(&self) -> f64 {
        self.h - TOP - BOTTOM
    }

    fn sx(&self, v: f64) -> f64 {
        LEFT + v / self.vmax * self.pw()
    }

    fn sy(&self, g: f64) -> f64 {
        TOP + self.ph() - g / self.gmax * self.ph()
    }

    fn ticks(&mut self) {
        let (pw, ph) = (self.pw(), self.ph());
        for (axis_max, is_x) in [(self.vmax, true), (self.gmax, false)] {
            let step = tick_step(axis_max);
            let mut k = 0;
            loop {
                let val = step * k as f64;
                if val > axis_max * (1.0 + 1e-9) {
                    break;
                }
                if is_x {
                    let x = px(self.sx(val));
                    let _ = writeln!(
                        self.o,
                        r##"<line x1="{x}" y1="{}" x2="{x}" y2="{}" stroke="#000"/>"##,
                        px(TOP + ph),
                        px(TOP + ph + 5.0)
                    );
                    let _ = writeln!(
                        self.o,
                        r#"<text x="{x}" y="{}" text-anchor="middle">{}</text>"#,
                        px(TOP + ph + 20.0),
                        coord(val)
                    );
                } else {
                    let y = px(self.sy(val));
                    let _ = writeln!(
                        self.o,
                        r##"<line x1="{}" y1="{y}" x2="{LEFT}" y2="{y}" stroke="#000"/>"##,
                        px(LEFT - 5.0)
                    );
                    let _ = writeln!(
                        self.o,
                        r#"<text x="{}" y="{}" text-anchor="end">{}</text>"#,
                        px(LEFT - 8.0),
                        px(self.sy(val) + 4.0),
                        coord(val)
                    );
                }
                k += 1;
            }
        }
        let _ = writeln!(
            self.o,
            r#"<text x="{}" y="{}" text-anchor="middle" font-size="15">v*</text>"#,
            px(LEFT + pw / 2.0),
            px(self.h - 25.0)
        );
        let _ = writeln!(
            self.o,
            r#"<text x="22" y="{}" text-anchor="middle" font-size="15" transform="rotate(-90 22 {})">γ</text>"#,
            px(TOP + ph / 2.0),
            px(TOP + ph / 2.0)
        );
    }

    /// One dot of radius `r` per point, in `fill`.
    fn dots<'a>(&mut self, points: impl Iterator<Item = &'a PointMsg>, fill: &str, r: f64) {
        let _ = writeln!(
            self.o,
            r##"<g clip-path="url(#{})" fill="{fill}">"##,
            self.clip
        );
        for p in points {
            let _ = writeln!(
                self.o,
                r#"<circle cx="{}" cy="{}" r="{}"/>"#,
                px(self.sx(p.v_star)),
                px(self.sy(p.gamma)),
                px(r)
            );
        }
        let _ = writeln!(self.o, "</g>");
    }

    /// One ring of radius `r` per point, in `stroke`.
    fn rings<'a>(&mut self, points: impl Iterator<Item = &'a PointMsg>, stroke: &str, r: f64) {
        let _ = writeln!(
            self.o,
            r##"<g clip-path="url(#{})" fill="none" stroke="{stroke}" stroke-width="1">"##,
            self.clip
        );
        for p in points {
            let _ = writeln!(
                self.o,
                r#"<circle cx="{}" cy="{}" r="{}"/>"#,
                px(self.sx(p.v_star)),
                px(self.sy(p.gamma)),
                px(r)
            );
        }
        let _ = writeln!(self.o, "</g>");
    }

    /// One grey square of half-width `r` per point.
    fn squares<'a>(&mut self, points: impl Iterator<Item = &'a PointMsg>, r: f64) {
        let _ = writeln!(
            self.o,
            r##"<g clip-path="url(#{})" fill="#999">"##,
            self.clip
        );
        for p in points {
            let _ = writeln!(
                self.o,
                r#"<rect x="{}" y="{}" width="{}" height="{}"/>"#,
                px(self.sx(p.v_star) - r),
                px(self.sy(p.gamma) - r),
                px(2.0 * r),
                px(2.0 * r)
            );
        }
        let _ = writeln!(self.o, "</g>");
    }

    /// The Melnikov threshold, sampled finely and with the cusp itself, and the cusp line.
    fn melnikov(&mut self, m: &Model) {
        let cusp = melnikov::cusp(m);
        let vs = melnikov::curve_speeds(m, self.vmax, 600);
        let pts: Vec<String> = vs
            .iter()
            .map(|&v| {
                format!(
                    "{},{}",
                    px(self.sx(v)),
                    px(self.sy(melnikov::gamma_c(m, v)))
                )
            })
            .collect();
        let _ = writeln!(
            self.o,
            r##"<polyline clip-path="url(#{})" fill="none" stroke="{MELNIKOV}" stroke-width="2" points="{}"/>"##,
            self.clip,
            pts.join(" ")
        );
        if cusp < self.vmax {
            let x = px(self.sx(cusp));
            let labelled = self.w >= 500.0;
            let _ = writeln!(
                self.o,
                r##"<line x1="{x}" y1="{TOP}" x2="{x}" y2="{}" stroke="#555" stroke-dasharray="5,4"/>"##,
                px(TOP + self.ph())
            );
            if !labelled {
                return;
            }
            // Right of the line, or left of it when the line is near the right edge.
            let (x, anchor) = if self.sx(cusp) + 170.0 < self.w - RIGHT {
                (self.sx(cusp) + 5.0, "start")
            } else {
                (self.sx(cusp) - 5.0, "end")
            };
            let _ = writeln!(
                self.o,
                r##"<text x="{}" y="{}" font-size="12" fill="#333" text-anchor="{anchor}">cusp v* = a/√(2b) ≈ {:.3}</text>"##,
                px(x),
                px(TOP + 16.0),
                cusp
            );
        }
    }

    /// A legend at the bottom right (below the threshold and past the cusp, where the
    /// paper's map is empty): a dot per colour, then the threshold line.
    fn legend(&mut self, entries: &[(&str, String)]) {
        let width = 270.0;
        let rows = entries.len() as f64 + 1.0;
        let lx = LEFT + self.pw() - width;
        let ly = TOP + self.ph() - 18.0 * rows + 4.0;
        let _ = writeln!(
            self.o,
            r##"<rect x="{}" y="{}" width="{width}" height="{}" fill="white" fill-opacity="0.85" stroke="#999"/>"##,
            px(lx - 6.0),
            px(ly - 14.0),
            px(18.0 * rows + 4.0)
        );
        let mut y = ly;
        for (fill, label) in entries {
            let _ = writeln!(
                self.o,
                r##"<circle cx="{}" cy="{}" r="3" fill="{fill}"/><text x="{}" y="{}">{}</text>"##,
                px(lx + 4.0),
                px(y - 4.0),
                px(lx + 14.0),
                px(y),
                esc(label)
            );
            y += 18.0;
        }
        let _ = writeln!(
            self.o,
            r##"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{MELNIKOV}" stroke-width="2"/><text x="{}" y="{}">Melnikov threshold γc(v*)</text>"##,
            px(lx - 2.0),
            px(y - 4.0),
            px(lx + 10.0),
            px(y - 4.0),
            px(lx + 14.0),
            px(y)
        );
    }

    fn finish(mut self) -> String {
        let _ = writeln!(self.o, "</svg>");
        self.o
    }
}

fn chaotic_of<'a>(
    points: &'a [PointMsg],
    kind: &'static str,
) -> impl Iterator<Item = &'a PointMsg> {
    points
        .iter()
        .filter(move |p| p.chaotic && p.chaos_type == kind)
}

/// The map: chaotic points in two colours (stick-slip, slip-slip), the threshold and the
/// cusp, scaled like the paper's Fig. 3.
pub fn figure(manifest: &Manifest, rec: &Recorded) -> String {
    let cfg = &rec.config;
    let g = cfg.grid();
    let s = summary(&rec.points);
    let m = &cfg.model;
    let subtitle = format!(
        "a={} b={} alpha={} beta={} T0={} omega={} eps={} (reconstructed), x(0)={} v(0)={}; {} x {} grid, {}, {} chaotic",
        m.a, m.b, m.alpha, m.beta, m.t0, m.omega, m.epsilon, cfg.initial.x, cfg.initial.v,
        g.v_star.n, g.gamma.n, cfg.integration.method, s.chaotic
    );
    let mut p = Plane::new(
        760.0,
        600.0,
        g.v_star.max,
        g.gamma.max,
        &manifest.title,
        &subtitle,
    );
    let r = (0.28 * p.pw() / g.v_star.n as f64).clamp(0.8, 4.0);
    p.dots(chaotic_of(&rec.points, "stick-slip"), STICK_SLIP, r);
    p.dots(chaotic_of(&rec.points, "slip-slip"), SLIP_SLIP, r);
    if s.unbounded + s.zeno > 0 {
        p.squares(
            rec.points
                .iter()
                .filter(|p| p.class == "unbounded" || p.class == "zeno"),
            r,
        );
    }
    p.melnikov(m);
    let proxy = if cfg.method() == crate::integrate::Method::Rk4 {
        " (rk4 proxy)"
    } else {
        ""
    };
    p.legend(&[
        (
            STICK_SLIP,
            format!("stick-slip chaos{proxy}: {}", s.stick_slip),
        ),
        (
            SLIP_SLIP,
            format!("slip-slip chaos{proxy}: {}", s.slip_slip),
        ),
    ]);
    p.finish()
}

/// The points whose verdict differs between two maps of the same grid: `rec` against
/// `other` (named `other_name`).
pub fn changes(rec: &Recorded, other: &Recorded, other_name: &str) -> String {
    let cfg = &rec.config;
    let g = cfg.grid();
    let pairs = || rec.points.iter().zip(&other.points);
    let gained: Vec<&PointMsg> = pairs()
        .filter(|(a, b)| a.chaotic && !b.chaotic)
        .map(|(a, _)| a)
        .collect();
    let lost: Vec<&PointMsg> = pairs()
        .filter(|(a, b)| !a.chaotic && b.chaotic)
        .map(|(a, _)| a)
        .collect();
    let subtitle = format!(
        "{} chaotic here and regular in {other_name}; {} the other way",
        gained.len(),
        lost.len()
    );
    let title = format!(
        "Verdicts that change: {} against {other_name}",
        cfg.integration.method
    );
    let mut p = Plane::new(560.0, 460.0, g.v_star.max, g.gamma.max, &title, &subtitle);
    let r = (0.4 * (p.pw() / g.v_star.n as f64).min(p.ph() / g.gamma.n as f64)).clamp(1.0, 4.0);
    p.dots(gained.into_iter(), STICK_SLIP, r);
    p.dots(lost.into_iter(), SLIP_SLIP, r);
    p.melnikov(&cfg.model);
    p.legend(&[
        (
            STICK_SLIP,
            format!("chaotic only with {}", cfg.integration.method),
        ),
        (SLIP_SLIP, format!("chaotic only in {other_name}")),
    ]);
    p.finish()
}

/// The opening of a page of panels: a white `w` x `h` sheet with `title` centred on top.
pub(super) fn titled_page(w: f64, h: f64, title: &str) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="13">"#
    );
    let _ = writeln!(o, r#"<rect width="{w}" height="{h}" fill="white"/>"#);
    let _ = writeln!(
        o,
        r#"<text x="{}" y="28" text-anchor="middle" font-size="16">{}</text>"#,
        px(w / 2.0),
        esc(title)
    );
    o
}

/// A study's small multiples: one panel per variant in the Fig. 3 style, the first
/// variant first, and on every other panel the points whose verdict differs from it.
pub fn small_multiples(title: &str, panels: &[(&str, &Recorded)]) -> String {
    const PW: f64 = 420.0;
    const PH: f64 = 380.0;
    let cols = match panels.len() {
        0 | 1 => 1,
        2 | 4 => 2,
        _ => 3,
    };
    let rows = panels.len().div_ceil(cols);
    let (w, h) = (PW * cols as f64, 50.0 + PH * rows as f64 + 40.0);
    let mut o = titled_page(w, h, title);
    let base = panels.first().map(|(_, r)| *r);
    for (n, (label, rec)) in panels.iter().enumerate() {
        let g = rec.config.grid();
        let same_grid = base.is_some_and(|b| b.config.grid == rec.config.grid);
        let chaotic = rec.points.iter().filter(|p| p.chaotic).count();
        let subtitle = match (n, base) {
            (0, _) => format!("{chaotic} chaotic; the others are compared with this one"),
            (_, Some(b)) if same_grid => {
                let differ = rec
                    .points
                    .iter()
                    .zip(&b.points)
                    .filter(|(a, b)| a.chaotic != b.chaotic)
                    .count();
                format!("{chaotic} chaotic, {differ} verdicts differ from the first")
            }
            _ => format!("{chaotic} chaotic (another grid: not compared)"),
        };
        let mut p = Plane::at(
            PW * (n % cols) as f64,
            50.0 + PH * (n / cols) as f64,
            &format!("panel-{n}"),
            (PW, PH),
            (g.v_star.max, g.gamma.max),
            label,
            &subtitle,
        );
        let r = (0.3 * (p.pw() / g.v_star.n as f64).min(p.ph() / g.gamma.n as f64)).clamp(0.5, 3.0);
        match base {
            Some(b) if n > 0 && same_grid => {
                let pairs = || rec.points.iter().zip(&b.points);
                p.dots(
                    pairs()
                        .filter(|(a, b)| a.chaotic && b.chaotic)
                        .map(|(a, _)| a),
                    STICK_SLIP,
                    r,
                );
                p.dots(
                    pairs()
                        .filter(|(a, b)| a.chaotic && !b.chaotic)
                        .map(|(a, _)| a),
                    SLIP_SLIP,
                    r,
                );
                p.rings(
                    pairs()
                        .filter(|(a, b)| !a.chaotic && b.chaotic)
                        .map(|(a, _)| a),
                    "#000",
                    r,
                );
            }
            _ => p.dots(rec.points.iter().filter(|p| p.chaotic), STICK_SLIP, r),
        }
        p.melnikov(&rec.config.model);
        o.push_str(&p.finish());
    }
    let ly = h - 18.0;
    let _ = writeln!(
        o,
        r##"<circle cx="20" cy="{}" r="3" fill="{STICK_SLIP}"/><text x="30" y="{}">chaotic (in the first panel too)</text><circle cx="270" cy="{}" r="3" fill="{SLIP_SLIP}"/><text x="280" y="{}">chaotic here only</text><circle cx="420" cy="{}" r="3" fill="none" stroke="#000"/><text x="430" y="{}">chaotic in the first panel only</text><line x1="660" y1="{}" x2="675" y2="{}" stroke="{MELNIKOV}" stroke-width="2"/><text x="682" y="{}">Melnikov threshold</text>"##,
        px(ly - 4.0),
        px(ly),
        px(ly - 4.0),
        px(ly),
        px(ly - 4.0),
        px(ly),
        px(ly - 4.0),
        px(ly - 4.0),
        px(ly)
    );
    let _ = writeln!(o, "</svg>");
    o
}

/// Several verdicts of one map side by side (a panel per indicator), each panel's points
/// that differ from the first panel's marked.
pub fn indicator_maps(title: &str, rec: &Recorded, panels: &[(&str, Vec<bool>)]) -> String {
    const PW: f64 = 420.0;
    const PH: f64 = 380.0;
    let g = rec.config.grid();
    let (w, h) = (PW * panels.len() as f64, 50.0 + PH + 40.0);
    let mut o = titled_page(w, h, title);
    let base = &panels[0].1;
    for (n, (label, chaotic)) in panels.iter().enumerate() {
        let count = chaotic.iter().filter(|&&c| c).count();
        let differ = chaotic.iter().zip(base).filter(|(a, b)| a != b).count();
        let subtitle = if n == 0 {
            format!("{count} chaotic")
        } else {
            format!("{count} chaotic, {differ} differ from {}", panels[0].0)
        };
        let mut p = Plane::at(
            PW * n as f64,
            50.0,
            &format!("indicator-{n}"),
            (PW, PH),
            (g.v_star.max, g.gamma.max),
            label,
            &subtitle,
        );
        let r = (0.3 * (p.pw() / g.v_star.n as f64).min(p.ph() / g.gamma.n as f64)).clamp(0.5, 3.0);
        let pick = |f: &dyn Fn(bool, bool) -> bool| -> Vec<&PointMsg> {
            rec.points
                .iter()
                .zip(chaotic.iter().zip(base))
                .filter(|(_, (a, b))| f(**a, **b))
                .map(|(p, _)| p)
                .collect()
        };
        p.dots(pick(&|a, b| a && (b || n == 0)).into_iter(), STICK_SLIP, r);
        p.dots(pick(&|a, b| a && !b && n > 0).into_iter(), SLIP_SLIP, r);
        p.rings(pick(&|a, b| !a && b && n > 0).into_iter(), "#000", r);
        p.melnikov(&rec.config.model);
        o.push_str(&p.finish());
    }
    let ly = h - 18.0;
    let first = esc(panels[0].0);
    let _ = writeln!(
        o,
        r##"<circle cx="20" cy="{}" r="3" fill="{STICK_SLIP}"/><text x="30" y="{}">chaotic (by {first} too)</text><circle cx="260" cy="{}" r="3" fill="{SLIP_SLIP}"/><text x="270" y="{}">chaotic here only</text><circle cx="420" cy="{}" r="3" fill="none" stroke="#000"/><text x="430" y="{}">chaotic by {first} only</text>"##,
        px(ly - 4.0),
        px(ly),
        px(ly - 4.0),
        px(ly),
        px(ly - 4.0),
        px(ly)
    );
    let _ = writeln!(o, "</svg>");
    o
}

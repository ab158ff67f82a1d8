//! The (v_star, gamma) plane that every map figure is drawn on: frame, ticks, dots, rings,
//! cells, the Melnikov curve and a legend, as plain SVG text (see `svg.rs` on why).

use super::coord;
use crate::melnikov;
use crate::model::Model;
use crate::record::schema::PointMsg;
use std::fmt::Write;

pub(super) const LEFT: f64 = 80.0;
pub(super) const RIGHT: f64 = 30.0;
pub(super) const TOP: f64 = 60.0;
pub(super) const BOTTOM: f64 = 70.0;

/// Colours of the point classes, shared by every figure.
pub const STICK_SLIP: &str = "#1f4fd6";
pub const SLIP_SLIP: &str = "#ff7f0e";
pub(super) const MELNIKOV: &str = "#d62728";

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
pub(super) struct Plane {
    pub(super) w: f64,
    pub(super) h: f64,
    pub(super) vmax: f64,
    pub(super) gmax: f64,
    pub(super) clip: String,
    pub(super) o: String,
}

impl Plane {
    /// Open the SVG with a title, a subtitle, axes, ticks and labels.
    pub(super) fn new(w: f64, h: f64, vmax: f64, gmax: f64, title: &str, subtitle: &str) -> Plane {
        Plane::at(0.0, 0.0, "plot", (w, h), (vmax, gmax), title, subtitle)
    }

    /// A plane placed at `(x, y)` inside another SVG (a panel), clipped by the clip path
    /// `clip` (unique within the file).
    pub(super) fn at(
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

    pub(super) fn pw(&self) -> f64 {
        self.w - LEFT - RIGHT
    }

    pub(super) fn ph(&self) -> f64 {
        self.h - TOP - BOTTOM
    }

    pub(super) fn sx(&self, v: f64) -> f64 {
        LEFT + v / self.vmax * self.pw()
    }

    pub(super) fn sy(&self, g: f64) -> f64 {
        TOP + self.ph() - g / self.gmax * self.ph()
    }

    pub(super) fn ticks(&mut self) {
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
    pub(super) fn dots<'a>(
        &mut self,
        points: impl Iterator<Item = &'a PointMsg>,
        fill: &str,
        r: f64,
    ) {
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
    pub(super) fn rings<'a>(
        &mut self,
        points: impl Iterator<Item = &'a PointMsg>,
        stroke: &str,
        r: f64,
    ) {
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
    pub(super) fn squares<'a>(&mut self, points: impl Iterator<Item = &'a PointMsg>, r: f64) {
        self.rects(points, r##"fill="#999""##, (r, r));
    }

    /// One filled cell per point, centred on its node, `dv` by `dg` in plane units.
    pub(super) fn cells<'a>(
        &mut self,
        points: impl Iterator<Item = &'a PointMsg>,
        fill: &str,
        (dv, dg): (f64, f64),
    ) {
        let (cw, ch) = (dv / self.vmax * self.pw(), dg / self.gmax * self.ph());
        let style = format!(r#"fill="{fill}" shape-rendering="crispEdges""#);
        self.rects(points, &style, (0.5 * cw, 0.5 * ch));
    }

    /// One rectangle of half-sizes `(hw, hh)` pixels per point, centred on it, in a group
    /// with the attributes `style`.
    fn rects<'a>(
        &mut self,
        points: impl Iterator<Item = &'a PointMsg>,
        style: &str,
        (hw, hh): (f64, f64),
    ) {
        let _ = writeln!(self.o, r#"<g clip-path="url(#{})" {style}>"#, self.clip);
        for p in points {
            let _ = writeln!(
                self.o,
                r#"<rect x="{}" y="{}" width="{}" height="{}"/>"#,
                px(self.sx(p.v_star) - hw),
                px(self.sy(p.gamma) - hh),
                px(2.0 * hw),
                px(2.0 * hh)
            );
        }
        let _ = writeln!(self.o, "</g>");
    }

    /// The Melnikov threshold, sampled finely and with the cusp itself, and the cusp line.
    pub(super) fn melnikov(&mut self, m: &Model) {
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
    pub(super) fn legend(&mut self, entries: &[(&str, String)]) {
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

    pub(super) fn finish(mut self) -> String {
        let _ = writeln!(self.o, "</svg>");
        self.o
    }
}

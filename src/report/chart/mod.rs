//! The one layout engine of every figure: a page, panels with two linear axes (the
//! (v*, gamma) plane of the maps is one, see `plane.rs`), their ticks and labels, and
//! legends. Written as plain SVG text rather than through a plotting crate: the bytes must
//! not depend on the fonts or the platform of the machine (the reports are compared byte
//! for byte in CI), and the figures need only marks, lines and text.
//!
//! No font is measured, so a text's width is estimated from its length, generously, and a
//! text estimated wider than its room is set in a smaller font, so that a title never runs
//! off its picture. Legends are laid out in rows below a panel, never over its data.

mod legend;
mod text;

pub use legend::{legend, legend_height, Mark};
pub use text::{esc, px, text, text_width};

use super::coord;
use std::fmt::Write;

/// The room around a panel's data area, in pixels (the top grows by [`SUBTITLE_ROOM`]
/// when the panel has a subtitle).
const LEFT: f64 = 66.0;
const RIGHT: f64 = 20.0;
const TOP: f64 = 34.0;
const BOTTOM: f64 = 46.0;
const SUBTITLE_ROOM: f64 = 18.0;

const TITLE_SIZE: f64 = 14.0;
const SUBTITLE_SIZE: f64 = 10.0;
const LABEL_SIZE: f64 = 13.0;
const TICK_SIZE: f64 = 11.0;

/// Tick spacing giving about 6 to 12 ticks over a span.
pub fn tick_step(span: f64) -> f64 {
    let raw = span / 8.0;
    let p = libm::pow(10.0, libm::log10(raw).floor());
    [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * p)
        .find(|&s| s >= raw)
        .unwrap_or(10.0 * p)
}

/// Values `lo..=hi` padded by 4% each side (or by 1 around a single value), for a range
/// that does not clip its extremes.
pub fn padded(lo: f64, hi: f64) -> (f64, f64) {
    if !(lo.is_finite() && hi.is_finite()) {
        return (-1.0, 1.0);
    }
    let span = hi - lo;
    if span <= 0.0 {
        return (lo - 1.0, hi + 1.0);
    }
    (lo - 0.04 * span, hi + 0.04 * span)
}

/// The range of `values` (finite ones), padded.
pub fn range_of(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    padded(lo, hi)
}

/// The opening of a white `w` x `h` page with `title` centred on top; close it with
/// `</svg>`.
pub fn page(w: f64, h: f64, title: &str) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="13">"#
    );
    let _ = writeln!(o, r#"<rect width="{w}" height="{h}" fill="white"/>"#);
    if !title.is_empty() {
        let _ = writeln!(
            o,
            "{}",
            text(
                w / 2.0,
                28.0,
                16.0,
                w - 16.0,
                r#"text-anchor="middle""#,
                title
            )
        );
    }
    o
}

/// A line of grey small print at `(x, y)`, fitted into `room` pixels: a figure's caption.
pub fn caption(x: f64, y: f64, room: f64, s: &str) -> String {
    text(x, y, TICK_SIZE, room, r##"fill="#444""##, s)
}

/// A panel's axes: the ranges and their labels.
pub struct Axes<'a> {
    pub x: (f64, f64),
    pub y: (f64, f64),
    pub x_label: &'a str,
    pub y_label: &'a str,
}

/// One panel at `(x, y)` of `w` x `h` pixels inside a page: a frame, ticks, labels, a title
/// (and a subtitle), and marks drawn in data coordinates, clipped to the data area.
pub struct Chart {
    w: f64,
    h: f64,
    top: f64,
    x: (f64, f64),
    y: (f64, f64),
    clip: String,
    o: String,
}

impl Chart {
    /// A panel with a title; `clip` names its clip path (unique within the page).
    pub fn new(at: (f64, f64), size: (f64, f64), axes: &Axes, title: &str, clip: &str) -> Chart {
        Chart::titled(at, size, axes, (title, ""), clip)
    }

    /// A panel with a title and a subtitle (none when empty).
    pub fn titled(
        at: (f64, f64),
        (w, h): (f64, f64),
        axes: &Axes,
        (title, subtitle): (&str, &str),
        clip: &str,
    ) -> Chart {
        let top = if subtitle.is_empty() {
            TOP
        } else {
            TOP + SUBTITLE_ROOM
        };
        let mut c = Chart {
            w,
            h,
            top,
            x: axes.x,
            y: axes.y,
            clip: clip.into(),
            o: String::new(),
        };
        let (pw, ph) = (c.pw(), c.ph());
        let _ = writeln!(
            c.o,
            r#"<svg x="{}" y="{}" width="{w}" height="{h}" viewBox="0 0 {w} {h}">"#,
            px(at.0),
            px(at.1)
        );
        if !title.is_empty() {
            let mid = r#"text-anchor="middle""#;
            let _ = writeln!(
                c.o,
                "{}",
                text(w / 2.0, 22.0, TITLE_SIZE, w - 12.0, mid, title)
            );
        }
        if !subtitle.is_empty() {
            let _ = writeln!(
                c.o,
                "{}",
                text(
                    w / 2.0,
                    40.0,
                    SUBTITLE_SIZE,
                    w - 12.0,
                    r##"text-anchor="middle" fill="#444""##,
                    subtitle
                )
            );
        }
        let _ = writeln!(
            c.o,
            r#"<defs><clipPath id="{clip}"><rect x="{LEFT}" y="{top}" width="{}" height="{}"/></clipPath></defs>"#,
            px(pw),
            px(ph)
        );
        let _ = writeln!(
            c.o,
            r##"<rect x="{LEFT}" y="{top}" width="{}" height="{}" fill="none" stroke="#000"/>"##,
            px(pw),
            px(ph)
        );
        c.ticks(axes.x_label, axes.y_label);
        c
    }

    /// The width of the data area.
    pub fn pw(&self) -> f64 {
        self.w - LEFT - RIGHT
    }

    /// The height of the data area.
    pub fn ph(&self) -> f64 {
        self.h - self.top - BOTTOM
    }

    /// The data area: left, top, right, bottom, in the panel's pixels.
    pub fn area(&self) -> (f64, f64, f64, f64) {
        (LEFT, self.top, LEFT + self.pw(), self.top + self.ph())
    }

    pub fn sx(&self, x: f64) -> f64 {
        LEFT + (x - self.x.0) / (self.x.1 - self.x.0) * self.pw()
    }

    pub fn sy(&self, y: f64) -> f64 {
        self.top + self.ph() - (y - self.y.0) / (self.y.1 - self.y.0) * self.ph()
    }

    /// The text being written, for marks of a figure's own.
    pub fn out(&mut self) -> &mut String {
        &mut self.o
    }

    fn ticks(&mut self, x_label: &str, y_label: &str) {
        let (pw, ph) = (self.pw(), self.ph());
        let base = self.top + ph;
        for vertical in [false, true] {
            let (lo, hi) = if vertical { self.y } else { self.x };
            let step = tick_step(hi - lo);
            // Within a rounding error of either end, a tick is drawn at it.
            let first = (lo / step - 1e-9).ceil() as i64;
            let last = (hi / step + 1e-9).floor() as i64;
            for n in first..=last {
                // Multiples of the step, so that 0 reads 0 and not -0.
                let val = n as f64 * step + 0.0;
                let label = coord(val);
                if vertical {
                    let y = px(self.sy(val));
                    let _ = writeln!(
                        self.o,
                        r##"<line x1="{}" y1="{y}" x2="{LEFT}" y2="{y}" stroke="#000"/><text x="{}" y="{}" text-anchor="end" font-size="{TICK_SIZE}">{label}</text>"##,
                        px(LEFT - 4.0),
                        px(LEFT - 6.0),
                        px(self.sy(val) + 4.0)
                    );
                } else {
                    let x = px(self.sx(val));
                    let _ = writeln!(
                        self.o,
                        r##"<line x1="{x}" y1="{}" x2="{x}" y2="{}" stroke="#000"/><text x="{x}" y="{}" text-anchor="middle" font-size="{TICK_SIZE}">{label}</text>"##,
                        px(base),
                        px(base + 4.0),
                        px(base + 16.0)
                    );
                }
            }
        }
        let _ = writeln!(
            self.o,
            "{}",
            text(
                LEFT + pw / 2.0,
                self.h - 10.0,
                LABEL_SIZE,
                pw,
                r#"text-anchor="middle""#,
                x_label
            )
        );
        let mid = self.top + ph / 2.0;
        let _ = writeln!(
            self.o,
            "{}",
            text(
                18.0,
                mid,
                LABEL_SIZE,
                ph,
                &format!(
                    r#"text-anchor="middle" transform="rotate(-90 18 {})""#,
                    px(mid)
                ),
                y_label
            )
        );
    }

    /// A line through `points`, broken where a value is not finite.
    pub fn line(&mut self, points: &[(f64, f64)], stroke: &str, width: f64) {
        for run in points.split(|(x, y)| !(x.is_finite() && y.is_finite())) {
            if run.is_empty() {
                continue;
            }
            let pts: Vec<String> = run
                .iter()
                .map(|&(x, y)| format!("{},{}", px(self.sx(x)), px(self.sy(y))))
                .collect();
            let _ = writeln!(
                self.o,
                r#"<polyline clip-path="url(#{})" fill="none" stroke="{stroke}" stroke-width="{width}" points="{}"/>"#,
                self.clip,
                pts.join(" ")
            );
        }
    }

    /// One dot of radius `r` per point.
    pub fn dots(&mut self, points: &[(f64, f64)], fill: &str, r: f64) {
        self.circles(points, &format!(r#"fill="{fill}""#), r);
    }

    /// One circle of radius `r` per point, in a group with the attributes `style`.
    pub fn circles(&mut self, points: &[(f64, f64)], style: &str, r: f64) {
        let _ = writeln!(self.o, r#"<g clip-path="url(#{})" {style}>"#, self.clip);
        for &(x, y) in points
            .iter()
            .filter(|(x, y)| x.is_finite() && y.is_finite())
        {
            let _ = writeln!(
                self.o,
                r#"<circle cx="{}" cy="{}" r="{}"/>"#,
                px(self.sx(x)),
                px(self.sy(y)),
                px(r)
            );
        }
        let _ = writeln!(self.o, "</g>");
    }

    /// One rectangle of half-sizes `(hw, hh)` pixels per point, centred on it, in a group
    /// with the attributes `style`.
    pub fn rects(&mut self, points: &[(f64, f64)], style: &str, (hw, hh): (f64, f64)) {
        let _ = writeln!(self.o, r#"<g clip-path="url(#{})" {style}>"#, self.clip);
        for &(x, y) in points {
            let _ = writeln!(
                self.o,
                r#"<rect x="{}" y="{}" width="{}" height="{}"/>"#,
                px(self.sx(x) - hw),
                px(self.sy(y) - hh),
                px(2.0 * hw),
                px(2.0 * hh)
            );
        }
        let _ = writeln!(self.o, "</g>");
    }

    /// A dashed vertical line at `x` with a label at its top.
    pub fn mark_x(&mut self, x: f64, stroke: &str, label: &str) {
        let sx = px(self.sx(x));
        let _ = writeln!(
            self.o,
            r#"<line clip-path="url(#{})" x1="{sx}" y1="{}" x2="{sx}" y2="{}" stroke="{stroke}" stroke-width="1.5" stroke-dasharray="5,3"/><text x="{}" y="{}" font-size="{TICK_SIZE}" fill="{stroke}">{}</text>"#,
            self.clip,
            px(self.top),
            px(self.top + self.ph()),
            px(self.sx(x) + 4.0),
            px(self.top + 13.0),
            esc(label)
        );
    }

    /// Cells of a `cols` x `rows` raster over the data area, `(col, row, shade)` with row 0
    /// at the bottom; cells of one shade share a path of unit squares.
    pub fn cells(
        &mut self,
        cols: usize,
        rows: usize,
        cells: &[(usize, usize, usize)],
        shades: &[&str],
    ) {
        let _ = writeln!(
            self.o,
            r#"<g clip-path="url(#{})"><g transform="translate({LEFT} {}) scale({} {})">"#,
            self.clip,
            px(self.top),
            px(self.pw() / cols as f64),
            px(self.ph() / rows as f64)
        );
        for (s, fill) in shades.iter().enumerate() {
            let mut d = String::new();
            for &(c, r, _) in cells.iter().filter(|(_, _, shade)| *shade == s) {
                let _ = write!(d, "M{c} {}h1v1h-1z", rows - 1 - r);
            }
            if !d.is_empty() {
                let _ = writeln!(self.o, r#"<path fill="{fill}" d="{d}"/>"#);
            }
        }
        let _ = writeln!(self.o, "</g></g>");
    }

    /// A band of cells just above the data area, one per column, `colours[k]` for column `k`.
    pub fn strip(&mut self, colours: &[&str], label: &str) {
        let n = colours.len().max(1) as f64;
        let y = self.top - 10.0;
        let _ = writeln!(
            self.o,
            r#"<g transform="translate({LEFT} {}) scale({} 8)">"#,
            px(y),
            px(self.pw() / n)
        );
        let mut k = 0;
        while k < colours.len() {
            let run = colours[k..]
                .iter()
                .take_while(|c| **c == colours[k])
                .count();
            let _ = writeln!(
                self.o,
                r#"<rect x="{k}" width="{run}" height="1" fill="{}"/>"#,
                colours[k]
            );
            k += run;
        }
        let _ = writeln!(
            self.o,
            "</g>{}",
            text(
                LEFT - 4.0,
                y + 8.0,
                10.0,
                LEFT - 6.0,
                r#"text-anchor="end""#,
                label
            )
        );
    }

    pub fn finish(mut self) -> String {
        let _ = writeln!(self.o, "</svg>");
        self.o
    }
}

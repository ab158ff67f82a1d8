//! A panel with two linear axes of any range, for the figures of the kinds beside the map
//! (friction law, orbit diagrams, portraits). Written as SVG text like the map's figure,
//! for the same reason: the bytes depend on nothing but the data (no fonts are measured).

use super::svg::{esc, px, tick_step};
use std::fmt::Write;

const LEFT: f64 = 62.0;
const RIGHT: f64 = 14.0;
const TOP: f64 = 34.0;
const BOTTOM: f64 = 44.0;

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

/// One panel at `(x, y)` of `w` x `h` pixels inside a page.
pub struct Chart {
    w: f64,
    h: f64,
    x: (f64, f64),
    y: (f64, f64),
    clip: String,
    o: String,
}

pub struct Axes<'a> {
    pub x: (f64, f64),
    pub y: (f64, f64),
    pub x_label: &'a str,
    pub y_label: &'a str,
}

impl Chart {
    pub fn new(at: (f64, f64), (w, h): (f64, f64), axes: &Axes, title: &str, clip: &str) -> Chart {
        let mut c = Chart {
            w,
            h,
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
        let _ = writeln!(
            c.o,
            r#"<text x="{}" y="20" text-anchor="middle" font-size="13">{}</text>"#,
            px(LEFT + pw / 2.0),
            esc(title)
        );
        let _ = writeln!(
            c.o,
            r#"<defs><clipPath id="{clip}"><rect x="{LEFT}" y="{TOP}" width="{}" height="{}"/></clipPath></defs>"#,
            px(pw),
            px(ph)
        );
        let _ = writeln!(
            c.o,
            r##"<rect x="{LEFT}" y="{TOP}" width="{}" height="{}" fill="none" stroke="#000"/>"##,
            px(pw),
            px(ph)
        );
        c.ticks(axes.x_label, axes.y_label);
        c
    }

    fn pw(&self) -> f64 {
        self.w - LEFT - RIGHT
    }

    fn ph(&self) -> f64 {
        self.h - TOP - BOTTOM
    }

    pub fn sx(&self, x: f64) -> f64 {
        LEFT + (x - self.x.0) / (self.x.1 - self.x.0) * self.pw()
    }

    pub fn sy(&self, y: f64) -> f64 {
        TOP + self.ph() - (y - self.y.0) / (self.y.1 - self.y.0) * self.ph()
    }

    fn ticks(&mut self, x_label: &str, y_label: &str) {
        let (pw, ph) = (self.pw(), self.ph());
        let base = TOP + ph;
        for vertical in [false, true] {
            let (lo, hi) = if vertical { self.y } else { self.x };
            let step = tick_step(hi - lo);
            let first = (lo / step).ceil() as i64;
            let last = (hi / step).floor() as i64;
            for n in first..=last {
                // Multiples of the step, so that 0 reads 0 and not -0.
                let val = n as f64 * step + 0.0;
                let label = super::coord(val);
                if vertical {
                    let y = px(self.sy(val));
                    let _ = writeln!(
                        self.o,
                        r##"<line x1="{}" y1="{y}" x2="{LEFT}" y2="{y}" stroke="#000"/><text x="{}" y="{}" text-anchor="end" font-size="11">{label}</text>"##,
                        px(LEFT - 4.0),
                        px(LEFT - 6.0),
                        px(self.sy(val) + 4.0)
                    );
                } else {
                    let x = px(self.sx(val));
                    let _ = writeln!(
                        self.o,
                        r##"<line x1="{x}" y1="{}" x2="{x}" y2="{}" stroke="#000"/><text x="{x}" y="{}" text-anchor="middle" font-size="11">{label}</text>"##,
                        px(base),
                        px(base + 4.0),
                        px(base + 16.0)
                    );
                }
            }
        }
        let _ = writeln!(
            self.o,
            r#"<text x="{}" y="{}" text-anchor="middle" font-size="13">{}</text>"#,
            px(LEFT + pw / 2.0),
            px(self.h - 8.0),
            esc(x_label)
        );
        let mid = px(TOP + ph / 2.0);
        let _ = writeln!(
            self.o,
            r#"<text x="16" y="{mid}" text-anchor="middle" font-size="13" transform="rotate(-90 16 {mid})">{}</text>"#,
            esc(y_label)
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
        let _ = writeln!(
            self.o,
            r#"<g clip-path="url(#{})" fill="{fill}">"#,
            self.clip
        );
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

    /// A dashed vertical line at `x` with a label at its top.
    pub fn mark_x(&mut self, x: f64, stroke: &str, label: &str) {
        let sx = px(self.sx(x));
        let _ = writeln!(
            self.o,
            r#"<line clip-path="url(#{})" x1="{sx}" y1="{TOP}" x2="{sx}" y2="{}" stroke="{stroke}" stroke-width="1.5" stroke-dasharray="5,3"/><text x="{}" y="{}" font-size="11" fill="{stroke}">{}</text>"#,
            self.clip,
            px(TOP + self.ph()),
            px(self.sx(x) + 4.0),
            px(TOP + 13.0),
            esc(label)
        );
    }

    /// Cells of a `cols` x `rows` raster over the plot area, `(col, row, shade)` with row 0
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
            r#"<g clip-path="url(#{})"><g transform="translate({LEFT} {TOP}) scale({} {})">"#,
            self.clip,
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

    /// A band of cells just above the plot area, one per column, `colours[k]` for column `k`.
    pub fn strip(&mut self, colours: &[&str], label: &str) {
        let n = colours.len().max(1) as f64;
        let y = TOP - 10.0;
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
            r#"</g><text x="{}" y="{}" text-anchor="end" font-size="10">{}</text>"#,
            px(LEFT - 4.0),
            px(y + 8.0),
            esc(label)
        );
    }

    pub fn finish(mut self) -> String {
        let _ = writeln!(self.o, "</svg>");
        self.o
    }
}

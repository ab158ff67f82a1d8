//! The (v_star, gamma) plane that every map figure is drawn on: a [`Chart`] from 0 to the
//! grid's maxima, with the marks a map needs (a grid point's dot, ring, square or cell),
//! the Melnikov curve and the cusp, and a figure page whose legend sits below the plane.

use super::chart::{self, px, Axes, Chart, Mark};
use crate::melnikov;
use crate::model::Model;
use crate::record::schema::PointMsg;
use std::fmt::Write;

/// Colours of the point classes, shared by every figure.
pub const STICK_SLIP: &str = "#1f4fd6";
pub const SLIP_SLIP: &str = "#ff7f0e";
pub const MELNIKOV: &str = "#d62728";

/// A (v_star, gamma) plane: a chart whose axes run from 0 to `vmax` and to `gmax`.
pub struct Plane {
    chart: Chart,
    w: f64,
    h: f64,
    vmax: f64,
}

fn node(p: &PointMsg) -> (f64, f64) {
    (p.v_star, p.gamma)
}

impl Plane {
    /// A plane of `w` x `h` pixels at the top left of its own figure ([`Plane::page`]).
    pub fn new(w: f64, h: f64, vmax: f64, gmax: f64, title: &str, subtitle: &str) -> Plane {
        Plane::at(0.0, 0.0, "plot", (w, h), (vmax, gmax), title, subtitle)
    }

    /// A plane placed at `(x, y)` inside a page (a panel), clipped by the clip path `clip`
    /// (unique within the page).
    pub fn at(
        x: f64,
        y: f64,
        clip: &str,
        (w, h): (f64, f64),
        (vmax, gmax): (f64, f64),
        title: &str,
        subtitle: &str,
    ) -> Plane {
        let axes = Axes {
            x: (0.0, vmax),
            y: (0.0, gmax),
            x_label: "v*",
            y_label: "γ",
        };
        Plane {
            chart: Chart::titled((x, y), (w, h), &axes, (title, subtitle), clip),
            w,
            h,
            vmax,
        }
    }

    pub fn pw(&self) -> f64 {
        self.chart.pw()
    }

    pub fn ph(&self) -> f64 {
        self.chart.ph()
    }

    pub fn sx(&self, v: f64) -> f64 {
        self.chart.sx(v)
    }

    pub fn sy(&self, g: f64) -> f64 {
        self.chart.sy(g)
    }

    /// The text being written, for marks of a figure's own.
    pub fn out(&mut self) -> &mut String {
        self.chart.out()
    }

    /// One dot of radius `r` per point, in `fill`.
    pub fn dots<'a>(&mut self, points: impl Iterator<Item = &'a PointMsg>, fill: &str, r: f64) {
        let pts: Vec<_> = points.map(node).collect();
        self.chart.dots(&pts, fill, r);
    }

    /// One ring of radius `r` per point, in `stroke`.
    pub fn rings<'a>(&mut self, points: impl Iterator<Item = &'a PointMsg>, stroke: &str, r: f64) {
        let pts: Vec<_> = points.map(node).collect();
        let style = format!(r#"fill="none" stroke="{stroke}" stroke-width="1""#);
        self.chart.circles(&pts, &style, r);
    }

    /// One grey square of half-width `r` per point.
    pub fn squares<'a>(&mut self, points: impl Iterator<Item = &'a PointMsg>, r: f64) {
        let pts: Vec<_> = points.map(node).collect();
        self.chart.rects(&pts, r##"fill="#999""##, (r, r));
    }

    /// One filled cell per point, centred on its node, `dv` by `dg` in plane units.
    pub fn cells<'a>(
        &mut self,
        points: impl Iterator<Item = &'a PointMsg>,
        fill: &str,
        (dv, dg): (f64, f64),
    ) {
        let pts: Vec<_> = points.map(node).collect();
        let (cw, ch) = (self.sx(dv) - self.sx(0.0), self.sy(0.0) - self.sy(dg));
        let style = format!(r#"fill="{fill}" shape-rendering="crispEdges""#);
        self.chart.rects(&pts, &style, (0.5 * cw, 0.5 * ch));
    }

    /// The Melnikov threshold, sampled finely and with the cusp itself, and the cusp line.
    pub fn melnikov(&mut self, m: &Model) {
        let (_, top, right, bottom) = self.chart.area();
        let vmax = self.vmax;
        let cusp = melnikov::cusp(m);
        let pts: Vec<(f64, f64)> = melnikov::curve_speeds(m, vmax, 600)
            .iter()
            .map(|&v| (v, melnikov::gamma_c(m, v)))
            .collect();
        self.chart.line(&pts, MELNIKOV, 2.0);
        if cusp < vmax {
            let x = self.sx(cusp);
            let o = self.chart.out();
            let _ = writeln!(
                o,
                r##"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="#555" stroke-dasharray="5,4"/>"##,
                px(x),
                px(top),
                px(x),
                px(bottom)
            );
            if self.w < 500.0 {
                return;
            }
            // Right of the line, or left of it when the line is near the right edge.
            let (x, anchor, room) = if x + 170.0 < right {
                (x + 5.0, "start", right - x - 8.0)
            } else {
                (x - 5.0, "end", x - 8.0)
            };
            let label = format!("cusp v* = a/√(2b) ≈ {cusp:.3}");
            let attrs = format!(r##"fill="#333" text-anchor="{anchor}""##);
            let _ = writeln!(
                o,
                "{}",
                chart::text(x, top + 16.0, 12.0, room, &attrs, &label)
            );
        }
    }

    /// The plane as a panel of a page.
    pub fn finish(self) -> String {
        self.chart.finish()
    }

    /// The plane as a figure of its own: the plane, then below it a legend of `entries`
    /// and the Melnikov threshold's line, the page as tall as both.
    pub fn page(self, entries: &[(Mark, String)]) -> String {
        let mut entries = entries.to_vec();
        entries.push((
            Mark::Line(MELNIKOV, 2.0),
            "Melnikov threshold γc(v*)".into(),
        ));
        let (left, _, right, _) = self.chart.area();
        let width = right - left;
        let lh = chart::legend_height(width, &entries);
        let (w, h) = (self.w, self.h);
        let mut o = chart::page(w, h + lh, "");
        o.push_str(&self.chart.finish());
        chart::legend(&mut o, (left, h - 4.0), width, &entries);
        let _ = writeln!(o, "</svg>");
        o
    }
}

//! Legends: a mark and a label per entry, laid out in rows below a panel so that they
//! never cover its data.

use super::text::{px, text, text_width};
use crate::report::coord;
use std::fmt::Write;

const LEGEND_SIZE: f64 = 12.0;
/// The height of one row of a legend.
const LEGEND_ROW: f64 = 17.0;

/// The mark of a legend entry.
#[derive(Debug, Clone, Copy)]
pub enum Mark<'a> {
    /// A filled dot.
    Dot(&'a str),
    /// An open ring.
    Ring(&'a str),
    /// A filled square with a dark edge: a cell's colour.
    Square(&'a str),
    /// A short line of the given width.
    Line(&'a str, f64),
    /// A filled diamond.
    Diamond(&'a str),
    /// No mark: a line of the legend that goes on from the one above.
    Blank,
}

impl Mark<'_> {
    /// The mark centred at `(x, y)`.
    pub fn draw(self, x: f64, y: f64) -> String {
        match self {
            Mark::Dot(fill) => format!(
                r#"<circle cx="{}" cy="{}" r="3" fill="{fill}"/>"#,
                px(x),
                px(y)
            ),
            Mark::Ring(stroke) => format!(
                r#"<circle cx="{}" cy="{}" r="3" fill="none" stroke="{stroke}"/>"#,
                px(x),
                px(y)
            ),
            Mark::Square(fill) => format!(
                r##"<rect x="{}" y="{}" width="10" height="10" fill="{fill}" stroke="#333"/>"##,
                px(x - 5.0),
                px(y - 5.0)
            ),
            Mark::Line(stroke, width) => format!(
                r#"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{stroke}" stroke-width="{}"/>"#,
                px(x - 9.0),
                px(y),
                px(x + 9.0),
                px(y),
                coord(width)
            ),
            Mark::Diamond(fill) => format!(
                r#"<path d="M{} {} L{} {} L{} {} L{} {} Z" fill="{fill}"/>"#,
                px(x),
                px(y - 5.0),
                px(x + 5.0),
                px(y),
                px(x),
                px(y + 5.0),
                px(x - 5.0),
                px(y)
            ),
            Mark::Blank => String::new(),
        }
    }
}

/// Where each entry of a legend goes in a band `width` wide: `(row, x offset)`, entries
/// side by side while they fit, a new row when the next does not.
fn legend_layout(width: f64, entries: &[(Mark, String)]) -> Vec<(usize, f64)> {
    let mut out = Vec::with_capacity(entries.len());
    let (mut row, mut x) = (0, 0.0);
    for (_, label) in entries {
        let w = 24.0 + text_width(label, LEGEND_SIZE) + 14.0;
        if x > 0.0 && x + w > width {
            row += 1;
            x = 0.0;
        }
        out.push((row, x));
        x += w;
    }
    out
}

/// The height a legend of `entries` takes in a band `width` wide.
pub fn legend_height(width: f64, entries: &[(Mark, String)]) -> f64 {
    legend_layout(width, entries)
        .last()
        .map_or(0.0, |&(row, _)| (row + 1) as f64 * LEGEND_ROW + 6.0)
}

/// A legend in a band `width` wide whose top left is `(x, y)`: a mark and a label per entry,
/// in rows. Returns the height it took (as [`legend_height`]).
pub fn legend(o: &mut String, (x, y): (f64, f64), width: f64, entries: &[(Mark, String)]) -> f64 {
    for (&(row, dx), (mark, label)) in legend_layout(width, entries).iter().zip(entries) {
        let cy = y + 9.0 + row as f64 * LEGEND_ROW;
        let _ = writeln!(
            o,
            "{}{}",
            mark.draw(x + dx + 10.0, cy),
            text(
                x + dx + 24.0,
                cy + 4.0,
                LEGEND_SIZE,
                width - dx - 24.0,
                "",
                label
            )
        );
    }
    legend_height(width, entries)
}

//! Text in a figure: coordinates rounded for short, stable output, escaping, and a text
//! set in a smaller font when its estimated width passes its room. No font is measured, so
//! the bytes do not depend on the machine's fonts.

use crate::report::coord;

/// Round to 0.01 px so the text stays short and stable.
pub fn px(x: f64) -> String {
    coord((x * 100.0).round() / 100.0)
}

pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The width `s` takes at font size `size`, estimated on the wide side (0.58 em per
/// character; sans-serif averages about 0.5).
pub fn text_width(s: &str, size: f64) -> f64 {
    0.58 * size * s.chars().count() as f64
}

/// A `<text>` at `(x, y)` of font size `size`, or smaller when at that size it is
/// estimated wider than `room` pixels; `attrs` are further attributes (anchor, colour,
/// transform).
pub fn text(x: f64, y: f64, size: f64, room: f64, attrs: &str, s: &str) -> String {
    let wide = text_width(s, size);
    let size = if wide > room {
        // Down to whole tenths of a pixel, so the text stays short and stable.
        (size * room.max(1.0) / wide * 10.0).floor() / 10.0
    } else {
        size
    };
    format!(
        r#"<text x="{}" y="{}" font-size="{}"{}{attrs}>{}</text>"#,
        px(x),
        px(y),
        coord(size.max(1.0)),
        if attrs.is_empty() { "" } else { " " },
        esc(s)
    )
}

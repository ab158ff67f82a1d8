//! The layout engine of every figure (`report::chart`, with the map's plane on top of it):
//! text fits its picture, and a legend sits outside the data.

use stickslip::report::chart::{self, Mark};
use stickslip::report::plane::Plane;

/// Every `<text ...>label</text>` of an SVG: (x, y, font size, label).
fn texts(svg: &str) -> Vec<(f64, f64, f64, String)> {
    let attr = |tag: &str, name: &str| -> f64 {
        let at = tag.find(&format!(" {name}=\"")).expect(name) + name.len() + 3;
        tag[at..tag[at..].find('"').unwrap() + at].parse().unwrap()
    };
    svg.split("<text ")
        .skip(1)
        .map(|t| {
            let (tag, rest) = t.split_once('>').unwrap();
            let label = rest.split("</text>").next().unwrap().to_string();
            let size = if tag.contains(" font-size=") {
                attr(&format!(" {tag}"), "font-size")
            } else {
                13.0
            };
            (
                attr(&format!(" {tag}"), "x"),
                attr(&format!(" {tag}"), "y"),
                size,
                label,
            )
        })
        .collect()
}

#[test]
fn a_title_wider_than_its_picture_is_set_smaller_so_that_it_fits() {
    let long =
        "An onset map: eight columns of v* from 0.03 to 0.6, each scanned at nine values of gamma";
    let svg = chart::page(400.0, 300.0, long);
    let (_, _, size, label) = texts(&svg).into_iter().next().unwrap();
    assert_eq!(label, long);
    assert!(size < 16.0, "font size {size}");
    assert!(chart::text_width(long, size) <= 400.0 - 16.0, "{size}");
    // A title that fits keeps its size.
    let (_, _, size, _) = texts(&chart::page(400.0, 300.0, "Fig. 3")).remove(0);
    assert_eq!(size, 16.0);
}

#[test]
fn a_map_figure_s_legend_is_below_the_plane_and_inside_the_picture() {
    let entries: Vec<(Mark, String)> = (1..=12)
        .map(|k| {
            (
                Mark::Square("#123456"),
                format!("period {k} ({} points)", 100 * k),
            )
        })
        .collect();
    let (w, h) = (760.0, 600.0);
    let p = Plane::new(w, h, 1.1, 1.5, "a plane", "its subtitle");
    let svg = p.page(&entries);
    let height: f64 = svg
        .split("height=\"")
        .nth(1)
        .and_then(|s| s.split('"').next())
        .unwrap()
        .parse()
        .unwrap();
    let all = texts(&svg);
    let axis_label = all.iter().find(|t| t.3 == "v*").expect("the v* label");
    let legend: Vec<_> = all
        .iter()
        .filter(|t| t.3.starts_with("period ") || t.3.starts_with("Melnikov"))
        .collect();
    assert_eq!(legend.len(), 13, "every entry and the threshold's line");
    for (x, y, size, label) in &legend {
        assert!(
            *y > axis_label.1,
            "{label} at y = {y}, over the plane (its axis label at {})",
            axis_label.1
        );
        assert!(
            *y <= height,
            "{label} at y = {y} below the picture of height {height}"
        );
        assert!(
            x + chart::text_width(label, *size) <= w,
            "{label} runs off the right edge"
        );
    }
    // Entries of one row do not overlap.
    for a in &legend {
        for b in &legend {
            if a.1 == b.1 && a.0 < b.0 {
                assert!(
                    a.0 + chart::text_width(&a.3, a.2) < b.0,
                    "{} runs into {}",
                    a.3,
                    b.3
                );
            }
        }
    }
}

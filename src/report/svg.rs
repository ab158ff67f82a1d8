//! The map figures: chaotic points as dots over the (v_star, gamma) plane with the
//! Melnikov threshold and the cusp, scaled like the paper's Fig. 3; the points whose
//! verdict changes between two maps; a study's and the indicators' small multiples.

use super::chart::{self, Mark};
use super::plane::{Plane, MELNIKOV};
pub(super) use super::plane::{SLIP_SLIP, STICK_SLIP};
use super::summary;
use crate::classify::Class;
use crate::manifest::Manifest;
use crate::record::{
    schema::{ChaosType, PointMsg},
    Recorded,
};
use std::fmt::Write;

fn chaotic_of(points: &[PointMsg], kind: ChaosType) -> impl Iterator<Item = &PointMsg> {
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
    p.dots(chaotic_of(&rec.points, ChaosType::StickSlip), STICK_SLIP, r);
    p.dots(chaotic_of(&rec.points, ChaosType::SlipSlip), SLIP_SLIP, r);
    if s.unbounded + s.zeno > 0 {
        p.squares(
            rec.points
                .iter()
                .filter(|p| matches!(p.class, Class::Unbounded | Class::Zeno)),
            r,
        );
    }
    p.melnikov(m);
    let proxy = if cfg.method() == crate::integrate::Method::Rk4 {
        " (rk4 proxy)"
    } else {
        ""
    };
    p.page(&[
        (
            Mark::Dot(STICK_SLIP),
            format!("stick-slip chaos{proxy}: {}", s.stick_slip),
        ),
        (
            Mark::Dot(SLIP_SLIP),
            format!("slip-slip chaos{proxy}: {}", s.slip_slip),
        ),
    ])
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
    p.page(&[
        (
            Mark::Dot(STICK_SLIP),
            format!("chaotic only with {}", cfg.integration.method),
        ),
        (
            Mark::Dot(SLIP_SLIP),
            format!("chaotic only in {other_name}"),
        ),
    ])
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
    let entries = [
        (
            Mark::Dot(STICK_SLIP),
            "chaotic (in the first panel too)".into(),
        ),
        (Mark::Dot(SLIP_SLIP), "chaotic here only".into()),
        (Mark::Ring("#000"), "chaotic in the first panel only".into()),
        (Mark::Line(MELNIKOV, 2.0), "Melnikov threshold".into()),
    ];
    let plots_h = 50.0 + PH * rows as f64;
    let w = PW * cols as f64;
    let h = plots_h + chart::legend_height(w - 40.0, &entries) + 4.0;
    let mut o = chart::page(w, h, title);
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
    chart::legend(&mut o, (20.0, plots_h), w - 40.0, &entries);
    let _ = writeln!(o, "</svg>");
    o
}

/// Several verdicts of one map side by side (a panel per indicator), each panel's points
/// that differ from the first panel's marked.
pub fn indicator_maps(title: &str, rec: &Recorded, panels: &[(&str, Vec<bool>)]) -> String {
    const PW: f64 = 420.0;
    const PH: f64 = 380.0;
    let g = rec.config.grid();
    let first = panels[0].0;
    let entries = [
        (Mark::Dot(STICK_SLIP), format!("chaotic (by {first} too)")),
        (Mark::Dot(SLIP_SLIP), "chaotic here only".into()),
        (Mark::Ring("#000"), format!("chaotic by {first} only")),
        (Mark::Line(MELNIKOV, 2.0), "Melnikov threshold".into()),
    ];
    let plots_h = 50.0 + PH;
    let w = PW * panels.len() as f64;
    let h = plots_h + chart::legend_height(w - 40.0, &entries) + 4.0;
    let mut o = chart::page(w, h, title);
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
    chart::legend(&mut o, (20.0, plots_h), w - 40.0, &entries);
    let _ = writeln!(o, "</svg>");
    o
}

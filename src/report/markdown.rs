//! `report.md`: settings, key, counts and the column-by-column comparison with the
//! Melnikov threshold.

use super::{coord, summary, Summary};
use crate::manifest::Manifest;
use crate::melnikov;
use crate::record::Recorded;
use std::fmt::Write;

/// The figure of the verdicts that change against the `rk4` map.
pub const CHANGES_SVG: &str = "changes.svg";

pub fn report(
    manifest: &Manifest,
    rec: &Recorded,
    svg_name: &str,
    paper: Option<&Recorded>,
) -> String {
    let m = &rec.config.model;
    let mut o = String::new();
    let _ = writeln!(o, "# {}\n", manifest.title);
    if let Some(d) = &manifest.description {
        let _ = writeln!(o, "{d}\n");
    }
    let _ = writeln!(o, "![{}]({svg_name})\n", manifest.name);
    let _ = writeln!(
        o,
        "eps = {} is the project's reconstruction, not a value printed in the paper (see the README, \"How the paper's choices were fixed\").\n",
        m.epsilon
    );
    settings(&mut o, rec);
    let s = summary(&rec.points);
    counts(&mut o, rec, &s);
    stick_slip(&mut o, rec);
    if let Some(paper) = paper {
        comparison(&mut o, rec, paper);
    }
    o.push_str(&super::period::section(rec));
    o.push_str(&super::indicators::section(rec));
    melnikov_two_ways(&mut o, manifest, rec);
    against_the_cusp(&mut o, rec, &s);
    column_by_column(&mut o, rec);
    files(&mut o, rec, svg_name);
    o
}

/// The settings table: model, grid, integration, classifier, recording, key.
fn settings(o: &mut String, rec: &Recorded) {
    let cfg = &rec.config;
    let g = cfg.grid();
    let m = &cfg.model;
    let _ = writeln!(o, "## Settings\n");
    let _ = writeln!(o, "| setting | value |\n|---|---|");
    let rows = [
        (
            "model",
            format!(
                "a = {}, b = {}, alpha = {}, beta = {}, T0 = {}, omega = {}, eps = {}",
                m.a, m.b, m.alpha, m.beta, m.t0, m.omega, m.epsilon
            ),
        ),
        (
            "initial state",
            format!("x(0) = {}, v(0) = {}", cfg.initial.x, cfg.initial.v),
        ),
        (
            "grid",
            format!(
                "v* in (0, {}] x {} nodes, gamma in (0, {}] x {} nodes",
                g.v_star.max, g.v_star.n, g.gamma.max, g.gamma.n
            ),
        ),
        (
            "integration",
            format!(
                "{}, h = {}, t_end = {}, transient = {}",
                cfg.integration.method,
                cfg.integration.step,
                cfg.integration.t_end,
                cfg.integration.t_transient
            ),
        ),
        (
            "classifier",
            format!(
                "alpha = {}, delta_rel = {}",
                cfg.wandering.alpha, cfg.wandering.delta_rel
            ),
        ),
        (
            "recording",
            format!(
                "stride {:?}, {} listed points, up to {} edge points, every {}th sample",
                cfg.record.stride,
                cfg.record.points.len(),
                cfg.record.edge_points,
                cfg.record.decimate
            ),
        ),
        ("key", format!("`{}`", rec.key)),
        ("engine", format!("`{}`", rec.engine)),
    ];
    for (k, v) in rows {
        let _ = writeln!(o, "| {k} | {v} |");
    }
}

/// The counts of the verdicts.
fn counts(o: &mut String, rec: &Recorded, s: &Summary) {
    let cfg = &rec.config;
    let total = rec.points.len();
    let _ = writeln!(o, "\n## Counts\n");
    let _ = writeln!(o, "| | points |\n|---|---|");
    let _ = writeln!(o, "| grid points | {total} |");
    let _ = writeln!(
        o,
        "| chaotic | {} ({:.1}%) |",
        s.chaotic,
        100.0 * s.chaotic as f64 / total as f64
    );
    let _ = writeln!(o, "| regular | {} |", s.regular);
    let _ = writeln!(o, "| unbounded (left every bound) | {} |", s.unbounded);
    let _ = writeln!(
        o,
        "| chaotic above the Melnikov threshold | {} |",
        s.chaotic_above
    );
    let _ = writeln!(
        o,
        "| chaotic on or below the threshold | {} |",
        s.chaotic_below
    );
    let _ = writeln!(o, "| regular above the threshold | {} |", s.regular_above);
    if s.zeno > 0 {
        let _ = writeln!(
            o,
            "| Zeno-like cascade (over 64 events in one step) | {} |",
            s.zeno
        );
    }
    let _ = writeln!(
        o,
        "| stick-slip chaos (chaotic, the reference sticks in the window) | {} |",
        s.stick_slip
    );
    let _ = writeln!(
        o,
        "| slip-slip chaos (chaotic, the reference never sticks in the window) | {} |",
        s.slip_slip
    );
    let _ = writeln!(
        o,
        "| points whose reference sticks in the window | {} |",
        s.sticking
    );
    let t1 = cfg.time_grid().t(cfg.time_grid().k_transient);
    let early = rec
        .points
        .iter()
        .filter(|p| p.diverged && p.t_star == t1)
        .count();
    let _ = writeln!(
        o,
        "| chaotic with t* = {t1} (apart already when the observed window opens) | {early} |"
    );
}

/// What the stick columns mean under the record's method, and the stick-slip points' sticks.
fn stick_slip(o: &mut String, rec: &Recorded) {
    let cfg = &rec.config;
    let is_paper = cfg.method() == crate::integrate::Method::Rk4;
    let _ = writeln!(o, "\n## Stick-slip and slip-slip\n");
    if is_paper {
        let _ = writeln!(
            o,
            "The `rk4` method never really sticks (sgn() in a fixed step makes y chatter around 0), so its stick columns are a proxy: `stick_fraction` is the share of the window's steps over which y = v - v* changes sign or is zero, and `stick_episodes` counts runs of such steps. The `rk4-event` method (experiments/fig3-event.json) has the exact stick phase."
        );
    } else {
        let _ = writeln!(
            o,
            "`stick_fraction` is the share of the observed window the reference spends sticking to the belt (v = v* exactly, |F| <= eps T0); `stick_episodes` counts the sticks that begin in the window. A chaotic point whose reference sticks in the window is stick-slip chaos, one that never sticks there slip-slip chaos."
        );
    }
    let chaotic_episodes: Vec<u64> = rec
        .points
        .iter()
        .filter(|p| p.chaos_type == crate::record::schema::ChaosType::StickSlip)
        .map(|p| p.stick_episodes)
        .collect();
    if !chaotic_episodes.is_empty() {
        let mean = chaotic_episodes.iter().sum::<u64>() as f64 / chaotic_episodes.len() as f64;
        let _ = writeln!(
            o,
            "\nStick-slip chaotic points have {mean:.1} stick episodes in the window on average ({} in all).",
            chaotic_episodes.iter().sum::<u64>()
        );
    }
}

/// The closed form of gamma_c against its quadrature, over the grid's speeds.
fn melnikov_two_ways(o: &mut String, manifest: &Manifest, rec: &Recorded) {
    let g = rec.config.grid();
    let m = &rec.config.model;
    let speeds = (1..=g.v_star.n).map(|i| g.v_star.value(i));
    let worst = melnikov::table(m, speeds)
        .into_iter()
        .map(|r| r.difference().abs())
        .fold(0.0, f64::max);
    let _ = writeln!(o, "\n## Melnikov threshold, two ways\n");
    let _ = writeln!(
        o,
        "The closed form (docs/numerics.md §5) and a quadrature of the Melnikov integral along the homoclinic orbit (split at the jumps of sgn) differ by at most {worst:.1e} in gamma_c over the {} grid speeds (`stickslip melnikov {}` prints the table).",
        g.v_star.n,
        manifest.path.display()
    );
}

/// The largest chaotic v* against the cusp of the threshold.
fn against_the_cusp(o: &mut String, rec: &Recorded, s: &Summary) {
    let m = &rec.config.model;
    let cusp = melnikov::cusp(m);
    let _ = writeln!(o, "\n## Chaos against the cusp\n");
    match s.max_chaotic_v_star {
        Some(v) => {
            let _ = writeln!(
                o,
                "The largest v* with a chaotic point is {} against the cusp a/sqrt(2b) = {:.4}: chaos is {} the cusp (the paper reports chaos before it).",
                coord(v),
                cusp,
                if v < cusp { "seen only before" } else { "also seen at or beyond" }
            );
        }
        None => {
            let _ = writeln!(
                o,
                "No point is chaotic. The cusp is at a/sqrt(2b) = {cusp:.4}."
            );
        }
    }
}

/// Every (5th) column's threshold against its lowest chaotic gamma.
fn column_by_column(o: &mut String, rec: &Recorded) {
    let g = rec.config.grid();
    let m = &rec.config.model;
    let every = if g.v_star.n > 20 { 5 } else { 1 };
    let _ = writeln!(o, "\n## Column by column\n");
    let _ = writeln!(
        o,
        "Every {} v* column: the Melnikov threshold gamma_c and the lowest chaotic gamma found (`-` when the column has no chaotic point).\n",
        if every == 1 { "".to_string() } else { format!("{every}th") }
    );
    let _ = writeln!(
        o,
        "| i | v* | gamma_c | lowest chaotic gamma | chaotic points |\n|---|---|---|---|---|"
    );
    for i in (every..=g.v_star.n).step_by(every) {
        let col: Vec<_> = (1..=g.gamma.n).map(|j| &rec.points[g.id(i, j)]).collect();
        let lowest = col
            .iter()
            .filter(|p| p.chaotic)
            .map(|p| p.gamma)
            .min_by(f64::total_cmp);
        let _ = writeln!(
            o,
            "| {i} | {} | {:.4} | {} | {} |",
            coord(g.v_star.value(i)),
            melnikov::gamma_c(m, g.v_star.value(i)),
            lowest.map(coord).unwrap_or_else(|| "-".into()),
            col.iter().filter(|p| p.chaotic).count()
        );
    }
}

/// The files of the report.
fn files(o: &mut String, rec: &Recorded, svg_name: &str) {
    let _ = writeln!(o, "\n## Files\n");
    let _ = writeln!(o, "- `map.csv`: one row per grid point (i, j, v_star, gamma, amplitude, t_star, chaotic, gamma_melnikov, ...)");
    let _ = writeln!(
        o,
        "- `grid.csv`: the map as a matrix, gamma from high to low, one column per v*"
    );
    let _ = writeln!(o, "- `{svg_name}`: the figure");
    let _ = writeln!(
        o,
        "- source: `results/{}.mcap` (trajectories viewable in Foxglove or Lichtblick)",
        rec.key
    );
}

/// Point-by-point comparison with the `rk4` map of the same grid.
fn comparison(o: &mut String, rec: &Recorded, paper: &Recorded) {
    let pairs: Vec<_> = rec.points.iter().zip(&paper.points).collect();
    let changed: Vec<_> = pairs.iter().filter(|(a, b)| a.class != b.class).collect();
    let gained = changed
        .iter()
        .filter(|(a, b)| a.chaotic && !b.chaotic)
        .count();
    let lost = changed
        .iter()
        .filter(|(a, b)| !a.chaotic && b.chaotic)
        .count();
    let above = changed.iter().filter(|(a, _)| a.above_melnikov).count();
    let chaotic_paper = paper.points.iter().filter(|p| p.chaotic).count();
    let both = pairs.iter().filter(|(a, b)| a.chaotic && b.chaotic).count();
    let either = pairs.iter().filter(|(a, b)| a.chaotic || b.chaotic).count();
    let _ = writeln!(o, "\n## Against the `rk4` map\n");
    let _ = writeln!(
        o,
        "Compared point by point with `results/{}.mcap` (the same manifest with `rk4`, {chaotic_paper} chaotic points).\n",
        paper.key
    );
    let _ = writeln!(o, "| | points |\n|---|---|");
    let _ = writeln!(
        o,
        "| verdicts that change | {} ({:.2}%) |",
        changed.len(),
        100.0 * changed.len() as f64 / pairs.len() as f64
    );
    let _ = writeln!(o, "| chaotic here, regular with `rk4` | {gained} |");
    let _ = writeln!(o, "| regular here, chaotic with `rk4` | {lost} |");
    let _ = writeln!(o, "| changes above the Melnikov threshold | {above} |");
    let _ = writeln!(
        o,
        "| Jaccard index of the two chaotic sets | {:.4} |",
        if either == 0 {
            1.0
        } else {
            both as f64 / either as f64
        }
    );
    let _ = writeln!(o, "\n![changed verdicts]({CHANGES_SVG})");
}

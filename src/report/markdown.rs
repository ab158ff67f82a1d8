//! `report.md`: settings, key, counts and the column-by-column comparison with the
//! Melnikov threshold.

use super::{coord, summary};
use crate::manifest::Manifest;
use crate::melnikov;
use crate::record::Recorded;
use std::fmt::Write;

pub fn report(manifest: &Manifest, rec: &Recorded, svg_name: &str) -> String {
    let cfg = &rec.config;
    let g = cfg.grid();
    let m = &cfg.model;
    let s = summary(&rec.points);
    let total = rec.points.len();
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
    o
}

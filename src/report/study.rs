//! A study's report, from its variants' records alone: `summary.csv`, the small
//! multiples `<study>.svg`, `report.md`, and each variant's `<slug>/map.csv`.

use super::{csv, load_record, svg, write_files, Result};
use crate::manifest::{Study, Variant};
use crate::record::Recorded;
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// One variant against the first.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    pub label: String,
    pub key: String,
    pub chaotic: usize,
    pub stick_slip: usize,
    pub slip_slip: usize,
    /// Share of verdicts equal to the first variant's; `None` on another grid.
    pub agreement: Option<f64>,
    /// Jaccard index of the chaotic sets against the first variant's.
    pub jaccard: Option<f64>,
    /// Points whose chaotic verdict differs from the first variant's, and how many of them
    /// lie on an edge of the first map (a 4-neighbour with the other verdict there).
    pub changed: Option<(usize, usize)>,
}

/// Whether node `id` of the map `points` has a 4-neighbour with another chaotic verdict.
fn on_edge(
    grid: &crate::grid::Grid,
    points: &[crate::record::schema::PointMsg],
    id: usize,
) -> bool {
    let (i, j) = grid.ij(id);
    let c = points[id].chaotic;
    let near = [
        (i > 1).then(|| grid.id(i - 1, j)),
        (i < grid.v_star.n).then(|| grid.id(i + 1, j)),
        (j > 1).then(|| grid.id(i, j - 1)),
        (j < grid.gamma.n).then(|| grid.id(i, j + 1)),
    ];
    near.into_iter().flatten().any(|n| points[n].chaotic != c)
}

/// Compare `rec` with the first variant's record `base`.
pub fn row(label: &str, rec: &Recorded, base: &Recorded) -> Row {
    let s = super::summary(&rec.points);
    let comparable = rec.config.grid == base.config.grid;
    let pairs = || rec.points.iter().zip(&base.points);
    let changed = comparable.then(|| {
        let grid = base.config.grid();
        let ids: Vec<usize> = (0..rec.points.len())
            .filter(|&id| rec.points[id].chaotic != base.points[id].chaotic)
            .collect();
        let edge = ids
            .iter()
            .filter(|&&id| on_edge(&grid, &base.points, id))
            .count();
        (ids.len(), edge)
    });
    let (agreement, jaccard) = if comparable {
        let equal = pairs().filter(|(a, b)| a.class == b.class).count();
        let both = pairs().filter(|(a, b)| a.chaotic && b.chaotic).count();
        let either = pairs().filter(|(a, b)| a.chaotic || b.chaotic).count();
        (
            Some(equal as f64 / rec.points.len() as f64),
            Some(if either == 0 {
                1.0
            } else {
                both as f64 / either as f64
            }),
        )
    } else {
        (None, None)
    };
    Row {
        label: label.into(),
        key: rec.key.clone(),
        chaotic: s.chaotic,
        stick_slip: s.stick_slip,
        slip_slip: s.slip_slip,
        agreement,
        jaccard,
        changed,
    }
}

fn share(x: Option<f64>) -> String {
    x.map(|x| format!("{x:.4}")).unwrap_or_default()
}

fn sets(v: &Variant) -> String {
    if v.set.is_empty() {
        return "(the base as it is)".into();
    }
    v.set
        .iter()
        .map(|(p, x)| format!("{p} = {x}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// `summary.csv`: `label,key,chaotic,agreement,jaccard,stick_slip,slip_slip`.
pub fn summary_csv(rows: &[Row]) -> Vec<u8> {
    let mut w = ::csv::WriterBuilder::new()
        .terminator(::csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    w.write_record([
        "label",
        "key",
        "chaotic",
        "agreement",
        "jaccard",
        "stick_slip",
        "slip_slip",
        "changed",
        "changed_on_edge",
    ])
    .expect("in-memory csv");
    for r in rows {
        w.write_record([
            r.label.clone(),
            r.key.clone(),
            r.chaotic.to_string(),
            share(r.agreement),
            share(r.jaccard),
            r.stick_slip.to_string(),
            r.slip_slip.to_string(),
            r.changed.map(|c| c.0.to_string()).unwrap_or_default(),
            r.changed.map(|c| c.1.to_string()).unwrap_or_default(),
        ])
        .expect("in-memory csv");
    }
    w.into_inner().expect("in-memory csv")
}

/// `report.md`: what varies, the table, the figure, and what the numbers say.
pub fn markdown(study: &Study, rows: &[Row], svg_name: &str, base_name: &str) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "# {}\n", study.title);
    if let Some(d) = &study.description {
        let _ = writeln!(o, "{d}\n");
    }
    let _ = writeln!(
        o,
        "Study `{}` of the base manifest `{base_name}`: {} variants, each an ordinary manifest with its own key, compared with the first. eps is the project's reconstruction, not a value printed in the paper.\n",
        study.name,
        study.variants.len()
    );
    let _ = writeln!(o, "![{}]({svg_name})\n", study.name);
    let _ = writeln!(
        o,
        "| variant | sets | chaotic | stick-slip | slip-slip | verdicts equal to the first's | Jaccard with the first | key |\n|---|---|---|---|---|---|---|---|"
    );
    for (r, v) in rows.iter().zip(&study.variants) {
        let _ = writeln!(
            o,
            "| {} | `{}` | {} | {} | {} | {} | {} | `{}` |",
            r.label,
            sets(v),
            r.chaotic,
            r.stick_slip,
            r.slip_slip,
            r.agreement
                .map(|a| format!("{:.2}%", 100.0 * a))
                .unwrap_or_else(|| "another grid".into()),
            r.jaccard
                .map(|j| format!("{j:.4}"))
                .unwrap_or_else(|| "-".into()),
            &r.key[..16]
        );
    }
    let _ = writeln!(o, "\n## What the numbers say\n");
    let first = &rows[0];
    for r in &rows[1..] {
        match (r.agreement, r.jaccard, r.changed) {
            (Some(a), Some(j), Some((changed, edge))) => {
                let d = r.chaotic as i64 - first.chaotic as i64;
                let _ = writeln!(
                    o,
                    "- {}: {} chaotic points ({}{d} against {}), {:.2}% of the verdicts as in {}, Jaccard index {j:.4}; {changed} points change, {edge} of them ({:.0}%) on an edge of the first map (next to a point with the other verdict).",
                    r.label,
                    r.chaotic,
                    if d >= 0 { "+" } else { "" },
                    first.label,
                    100.0 * a,
                    first.label,
                    if changed == 0 { 0.0 } else { 100.0 * edge as f64 / changed as f64 }
                );
            }
            _ => {
                let _ = writeln!(
                    o,
                    "- {}: {} chaotic points, on another grid than {} (not compared point by point).",
                    r.label, r.chaotic, first.label
                );
            }
        }
    }
    let compared: Vec<&Row> = rows[1..].iter().filter(|r| r.jaccard.is_some()).collect();
    let lowest = compared
        .iter()
        .min_by(|a, b| a.jaccard.partial_cmp(&b.jaccard).expect("finite"));
    if let Some(c) = &study.claim {
        let _ = writeln!(o, "\n## The claim\n");
        let _ = writeln!(o, "> {}\n", c.text);
        match lowest {
            Some(l) => {
                let j = l.jaccard.expect("compared");
                let _ = writeln!(
                    o,
                    "It {} by this study's test (every variant's chaotic set has a Jaccard index of at least {} with the first's): the lowest is {j:.4}, for {}.",
                    if j >= c.min_jaccard { "holds" } else { "does not hold" },
                    c.min_jaccard,
                    l.label
                );
            }
            None => {
                let _ = writeln!(
                    o,
                    "No variant shares the first one's grid, so it is not tested here."
                );
            }
        }
    } else if let Some(l) = lowest {
        let _ = writeln!(
            o,
            "\nThe lowest Jaccard index with the first variant is {:.4}, for {}.",
            l.jaccard.expect("compared"),
            l.label
        );
    }
    let _ = writeln!(o, "\n## Files\n");
    let _ = writeln!(o, "- `summary.csv`: the table above, one row per variant");
    let _ = writeln!(o, "- `{svg_name}`: one panel per variant; on every panel but the first, the points whose verdict differs from the first's are marked");
    for v in &study.variants {
        let _ = writeln!(o, "- `{}/map.csv`: the map of {}", v.slug, v.label);
    }
    o
}

/// Read every variant's record under `results_dir` and write the study's report under
/// `reports_dir/<study>/`. Nothing is written unless every record is there and verified.
pub fn report(study: &Study, results_dir: &Path, reports_dir: &Path) -> Result<Vec<PathBuf>> {
    let recs: Vec<Recorded> = study
        .variants
        .iter()
        .map(|v| load_record(&v.manifest, results_dir))
        .collect::<Result<_>>()?;
    let rows: Vec<Row> = study
        .variants
        .iter()
        .zip(&recs)
        .map(|(v, r)| row(&v.label, r, &recs[0]))
        .collect();
    let svg_name = format!("{}.svg", study.name);
    let panels: Vec<(&str, &Recorded)> = study
        .variants
        .iter()
        .map(|v| v.label.as_str())
        .zip(&recs)
        .collect();
    let base_name = study
        .base
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut files = vec![
        ("summary.csv".to_string(), summary_csv(&rows)),
        (
            svg_name.clone(),
            svg::small_multiples(&study.title, &panels).into_bytes(),
        ),
        (
            "report.md".to_string(),
            markdown(study, &rows, &svg_name, &base_name).into_bytes(),
        ),
    ];
    for (v, r) in study.variants.iter().zip(&recs) {
        files.push((format!("{}/map.csv", v.slug), csv::map(r)));
    }
    write_files(&reports_dir.join(&study.name), files)
}

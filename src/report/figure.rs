//! The report of a manifest of another kind than the map, from its verified record alone:
//! `<name>.svg`, a CSV and `report.md` under `reports/<name>/`.

use super::{write_files, ReportError, Result};
use crate::experiment::basin::Partition;
use crate::experiment::record::{Data, FigureRecord};
use crate::manifest::{Figure, FigureConfig};
use crate::record::Recorded;
use std::path::{Path, PathBuf};

/// The verified record of `fig` under `results_dir`.
pub fn load(fig: &Figure, results_dir: &Path) -> Result<FigureRecord> {
    let key = fig.key();
    let path = crate::results::Paths::new(results_dir, &key).mcap;
    if !path.exists() {
        return Err(ReportError::NotRun {
            path,
            manifest: fig.path.clone(),
        });
    }
    crate::results::check_figure(&path, fig, &key).map_err(|source| ReportError::Unusable {
        path: path.clone(),
        manifest: fig.path.clone(),
        source,
    })
}

/// The files of the report, by name.
pub fn render(fig: &Figure, rec: &FigureRecord, map: Option<&Recorded>) -> Vec<(String, Vec<u8>)> {
    if let (FigureConfig::Basin(c), Data::Basin(parts)) = (&rec.config, &rec.data) {
        if c.onset.is_some() {
            let points = map.map(|m| m.points.as_slice());
            return super::onset::render(fig, c, parts, &rec.key, points);
        }
        let mut files = vec![
            (
                "basins.svg".to_string(),
                super::basin::basins_svg(fig, c, parts, Partition::Attractors).into_bytes(),
            ),
            (
                "wells.svg".to_string(),
                super::basin::basins_svg(fig, c, parts, Partition::Wells).into_bytes(),
            ),
            ("basins.csv".into(), super::basin::basins_csv(c, parts)),
            ("attractors.csv".into(), super::basin::attractors_csv(parts)),
        ];
        if c.uncertainty.is_some() {
            files.push((
                "uncertainty.csv".into(),
                super::basin_findings::uncertainty_csv(parts),
            ));
            if c.sweep.is_some() {
                files.push((
                    "uncertainty.svg".into(),
                    super::basin::uncertainty_svg(fig, c, parts).into_bytes(),
                ));
            }
        }
        files.push((
            "report.md".into(),
            super::basin_findings::markdown(fig, c, parts, &rec.key).into_bytes(),
        ));
        return files;
    }
    let svg_name = format!("{}.svg", fig.name);
    let key = rec.key.as_str();
    let (svg, csv_name, csv, md) = match (&rec.config, &rec.data) {
        (FigureConfig::Friction(c), Data::Friction(f)) => (
            super::friction::svg(fig, c, f),
            "friction.csv",
            super::friction::csv(f),
            super::friction::markdown(fig, c, f, &svg_name, key),
        ),
        (FigureConfig::Orbit(c), Data::Orbit(v)) => (
            super::orbit::svg(fig, c, v),
            "orbit.csv",
            super::orbit::csv(v),
            super::orbit::markdown(fig, c, v, &svg_name, key),
        ),
        (FigureConfig::Portrait(c), Data::Portrait(p)) => (
            super::portrait::svg(fig, c, p),
            "points.csv",
            super::portrait::csv(p),
            super::portrait::markdown(fig, c, p, &svg_name, key),
        ),
        _ => unreachable!("a record's data is of its config's kind"),
    };
    vec![
        (svg_name, svg.into_bytes()),
        (csv_name.into(), csv),
        ("report.md".into(), md.into_bytes()),
    ]
}

/// The verified record of `fig`'s base map, when an onset map's report draws it and it
/// is there.
fn base_map(fig: &Figure, results_dir: &Path) -> Option<Recorded> {
    let onset = matches!(&fig.config, FigureConfig::Basin(c) if c.onset.is_some());
    let base = crate::manifest::Manifest::load(fig.base.as_ref().filter(|_| onset)?).ok()?;
    super::load_record(&base, results_dir).ok()
}

pub fn report(fig: &Figure, results_dir: &Path, reports_dir: &Path) -> Result<Vec<PathBuf>> {
    let rec = load(fig, results_dir)?;
    let map = base_map(fig, results_dir);
    write_files(
        &reports_dir.join(&fig.name),
        render(fig, &rec, map.as_ref()),
    )
}

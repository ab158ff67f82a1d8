//! The report of a manifest of any kind, from its verified record alone (and the record
//! of the map the kind draws beside it, [`Kind::companion`]): the files the kind's
//! [`Kind::report`] makes, under `reports/<name>/`.

use super::{write_files, ReportError, Result};
use crate::experiment::{Figure, FigureRecord, Kind};
use crate::manifest::Manifest;
use crate::record::Recorded;
use std::path::{Path, PathBuf};

/// The verified record of `fig` under `results_dir`.
pub fn load<K: Kind>(fig: &Figure<K>, results_dir: &Path) -> Result<FigureRecord<K>> {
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

/// The files of a report of one figure `<name>.svg`, one CSV `csv_name` and `report.md`:
/// `make` gets the SVG's file name (the Markdown links it) and gives the SVG, the CSV and
/// the Markdown.
pub fn one_figure(
    name: &str,
    csv_name: &str,
    make: impl FnOnce(&str) -> (String, Vec<u8>, String),
) -> Vec<(String, Vec<u8>)> {
    let svg_name = format!("{name}.svg");
    let (svg, csv, md) = make(&svg_name);
    vec![
        (svg_name, svg.into_bytes()),
        (csv_name.into(), csv),
        ("report.md".into(), md.into_bytes()),
    ]
}

/// The files of the report, by name.
pub fn render<K: Kind>(
    fig: &Figure<K>,
    rec: &FigureRecord<K>,
    base: Option<&Recorded>,
) -> Vec<(String, Vec<u8>)> {
    K::report(fig, &rec.data, &rec.key, base)
}

/// The verified record of the map [`Kind::companion`] names for `fig`, when it is there: a
/// record missing or unusable leaves the report without it (the report says so).
fn companion<K: Kind>(fig: &Figure<K>, results_dir: &Path) -> Option<Recorded> {
    let base = fig.base.as_ref().and_then(|b| Manifest::load(b).ok());
    let config = K::companion(&fig.config, base.as_ref().map(|m| &m.config))?;
    let key = config.key();
    let path = crate::results::Paths::new(results_dir, &key).mcap;
    crate::results::check_map(&path, &config, &key).ok()
}

/// Read the verified record of `fig` under `results_dir` and write its report under
/// `reports_dir/<name>/`. Returns the paths written.
pub fn report<K: Kind>(
    fig: &Figure<K>,
    results_dir: &Path,
    reports_dir: &Path,
) -> Result<Vec<PathBuf>> {
    let rec = load(fig, results_dir)?;
    let map = companion(fig, results_dir);
    write_files(
        &reports_dir.join(&fig.name),
        render(fig, &rec, map.as_ref()),
    )
}

//! The report of a manifest of a kind beside the map, from its verified record alone:
//! the files the kind's [`Kind::report`] makes, under `reports/<name>/`.

use super::{write_files, ReportError, Result};
use crate::experiment::record::FigureRecord;
use crate::experiment::{Figure, Kind};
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

/// The verified record of `fig`'s base map, when the kind's report draws it and it is
/// there.
fn base_map<K: Kind>(fig: &Figure<K>, results_dir: &Path) -> Option<Recorded> {
    let path = fig.base.as_ref().filter(|_| K::draws_base(&fig.config))?;
    let base = crate::manifest::Manifest::load(path).ok()?;
    super::load_record(&base, results_dir).ok()
}

pub fn report<K: Kind>(
    fig: &Figure<K>,
    results_dir: &Path,
    reports_dir: &Path,
) -> Result<Vec<PathBuf>> {
    let rec = load(fig, results_dir)?;
    let map = base_map(fig, results_dir);
    write_files(
        &reports_dir.join(&fig.name),
        render(fig, &rec, map.as_ref()),
    )
}

//! Reports: CSV maps, the SVG figure and the Markdown comparison, made from a record alone.
//!
//! The report never runs anything: it reads `results/<key>.mcap` (verified) and writes
//! `reports/<name>/`. All four files are built in memory first and then each is written
//! atomically (temporary name, sync, rename), so no file is ever left half written.

pub mod basin;
pub mod basin_findings;
pub mod chart;
pub mod csv;
pub mod figure;
pub mod friction;
pub mod heading;
pub mod indicators;
pub mod markdown;
pub mod onset;
pub mod onset_findings;
pub mod orbit;
pub mod period;
pub mod plane;
pub mod portrait;
pub mod study;
pub mod svg;

use crate::manifest::Manifest;
use crate::record::{schema::PointMsg, Recorded};
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error("no results for this manifest yet: {} does not exist; run `stickslip run {}` first (or `make fig3`)", path.display(), manifest.display())]
    NotRun { path: PathBuf, manifest: PathBuf },
    #[error("{} cannot be used ({source}); run `stickslip run {}` to recompute it", path.display(), manifest.display())]
    Unusable {
        path: PathBuf,
        manifest: PathBuf,
        #[source]
        source: crate::record::RecordError,
    },
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

pub type Result<T, E = ReportError> = std::result::Result<T, E>;

/// The files of a report, by name, with their contents. `paper` is the `rk4` record of
/// the same grid, when the manifest uses another method and that record exists.
pub fn render(
    manifest: &Manifest,
    rec: &Recorded,
    paper: Option<&Recorded>,
) -> Vec<(String, Vec<u8>)> {
    let svg_name = format!("{}.svg", manifest.name);
    let mut files = vec![
        ("map.csv".into(), csv::map(rec)),
        ("grid.csv".into(), csv::grid(rec)),
        (svg_name.clone(), svg::figure(manifest, rec).into_bytes()),
        (
            period::SVG.into(),
            period::svg(&manifest.title, rec).into_bytes(),
        ),
        (
            "report.md".into(),
            markdown::report(manifest, rec, &svg_name, paper).into_bytes(),
        ),
    ];
    if rec.config.indicators.is_some() {
        let v = indicators::verdicts(rec);
        let panels: Vec<(&str, Vec<bool>)> = v.into_iter().collect();
        files.push((
            indicators::SVG.into(),
            svg::indicator_maps(&manifest.title, rec, &panels).into_bytes(),
        ));
    }
    if let Some(paper) = paper {
        files.push((
            markdown::CHANGES_SVG.into(),
            svg::changes(rec, paper, "rk4").into_bytes(),
        ));
    }
    files
}

/// The verified record of the map `manifest` under `results_dir` (a study's variants are
/// map manifests).
pub fn load_record(manifest: &Manifest, results_dir: &Path) -> Result<Recorded> {
    let key = manifest.key();
    let path = crate::results::Paths::new(results_dir, &key).mcap;
    if !path.exists() {
        return Err(ReportError::NotRun {
            path,
            manifest: manifest.path.clone(),
        });
    }
    crate::results::check_map(&path, &manifest.config, &key).map_err(|source| {
        ReportError::Unusable {
            path: path.clone(),
            manifest: manifest.path.clone(),
            source,
        }
    })
}

/// Write `files` under `dir` (names may hold one folder level), each atomically.
pub fn write_files(dir: &Path, files: Vec<(String, Vec<u8>)>) -> Result<Vec<PathBuf>> {
    let mut written = Vec::new();
    for (name, bytes) in files {
        let p = dir.join(name);
        let parent = p.parent().unwrap_or(dir).to_path_buf();
        std::fs::create_dir_all(&parent).map_err(|source| ReportError::Io {
            path: parent.clone(),
            source,
        })?;
        crate::results::write_atomic(&p, &bytes).map_err(|source| ReportError::Io {
            path: p.clone(),
            source,
        })?;
        written.push(p);
    }
    Ok(written)
}

/// A grid coordinate, to 12 significant digits without trailing zeros, so that
/// `1.1 * 10 / 100` reads `0.11`.
pub fn coord(x: f64) -> String {
    let s = format!("{:.12}", x);
    let s = s.trim_end_matches('0');
    s.trim_end_matches('.').to_string()
}

/// Summary numbers shared by the Markdown report and the figure.
pub struct Summary {
    pub chaotic: usize,
    pub regular: usize,
    pub unbounded: usize,
    /// Points whose event integration met a Zeno-like cascade.
    pub zeno: usize,
    /// Chaotic points whose reference sticks in the observed window.
    pub stick_slip: usize,
    /// Chaotic points whose reference never sticks in the observed window.
    pub slip_slip: usize,
    /// Points whose reference sticks at all in the observed window.
    pub sticking: usize,
    pub chaotic_above: usize,
    pub chaotic_below: usize,
    pub regular_above: usize,
    /// Largest v_star with a chaotic point.
    pub max_chaotic_v_star: Option<f64>,
}

pub fn summary(points: &[PointMsg]) -> Summary {
    let chaotic: Vec<&PointMsg> = points.iter().filter(|p| p.chaotic).collect();
    Summary {
        chaotic: chaotic.len(),
        regular: points
            .iter()
            .filter(|p| p.class == crate::classify::Class::Regular)
            .count(),
        unbounded: points
            .iter()
            .filter(|p| p.class == crate::classify::Class::Unbounded)
            .count(),
        zeno: points
            .iter()
            .filter(|p| p.class == crate::classify::Class::Zeno)
            .count(),
        stick_slip: chaotic
            .iter()
            .filter(|p| p.chaos_type == crate::record::schema::ChaosType::StickSlip)
            .count(),
        slip_slip: chaotic
            .iter()
            .filter(|p| p.chaos_type == crate::record::schema::ChaosType::SlipSlip)
            .count(),
        sticking: points.iter().filter(|p| p.stick_fraction > 0.0).count(),
        chaotic_above: chaotic.iter().filter(|p| p.above_melnikov).count(),
        chaotic_below: chaotic.iter().filter(|p| !p.above_melnikov).count(),
        regular_above: points
            .iter()
            .filter(|p| p.class == crate::classify::Class::Regular && p.above_melnikov)
            .count(),
        max_chaotic_v_star: chaotic.iter().map(|p| p.v_star).max_by(f64::total_cmp),
    }
}

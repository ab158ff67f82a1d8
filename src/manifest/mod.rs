//! Manifests: loading with JSON paths in every error, validation, defaults, the
//! canonical form and the cache key.
//!
//! A manifest is parsed in one go with `serde_path_to_error`, so a type error, a missing
//! key or an unknown key is reported with the path of the field (`grid.v_star.n`). Unknown
//! keys are errors, never ignored. After parsing, [`Manifest::validate`] checks every value
//! against the ranges listed in the README and `experiments/manifest.schema.json`.
//!
//! The key is the sha256 of the canonical form: compact JSON, keys sorted, of
//! `{"config": <resolved config>, "engine": <engine id>}` where the resolved config is the
//! manifest without its descriptive fields (`name`, `title`, `description`, `$schema`) and
//! with every default filled in. Numbers go through `f64` (counts through integers), so
//! `1`, `1.0` and `1e0` give the same key.

#[macro_use]
mod dynamics;
pub mod basin;
mod error;
pub mod kinds;
pub mod study;
mod validate;

pub use validate::recorded_config;

use error::{field_error, line_col, strip_position};
pub use error::{ManifestError, Result};

pub use study::{Experiment, Study, Variant};
pub(crate) use validate::without_path;

use crate::grid::{Axis, Grid};
use crate::model::Model;
use serde::{Deserialize, Deserializer, Serialize};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

/// Identifies the code that produces recorded results: crate version plus a fingerprint
/// of the numerics and recording sources taken at build time (see `build.rs`).
pub const ENGINE: &str = concat!(
    "stickslip-",
    env!("CARGO_PKG_VERSION"),
    "+",
    env!("STICKSLIP_ENGINE_FINGERPRINT")
);

fn default_alpha() -> f64 {
    1.0 / 3.0
}
fn default_delta() -> f64 {
    0.005
}

/// Counts accept any JSON number with an integral value (`100`, `100.0`, `1e2`).
fn de_count<'de, D: Deserializer<'de>>(d: D) -> std::result::Result<usize, D::Error> {
    let x = f64::deserialize(d)?;
    if x.fract() != 0.0 || !(0.0..=9.0e15).contains(&x) {
        return Err(serde::de::Error::custom(format!(
            "expected a whole number from 0 to 9e15, got {x}"
        )));
    }
    Ok(x as usize)
}

fn de_opt_count<'de, D: Deserializer<'de>>(d: D) -> std::result::Result<Option<usize>, D::Error> {
    de_count(d).map(Some)
}

/// A grid node named by its 1-based `[i, j]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
pub struct Node(pub usize, pub usize);

impl<'de> Deserialize<'de> for Node {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        #[derive(Deserialize)]
        struct Pair(
            #[serde(deserialize_with = "de_count")] usize,
            #[serde(deserialize_with = "de_count")] usize,
        );
        let Pair(i, j) = Pair::deserialize(d)?;
        Ok(Node(i, j))
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Initial {
    pub x: f64,
    pub v: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisSpec {
    pub max: f64,
    #[serde(deserialize_with = "de_count")]
    pub n: usize,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridSpec {
    pub v_star: AxisSpec,
    pub gamma: AxisSpec,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Integration {
    /// Spelled "rk4" or "rk4-event"; serde refuses any other text, naming both.
    #[serde(default)]
    pub method: crate::integrate::Method,
    pub step: f64,
    pub t_end: f64,
    pub t_transient: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WanderingSpec {
    #[serde(default = "default_alpha")]
    pub alpha: f64,
    #[serde(default = "default_delta")]
    pub delta_rel: f64,
}

impl Default for WanderingSpec {
    fn default() -> Self {
        WanderingSpec {
            alpha: default_alpha(),
            delta_rel: default_delta(),
        }
    }
}

/// Which points get full trajectories in the MCAP, as written in the manifest.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecordSpec {
    /// Record every `stride`-th node along each axis (`[s_v, s_gamma]`; 0 turns it off).
    #[serde(default)]
    pub stride: Option<[Stride; 2]>,
    /// Explicit nodes to record.
    #[serde(default)]
    pub points: Vec<Node>,
    /// At most this many chaotic points that border a regular one.
    #[serde(default, deserialize_with = "de_opt_count")]
    pub edge_points: Option<usize>,
    /// Keep every `decimate`-th sample of a recorded trajectory.
    #[serde(default, deserialize_with = "de_opt_count")]
    pub decimate: Option<usize>,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Stride(pub usize);

impl<'de> Deserialize<'de> for Stride {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        de_count(d).map(Stride)
    }
}

/// The recording settings with every default filled in.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Record {
    pub stride: [usize; 2],
    pub points: Vec<[usize; 2]>,
    pub edge_points: usize,
    pub decimate: usize,
}

/// Default number of edge points recorded.
pub const DEFAULT_EDGE_POINTS: usize = 50;
/// Default decimation of recorded trajectories (every 50th sample: 0.15 time units at h = 3e-3).
pub const DEFAULT_DECIMATE: usize = 50;

impl Record {
    fn resolve(spec: &RecordSpec, grid: &GridSpec) -> Record {
        let stride = match spec.stride {
            Some([a, b]) => [a.0, b.0],
            None => [grid.v_star.n.div_ceil(10), grid.gamma.n.div_ceil(10)],
        };
        Record {
            stride,
            points: spec.points.iter().map(|n| [n.0, n.1]).collect(),
            edge_points: spec.edge_points.unwrap_or(DEFAULT_EDGE_POINTS),
            decimate: spec.decimate.unwrap_or(DEFAULT_DECIMATE),
        }
    }
}

/// Everything that affects the recorded results. Its canonical JSON, with the engine id,
/// is hashed into the key.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    pub model: Model,
    pub initial: Initial,
    pub grid: GridSpec,
    pub integration: Integration,
    pub wandering: WanderingSpec,
    /// How the period of each point's attractor is read from its section.
    #[serde(default)]
    pub period: crate::attractor::PeriodRule,
    pub record: Record,
    /// Chaos indicators beside the wandering verdict; absent from the canonical form when
    /// not asked for, so that the keys of manifests without them keep their meaning.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub indicators: Option<crate::indicators::Indicators>,
}

impl Config {
    pub fn grid(&self) -> Grid {
        Grid {
            v_star: Axis {
                max: self.grid.v_star.max,
                n: self.grid.v_star.n,
            },
            gamma: Axis {
                max: self.grid.gamma.max,
                n: self.grid.gamma.n,
            },
        }
    }

    /// The canonical text hashed into the key.
    pub fn canonical(&self) -> String {
        let value = serde_json::json!({ "config": self, "engine": ENGINE });
        serde_json::to_string(&value).expect("a config always serialises")
    }

    /// The hex sha256 of [`Config::canonical`].
    pub fn key(&self) -> String {
        let digest = Sha256::digest(self.canonical().as_bytes());
        digest.iter().map(|b| format!("{b:02x}")).collect()
    }
}

/// The manifest as written, before defaults.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    #[serde(rename = "$schema", default)]
    _schema: Option<String>,
    /// `"map"` or absent (checked before parsing).
    #[serde(rename = "kind", default)]
    _kind: Option<String>,
    name: String,
    #[serde(default)]
    title: Option<String>,
    #[serde(default)]
    description: Option<String>,
    model: Model,
    initial: Initial,
    grid: GridSpec,
    integration: Integration,
    #[serde(default)]
    wandering: WanderingSpec,
    #[serde(default)]
    period: crate::attractor::PeriodRule,
    #[serde(default)]
    record: RecordSpec,
    #[serde(default)]
    indicators: Option<crate::indicators::Indicators>,
}

/// A loaded, validated manifest.
#[derive(Debug, Clone, PartialEq)]
pub struct Manifest {
    pub path: PathBuf,
    /// Names the report folder `reports/<name>/`.
    pub name: String,
    pub title: String,
    pub description: Option<String>,
    pub config: Config,
}

impl Manifest {
    /// Read, parse and validate a manifest file.
    pub fn load(path: &Path) -> Result<Manifest> {
        if path.is_dir() {
            return Err(ManifestError::IsDirectory { path: path.into() });
        }
        let bytes = std::fs::read(path).map_err(|source| ManifestError::Io {
            path: path.into(),
            source,
        })?;
        Manifest::parse(path, &bytes)
    }

    /// Parse and validate manifest bytes; `path` is only used in messages.
    pub fn parse(path: &Path, bytes: &[u8]) -> Result<Manifest> {
        let text = json_text(path, bytes)?;
        // Syntax first, so a broken file is reported as such and not as a type error.
        if let Err(e) = serde_json::from_str::<serde::de::IgnoredAny>(text) {
            if e.is_syntax() || e.is_eof() {
                return Err(study::syntax(path, &e));
            }
        }
        // The kinds are registered above the manifests (`crate::kinds`), which name them
        // when a command that takes any kind is given an unknown one.
        if let Some(kind) = kinds::kind_of(text).filter(|k| k != "map") {
            return Err(ManifestError::Invalid {
                path: path.into(),
                field: "kind".into(),
                value: format!("{kind:?}"),
                allowed: "\"map\" (this takes a map manifest such as experiments/fig3.json)".into(),
            });
        }
        let mut de = serde_json::Deserializer::from_str(text);
        let raw: Raw =
            serde_path_to_error::deserialize(&mut de).map_err(|e| field_error(path, e))?;
        let record = Record::resolve(&raw.record, &raw.grid);
        let manifest = Manifest {
            path: path.into(),
            title: raw.title.unwrap_or_else(|| raw.name.clone()),
            name: raw.name,
            description: raw.description,
            config: Config {
                model: raw.model,
                initial: raw.initial,
                grid: raw.grid,
                integration: raw.integration,
                wandering: raw.wandering,
                period: raw.period,
                record,
                indicators: raw.indicators,
            },
        };
        manifest.validate()?;
        Ok(manifest)
    }

    pub fn key(&self) -> String {
        self.config.key()
    }

    fn invalid(&self, field: &str, value: impl std::fmt::Display, allowed: &str) -> ManifestError {
        ManifestError::Invalid {
            path: self.path.clone(),
            field: field.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }
}

/// Whether `name` may name a folder `reports/<name>/`.
pub(crate) fn valid_name(name: &str) -> bool {
    !name.is_empty()
        && name.len() <= 64
        && name
            .chars()
            .all(|ch| ch.is_ascii_alphanumeric() || ch == '-' || ch == '_')
}

/// Largest number of nodes on one axis.
pub const MAX_AXIS: usize = 100_000;
/// Largest number of grid points.
pub const MAX_POINTS: usize = 100_000_000;
/// Largest number of steps.
pub const MAX_STEPS: f64 = 1e9;

impl Config {
    pub fn time_grid(&self) -> crate::integrate::TimeGrid {
        let it = &self.integration;
        crate::integrate::TimeGrid::new(it.step, it.t_end, it.t_transient)
    }

    pub fn wandering(&self) -> crate::classify::Wandering {
        crate::classify::Wandering {
            alpha: self.wandering.alpha,
            delta_rel: self.wandering.delta_rel,
        }
    }

    pub fn method(&self) -> crate::integrate::Method {
        self.integration.method
    }

    /// The numerical problem this config describes.
    pub fn problem(&self) -> crate::classify::Problem {
        crate::classify::Problem::new(
            self.model,
            self.time_grid(),
            self.wandering(),
            self.initial.x,
            self.initial.v,
        )
        .with_method(self.method())
        .with_period(self.period)
    }
}

/// The file as UTF-8 text that is not empty, or the error a manifest gets.
pub(crate) fn json_text<'a>(path: &Path, bytes: &'a [u8]) -> Result<&'a str> {
    let text = std::str::from_utf8(bytes).map_err(|e| {
        let (line, column) = line_col(bytes, e.valid_up_to());
        ManifestError::Syntax {
            path: path.into(),
            line,
            column,
            message: "the file is not UTF-8 text".into(),
        }
    })?;
    if text.trim().is_empty() {
        return Err(ManifestError::Empty { path: path.into() });
    }
    Ok(text)
}

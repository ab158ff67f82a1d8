//! Manifests of the kinds beside the map: `friction` (the law of the paper's Fig. 2),
//! `orbit` (the Poincaré sections along a one-parameter sweep) and `portrait` (a few points
//! in full).
//!
//! A manifest names its kind in `kind`; without one it is a map, so every map manifest and
//! key keeps its meaning. The kinds that integrate take their model, initial state,
//! integration and wandering settings from a `base` map manifest (relative to their own
//! folder), from their own fields, or both (their own fields win), and are checked by the
//! same rules as a map. The key is the sha256 of `{"config": <resolved config>, "engine":
//! FIGURE_ENGINE}`, where the config carries its `kind`; the base's file name is not in it.

pub(crate) use super::dynamics::kind_of;

/// The kind of a manifest that names none: the map.
pub const DEFAULT_KIND: &str = "map";
use super::dynamics::{check_sweep, dynamics, finite, invalid, missing, parse_as, RawDynamics};
pub use super::dynamics::{At, Dynamics, Parameter, Sweep};
use super::{
    de_count, de_opt_count, validate::check_dynamics, Initial, Integration, ManifestError, Node,
    Result, WanderingSpec,
};
use crate::model::Model;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Identifies the code that computes and records the kinds: the map's engine files plus
/// `src/experiment` (see `build.rs`), so that work on a kind does not re-key the maps.
pub const FIGURE_ENGINE: &str = concat!(
    "stickslip-",
    env!("CARGO_PKG_VERSION"),
    "+",
    env!("STICKSLIP_FIGURE_FINGERPRINT")
);

/// Largest number of values of a friction curve or a sweep.
pub const MAX_VALUES: usize = 100_000;
/// Largest number of points of a portrait.
pub const MAX_PORTRAITS: usize = 64;
/// Default decimation of a portrait's trajectories.
pub const DEFAULT_PORTRAIT_DECIMATE: usize = 20;

/// The friction law `T(y) = T0 sgn(y) - alpha y + beta y^3`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionLaw {
    pub t0: f64,
    pub alpha: f64,
    pub beta: f64,
}

/// `n` samples of `[min, max]`, both ends included.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Samples {
    pub min: f64,
    pub max: f64,
    #[serde(deserialize_with = "de_count")]
    pub n: usize,
}

impl Samples {
    /// Sample `k` of `0..n`.
    pub fn value(&self, k: usize) -> f64 {
        self.min + (self.max - self.min) * k as f64 / (self.n - 1) as f64
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionConfig {
    pub friction: FrictionLaw,
    pub y: Samples,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OrbitConfig {
    #[serde(flatten)]
    pub dynamics: Dynamics,
    pub sweep: Sweep,
    pub at: At,
}

impl OrbitConfig {
    /// The Melnikov threshold at the sweep's belt speed, for a sweep of gamma.
    pub fn gamma_c(&self) -> Option<f64> {
        (self.sweep.parameter == Parameter::Gamma)
            .then(|| crate::melnikov::gamma_c(&self.dynamics.model, self.at.v_star.unwrap_or(0.0)))
    }

    /// The log time of sweep value `value` in a record, in ns: the value itself in seconds,
    /// from 0 or from the sweep's minimum when that is negative, so that a viewer's time
    /// axis reads the swept value.
    pub fn log_time(&self, value: f64) -> u64 {
        ((value - self.sweep.min.min(0.0)) * 1e9).round() as u64
    }
    /// The model and point at sweep value `x`.
    pub fn at_value(&self, x: f64) -> (Model, crate::model::Point) {
        let mut m = self.dynamics.model;
        let mut pt = crate::model::Point {
            v_star: self.at.v_star.unwrap_or(0.0),
            gamma: self.at.gamma.unwrap_or(0.0),
        };
        self.sweep.parameter.set(&mut m, &mut pt, x);
        (m, pt)
    }

    /// Whether every value shares one model (the sweep is along v_star or gamma), so
    /// values can share a SIMD batch.
    pub fn shares_model(&self) -> bool {
        self.sweep.parameter.of_point()
    }
}

/// One point of a portrait.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PortraitPoint {
    pub label: String,
    pub v_star: f64,
    pub gamma: f64,
    /// The base map's grid node it was named by.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub node: Option<[usize; 2]>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PortraitConfig {
    #[serde(flatten)]
    pub dynamics: Dynamics,
    pub points: Vec<PortraitPoint>,
    pub decimate: usize,
}

/// What every kind's manifest holds beside its config: the report folder's name, the
/// title, the description, and the `base` map manifest (as written, relative to the
/// manifest's folder) when it names one.
#[derive(Debug, Clone, PartialEq)]
pub struct Heading {
    pub name: String,
    pub title: Option<String>,
    pub description: Option<String>,
    pub base: Option<String>,
}

raw_manifest!(RawFriction {
    friction: FrictionLaw,
    y: Samples,
});

raw_manifest!(RawOrbit dynamics {
    sweep: Sweep,
    #[serde(default)]
    at: Option<At>,
});

raw_manifest!(RawBasinManifest dynamics {
    #[serde(default)]
    at: Option<At>,
    #[serde(default)]
    sweep: Option<Sweep>,
    #[serde(default)]
    onset: Option<super::basin::Onset>,
    starts: super::basin::Starts,
    settle: super::basin::Settle,
    #[serde(default)]
    uncertainty: Option<super::basin::Uncertainty>,
    #[serde(default)]
    draw: Option<Vec<usize>>,
});

raw_manifest!(RawPortrait dynamics {
    points: Vec<RawPoint>,
    #[serde(default, deserialize_with = "de_opt_count")]
    decimate: Option<usize>,
});

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPoint {
    label: String,
    #[serde(default)]
    node: Option<Node>,
    #[serde(default)]
    v_star: Option<f64>,
    #[serde(default)]
    gamma: Option<f64>,
}

/// The heading of a raw manifest of a kind that integrates, taken before its settings move.
macro_rules! heading {
    ($d:expr) => {
        Heading {
            name: $d.name.clone(),
            title: $d.title.clone(),
            description: $d.description.clone(),
            base: $d.base.clone(),
        }
    };
}

/// The config of a `friction` manifest.
pub fn parse_friction(path: &Path, text: &str) -> Result<(Heading, FrictionConfig)> {
    let d: RawFriction = parse_as(path, text)?;
    let c = friction(path, d.friction, d.y)?;
    let heading = Heading {
        name: d.name,
        title: d.title,
        description: d.description,
        base: None,
    };
    Ok((heading, c))
}

/// The config of an `orbit` manifest.
pub fn parse_orbit(path: &Path, text: &str) -> Result<(Heading, OrbitConfig)> {
    let d: RawOrbit = parse_as(path, text)?;
    let heading = heading!(d);
    Ok((heading, orbit(path, raw_dynamics!(d), d.sweep, d.at)?))
}

/// The config of a `portrait` manifest.
pub fn parse_portrait(path: &Path, text: &str) -> Result<(Heading, PortraitConfig)> {
    let d: RawPortrait = parse_as(path, text)?;
    let heading = heading!(d);
    Ok((
        heading,
        portrait(path, raw_dynamics!(d), d.points, d.decimate)?,
    ))
}

/// The config of a `basin` manifest.
pub fn parse_basin(path: &Path, text: &str) -> Result<(Heading, super::basin::BasinConfig)> {
    let d: RawBasinManifest = parse_as(path, text)?;
    let heading = heading!(d);
    let raw = super::basin::check::RawBasin {
        at: d.at,
        sweep: d.sweep.clone(),
        onset: d.onset.clone(),
        starts: d.starts,
        settle: d.settle,
        uncertainty: d.uncertainty.clone(),
        draw: d.draw.clone(),
    };
    Ok((
        heading,
        super::basin::check::basin(path, raw_dynamics!(d), raw)?,
    ))
}

fn friction(path: &Path, law: FrictionLaw, y: Samples) -> Result<FrictionConfig> {
    let f = &law;
    if !(f.t0.is_finite() && (0.0..=1e6).contains(&f.t0)) {
        return Err(invalid(path, "friction.t0", f.t0, "0 <= t0 <= 1e6"));
    }
    finite(
        path,
        "friction.alpha",
        f.alpha,
        "a finite number with |alpha| <= 1e6",
    )?;
    finite(
        path,
        "friction.beta",
        f.beta,
        "a finite number with |beta| <= 1e6",
    )?;
    finite(path, "y.min", y.min, "a finite number with |min| <= 1e6")?;
    finite(path, "y.max", y.max, "a finite number with |max| <= 1e6")?;
    if !(y.min < 0.0 && y.max > 0.0) {
        return Err(invalid(
            path,
            "y",
            format!("[{}, {}]", y.min, y.max),
            "min < 0 < max (the range must hold the jump at y = 0)",
        ));
    }
    if !(2..=MAX_VALUES).contains(&y.n) {
        return Err(invalid(path, "y.n", y.n, "a whole number from 2 to 100000"));
    }
    Ok(FrictionConfig { friction: law, y })
}

fn orbit(path: &Path, raw: RawDynamics, sweep: Sweep, at: Option<At>) -> Result<OrbitConfig> {
    let (dynamics, _) = dynamics(path, raw)?;
    let s = &sweep;
    check_sweep(path, s, &Parameter::ALL, MAX_VALUES)?;
    let at = at.unwrap_or(At {
        v_star: None,
        gamma: None,
    });
    for (name, value) in [("v_star", at.v_star), ("gamma", at.gamma)] {
        let field = format!("at.{name}");
        match value {
            None if s.parameter.as_str() != name => {
                return Err(missing(
                    path,
                    &field,
                    &format!("a sweep of {} is taken at a fixed {name}", s.parameter),
                ))
            }
            Some(x) => finite(path, &field, x, "a finite number with |value| <= 1e6")?,
            None => {}
        }
    }
    let config = OrbitConfig {
        dynamics,
        sweep,
        at,
    };
    // A model parameter must be valid at both ends of the sweep.
    if !config.shares_model() {
        for (k, end) in [(1, "sweep.min"), (config.sweep.n, "sweep.max")] {
            let (m, _) = config.at_value(config.sweep.value(k));
            let d = &config.dynamics;
            check_dynamics(path, &m, &d.initial, &d.integration, &d.wandering).map_err(
                |e| match e {
                    ManifestError::Invalid { allowed, .. } => invalid(
                        path,
                        end,
                        config.sweep.value(k),
                        &format!(
                            "the swept model.{} must stay in {allowed}",
                            config.sweep.parameter
                        ),
                    ),
                    other => other,
                },
            )?;
        }
    }
    Ok(config)
}

fn portrait(
    path: &Path,
    raw: RawDynamics,
    raw_points: Vec<RawPoint>,
    decimate: Option<usize>,
) -> Result<PortraitConfig> {
    let (dynamics, base) = dynamics(path, raw)?;
    if raw_points.is_empty() || raw_points.len() > MAX_PORTRAITS {
        return Err(invalid(
            path,
            "points",
            format!("{} points", raw_points.len()),
            "1 to 64 points",
        ));
    }
    let mut points: Vec<PortraitPoint> = Vec::with_capacity(raw_points.len());
    for (k, p) in raw_points.into_iter().enumerate() {
        let at = |f: &str| format!("points[{k}].{f}");
        if p.label.is_empty() || p.label.len() > 64 {
            return Err(invalid(
                path,
                &at("label"),
                format!("{:?}", p.label),
                "1 to 64 characters",
            ));
        }
        if points.iter().any(|q| q.label == p.label) {
            return Err(ManifestError::Field {
                path: path.into(),
                field: at("label"),
                message: format!(
                    "{:?} labels another point too; labels must be unique",
                    p.label
                ),
            });
        }
        let resolved = match (p.node, p.v_star, p.gamma) {
            (Some(Node(i, j)), None, None) => {
                let Some(base) = &base else {
                    return Err(ManifestError::Field {
                        path: path.into(),
                        field: at("node"),
                        message: "a node is a grid node of the `base` map manifest; name a base or give v_star and gamma".into(),
                    });
                };
                let g = base.config.grid();
                if i == 0 || i > g.v_star.n || j == 0 || j > g.gamma.n {
                    return Err(invalid(
                        path,
                        &at("node"),
                        format!("[{i}, {j}]"),
                        &format!(
                            "1 <= i <= {} and 1 <= j <= {} (1-based nodes of the base's grid)",
                            g.v_star.n, g.gamma.n
                        ),
                    ));
                }
                let pt = g.point(g.id(i, j));
                PortraitPoint {
                    label: p.label,
                    v_star: pt.v_star,
                    gamma: pt.gamma,
                    node: Some([i, j]),
                }
            }
            (None, Some(v), Some(g)) => {
                finite(
                    path,
                    &at("v_star"),
                    v,
                    "a finite number with |v_star| <= 1e6",
                )?;
                finite(path, &at("gamma"), g, "a finite number with |gamma| <= 1e6")?;
                PortraitPoint {
                    label: p.label,
                    v_star: v,
                    gamma: g,
                    node: None,
                }
            }
            _ => return Err(ManifestError::Field {
                path: path.into(),
                field: format!("points[{k}]"),
                message:
                    "give either `node` ([i, j] of the base's grid) or both `v_star` and `gamma`"
                        .into(),
            }),
        };
        points.push(resolved);
    }
    let decimate = decimate.unwrap_or(DEFAULT_PORTRAIT_DECIMATE);
    if decimate == 0 {
        return Err(invalid(path, "decimate", decimate, "a whole number >= 1"));
    }
    Ok(PortraitConfig {
        dynamics,
        points,
        decimate,
    })
}

//! What every kind that integrates shares with a map, and the pieces every kind's manifest
//! is parsed with: the model, initial state, integration, wandering and period settings,
//! taken from a `base` map manifest, from the manifest's own fields, or both (its own win);
//! a sweep of one parameter and the fixed point it is taken at; and the error helpers.
//! Below `kinds` and `basin`, which both use it.

use super::{
    de_count, field_error, json_text, validate::check_dynamics, Initial, Integration, Manifest,
    ManifestError, Result, WanderingSpec,
};
use crate::model::Model;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The `kind` of a manifest's JSON text, if it has one that is a string.
pub(crate) fn kind_of(text: &str) -> Option<String> {
    #[derive(Deserialize)]
    struct Peek {
        kind: Option<serde_json::Value>,
    }
    let v = serde_json::from_str::<Peek>(text).ok()?.kind?;
    Some(match v {
        serde_json::Value::String(s) => s,
        other => other.to_string(),
    })
}

pub(super) fn invalid(
    path: &Path,
    field: &str,
    value: impl std::fmt::Display,
    allowed: &str,
) -> ManifestError {
    ManifestError::Invalid {
        path: path.into(),
        field: field.into(),
        value: value.to_string(),
        allowed: allowed.into(),
    }
}

pub(super) fn missing(path: &Path, field: &str, why: &str) -> ManifestError {
    ManifestError::Field {
        path: path.into(),
        field: field.into(),
        message: format!("missing; {why}"),
    }
}

pub(super) fn finite(path: &Path, field: &str, x: f64, allowed: &str) -> Result<()> {
    if x.is_finite() && x.abs() <= 1e6 {
        Ok(())
    } else {
        Err(invalid(path, field, x, allowed))
    }
}

pub(super) fn quoted(names: &[&str]) -> String {
    names
        .iter()
        .map(|n| format!("\"{n}\""))
        .collect::<Vec<_>>()
        .join(", ")
}

pub(super) fn parse_as<T: serde::de::DeserializeOwned>(path: &Path, text: &str) -> Result<T> {
    let mut de = serde_json::Deserializer::from_str(text);
    serde_path_to_error::deserialize(&mut de).map_err(|e| field_error(path, e))
}

/// `n` values of `(min, max]`: `min + (max - min) k / n` for `k = 1..=n`, the grid's
/// left-open rule, so that a sweep from 0 hits the grid's values bit for bit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sweep {
    pub parameter: Parameter,
    #[serde(default)]
    pub min: f64,
    pub max: f64,
    #[serde(deserialize_with = "de_count")]
    pub n: usize,
}

impl Sweep {
    /// Value `k` of `1..=n`.
    pub fn value(&self, k: usize) -> f64 {
        self.min + (self.max - self.min) * k as f64 / self.n as f64
    }
}

/// What a sweep varies: the belt speed or forcing amplitude of the point, or one field of
/// the model. Spelled as the field it sets; serde refuses any other text.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Parameter {
    VStar,
    Gamma,
    A,
    B,
    Alpha,
    Beta,
    T0,
    Omega,
    Epsilon,
}

impl Parameter {
    /// Every parameter an orbit diagram may sweep, in the order its error message lists them.
    pub const ALL: [Parameter; 9] = [
        Parameter::VStar,
        Parameter::Gamma,
        Parameter::A,
        Parameter::B,
        Parameter::Alpha,
        Parameter::Beta,
        Parameter::T0,
        Parameter::Omega,
        Parameter::Epsilon,
    ];

    pub fn as_str(self) -> &'static str {
        match self {
            Parameter::VStar => "v_star",
            Parameter::Gamma => "gamma",
            Parameter::A => "a",
            Parameter::B => "b",
            Parameter::Alpha => "alpha",
            Parameter::Beta => "beta",
            Parameter::T0 => "t0",
            Parameter::Omega => "omega",
            Parameter::Epsilon => "epsilon",
        }
    }

    /// Whether the parameter is a coordinate of the (v*, gamma) plane, so that every value
    /// shares one model.
    pub fn of_point(self) -> bool {
        matches!(self, Parameter::VStar | Parameter::Gamma)
    }

    /// Sets this parameter to `x` in the model or the point.
    pub fn set(self, model: &mut Model, point: &mut crate::model::Point, x: f64) {
        match self {
            Parameter::VStar => point.v_star = x,
            Parameter::Gamma => point.gamma = x,
            Parameter::A => model.a = x,
            Parameter::B => model.b = x,
            Parameter::Alpha => model.alpha = x,
            Parameter::Beta => model.beta = x,
            Parameter::T0 => model.t0 = x,
            Parameter::Omega => model.omega = x,
            Parameter::Epsilon => model.epsilon = x,
        }
    }
}

impl std::fmt::Display for Parameter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The fixed belt speed and forcing amplitude of a sweep (the swept one is not used).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct At {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub v_star: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gamma: Option<f64>,
}

/// What every integrating kind shares with a map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Dynamics {
    pub model: Model,
    pub initial: Initial,
    pub integration: Integration,
    pub wandering: WanderingSpec,
    #[serde(default)]
    pub period: crate::attractor::PeriodRule,
}

impl Dynamics {
    /// The numerical problem, as a map of the same settings builds it.
    pub fn problem(&self) -> crate::classify::Problem {
        let it = &self.integration;
        crate::classify::Problem::new(
            self.model,
            crate::integrate::TimeGrid::new(it.step, it.t_end, it.t_transient),
            crate::classify::Wandering {
                alpha: self.wandering.alpha,
                delta_rel: self.wandering.delta_rel,
            },
            self.initial.x,
            self.initial.v,
        )
        .with_method(it.method)
        .with_period(self.period)
    }
}

/// A raw manifest of one kind: the descriptive fields, then the kind's own. (serde's
/// `flatten` cannot be combined with `deny_unknown_fields`, hence a macro.)
macro_rules! raw_manifest {
    ($name:ident { $($field:tt)* }) => {
        #[derive(Deserialize)]
        #[serde(deny_unknown_fields)]
        struct $name {
            #[serde(rename = "$schema", default)]
            _schema: Option<String>,
            #[serde(rename = "kind")]
            _kind: String,
            name: String,
            #[serde(default)]
            title: Option<String>,
            #[serde(default)]
            description: Option<String>,
            $($field)*
        }
    };
    // A kind that integrates: the settings it may take from a base map manifest.
    ($name:ident dynamics { $($field:tt)* }) => {
        raw_manifest!($name {
            #[serde(default)]
            base: Option<String>,
            #[serde(default)]
            model: Option<Model>,
            #[serde(default)]
            initial: Option<Initial>,
            #[serde(default)]
            integration: Option<Integration>,
            #[serde(default)]
            wandering: Option<WanderingSpec>,
            #[serde(default)]
            period: Option<crate::attractor::PeriodRule>,
            $($field)*
        });
    };
}

/// The settings an integrating kind may take from its base or give itself.
pub(super) struct RawDynamics {
    pub(super) base: Option<String>,
    pub(super) model: Option<Model>,
    pub(super) initial: Option<Initial>,
    pub(super) integration: Option<Integration>,
    pub(super) wandering: Option<WanderingSpec>,
    pub(super) period: Option<crate::attractor::PeriodRule>,
}

macro_rules! raw_dynamics {
    ($raw:expr) => {
        RawDynamics {
            base: $raw.base,
            model: $raw.model,
            initial: $raw.initial,
            integration: $raw.integration,
            wandering: $raw.wandering,
            period: $raw.period,
        }
    };
}

/// The base (if any) and the settings of the manifest itself, merged and checked.
pub(super) fn dynamics(path: &Path, raw: RawDynamics) -> Result<(Dynamics, Option<Manifest>)> {
    let base = match &raw.base {
        None => None,
        Some(b) => {
            let p = path.parent().unwrap_or(Path::new("")).join(b);
            let bytes = std::fs::read(&p).map_err(|e| ManifestError::Field {
                path: path.into(),
                field: "base".into(),
                message: format!(
                    "{b:?}: cannot read {} ({e}); the base is a map manifest, named relative to this manifest's folder",
                    p.display()
                ),
            })?;
            let text = json_text(&p, &bytes)?;
            if kind_of(text).is_some_and(|k| k != "map") {
                return Err(ManifestError::Field {
                    path: path.into(),
                    field: "base".into(),
                    message: format!(
                        "{b:?} is not a map manifest; the base must be one, such as fig3.json"
                    ),
                });
            }
            Some(Manifest::parse(&p, &bytes)?)
        }
    };
    let from_base = |what: &str| {
        missing(
            path,
            what,
            "give it here or name a `base` map manifest that has it",
        )
    };
    let c = base.as_ref().map(|m| &m.config);
    let d = Dynamics {
        model: raw
            .model
            .or(c.map(|c| c.model))
            .ok_or_else(|| from_base("model"))?,
        initial: raw
            .initial
            .or(c.map(|c| c.initial))
            .ok_or_else(|| from_base("initial"))?,
        integration: raw
            .integration
            .or(c.map(|c| c.integration.clone()))
            .ok_or_else(|| from_base("integration"))?,
        wandering: raw.wandering.or(c.map(|c| c.wandering)).unwrap_or_default(),
        period: raw.period.or(c.map(|c| c.period)).unwrap_or_default(),
    };
    check_dynamics(path, &d.model, &d.initial, &d.integration, &d.wandering)?;
    super::validate::check_period(path, &d.period)?;
    Ok((d, base))
}

/// A sweep's parameter among `parameters` (as `allowed`, for the message), its ends and
/// its count of at most `max_n` values.
pub(super) fn check_sweep(
    path: &Path,
    s: &Sweep,
    parameters: &[Parameter],
    max_n: usize,
) -> Result<()> {
    if !parameters.contains(&s.parameter) {
        let names: Vec<&str> = parameters.iter().map(|p| p.as_str()).collect();
        return Err(invalid(
            path,
            "sweep.parameter",
            format!("{:?}", s.parameter.as_str()),
            &format!("one of {}", quoted(&names)),
        ));
    }
    finite(
        path,
        "sweep.min",
        s.min,
        "a finite number with |min| <= 1e6",
    )?;
    finite(
        path,
        "sweep.max",
        s.max,
        "a finite number with |max| <= 1e6",
    )?;
    if s.max <= s.min {
        return Err(invalid(
            path,
            "sweep.max",
            s.max,
            &format!("min < max (min is {})", s.min),
        ));
    }
    if !(1..=max_n).contains(&s.n) {
        return Err(invalid(
            path,
            "sweep.n",
            s.n,
            &format!("a whole number from 1 to {max_n}"),
        ));
    }
    Ok(())
}

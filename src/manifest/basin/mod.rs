//! The `basin` kind's manifest: basins of attraction over a grid of starts at one point of
//! the (v_star, gamma) plane, at every value of a sweep of v_star or gamma, or over an
//! onset map (columns of v_star, each scanned in gamma across its Melnikov gamma_c), with
//! an optional uncertainty exponent at each value.

//!
//! The settings' types and what they resolve to are here; the raw manifest fields and
//! their range checks are in [`check`].

pub(super) mod check;

use super::de_count;
use super::dynamics::{At, Dynamics, Sweep};
use crate::model::Point;
use serde::{Deserialize, Serialize};

/// Largest number of starts per axis.
/// The most columns of an onset map, and the most values of a column.
pub const MAX_COLUMNS: usize = 64;
pub const MAX_COLUMN_VALUES: usize = 100;
/// The largest fraction of gamma_c a column may reach.
pub const MAX_RATIO: f64 = 3.0;
pub const MAX_STARTS_PER_AXIS: usize = 2000;
/// The most trajectories the exponent may spend at one value.
pub const MAX_BUDGET: u64 = 10_000_000;
/// The largest epsilon, as a fraction of the box's x side: larger ones are outside the
/// scaling range of f(eps) (where the basins' own size bends it).
pub const MAX_EPSILON_FRACTION: f64 = 0.01;

/// `n` cell centres of `[min, max]`: `min + (max - min)(i + 1/2)/n`, `i = 0..n`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Cells {
    pub min: f64,
    pub max: f64,
    #[serde(deserialize_with = "de_count")]
    pub n: usize,
}

impl Cells {
    pub fn value(&self, i: usize) -> f64 {
        self.min + (self.max - self.min) * (i as f64 + 0.5) / self.n as f64
    }
}

/// The grid of starts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Starts {
    pub x: Cells,
    pub v: Cells,
}

impl Starts {
    /// Start `(i, j)` as `(x0, v0)`; starts are numbered `j n_x + i`.
    pub fn start(&self, id: usize) -> (f64, f64) {
        (self.x.value(id % self.x.n), self.v.value(id / self.x.n))
    }

    pub fn len(&self) -> usize {
        self.x.n * self.v.n
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The larger side of the box.
    pub fn extent(&self) -> f64 {
        (self.x.max - self.x.min).max(self.v.max - self.v.min)
    }
}

/// How long a start is integrated, and over how many forcing periods a window of its
/// attractor is read: it has settled when the three windows ending at `t_end` agree, or
/// three consecutive later windows do by `t_max` ([`crate::basin::settle`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Settle {
    pub t_end: f64,
    #[serde(deserialize_with = "de_count")]
    pub periods: usize,
    /// Default: three times `t_end`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub t_max: Option<f64>,
    /// Two settled sections are one attractor when their points lie within this fraction
    /// of the larger of the amplitude and a tenth of the box.
    #[serde(default = "match_tolerance")]
    pub tolerance: f64,
}

fn match_tolerance() -> f64 {
    0.05
}

impl Settle {
    pub fn t_max(&self) -> f64 {
        self.t_max.unwrap_or(3.0 * self.t_end)
    }
}

/// `uncertainty`: the uncertainty exponent from nested lattices on random lines
/// ([`crate::basin::uncertainty`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Uncertainty {
    /// Default: 1% of the box's x side.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub epsilon_max: Option<f64>,
    #[serde(default = "three", deserialize_with = "de_count")]
    pub decades: usize,
    #[serde(default = "hundred")]
    pub min_uncertain: u64,
    #[serde(default = "default_budget")]
    pub budget: u64,
    #[serde(default = "one")]
    pub seed: u64,
}

fn one() -> u64 {
    1
}
fn three() -> usize {
    3
}
fn hundred() -> u64 {
    100
}
fn default_budget() -> u64 {
    100_000
}

/// `onset`: columns of v_star, each scanned in gamma over the same fractions of its own
/// Melnikov threshold gamma_c(v_star), so that every column brackets its threshold.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Onset {
    /// The columns' belt speeds, increasing, each in (0, the cusp).
    pub v_star: Vec<f64>,
    /// `n` fractions of gamma_c from `min` to `max`, both included.
    pub ratio: Ratios,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ratios {
    pub min: f64,
    pub max: f64,
    #[serde(deserialize_with = "de_count")]
    pub n: usize,
}

impl Ratios {
    /// Fraction `i` of `0..n`.
    pub fn value(&self, i: usize) -> f64 {
        self.min + (self.max - self.min) * i as f64 / (self.n - 1) as f64
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BasinConfig {
    #[serde(flatten)]
    pub dynamics: Dynamics,
    pub at: At,
    /// A sweep of `v_star` or `gamma`; without one, the basin at `at` alone.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sweep: Option<Sweep>,
    /// An onset map instead of a sweep: value `k` is column `(k - 1) / n`, fraction
    /// `(k - 1) % n`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub onset: Option<Onset>,
    pub starts: Starts,
    pub settle: Settle,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub uncertainty: Option<Uncertainty>,
    /// The values (1-based indices of the sweep) whose basins are computed over the grid
    /// of starts and drawn; `[1]` without a sweep.
    pub draw: Vec<usize>,
}

impl BasinConfig {
    /// Values of the sweep or the onset map (one without either).
    pub fn values(&self) -> usize {
        match (&self.sweep, &self.onset) {
            (Some(s), _) => s.n,
            (None, Some(o)) => o.v_star.len() * o.ratio.n,
            (None, None) => 1,
        }
    }

    /// The swept value `k` (1-based; an onset map's gamma), or `None` without a sweep.
    pub fn value(&self, k: usize) -> Option<f64> {
        match (&self.sweep, &self.onset) {
            (Some(s), _) => Some(s.value(k)),
            (None, Some(_)) => Some(self.point(k).gamma),
            (None, None) => None,
        }
    }

    /// The onset map's column of value `k` (0-based) and its fraction of gamma_c.
    pub fn column(&self, k: usize) -> Option<(usize, f64)> {
        let o = self.onset.as_ref()?;
        Some(((k - 1) / o.ratio.n, o.ratio.value((k - 1) % o.ratio.n)))
    }

    /// The Melnikov threshold of an onset map's column `j` (0-based).
    pub fn column_gamma_c(&self, j: usize) -> Option<f64> {
        let o = self.onset.as_ref()?;
        Some(crate::melnikov::gamma_c(&self.dynamics.model, o.v_star[j]))
    }

    /// The point of value `k`.
    pub fn point(&self, k: usize) -> Point {
        if let (Some(o), Some((j, ratio))) = (&self.onset, self.column(k)) {
            let v_star = o.v_star[j];
            return Point {
                v_star,
                gamma: ratio * crate::melnikov::gamma_c(&self.dynamics.model, v_star),
            };
        }
        let mut pt = Point {
            v_star: self.at.v_star.unwrap_or(0.0),
            gamma: self.at.gamma.unwrap_or(0.0),
        };
        if let Some(s) = &self.sweep {
            let x = s.value(k);
            // A basin sweeps v* or gamma (checked when parsed), so the model is unchanged.
            s.parameter
                .set(&mut self.dynamics.model.clone(), &mut pt, x);
        }
        pt
    }

    /// The problem of every value: the dynamics with a time grid to `settle.t_max`.
    pub fn problem(&self) -> crate::classify::Problem {
        let mut d = self.dynamics.clone();
        d.integration.t_end = self.settle.t_max();
        d.integration.t_transient = 0.0;
        d.problem()
    }

    pub fn windows(&self) -> crate::basin::Windows {
        crate::basin::Windows {
            periods: self.settle.periods,
            t_end: self.settle.t_end,
            t_max: self.settle.t_max(),
        }
    }

    pub fn matching(&self) -> crate::basin::Matching {
        crate::basin::Matching::new(
            self.dynamics.period,
            self.starts.extent(),
            self.settle.tolerance,
        )
    }

    /// The estimator's design at every value, `None` without `uncertainty`.
    pub fn design(&self) -> Option<crate::basin::uncertainty::Design> {
        self.uncertainty
            .as_ref()
            .map(|u| crate::basin::uncertainty::Design {
                epsilon_max: u
                    .epsilon_max
                    .unwrap_or(MAX_EPSILON_FRACTION * (self.starts.x.max - self.starts.x.min)),
                decades: u.decades,
                min_uncertain: u.min_uncertain,
                budget: u.budget,
                seed: u.seed,
            })
    }
}

//! The friction law of the paper's Fig. 2, sampled: `T(y) = T0 sgn(y) - alpha y + beta y^3`
//! away from `y = 0`, and at `y = 0` the set `[-T0, T0]` that the paper draws as a
//! vertical segment (the force a sticking mass can get).

use crate::manifest::kinds::{FrictionConfig, FrictionLaw};
use crate::model::Model;
use serde::{Deserialize, Serialize};

/// The sampled curve (`/stickslip/friction`, one message).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FrictionMsg {
    pub y: Vec<f64>,
    /// `T(y)`, with `sgn(0) = 0` where a sample falls on the jump.
    pub t: Vec<f64>,
    /// The set-valued jump at `y = 0`: `[-T0, T0]`.
    pub jump_min: f64,
    pub jump_max: f64,
}

/// The model's own friction law (the one the integrators use) with these coefficients.
pub fn law(f: &FrictionLaw) -> Model {
    Model {
        a: 0.0,
        b: 0.0,
        alpha: f.alpha,
        beta: f.beta,
        t0: f.t0,
        omega: 1.0,
        epsilon: 1.0,
    }
}

pub fn compute(c: &FrictionConfig) -> FrictionMsg {
    let m = law(&c.friction);
    let y: Vec<f64> = (0..c.y.n).map(|k| c.y.value(k)).collect();
    FrictionMsg {
        t: y.iter().map(|&y| m.friction(y)).collect(),
        y,
        jump_min: -c.friction.t0,
        jump_max: c.friction.t0,
    }
}

/// Where `dT/dy = -alpha + 3 beta y^2` is zero on the side `y > 0`: `sqrt(alpha / (3 beta))`,
/// when `alpha / beta > 0` (the law then has a falling branch).
pub fn turning_speed(f: &FrictionLaw) -> Option<f64> {
    let r = f.alpha / (3.0 * f.beta);
    (f.beta != 0.0 && r > 0.0).then(|| r.sqrt())
}

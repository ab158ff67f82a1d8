//! The oscillator of the paper's eq. (1), as plain numbers and one pure right-hand side.
//!
//! `x'' = a x - b x^3 + eps (gamma cos(omega t) - T(x' - v_star))` with the friction law
//! `T(y) = T0 sgn(y) - alpha y + beta y^3` and `sgn(0) = 0` (docs/numerics.md §1).
//! The per-point parameters (belt speed and forcing amplitude) are kept apart from the
//! shared ones so that a batch of grid points can share one [`Model`].

use crate::real::Real;
use serde::{Deserialize, Serialize};

/// Parameters shared by every point of a map.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Model {
    /// Linear stiffness (negative spring, so the origin is a saddle).
    pub a: f64,
    /// Cubic stiffness.
    pub b: f64,
    /// Falling-branch slope of the friction law.
    pub alpha: f64,
    /// Cubic coefficient of the friction law.
    pub beta: f64,
    /// Static (Coulomb) part of the friction law.
    pub t0: f64,
    /// Forcing frequency.
    pub omega: f64,
    /// Perturbation parameter; see the README on why Fig. 3 uses 1.
    pub epsilon: f64,
}

impl Model {
    /// The parameters of the paper's Fig. 3 with the project's eps = 1.
    pub const FIG3: Model = Model {
        a: 1.0,
        b: 1.0,
        alpha: 0.3,
        beta: 0.3,
        t0: 0.3,
        omega: 2.0,
        epsilon: 1.0,
    };

    /// The Coulomb part `T0 sgn(y)` of paper mode, with `sgn(0) = 0`.
    ///
    /// A select between `T0`, `-T0` and `0` rather than a product with `f64::signum`
    /// (which maps 0 to 1): it follows the contract, vectorises without branches, and gives
    /// the same bits as `T0 * sgn(y)`.
    #[inline(always)]
    pub fn coulomb(&self, y: f64) -> f64 {
        if y > 0.0 {
            self.t0
        } else if y < 0.0 {
            -self.t0
        } else {
            0.0
        }
    }

    /// Friction force `T(y)` for relative velocity `y = v - v_star`.
    #[inline(always)]
    pub fn friction(&self, y: f64) -> f64 {
        self.friction_with(self.coulomb(y), y)
    }

    /// `T(y)` with its Coulomb part given: `coulomb - alpha y + beta y^3`. The event
    /// integrator fixes the Coulomb part by the slip mode instead of by the sign of `y`.
    #[inline(always)]
    pub fn friction_with<R: Real>(&self, coulomb: R, y: R) -> R {
        coulomb - R::splat(self.alpha) * y + R::splat(self.beta) * y * y * y
    }

    /// Acceleration `v'` at position `x`, velocity `v`, for one grid point
    /// (`v_star`, `gamma`) and a forcing value `c = cos(omega t)` supplied by the caller.
    #[inline(always)]
    pub fn accel(&self, x: f64, v: f64, v_star: f64, gamma: f64, c: f64) -> f64 {
        self.accel_with(self.coulomb(v - v_star), x, v, v_star, gamma, c)
    }

    /// [`Model::accel`] with the Coulomb part of friction given (see [`Model::friction_with`]).
    /// Generic over [`Real`] so that one formula serves a trajectory and a group of lanes.
    #[inline(always)]
    pub fn accel_with<R: Real>(&self, coulomb: R, x: R, v: R, v_star: R, gamma: R, c: R) -> R {
        R::splat(self.a) * x - R::splat(self.b) * x * x * x
            + R::splat(self.epsilon) * (gamma * c - self.friction_with(coulomb, v - v_star))
    }

    /// Every force but friction, `F = a x - b x^3 + eps gamma cos(omega t)` (docs/numerics.md §6):
    /// the mass sticks to the belt while `|F|` stays within [`Model::static_limit`].
    #[inline(always)]
    pub fn applied(&self, x: f64, gamma: f64, c: f64) -> f64 {
        self.a * x - self.b * x * x * x + self.epsilon * gamma * c
    }

    /// The largest friction force the belt can exert on a sticking mass, `eps T0`.
    pub fn static_limit(&self) -> f64 {
        self.epsilon * self.t0
    }

    /// Energy of the unforced, frictionless system; conserved when `epsilon = 0`.
    pub fn energy(&self, x: f64, v: f64) -> f64 {
        0.5 * v * v - 0.5 * self.a * x * x + 0.25 * self.b * x * x * x * x
    }
}

/// The parameters that vary over the map: belt speed and forcing amplitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    pub v_star: f64,
    pub gamma: f64,
}

//! Chaos indicators beside the wandering verdict: the largest Lyapunov exponent
//! ([`lyapunov`]) and the 0-1 test ([`zero_one`]). Pure functions over a [`Problem`] and a
//! grid point; a manifest asks for them in its optional `indicators` object (absent: the
//! wandering verdict alone, and the key means what it meant before).

pub mod lyapunov;
pub mod values;
pub mod zero_one;

pub use values::Values;

use crate::classify::Problem;
use crate::model::Point;
use serde::{Deserialize, Serialize};

fn one() -> f64 {
    1.0
}
fn lyapunov_threshold() -> f64 {
    0.02
}
fn d0s() -> [f64; 2] {
    [1e-8, 1e-4]
}
fn periods() -> usize {
    1000
}
fn c_values() -> usize {
    100
}
fn seed() -> u64 {
    1
}
fn k01_threshold() -> f64 {
    0.5
}

/// `indicators.lyapunov`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LyapunovSpec {
    /// Renormalisation interval, in time units.
    #[serde(default = "one")]
    pub every: f64,
    /// A point is chaotic by the exponent above this (per unit time). The finite-time
    /// estimate of a regular point over a 150-unit window is off by about
    /// ln(10)/150 = 0.015 when its tangent vector changes by a factor 10 between the ends.
    #[serde(default = "lyapunov_threshold")]
    pub threshold: f64,
    /// Initial distances of the two-trajectory (Benettin) estimate, `rk4` only.
    #[serde(default = "d0s")]
    pub d0: [f64; 2],
}

/// `indicators.zero_one`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ZeroOneSpec {
    /// Forcing periods observed after the transient (x once per period).
    #[serde(default = "periods")]
    pub periods: usize,
    /// Values of c drawn from (pi/5, 4 pi/5); K is the median of K_c over them.
    #[serde(default = "c_values")]
    pub c_values: usize,
    /// Seed of the generator of the c values.
    #[serde(default = "seed")]
    pub seed: u64,
    /// A point is chaotic by the test when K is above this.
    #[serde(default = "k01_threshold")]
    pub threshold: f64,
}

/// The `indicators` object of a manifest.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Indicators {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lyapunov: Option<LyapunovSpec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub zero_one: Option<ZeroOneSpec>,
}

/// What one run needs to compute the indicators: the 0-1 test's longer problem and its
/// c values, made once.
pub struct Prepared {
    pub spec: Indicators,
    observe: Option<(Problem, Vec<f64>)>,
}

impl Prepared {
    pub fn new(p: &Problem, spec: Indicators) -> Prepared {
        Prepared {
            spec,
            observe: spec.zero_one.map(|z| {
                (
                    zero_one::observation_problem(p, z.periods),
                    zero_one::c_values(z.seed, z.c_values),
                )
            }),
        }
    }

    /// The indicator values of `points` (for the 0-1 test, observed in SIMD batches).
    pub fn values(&self, p: &Problem, points: &[Point]) -> Vec<Values> {
        let mut out = vec![Values::default(); points.len()];
        if let Some(l) = self.spec.lyapunov {
            for (o, e) in out
                .iter_mut()
                .zip(lyapunov::variational_batch(p, points, l.every))
            {
                o.lyapunov = e;
            }
            for (o, &pt) in out.iter_mut().zip(points) {
                if p.method == crate::integrate::Method::Rk4 {
                    let a = lyapunov::two_trajectory(p, pt, l.d0[0], l.every);
                    let b = lyapunov::two_trajectory(p, pt, l.d0[1], l.every);
                    o.lyapunov_d0 = a.zip(b).map(|(a, b)| [a, b]);
                }
            }
        }
        if let (Some(z), Some((long, cs))) = (self.spec.zero_one, &self.observe) {
            let series = zero_one::observe(long, points, z.periods);
            for (o, s) in out.iter_mut().zip(series) {
                o.k01 = s.map(|phi| zero_one::k_median(&phi, cs));
            }
        }
        out
    }
}

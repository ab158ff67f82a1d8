//! The largest Lyapunov exponent of a grid point.
//!
//! [`variational`] integrates the tangent vector along the reference trajectory with the
//! same steps: under `rk4` the smooth variational equations (sgn has no derivative inside a
//! step), under `rk4-event` the variational equations of each mode with the saltation
//! jump at every event ([`crate::integrate::event::advance_tangent`]). [`two_trajectory`] is
//! Benettin's method: a second trajectory `d0` away, renormalised back to `d0`. Both
//! renormalise every `every` time units and average the logarithms of the growth over the
//! observed window only.

use crate::classify::Problem;
use crate::integrate::event::{advance_tangent, Params, StepLog};
use crate::integrate::{rk4_step, rk4_step_tangent, BySign, Method};
use crate::model::Point;

/// Sums `ln` of the growth at renormalisations that close an interval inside the window.
struct Average {
    every: usize,
    k1: usize,
    n: usize,
    last: usize,
    sum: f64,
}

impl Average {
    fn new(p: &Problem, every: f64) -> Average {
        let tg = &p.time;
        Average {
            every: ((every / tg.h).round() as usize).max(1),
            k1: tg.k_transient,
            n: tg.n_steps,
            last: 0,
            sum: 0.0,
        }
    }

    /// Whether sample `j` is a renormalisation point.
    fn due(&self, j: usize) -> bool {
        j == self.k1 || j == self.n || (j > self.k1 && (j - self.k1).is_multiple_of(self.every))
    }

    fn add(&mut self, j: usize, growth: f64) {
        if self.last >= self.k1 {
            self.sum += growth.max(f64::MIN_POSITIVE).ln();
        }
        self.last = j;
    }

    fn exponent(&self, h: f64) -> Option<f64> {
        let t = (self.n - self.k1.min(self.n)) as f64 * h;
        (t > 0.0 && self.sum.is_finite()).then(|| self.sum / t)
    }
}

fn bounded(x: f64, v: f64) -> bool {
    x.abs() <= crate::classify::BOUND && v.abs() <= crate::classify::BOUND
}

/// The variational estimate for `pt`; `None` if the trajectory leaves every bound.
pub fn variational(p: &Problem, pt: Point, every: f64) -> Option<f64> {
    let tg = &p.time;
    let m = &p.model;
    let mut avg = Average::new(p, every);
    let (mut x, mut v) = (p.x0, p.v0);
    let mut d = (
        std::f64::consts::FRAC_1_SQRT_2,
        std::f64::consts::FRAC_1_SQRT_2,
    );
    let params = Params::new(*m, pt);
    let mut mode = params.start(x, v);
    if p.method == Method::Rk4Event && mode.sticking() {
        d = (1.0, 0.0);
    }
    for k in 0..tg.n_steps {
        match p.method {
            Method::Rk4 => {
                ((x, v), d) = rk4_step_tangent(
                    m,
                    BySign,
                    pt.v_star,
                    pt.gamma,
                    (x, v),
                    d,
                    tg.h,
                    p.forcing.stage(k),
                );
            }
            Method::Rk4Event => {
                let mut log = StepLog::default();
                (x, v) = advance_tangent(&params, &mut mode, x, v, tg.t(k), tg.h, &mut log, &mut d)
                    .ok()?;
            }
        }
        if !bounded(x, v) {
            return None;
        }
        let j = k + 1;
        if avg.due(j) {
            let norm = d.0.hypot(d.1);
            avg.add(j, norm);
            d = if norm > 0.0 && norm.is_finite() {
                (d.0 / norm, d.1 / norm)
            } else {
                (1.0, 0.0)
            };
        }
    }
    avg.exponent(tg.h)
}

/// Benettin's two-trajectory estimate under `rk4` at initial distance `d0`.
pub fn two_trajectory(p: &Problem, pt: Point, d0: f64, every: f64) -> Option<f64> {
    let tg = &p.time;
    let m = &p.model;
    let mut avg = Average::new(p, every);
    let (mut x, mut v) = (p.x0, p.v0);
    let (mut xn, mut vn) = (p.x0 + d0, p.v0);
    for k in 0..tg.n_steps {
        let c = p.forcing.stage(k);
        (x, v) = rk4_step(m, BySign, pt.v_star, pt.gamma, x, v, tg.h, c);
        (xn, vn) = rk4_step(m, BySign, pt.v_star, pt.gamma, xn, vn, tg.h, c);
        if !bounded(x, v) || !bounded(xn, vn) {
            return None;
        }
        let j = k + 1;
        if avg.due(j) {
            let (dx, dv) = (xn - x, vn - v);
            let dist = dx.hypot(dv);
            avg.add(j, dist / d0);
            let s = if dist > 0.0 { d0 / dist } else { 0.0 };
            (xn, vn) = if dist > 0.0 {
                (x + dx * s, v + dv * s)
            } else {
                (x + d0, v)
            };
        }
    }
    avg.exponent(tg.h)
}

//! The largest Lyapunov exponent of a grid point.
//!
//! [`variational`] integrates the tangent vector along the reference trajectory with the
//! same steps: under `rk4` the smooth variational equations (sgn has no derivative inside a
//! step), under `rk4-event` the variational equations of each mode with the saltation
//! jump at every event ([`crate::integrate::event::advance_tangent`]). [`two_trajectory`] is
//! Benettin's method: a second trajectory `d0` away, renormalised back to `d0`. Both
//! renormalise every `every` time units and average the logarithms of the growth over the
//! observed window only.

use crate::classify::{Problem, LANES};
use crate::integrate::event::{advance_tangent, EventLanes, Params, StepLog};
use crate::integrate::{rk4_step, rk4_step_tangent, Aligned, BySign, Lanes, Method, PaperLanes};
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

    /// A growth f64 cannot measure inside the window (a tangent that overflowed to NaN
    /// within one interval, a pair whose separation fell below an ulp) has a log that is not
    /// finite, and so leaves no exponent: a floor would count a growth past `f64::MAX` as a
    /// contraction of -708.
    fn add(&mut self, j: usize, growth: f64) {
        if self.last >= self.k1 {
            self.sum += libm::log(growth);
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

/// The tangent vector a point starts with: along the diagonal, or `(1, 0)` when the
/// event integrator starts it in stick (where `dv` is 0).
fn start_tangent(p: &Problem, pt: Point) -> (f64, f64) {
    let sticking =
        p.method == Method::Rk4Event && Params::new(p.model, pt).start(p.x0, p.v0).sticking();
    if sticking {
        (1.0, 0.0)
    } else {
        (
            std::f64::consts::FRAC_1_SQRT_2,
            std::f64::consts::FRAC_1_SQRT_2,
        )
    }
}

/// The tangent vector after a renormalisation with `norm`.
fn renormalised(d: (f64, f64), norm: f64) -> (f64, f64) {
    if norm > 0.0 && norm.is_finite() {
        (d.0 / norm, d.1 / norm)
    } else {
        (1.0, 0.0)
    }
}

/// [`variational`] for up to [`LANES`] points at once, in the SIMD lanes of the method
/// (events are resolved lane by lane with the saltation jump); the same bits as
/// `variational` point by point.
pub fn variational_batch(p: &Problem, points: &[Point], every: f64) -> Vec<Option<f64>> {
    assert!(!points.is_empty() && points.len() <= LANES);
    let last = points[points.len() - 1];
    let pick = |l: usize| points.get(l).copied().unwrap_or(last);
    let v_star: [f64; LANES] = std::array::from_fn(|l| pick(l).v_star);
    let gamma: [f64; LANES] = std::array::from_fn(|l| pick(l).gamma);
    let mut out = tangent_kernel(p, &v_star, &gamma, every).to_vec();
    out.truncate(points.len());
    out
}

crate::simd_dispatch! {
    fn tangent_kernel(p: &Problem, v_star: &[f64; LANES], gamma: &[f64; LANES], every: f64) -> [Option<f64>; LANES] => tangent_by_method
}

#[inline(always)]
fn tangent_by_method<const G: usize>(
    p: &Problem,
    v_star: &[f64; LANES],
    gamma: &[f64; LANES],
    every: f64,
) -> [Option<f64>; LANES] {
    match p.method {
        Method::Rk4 => tangent_lanes::<PaperLanes<LANES>>(p, v_star, gamma, every),
        Method::Rk4Event => tangent_lanes::<EventLanes<LANES, G>>(p, v_star, gamma, every),
    }
}

#[inline(always)]
fn tangent_lanes<S: Lanes<LANES>>(
    p: &Problem,
    v_star: &[f64; LANES],
    gamma: &[f64; LANES],
    every: f64,
) -> [Option<f64>; LANES] {
    let tg = &p.time;
    let b = p.batch(*v_star, *gamma);
    let mut x = Aligned([p.x0; LANES]);
    let mut v = Aligned([p.v0; LANES]);
    let mut lanes = S::start(&b, &x, &v, usize::MAX);
    let mut dx = Aligned([0.0; LANES]);
    let mut dv = Aligned([0.0; LANES]);
    for l in 0..LANES {
        let pt = Point {
            v_star: v_star[l],
            gamma: gamma[l],
        };
        (dx[l], dv[l]) = start_tangent(p, pt);
    }
    let mut avg: [Average; LANES] = std::array::from_fn(|_| Average::new(p, every));
    let mut bad = [false; LANES];
    for k in 0..tg.n_steps {
        lanes.step_tangent(&b, k, (&mut x, &mut v), (&mut dx, &mut dv));
        for l in 0..LANES {
            bad[l] |= !bounded(x[l], v[l]);
        }
        if bad.iter().all(|&b| b) {
            break;
        }
        let j = k + 1;
        if avg[0].due(j) {
            for l in 0..LANES {
                let norm = libm::hypot(dx[l], dv[l]);
                avg[l].add(j, norm);
                (dx[l], dv[l]) = renormalised((dx[l], dv[l]), norm);
            }
        }
    }
    let failed = lanes.failed();
    std::array::from_fn(|l| {
        if bad[l] || failed[l] {
            None
        } else {
            avg[l].exponent(tg.h)
        }
    })
}

/// The variational estimate for `pt`; `None` if the trajectory leaves every bound.
pub fn variational(p: &Problem, pt: Point, every: f64) -> Option<f64> {
    let tg = &p.time;
    let m = &p.model;
    let mut avg = Average::new(p, every);
    let (mut x, mut v) = (p.x0, p.v0);
    let mut d = start_tangent(p, pt);
    let params = Params::new(*m, pt);
    let mut mode = params.start(x, v);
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
            let norm = libm::hypot(d.0, d.1);
            avg.add(j, norm);
            d = renormalised(d, norm);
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
            let dist = libm::hypot(dx, dv);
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

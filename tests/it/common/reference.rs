//! The contract (numerics.md) implemented as plainly as possible, as the reference model of
//! the tests and the baseline of `make bench`: one point at a time, `cos` evaluated at
//! every RK4 stage, three integrations per point (the reference for A, then reference and
//! neighbour together, stopping at divergence). It shares no code with the kernel.

use stickslip::classify::Problem;
use stickslip::model::Point;

/// What the reference finds for one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reference {
    pub chaotic: bool,
    pub amplitude: f64,
    pub k_star: Option<usize>,
    /// Trajectory-steps integrated.
    pub steps: u64,
}

/// Eq. 1's acceleration at `(x, v)` and time `t`, the friction's sign 0 on the belt.
pub fn force(m: &stickslip::model::Model, pt: Point, x: f64, v: f64, t: f64) -> f64 {
    let y = v - pt.v_star;
    let sgn = if y > 0.0 {
        1.0
    } else if y < 0.0 {
        -1.0
    } else {
        0.0
    };
    m.a * x - m.b * x * x * x
        + m.epsilon
            * (pt.gamma * libm::cos(m.omega * t) - (m.t0 * sgn - m.alpha * y + m.beta * y * y * y))
}

/// One classical RK4 step of size `h` from `(x, v)` at time `t`, cos at each stage's time.
pub fn rk4(
    m: &stickslip::model::Model,
    pt: Point,
    (x, v): (f64, f64),
    t: f64,
    h: f64,
) -> (f64, f64) {
    let f = |x: f64, v: f64, t: f64| force(m, pt, x, v, t);
    let k1 = (v, f(x, v, t));
    let k2 = (
        v + h / 2.0 * k1.1,
        f(x + h / 2.0 * k1.0, v + h / 2.0 * k1.1, t + 0.5 * h),
    );
    let k3 = (
        v + h / 2.0 * k2.1,
        f(x + h / 2.0 * k2.0, v + h / 2.0 * k2.1, t + 0.5 * h),
    );
    let k4 = (v + h * k3.1, f(x + h * k3.0, v + h * k3.1, t + h));
    (
        x + h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0),
        v + h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1),
    )
}

pub fn reference_verdict(p: &Problem, pt: Point) -> Reference {
    let m = &p.model;
    let tg = &p.time;
    let h = tg.h;
    let step = |x: f64, v: f64, t: f64| rk4(m, pt, (x, v), t, h);
    let (mut x, mut v) = (p.x0, p.v0);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for k in 0..=tg.n_steps {
        if k >= tg.k_transient {
            lo = lo.min(x);
            hi = hi.max(x);
        }
        if k < tg.n_steps {
            (x, v) = step(x, v, k as f64 * h);
        }
    }
    let a = (hi - lo) / 2.0;
    let mut steps = tg.n_steps as u64;
    let (mut x, mut v) = (p.x0, p.v0);
    let (mut xn, mut vn) = (p.x0 + p.wandering.delta_rel * a, p.v0);
    for k in 0..=tg.n_steps {
        if k >= tg.k_transient && (x - xn).abs() > p.wandering.alpha * a {
            return Reference {
                chaotic: true,
                amplitude: a,
                k_star: Some(k),
                steps,
            };
        }
        if k < tg.n_steps {
            let t = k as f64 * h;
            (x, v) = step(x, v, t);
            (xn, vn) = step(xn, vn, t);
            steps += 2;
        }
    }
    Reference {
        chaotic: false,
        amplitude: a,
        k_star: None,
        steps,
    }
}

//! numerics.md §6 implemented as plainly as possible, sharing no code with the kernel: one
//! point at a time, `cos` at every stage, events located by plain bisection (the kernel
//! uses regula falsi), the stick checked at the end of every step and at 8 points inside
//! it (the kernel: middle and end), three integrations per point.

use stickslip::classify::Problem;
use stickslip::model::Point;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EventReference {
    pub chaotic: bool,
    pub amplitude: f64,
    pub stick_fraction: f64,
}

struct Lane<'a> {
    p: &'a Problem,
    pt: Point,
    /// +1, -1 slip; 0 stick.
    s: f64,
    x_e: f64,
    t_e: f64,
}

impl Lane<'_> {
    fn applied(&self, x: f64, t: f64) -> f64 {
        let m = &self.p.model;
        m.a * x - m.b * x.powi(3) + m.epsilon * self.pt.gamma * (m.omega * t).cos()
    }

    fn limit(&self) -> f64 {
        self.p.model.epsilon * self.p.model.t0
    }

    fn rule(&mut self, x: f64, t: f64) {
        let f = self.applied(x, t);
        if f.abs() <= self.limit() {
            self.s = 0.0;
            self.x_e = x;
            self.t_e = t;
        } else {
            self.s = f.signum();
        }
    }

    /// RK4 in slip side s from (x, v) at t over tau.
    fn slip(&self, x: f64, v: f64, t: f64, tau: f64) -> (f64, f64) {
        let m = &self.p.model;
        let f = |x: f64, v: f64, t: f64| {
            let y = v - self.pt.v_star;
            m.a * x - m.b * x.powi(3)
                + m.epsilon
                    * (self.pt.gamma * (m.omega * t).cos()
                        - (m.t0 * self.s - m.alpha * y + m.beta * y.powi(3)))
        };
        let k1 = (v, f(x, v, t));
        let k2 = (
            v + tau / 2.0 * k1.1,
            f(x + tau / 2.0 * k1.0, v + tau / 2.0 * k1.1, t + tau / 2.0),
        );
        let k3 = (
            v + tau / 2.0 * k2.1,
            f(x + tau / 2.0 * k2.0, v + tau / 2.0 * k2.1, t + tau / 2.0),
        );
        let k4 = (v + tau * k3.1, f(x + tau * k3.0, v + tau * k3.1, t + tau));
        (
            x + tau / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0),
            v + tau / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1),
        )
    }

    /// One step from t to t + h; returns the state and the time spent sticking.
    fn step(&mut self, mut x: f64, mut v: f64, t: f64, h: f64) -> (f64, f64, f64) {
        let mut a = t;
        let end = t + h;
        let mut stuck = 0.0;
        for _ in 0..100 {
            if a >= end {
                break;
            }
            if self.s == 0.0 {
                let g = |tt: f64| {
                    self.applied(self.x_e + self.pt.v_star * (tt - self.t_e), tt)
                        .abs()
                        - self.limit()
                };
                let probes: Vec<f64> = (1..=8).map(|i| a + (end - a) * i as f64 / 8.0).collect();
                match probes.iter().position(|&tt| g(tt) > 0.0) {
                    None => {
                        stuck += end - a;
                        x = self.x_e + self.pt.v_star * (end - self.t_e);
                        v = self.pt.v_star;
                        a = end;
                    }
                    Some(i) => {
                        let mut lo = if i == 0 { a } else { probes[i - 1] };
                        let mut hi = probes[i];
                        // Absolute times: stop at 1e-13 or where f64 has no point between.
                        loop {
                            let mid = 0.5 * (lo + hi);
                            if hi - lo <= 1e-13 || mid <= lo || mid >= hi {
                                break;
                            }
                            if g(mid) > 0.0 {
                                hi = mid;
                            } else {
                                lo = mid;
                            }
                        }
                        stuck += hi - a;
                        x = self.x_e + self.pt.v_star * (hi - self.t_e);
                        v = self.pt.v_star;
                        self.s = self.applied(x, hi).signum();
                        a = hi;
                    }
                }
            } else {
                let (xe, ve) = self.slip(x, v, a, end - a);
                if self.s * (ve - self.pt.v_star) > 0.0 {
                    return (xe, ve, stuck);
                }
                // Bisection for the first time y reaches 0, from a point on side s.
                let y = |tau: f64| self.s * (self.slip(x, v, a, tau).1 - self.pt.v_star);
                let mut lo = 0.0;
                if y(0.0) <= 0.0 {
                    let mut tau = end - a;
                    while tau > 1e-300 {
                        tau *= 0.5;
                        if y(tau) > 0.0 {
                            lo = tau;
                            break;
                        }
                    }
                }
                let mut hi = end - a;
                while hi - lo > 1e-14 {
                    let mid = 0.5 * (lo + hi);
                    if y(mid) > 0.0 {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                x = self.slip(x, v, a, hi).0;
                v = self.pt.v_star;
                a += hi;
                self.rule(x, a);
            }
        }
        (x, v, stuck)
    }
}

pub fn event_reference_verdict(p: &Problem, pt: Point) -> EventReference {
    let tg = &p.time;
    let h = tg.h;
    let start = |x0: f64, v0: f64| {
        let mut lane = Lane {
            p,
            pt,
            s: (v0 - pt.v_star).signum(),
            x_e: 0.0,
            t_e: 0.0,
        };
        if v0 == pt.v_star {
            lane.rule(x0, 0.0);
        }
        lane
    };
    let (mut x, mut v) = (p.x0, p.v0);
    let mut lane = start(x, v);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut stuck = 0.0;
    for k in 0..=tg.n_steps {
        if k >= tg.k_transient {
            lo = lo.min(x);
            hi = hi.max(x);
        }
        if k < tg.n_steps {
            let (nx, nv, s) = lane.step(x, v, k as f64 * h, h);
            if k >= tg.k_transient {
                stuck += s;
            }
            (x, v) = (nx, nv);
        }
    }
    let amplitude = (hi - lo) / 2.0;
    let window = (tg.n_steps - tg.k_transient) as f64 * h;
    let (mut x, mut v) = (p.x0, p.v0);
    let (mut xn, mut vn) = (p.x0 + p.wandering.delta_rel * amplitude, p.v0);
    let mut a = start(x, v);
    let mut b = start(xn, vn);
    let mut chaotic = false;
    for k in 0..=tg.n_steps {
        if k >= tg.k_transient && (x - xn).abs() > p.wandering.alpha * amplitude {
            chaotic = true;
            break;
        }
        if k < tg.n_steps {
            let t = k as f64 * h;
            (x, v, _) = a.step(x, v, t, h);
            (xn, vn, _) = b.step(xn, vn, t, h);
        }
    }
    EventReference {
        chaotic,
        amplitude,
        stick_fraction: stuck / window,
    }
}

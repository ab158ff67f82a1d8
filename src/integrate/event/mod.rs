//! `rk4-event`: RK4 between events, located crossings of `y = 0`, and an exact stick
//! phase (docs/numerics.md §6).
//!
//! A lane is in one of three modes: slip on side `s = +1` or `s = -1` (the Coulomb part of
//! friction is `s T0` for the whole step, so the right-hand side is smooth), or stick
//! (`s = 0`: `v = v_star` and `x = x_e + v_star (t - t_e)` exactly).
//!
//! [`advance`] is the one exact description of a step: it integrates a lane over a step,
//! locating every event in it. [`EventLanes`] is a shortcut for the common case of a step
//! without events: all lanes take the ordinary RK4 step (or the stick flow) together, and a
//! lane is handed to [`advance`] only when its step shows an event: a slip lane that ends
//! the step off its side, or a stick lane whose applied force leaves `[-eps T0, eps T0]` at
//! the middle or the end of the step. The shortcut does the same operations as
//! [`advance`] on an event-free step, so the result does not depend on which one ran.
//!
//! Events are located by the Illinois variant of regula falsi on the length of a partial
//! RK4 step from the start of the (sub-)step: it keeps a bracket, like bisection, but
//! needs about 6 to 10 evaluations for a bracket of [`EVENT_TOL`] instead of about 35.

mod lanes;

pub use lanes::EventLanes;

use super::rk4::{rk4_step, rk4_step_tangent, Fixed};
use crate::model::{Model, Point};
use std::cell::Cell;

/// Width of the time bracket an event is located to.
pub const EVENT_TOL: f64 = 1e-13;

/// More events than this within one step is a Zeno-like cascade (docs/numerics.md §6, guard).
pub const MAX_EVENTS_PER_STEP: u32 = 64;

/// Slip or stick, with where the current stick began.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mode {
    /// `+1` or `-1` in slip (the sign of `y`), `0` in stick.
    pub side: f64,
    /// Position where the current stick began.
    pub x_e: f64,
    /// Time when the current stick began.
    pub t_e: f64,
}

impl Mode {
    pub fn slip(side: f64) -> Mode {
        Mode {
            side,
            x_e: 0.0,
            t_e: 0.0,
        }
    }

    pub fn stick(x_e: f64, t_e: f64) -> Mode {
        Mode {
            side: 0.0,
            x_e,
            t_e,
        }
    }

    pub fn sticking(&self) -> bool {
        self.side == 0.0
    }

    /// Position at `t` during the stick that began at `(x_e, t_e)`, on a belt at `v_star`:
    /// the one formula of both the exact step and the lane shortcut.
    #[inline(always)]
    fn stuck_x(&self, v_star: f64, t: f64) -> f64 {
        self.x_e + v_star * (t - self.t_e)
    }
}

/// One grid point under the event integrator. `limit` is the largest static friction
/// force, `eps T0` for the paper's law ([`Params::new`]); a test may set another one to
/// model static friction above kinetic.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    pub model: Model,
    pub point: Point,
    pub limit: f64,
}

impl Params {
    pub fn new(model: Model, point: Point) -> Params {
        Params {
            model,
            point,
            limit: model.static_limit(),
        }
    }

    fn force(&self, x: f64, c: f64) -> f64 {
        self.model.applied(x, self.point.gamma, c)
    }

    /// The rule at `y = 0` (docs/numerics.md §6): stick while `|F| <= limit`, else slip towards
    /// the sign of `F`.
    pub fn rule_at_zero(&self, x: f64, t: f64) -> f64 {
        self.rule_at(x, cos(&self.model, t))
    }

    /// [`Params::rule_at_zero`] with the forcing `c = cos(omega t)` given.
    fn rule_at(&self, x: f64, c: f64) -> f64 {
        let f = self.force(x, c);
        if f.abs() <= self.limit {
            0.0
        } else if f > 0.0 {
            1.0
        } else {
            -1.0
        }
    }

    /// The mode at the start of a trajectory at `(x0, v0)`, time 0.
    pub fn start(&self, x0: f64, v0: f64) -> Mode {
        let y = v0 - self.point.v_star;
        if y > 0.0 {
            Mode::slip(1.0)
        } else if y < 0.0 {
            Mode::slip(-1.0)
        } else {
            match self.rule_at_zero(x0, 0.0) {
                0.0 => Mode::stick(x0, 0.0),
                s => Mode::slip(s),
            }
        }
    }
}

#[inline(always)]
fn cos(m: &Model, t: f64) -> f64 {
    libm::cos(m.omega * t)
}

/// `cos(omega t)` at the start, middle and end of a partial step `[t, t + tau]`.
#[inline(always)]
fn stages(m: &Model, t: f64, tau: f64) -> [f64; 3] {
    [cos(m, t), cos(m, t + 0.5 * tau), cos(m, t + tau)]
}

/// The forcing within one step `[t, t + len]`: `cos(omega (t + tau))` for an offset `tau`,
/// taken from the step's three stage values where `tau` is `0`, `len / 2` or `len` (the
/// same argument, so the same bits) and from `libm` elsewhere. Locating an event evaluates
/// the forcing again and again at the same few times; a lane's exact step gets those
/// values from the forcing table, and a strobe's from one evaluation for the whole batch.
/// The values `libm` gave last are kept by their argument (`cos` is a pure function, so a
/// kept value is the bits a new evaluation would give): the end of a located event is
/// where the search evaluated last, and the mode's rule and the next segment ask for the
/// forcing there again.
#[derive(Debug, Clone)]
struct StepCos<'a> {
    m: &'a Model,
    t: f64,
    len: f64,
    c: [f64; 3],
    kept: Cell<[(f64, f64); 2]>,
}

impl<'a> StepCos<'a> {
    fn new(m: &'a Model, t: f64, len: f64, c: [f64; 3]) -> Self {
        StepCos {
            m,
            t,
            len,
            c,
            kept: Cell::new([(f64::NAN, 0.0); 2]),
        }
    }

    /// `cos(omega t)`, from the kept values when `t` is one of their arguments.
    #[inline(always)]
    fn cos(&self, t: f64) -> f64 {
        let kept = self.kept.get();
        if kept[0].0 == t {
            return kept[0].1;
        }
        if kept[1].0 == t {
            return kept[1].1;
        }
        let c = cos(self.m, t);
        self.keep(t, c);
        c
    }

    /// Keep `c`, which is `cos(omega t)` bit for bit.
    #[inline(always)]
    fn keep(&self, t: f64, c: f64) {
        let kept = self.kept.get();
        self.kept.set([(t, c), kept[0]]);
    }

    #[inline(always)]
    fn at(&self, tau: f64) -> f64 {
        if tau == self.len {
            self.c[2]
        } else if tau == 0.5 * self.len {
            self.c[1]
        } else if tau == 0.0 {
            self.c[0]
        } else {
            self.cos(self.t + tau)
        }
    }

    /// The stage values of a partial step of length `tau` from offset `a`, whose start's
    /// value is `c_a` (`cos(omega (t + a))`): the step's own at `a = 0, tau = len`.
    #[inline(always)]
    fn partial(&self, a: f64, c_a: f64, tau: f64) -> [f64; 3] {
        if a == 0.0 && tau == self.len {
            return self.c;
        }
        let t_a = self.t + a;
        [c_a, self.cos(t_a + 0.5 * tau), self.cos(self.end(a, tau))]
    }

    /// The time at the end of a partial step of length `tau` from offset `a`: the argument
    /// of [`StepCos::partial`]'s last value, so that a value kept for it is found again.
    #[inline(always)]
    fn end(&self, a: f64, tau: f64) -> f64 {
        self.t + a + tau
    }
}

/// What happened within one step.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StepLog {
    /// Time spent sticking.
    pub stick_time: f64,
    /// Sticks that began.
    pub stick_starts: u32,
    /// Events (mode changes) located.
    pub events: u32,
    /// Time of the last event located (0 when there was none).
    pub last_event: f64,
}

/// The step held more than [`MAX_EVENTS_PER_STEP`] events.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Zeno;

/// A partial RK4 step in slip side `s` from `(x, v)` over `tau`, with the forcing `c` at
/// its start, middle and end.
#[inline(always)]
fn slip_step(p: &Params, s: f64, x: f64, v: f64, tau: f64, c: [f64; 3]) -> (f64, f64) {
    let m = &p.model;
    rk4_step(
        m,
        Fixed(s * m.t0),
        p.point.v_star,
        p.point.gamma,
        x,
        v,
        tau,
        c,
    )
}

/// The first root of `g` in `(lo, hi]`, given `g(lo) > 0 >= g(hi)`, to [`EVENT_TOL`]:
/// the end of the final bracket at which `g <= 0`. Where the regula falsi point rounds onto
/// an end of the bracket (one end's `g` tiny against the other's), the step bisects, so the
/// bracket always shrinks. Public so that tests can give it such a `g`.
pub fn locate(
    mut lo: f64,
    mut g_lo: f64,
    mut hi: f64,
    mut g_hi: f64,
    mut g: impl FnMut(f64) -> f64,
) -> f64 {
    #[derive(PartialEq)]
    enum Kept {
        None,
        Lo,
        Hi,
    }
    let mut kept = Kept::None;
    for _ in 0..200 {
        let width = hi - lo;
        if width <= EVENT_TOL || g_hi == 0.0 {
            break;
        }
        let mut m = hi - g_hi * width / (g_hi - g_lo);
        if !(m > lo && m < hi) {
            m = lo + 0.5 * width;
        }
        let g_m = g(m);
        if g_m > 0.0 {
            lo = m;
            g_lo = g_m;
            if kept == Kept::Hi {
                g_hi *= 0.5;
            }
            kept = Kept::Hi;
        } else {
            hi = m;
            g_hi = g_m;
            if kept == Kept::Lo {
                g_lo *= 0.5;
            }
            kept = Kept::Lo;
        }
    }
    hi
}

/// A tangent vector `(dx, dv)` over a partial step in slip side `s`, with the forcing `c`
/// as in [`slip_step`].
fn slip_tangent(
    p: &Params,
    s: f64,
    (x, v): (f64, f64),
    d: (f64, f64),
    tau: f64,
    c: [f64; 3],
) -> (f64, f64) {
    let m = &p.model;
    rk4_step_tangent(
        m,
        Fixed(s * m.t0),
        p.point.v_star,
        p.point.gamma,
        (x, v),
        d,
        tau,
        c,
    )
    .1
}

/// Integrate one lane over the step `[t, t + len]` from `(x, v)` in `mode`, locating every
/// event in it; returns the state at `t + len` and updates `mode`. An event-free step does
/// exactly what [`EventLanes`] does for it.
pub fn advance(
    p: &Params,
    mode: &mut Mode,
    x: f64,
    v: f64,
    t: f64,
    len: f64,
    log: &mut StepLog,
) -> Result<(f64, f64), Zeno> {
    let c = stages(&p.model, t, len);
    step(p, mode, x, v, (t, len, c), log, None, None)
}

/// [`advance`] carrying a tangent vector `(dx, dv)` along: the variational equations of the
/// mode between events, and at each event the jump of the saltation matrix. For the
/// surface `y = 0` (normal `(0, 1)`) it is `S = I + (f+ - f-) n^T / (n . f-)`, which
/// leaves `dx` and scales `dv` by `a+ / a-` (the accelerations after and before):
/// slip-slip crossing `a+ = F - eps s+ T0`, slip to stick `a+ = 0` (so `dv = 0`, and it
/// stays 0 in stick, where `dx` is carried unchanged; a trajectory that starts in stick
/// starts with `dv = 0`). Leaving stick, the acceleration is
/// continuous (`F` has just reached `s eps T0`), so `S = I`.
#[allow(clippy::too_many_arguments)]
pub fn advance_tangent(
    p: &Params,
    mode: &mut Mode,
    x: f64,
    v: f64,
    t: f64,
    len: f64,
    log: &mut StepLog,
    tangent: &mut (f64, f64),
) -> Result<(f64, f64), Zeno> {
    let c = stages(&p.model, t, len);
    step(p, mode, x, v, (t, len, c), log, Some(tangent), None)
}

/// [`advance`] or [`advance_tangent`] over `[t, t + len]`, given `c = stages(model, t, len)`
/// (bit for bit: a caller may take it from the forcing table or share it between lanes).
/// `slipped`, when given, is the whole step's RK4 step in the starting slip mode from
/// `(x, v)`, bit for bit (the lane shortcut has taken it already).
#[allow(clippy::too_many_arguments)]
fn step(
    p: &Params,
    mode: &mut Mode,
    x: f64,
    v: f64,
    (t, len, c): (f64, f64, [f64; 3]),
    log: &mut StepLog,
    mut tangent: Option<&mut (f64, f64)>,
    mut slipped: Option<(f64, f64)>,
) -> Result<(f64, f64), Zeno> {
    let v_star = p.point.v_star;
    let m = &p.model;
    let forcing = StepCos::new(m, t, len, c);
    let (mut x, mut v) = (x, v);
    // Offset within the step where the current segment begins.
    let mut a = 0.0;
    while a < len {
        if log.events > MAX_EVENTS_PER_STEP {
            return Err(Zeno);
        }
        if mode.sticking() {
            let g = |tau: f64| {
                p.force(mode.stuck_x(v_star, t + tau), forcing.at(tau))
                    .abs()
                    - p.limit
            };
            let mid = a + 0.5 * (len - a);
            let (g_mid, g_end) = (g(mid), g(len));
            let leave = if g_mid > 0.0 {
                Some(locate_up(a, g(a), mid, g_mid, g))
            } else if g_end > 0.0 {
                Some(locate_up(mid, g_mid, len, g_end, g))
            } else {
                None
            };
            let e = leave.unwrap_or(len);
            log.stick_time += e - a;
            x = mode.stuck_x(v_star, t + e);
            v = v_star;
            if leave.is_some() {
                log.events += 1;
                log.last_event = t + e;
                // `|F| > limit >= 0` there (`locate_up`), so F is not 0.
                let f = p.force(x, forcing.at(e));
                *mode = Mode::slip(if f > 0.0 { 1.0 } else { -1.0 });
            }
            a = e;
        } else {
            let s = mode.side;
            // The segment's start: every partial step of it, and its tangent, run from here.
            let (x_a, v_a, c_a) = (x, v, forcing.at(a));
            let stages = |tau: f64| forcing.partial(a, c_a, tau);
            let whole = || slip_step(p, s, x_a, v_a, len - a, stages(len - a));
            // Only the first segment (from `a = 0`, in the starting mode) is the step given.
            let (xe, ve) = match slipped.take() {
                Some(xv) if a == 0.0 => xv,
                _ => whole(),
            };
            if s * (ve - v_star) > 0.0 {
                if let Some(d) = tangent.as_deref_mut() {
                    *d = slip_tangent(p, s, (x_a, v_a), *d, len - a, stages(len - a));
                }
                (x, v) = (xe, ve);
                break;
            }
            // y reaches 0 in (a, len]: bracket it from a point still on side s. The partial
            // step last evaluated at or past the crossing is kept: the located event is the
            // end of the final bracket, where the search evaluated it.
            let past = Cell::new((f64::NAN, 0.0, [0.0; 3]));
            let g = |tau: f64| {
                let c = stages(tau - a);
                let (x_tau, v_tau) = slip_step(p, s, x_a, v_a, tau - a, c);
                let g = s * (v_tau - v_star);
                // Where `locate` moves the bracket's end (`g > 0` fails, NaN included).
                if g <= 0.0 || g.is_nan() {
                    past.set((tau, x_tau, c));
                }
                g
            };
            let mut lo = None;
            if s * (v_a - v_star) > 0.0 {
                lo = Some((a, s * (v_a - v_star)));
            } else {
                // The segment starts at y = 0 (just after an event): step away from it.
                let mut tau = len;
                for _ in 0..60 {
                    tau = a + 0.5 * (tau - a);
                    let g_tau = g(tau);
                    if g_tau > 0.0 {
                        lo = Some((tau, g_tau));
                        break;
                    }
                }
            }
            let e = match lo {
                Some((lo, g_lo)) => locate(lo, g_lo, len, s * (ve - v_star), g),
                // An event so close to the step's end that no partial step moves `v` off
                // `v_star` in f64: the lane has not come back to `y = 0`, it has not yet
                // visibly left it. It ends the step there, still on side s. (Taking it as
                // an event at `a` repeated the same event until the guard called a
                // regular point Zeno: docs/numerics.md §6.)
                None if ve == v_star => {
                    if let Some(d) = tangent.as_deref_mut() {
                        *d = slip_tangent(p, s, (x_a, v_a), *d, len - a, stages(len - a));
                    }
                    (x, v) = (xe, ve);
                    break;
                }
                None => a,
            };
            // The partial step to `e` and its stages, as the search evaluated them.
            let (x_e, c_e) = match past.get() {
                (tau, x_tau, c) if tau == e => (x_tau, c),
                _ if e == len => (xe, stages(len - a)),
                _ => {
                    let c = stages(e - a);
                    (slip_step(p, s, x_a, v_a, e - a, c).0, c)
                }
            };
            forcing.keep(forcing.end(a, e - a), c_e[2]);
            x = x_e;
            v = v_star;
            log.events += 1;
            log.last_event = t + e;
            let side = p.rule_at(x, forcing.at(e));
            if let Some(d) = tangent.as_deref_mut() {
                if e > a {
                    *d = slip_tangent(p, s, (x_a, v_a), *d, e - a, c_e);
                }
                let c = forcing.at(e);
                let before = m.accel_with(s * m.t0, x, v_star, v_star, p.point.gamma, c);
                let after = if side == 0.0 {
                    0.0
                } else {
                    m.accel_with(side * m.t0, x, v_star, v_star, p.point.gamma, c)
                };
                // A grazing arrival (before = 0) has no finite jump; dv is kept.
                if before != 0.0 {
                    d.1 *= after / before;
                }
            }
            if side == 0.0 {
                *mode = Mode::stick(x, t + e);
                log.stick_starts += 1;
            } else {
                *mode = Mode::slip(side);
            }
            a = e;
        }
    }
    if log.events > MAX_EVENTS_PER_STEP {
        return Err(Zeno);
    }
    Ok((x, v))
}

/// Where a stick ends: the first point of `(lo, hi]` at which `g = |F| - limit` is above 0,
/// given `g(lo) <= 0 < g(hi)` (or `lo` itself if `g(lo) > 0`), to [`EVENT_TOL`]. A stick
/// holds while `|F| <= limit`, so `g = 0` counts as stuck: the point returned always has
/// `g > 0`, which puts `|F|` strictly past the limit and so gives the side, the sign of
/// `F`, even when the limit is 0. Public so that tests can give it such a `g`.
pub fn locate_up(lo: f64, g_lo: f64, hi: f64, g_hi: f64, g: impl Fn(f64) -> f64) -> f64 {
    if g_lo > 0.0 {
        return lo;
    }
    // `locate` wants the positive end first: it searches `stuck`, above 0 where the lane
    // still sticks (`g <= 0`), and `-g` itself, bit for bit, for any `g` above 2^-968.
    let stuck = |g: f64| f64::MIN_POSITIVE - g;
    locate(lo, stuck(g_lo), hi, stuck(g_hi), |tau| stuck(g(tau)))
}

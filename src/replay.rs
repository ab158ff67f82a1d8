//! Replaying points with both trajectories side by side, for the record and for long
//! sections (the 0-1 test, the orbit diagrams, the basins).
//!
//! A replay uses the classifier's step, forcing table and strobe times
//! ([`crate::classify`]), so a replayed separation crosses the threshold at exactly the
//! `t_star` of the verdict and a replayed section is the one the period was read from.

use crate::classify::{first_strobe, out_of_bounds, strobes_in_step, Problem, LANES};
use crate::integrate::event::EventLanes;
use crate::integrate::{Aligned, Lanes, Method, PaperLanes};
use crate::model::Point;

/// One recorded sample of a traced point: both trajectories at sample `k`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    pub k: usize,
    pub t: f64,
    pub x: f64,
    pub v: f64,
    pub x_n: f64,
    pub v_n: f64,
}

/// The state of both trajectories at a stroboscopic time `t = 2 pi m / omega`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Strobe {
    pub m: usize,
    pub t: f64,
    pub x: f64,
    pub v: f64,
    pub x_n: f64,
    pub v_n: f64,
}

/// A point replayed with both trajectories for recording.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trace {
    /// Every `decimate`-th sample from `k = 0`, and the last sample; stops at a blow-up.
    pub samples: Vec<Sample>,
    /// The stroboscopic (Poincaré) section after the transient.
    pub strobes: Vec<Strobe>,
}

/// Points replayed together by [`trace_batch`]: each takes two lanes.
pub const TRACE_POINTS: usize = LANES / 2;

/// Replay `point` with its reference and neighbour side by side over the whole time
/// span, given the amplitude its verdict found.
pub fn trace(p: &Problem, point: Point, amplitude: f64, decimate: usize) -> Trace {
    trace_batch(p, &[(point, amplitude)], decimate).remove(0)
}

/// Replay up to [`TRACE_POINTS`] points (each with the amplitude its verdict found): lane
/// `l` carries the reference of point `l`, lane `l + TRACE_POINTS` its neighbour. Strobe
/// states between two samples are reached by a partial RK4 step from the sample before,
/// so they are as accurate as the samples themselves.
pub fn trace_batch(p: &Problem, items: &[(Point, f64)], decimate: usize) -> Vec<Trace> {
    assert!(!items.is_empty() && items.len() <= TRACE_POINTS);
    let last = items[items.len() - 1];
    let mut v_star = [0.0; LANES];
    let mut gamma = [0.0; LANES];
    let mut x = [p.x0; LANES];
    for l in 0..TRACE_POINTS {
        let (pt, amp) = items.get(l).copied().unwrap_or(last);
        v_star[l] = pt.v_star;
        v_star[l + TRACE_POINTS] = pt.v_star;
        gamma[l] = pt.gamma;
        gamma[l + TRACE_POINTS] = pt.gamma;
        x[l + TRACE_POINTS] = p.x0 + p.wandering.delta_rel * amp;
    }
    let mut out = trace_kernel(p, &v_star, &gamma, x, decimate.max(1));
    out.truncate(items.len());
    out
}

/// The reference's section, x at `t = 2 pi m / omega` after the transient, for up to
/// [`LANES`] points from the problem's start (no neighbour): a long observation at one
/// trajectory per lane. The bits are those of [`trace_batch`]'s strobes of each point,
/// which stop where its trajectory leaves every bound.
pub fn section_batch(p: &Problem, points: &[Point]) -> Vec<Vec<f64>> {
    assert!(!points.is_empty() && points.len() <= LANES);
    let last = points[points.len() - 1];
    let pick = |l: usize| points.get(l).copied().unwrap_or(last);
    let v_star: [f64; LANES] = std::array::from_fn(|l| pick(l).v_star);
    let gamma: [f64; LANES] = std::array::from_fn(|l| pick(l).gamma);
    // Lane l + TRACE_POINTS, the "neighbour" of trace l, is the reference of another
    // point here; both start at x0, as a neighbour at distance 0 would.
    let n = p.time.n_steps;
    let traces = trace_kernel(p, &v_star, &gamma, [p.x0; LANES], n.max(1));
    let whole = |tr: &Trace| tr.samples.last().is_some_and(|s| s.k == n);
    (0..points.len())
        .map(|l| {
            let (tr, own) = (&traces[l % TRACE_POINTS], l < TRACE_POINTS);
            if whole(tr) {
                return tr
                    .strobes
                    .iter()
                    .map(|s| if own { s.x } else { s.x_n })
                    .collect();
            }
            // The pair stopped early: replay the point with its own (zero-distance) pair.
            let tr = trace_batch(p, &[(points[l], 0.0)], n.max(1)).remove(0);
            tr.strobes.iter().map(|s| s.x).collect()
        })
        .collect()
}

crate::simd_dispatch! {
    fn trace_kernel(p: &Problem, v_star: &[f64; LANES], gamma: &[f64; LANES], x: [f64; LANES], decimate: usize) -> Vec<Trace> => replay_by_method
}

#[inline(always)]
fn replay_by_method<const G: usize>(
    p: &Problem,
    v_star: &[f64; LANES],
    gamma: &[f64; LANES],
    x: [f64; LANES],
    decimate: usize,
) -> Vec<Trace> {
    match p.method {
        Method::Rk4 => replay::<PaperLanes<LANES>>(p, v_star, gamma, x, decimate),
        Method::Rk4Event => replay::<EventLanes<LANES, G>>(p, v_star, gamma, x, decimate),
    }
}

#[inline(always)]
fn replay<S: Lanes<LANES>>(
    p: &Problem,
    v_star: &[f64; LANES],
    gamma: &[f64; LANES],
    x: [f64; LANES],
    decimate: usize,
) -> Vec<Trace> {
    const H: usize = TRACE_POINTS;
    let mut x = Aligned(x);
    let b = p.batch(*v_star, *gamma);
    let m = &p.model;
    let tg = &p.time;
    let n = tg.n_steps;
    let mut v = Aligned([p.v0; LANES]);
    let mut lanes = S::start(&b, &x, &v, usize::MAX);
    let strobe_period = 2.0 * std::f64::consts::PI / m.omega;
    let mut strobe_m = first_strobe(tg, strobe_period);
    let mut out = vec![Trace::default(); H];
    let mut alive = [true; H];
    for k in 0..=n {
        for l in 0..H {
            alive[l] &= !(out_of_bounds(x[l], v[l]) || out_of_bounds(x[l + H], v[l + H]));
        }
        let t = tg.t(k);
        if k % decimate == 0 || k == n {
            for l in (0..H).filter(|&l| alive[l]) {
                out[l].samples.push(Sample {
                    k,
                    t,
                    x: x[l],
                    v: v[l],
                    x_n: x[l + H],
                    v_n: v[l + H],
                });
            }
        }
        strobes_in_step(tg, strobe_period, k, &mut strobe_m, |sm, ts| {
            let (sx, sv) = lanes.peek(&b, k, &x, &v, ts);
            for l in (0..H).filter(|&l| alive[l]) {
                out[l].strobes.push(Strobe {
                    m: sm,
                    t: ts,
                    x: sx[l],
                    v: sv[l],
                    x_n: sx[l + H],
                    v_n: sv[l + H],
                });
            }
        });
        if k == n || !alive.iter().any(|&a| a) {
            break;
        }
        lanes.step(&b, k, &mut x, &mut v);
    }
    out
}

//! Integrating starts until they have settled (pure): the kernel of the basin kind.
//!
//! A start is read window by window, each window `periods` forcing periods of its
//! Poincaré section. It has settled when its last three windows pass
//! [`Matching::settled`] (three, so that a drift can be told from a convergence); the
//! last window is then its reading. The first decision is on the three windows that end
//! at `t_end`; a start that has not settled by then is integrated on, one window at a
//! time, while a further window still ends by `t_max`, and is `unsettled` if it never
//! passes. A start that leaves
//! the bounds is `unbounded` at once.
//!
//! Each lane's outcome depends only on its own trajectory (the check is per lane and a
//! lane's reading is frozen when it settles), so the batch may stop as soon as every lane
//! is decided without changing any lane's bits: results are the same whatever the batch,
//! thread or SIMD path.

use super::{Matching, Settled, Status};
use crate::classify::{Problem, BOUND, LANES};
use crate::integrate::event::EventLanes;
use crate::integrate::{Aligned, Lanes, Method, PaperLanes};
use crate::model::Point;

/// How long starts are integrated and over how many forcing periods a window is read.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Windows {
    pub periods: usize,
    /// The two first windows end at the last strobe time at or before `t_end`.
    pub t_end: f64,
    /// No window ends after the last strobe time at or before `t_max`.
    pub t_max: f64,
}

/// Integrate up to [`LANES`] starts `(x0, v0)` of one point `pt` under `p` (whose time grid
/// must reach `w.t_max`) until each has settled, left the bounds, or reached `t_max`.
pub fn settle_batch(
    p: &Problem,
    pt: Point,
    starts: &[(f64, f64)],
    w: &Windows,
    m: &Matching,
) -> Vec<Settled> {
    assert!(!starts.is_empty() && starts.len() <= LANES);
    let last = starts[starts.len() - 1];
    let pick = |l: usize| starts.get(l).copied().unwrap_or(last);
    let x: [f64; LANES] = std::array::from_fn(|l| pick(l).0);
    let v: [f64; LANES] = std::array::from_fn(|l| pick(l).1);
    let mut out = settle_kernel(p, pt, &x, &v, w, m);
    out.truncate(starts.len());
    out
}

crate::simd_dispatch! {
    fn settle_kernel(p: &Problem, pt: Point, x: &[f64; LANES], v: &[f64; LANES], w: &Windows, m: &Matching) -> Vec<Settled> => settle_by_method
}

#[inline(always)]
fn settle_by_method<const G: usize>(
    p: &Problem,
    pt: Point,
    x: &[f64; LANES],
    v: &[f64; LANES],
    w: &Windows,
    m: &Matching,
) -> Vec<Settled> {
    match p.method {
        Method::Rk4 => settle::<PaperLanes<LANES>>(p, pt, x, v, w, m),
        Method::Rk4Event => settle::<EventLanes<LANES, G>>(p, pt, x, v, w, m),
    }
}

/// Every lane's statistics over the window being read, lane by lane in arrays so that the
/// per-step update of `lo` and `hi` is a vector min and max (as an array of structs it
/// compiled to a scalar loop).
#[derive(Clone, Copy)]
struct WindowStats {
    lo: [f64; LANES],
    hi: [f64; LANES],
    stick_at_start: [f64; LANES],
}

#[inline(always)]
fn settle<S: Lanes<LANES>>(
    p: &Problem,
    pt: Point,
    x0: &[f64; LANES],
    v0: &[f64; LANES],
    w: &Windows,
    m: &Matching,
) -> Vec<Settled> {
    let tg = &p.time;
    let n = tg.n_steps;
    let b = p.batch([pt.v_star; LANES], [pt.gamma; LANES]);
    let strobe_period = 2.0 * std::f64::consts::PI / p.model.omega;
    let per = w.periods.max(1);
    // Strobe indices: the first window starts at `m_first`; window i is
    // `m_first + i per .. m_first + (i + 1) per`; no window may end after `m_max`.
    let m_end = (w.t_end.min(tg.t(n)) / strobe_period).floor() as usize;
    let m_max = (w.t_max.min(tg.t(n)) / strobe_period).floor() as usize;
    let m_first = (m_end + 1).saturating_sub(3 * per);
    let k_from = ((m_first as f64 * strobe_period) / tg.h).floor() as usize;
    let (mut x, mut v) = (Aligned(*x0), Aligned(*v0));
    let mut lanes = S::start(&b, &x, &v, k_from);
    let mut cur = WindowStats {
        lo: [f64::INFINITY; LANES],
        hi: [f64::NEG_INFINITY; LANES],
        stick_at_start: [0.0; LANES],
    };
    let mut amplitudes = [[0.0f64; 2]; LANES];
    let mut bad = [false; LANES];
    // Lanes already decided as unbounded, kept apart from `done` so that the per-step test
    // for a newly unbounded lane is an OR over plain arrays, which vectorises; a loop over
    // `done` every step was about a tenth of the kernel's time.
    let mut marked = [false; LANES];
    let mut done: Vec<Option<Settled>> = vec![None; LANES];
    let mut open = LANES;
    let mut section: Vec<([f64; LANES], [f64; LANES])> = Vec::new();
    let mut s = m_first;
    for k in 0..=n {
        for l in 0..LANES {
            bad[l] |= !((x[l].abs() <= BOUND) & (v[l].abs() <= BOUND));
        }
        if k >= k_from {
            for l in 0..LANES {
                cur.lo[l] = cur.lo[l].min(x[l]);
                cur.hi[l] = cur.hi[l].max(x[l]);
            }
            let t = tg.t(k);
            loop {
                let ts = s as f64 * strobe_period;
                let before_next = if k == n { ts <= t } else { ts < tg.t(k + 1) };
                if !before_next || s > m_max {
                    break;
                }
                let point = lanes.peek(&b, k, &x, &v, ts);
                section.push(point);
                let i = s - m_first;
                if i.is_multiple_of(per) {
                    // A window starts: its statistics start here.
                    let (stick, _) = lanes.stick();
                    cur = WindowStats {
                        lo: point.0,
                        hi: point.0,
                        stick_at_start: stick,
                    };
                }
                if i % per == per - 1 {
                    let window = i / per;
                    let more = s + per <= m_max;
                    open -= decide(
                        m,
                        &section,
                        window,
                        per,
                        more,
                        &cur,
                        &mut amplitudes,
                        &lanes,
                        &bad,
                        &mut done,
                    );
                }
                s += 1;
            }
        }
        let failed = lanes.failed();
        let mut hit = false;
        for l in 0..LANES {
            hit |= (bad[l] | failed[l]) & !marked[l];
        }
        if hit {
            for l in 0..LANES {
                if (bad[l] || failed[l]) && !marked[l] {
                    marked[l] = true;
                    if done[l].is_none() {
                        done[l] = Some(Settled::outside(Status::Unbounded));
                        open -= 1;
                    }
                }
            }
        }
        if k == n || open == 0 {
            break;
        }
        lanes.step(&b, k, &mut x, &mut v);
    }
    done.into_iter()
        .map(|d| d.unwrap_or_else(|| Settled::outside(Status::Unsettled)))
        .collect()
}

/// At the end of window `window`, settle every undecided lane whose last three windows
/// pass [`Matching::settled`]; with no further window to come, the rest are unsettled.
/// Returns how many lanes it decided.
#[allow(clippy::too_many_arguments)]
#[inline(never)]
fn decide<S: Lanes<LANES>>(
    m: &Matching,
    section: &[([f64; LANES], [f64; LANES])],
    window: usize,
    per: usize,
    more: bool,
    cur: &WindowStats,
    amplitudes: &mut [[f64; 2]; LANES],
    lanes: &S,
    bad: &[bool; LANES],
    done: &mut [Option<Settled>],
) -> usize {
    let (stick, _) = lanes.stick();
    let mut decided = 0;
    let failed = lanes.failed();
    let lane_window = |l: usize, i: usize| -> Vec<(f64, f64)> {
        section[i * per..(i + 1) * per]
            .iter()
            .map(|s| (s.0[l], s.1[l]))
            .collect()
    };
    for l in 0..LANES {
        let amplitude = 0.5 * (cur.hi[l] - cur.lo[l]);
        let [before, last] = amplitudes[l];
        amplitudes[l] = [last, amplitude];
        if done[l].is_some() || bad[l] || failed[l] || window < 2 {
            continue;
        }
        let windows = [
            lane_window(l, window - 2),
            lane_window(l, window - 1),
            lane_window(l, window),
        ];
        let r = [
            m.read(&windows[0], before),
            m.read(&windows[1], last),
            m.read(&windows[2], amplitude),
        ];
        if m.settled([&r[0], &r[1], &r[2]], &windows.concat()) {
            done[l] = Some(Settled {
                status: Status::Settled,
                section: windows[2].clone(),
                amplitude,
                x_range: (cur.lo[l], cur.hi[l]),
                stick_time: stick[l] - cur.stick_at_start[l],
            });
            decided += 1;
        } else if !more {
            done[l] = Some(Settled::outside(Status::Unsettled));
            decided += 1;
        }
    }
    decided
}

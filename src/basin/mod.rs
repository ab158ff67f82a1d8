//! Basins of attraction (pure): where each start settles, which attractors there are, and
//! how uncertain the final state is near the basin boundaries ([`uncertainty`]).
//!
//! A start is a grid point with its own initial state, so starts run in the SIMD lanes of
//! the map's kernel ([`settle_batch`]): each is integrated by the problem's method to the
//! end of its time grid, and its Poincaré section (x and v at t = 2 pi m / omega) over the
//! last `periods` forcing periods is kept, with its amplitude and stick time there.
//!
//! [`Attractors`] tells the settled states apart. A section is periodic when
//! [`crate::attractor::repeat_period`] finds a p over the whole settled section; a periodic
//! attractor is the set of its last p points, and two are the same when every point of
//! one lies within the tolerance of some point of the other (so neither the phase a start
//! reached it at nor a cycle read at a multiple of its period while it settles counts).
//! Aperiodic sections (chaotic, or of a period above `p_max`) are told apart only by their
//! well. Ids are given in order of first appearance, so they do not depend on threads or
//! batches.

pub mod uncertainty;

use crate::attractor::{repeat_period, PeriodRule};
use crate::classify::{Problem, BOUND, LANES};
use crate::integrate::event::EventLanes;
use crate::integrate::{Batch, Lanes, Method, PaperLanes};
use crate::model::Point;

/// Where one start settled.
#[derive(Debug, Clone, PartialEq)]
pub struct Settled {
    /// The section over the last periods, `(x, v)`; empty when the start left the bounds.
    pub section: Vec<(f64, f64)>,
    /// Half the range of x over those periods.
    pub amplitude: f64,
    /// Time spent sticking over those periods (paper mode: its proxy).
    pub stick_time: f64,
}

impl Settled {
    pub fn bounded(&self) -> bool {
        !self.section.is_empty()
    }
}

/// Integrate up to [`LANES`] starts `(x0, v0)` of one point `pt` under `p` to the end of
/// its time grid, keeping the section over the last `periods` forcing periods.
pub fn settle_batch(p: &Problem, pt: Point, starts: &[(f64, f64)], periods: usize) -> Vec<Settled> {
    assert!(!starts.is_empty() && starts.len() <= LANES);
    let last = starts[starts.len() - 1];
    let pick = |l: usize| starts.get(l).copied().unwrap_or(last);
    let x: [f64; LANES] = std::array::from_fn(|l| pick(l).0);
    let v: [f64; LANES] = std::array::from_fn(|l| pick(l).1);
    let mut out = settle_kernel(p, pt, &x, &v, periods);
    out.truncate(starts.len());
    out
}

crate::simd_dispatch! {
    fn settle_kernel(p: &Problem, pt: Point, x: &[f64; LANES], v: &[f64; LANES], periods: usize) -> Vec<Settled> => settle_by_method
}

#[inline(always)]
fn settle_by_method(
    p: &Problem,
    pt: Point,
    x: &[f64; LANES],
    v: &[f64; LANES],
    periods: usize,
) -> Vec<Settled> {
    match p.method {
        Method::Rk4 => settle::<PaperLanes<LANES>>(p, pt, x, v, periods),
        Method::Rk4Event => settle::<EventLanes<LANES>>(p, pt, x, v, periods),
    }
}

#[inline(always)]
fn settle<S: Lanes<LANES>>(
    p: &Problem,
    pt: Point,
    x0: &[f64; LANES],
    v0: &[f64; LANES],
    periods: usize,
) -> Vec<Settled> {
    let tg = &p.time;
    let n = tg.n_steps;
    let b = Batch {
        model: &p.model,
        time: &p.time,
        forcing: &p.forcing,
        v_star: [pt.v_star; LANES],
        gamma: [pt.gamma; LANES],
    };
    let strobe_period = 2.0 * std::f64::consts::PI / p.model.omega;
    // The last `periods` strobe times at or before t_N, and the samples from the first.
    let m_last = (tg.t(n) / strobe_period).floor() as usize;
    let m_first = (m_last + 1).saturating_sub(periods.max(1));
    let k_from = ((m_first as f64 * strobe_period) / tg.h).floor() as usize;
    let (mut x, mut v) = (*x0, *v0);
    let mut lanes = S::start(&b, &x, &v, k_from);
    let mut lo = [f64::INFINITY; LANES];
    let mut hi = [f64::NEG_INFINITY; LANES];
    let mut bad = [0.0f64; LANES];
    let mut section: Vec<([f64; LANES], [f64; LANES])> = Vec::with_capacity(periods);
    let mut m = m_first;
    for k in 0..=n {
        for l in 0..LANES {
            let out = !((x[l].abs() <= BOUND) & (v[l].abs() <= BOUND));
            bad[l] = if out { 1.0 } else { bad[l] };
        }
        if k >= k_from {
            for l in 0..LANES {
                lo[l] = lo[l].min(x[l]);
                hi[l] = hi[l].max(x[l]);
            }
            let t = tg.t(k);
            loop {
                let ts = m as f64 * strobe_period;
                let before_next = if k == n { ts <= t } else { ts < tg.t(k + 1) };
                if !before_next || m > m_last {
                    break;
                }
                section.push(lanes.peek(&b, k, &x, &v, ts));
                m += 1;
            }
        }
        if k == n || bad.iter().all(|&b| b != 0.0) {
            break;
        }
        lanes.step(&b, k, &mut x, &mut v);
    }
    let failed = lanes.failed();
    let (stick, _) = lanes.stick();
    (0..LANES)
        .map(|l| {
            if bad[l] != 0.0 || failed[l] {
                return Settled {
                    section: Vec::new(),
                    amplitude: 0.0,
                    stick_time: 0.0,
                };
            }
            Settled {
                section: section.iter().map(|s| (s.0[l], s.1[l])).collect(),
                amplitude: 0.5 * (hi[l] - lo[l]),
                stick_time: stick[l],
            }
        })
        .collect()
}

/// Which well an attractor lives in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Well {
    Right,
    Left,
    Both,
}

impl Well {
    pub fn of(section: &[(f64, f64)]) -> Well {
        if section.iter().all(|s| s.0 > 0.0) {
            Well::Right
        } else if section.iter().all(|s| s.0 < 0.0) {
            Well::Left
        } else {
            Well::Both
        }
    }

    pub fn as_str(self) -> &'static str {
        match self {
            Well::Right => "right",
            Well::Left => "left",
            Well::Both => "both",
        }
    }
}

/// One attractor found.
#[derive(Debug, Clone, PartialEq)]
pub struct Attractor {
    /// 1-based, in order of first appearance (0 is `unbounded`).
    pub id: u32,
    /// 0 when aperiodic (or of a period above `p_max`).
    pub period: u32,
    pub well: Well,
    /// Whether its first start stuck in the settle window.
    pub sticks: bool,
    /// The section points of its first start (its p points, or the whole section).
    pub points: Vec<(f64, f64)>,
    /// The amplitude of its first start, the scale of the tolerance.
    pub amplitude: f64,
    /// Starts that settled on it.
    pub starts: u64,
}

/// The attractor table, grown start by start.
#[derive(Debug, Clone, PartialEq)]
pub struct Attractors {
    pub rule: PeriodRule,
    /// The least scale of the tolerance: a start that settles on an equilibrium has an
    /// amplitude that keeps shrinking, so a tolerance relative to it alone never matches.
    pub floor: f64,
    /// The tolerance of matching two sections, as a fraction of that scale.
    pub matching: f64,
    pub found: Vec<Attractor>,
    pub unbounded: u64,
}

impl Attractors {
    /// A table for starts in a box whose larger side is `extent`: the period is read with
    /// `rule.tolerance`, and two sections match within `matching`, each times the larger
    /// of the amplitude and a tenth of the box.
    pub fn new(rule: PeriodRule, extent: f64, matching: f64) -> Attractors {
        Attractors {
            rule,
            floor: 0.1 * extent,
            matching,
            found: Vec::new(),
            unbounded: 0,
        }
    }

    /// The id of the attractor `s` settled on (0: unbounded), adding it when new.
    pub fn identify(&mut self, s: &Settled) -> u32 {
        if !s.bounded() {
            self.unbounded += 1;
            return 0;
        }
        let (xs, vs): (Vec<f64>, Vec<f64>) = s.section.iter().copied().unzip();
        let p = repeat_period(&xs, &vs, s.amplitude.max(self.floor), &self.rule);
        let well = Well::of(&s.section);
        let tol = self.matching;
        let cycle: Vec<(f64, f64)> = if p > 0 {
            s.section[s.section.len() - p as usize..].to_vec()
        } else {
            s.section.clone()
        };
        // Periodic sections are compared as sets of points, whatever period was read: a
        // start still settling onto a cycle may read as a multiple of its period.
        let same = |a: &Attractor| {
            if (a.period == 0) != (p == 0) || a.well != well {
                return false;
            }
            if p == 0 {
                return true;
            }
            let scale = tol * a.amplitude.max(s.amplitude).max(self.floor);
            let near = |q: &(f64, f64), set: &[(f64, f64)]| {
                set.iter()
                    .any(|r| (q.0 - r.0).abs() <= scale && (q.1 - r.1).abs() <= scale)
            };
            cycle.iter().all(|q| near(q, &a.points)) && a.points.iter().all(|q| near(q, &cycle))
        };
        if let Some(a) = self.found.iter_mut().find(|a| same(a)) {
            a.starts += 1;
            return a.id;
        }
        let id = self.found.len() as u32 + 1;
        self.found.push(Attractor {
            id,
            period: p,
            well,
            sticks: s.stick_time > 0.0,
            points: cycle,
            amplitude: s.amplitude,
            starts: 1,
        });
        id
    }
}

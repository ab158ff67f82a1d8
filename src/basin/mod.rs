//! Basins of attraction (pure): where each start settles ([`settle`]), which attractors
//! there are ([`Attractors`]), how uncertain the final state is near the basin boundaries
//! ([`uncertainty`]), and how mixed the basins are in boxes of a grid ([`entropy`]).
//!
//! A start is a grid point with its own initial state, so starts run in the SIMD lanes of
//! the map's kernel. Its reading is a window of its Poincaré section (x and v at
//! t = 2 pi m / omega): periodic when [`crate::attractor::repeat_period`] finds a p over
//! the whole window, and then the set of its last p points; aperiodic otherwise (chaotic,
//! or of a period above `p_max`), told apart only by where it lies (the ranges of x and v
//! overlap) and its amplitude (within a factor of 2). Two readings are the same
//! attractor ([`Matching::same`]) when every point of one lies within the tolerance of
//! some point of the other, so neither the phase a start reached it at nor a cycle read
//! at a multiple of its period counts. A start counts only once two consecutive windows
//! agree; one that never settles is `unsettled`, never a new attractor. Ids are given in
//! order of first appearance, so they do not depend on threads or batches.
//!
//! # Two partitions of the starts
//!
//! The attractor a start settles on is one partition of the plane of starts. Melnikov's
//! criterion speaks to a coarser one: the homoclinic orbit it follows is the one that
//! separates the two wells, so the boundary it predicts to break first is the one between
//! the starts that end in the left well and those that end in the right. A start's
//! [`Settled::well_label`] is that second partition: right, left, or crossing (its x took
//! both signs over the settled window, read at every step, not only at the strobes). Two
//! cycles in one well are one set in it; a start that is unsettled or unbounded is so in
//! both partitions, so both are read over the same starts.

pub mod entropy;
pub mod settle;
pub mod uncertainty;

use crate::attractor::{repeat_period, PeriodRule};

pub use settle::{settle_batch, Windows};

/// The id of a start that left the bounds.
pub const UNBOUNDED: u32 = 0;
/// The id of a start that had not settled by `t_max`.
pub const UNSETTLED: u32 = u32::MAX;
/// The well partition's labels of a settled start ([`Settled::well_label`]); unbounded and
/// unsettled starts keep [`UNBOUNDED`] and [`UNSETTLED`].
pub const RIGHT: u32 = 1;
pub const LEFT: u32 = 2;
pub const CROSSING: u32 = 3;

/// How a start ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// Two consecutive windows read as one attractor.
    Settled,
    /// It left the bounds (or its integration broke down).
    Unbounded,
    /// No two consecutive windows agreed by `t_max`.
    Unsettled,
}

/// Where one start settled.
#[derive(Debug, Clone, PartialEq)]
pub struct Settled {
    pub status: Status,
    /// The section over the settled window, `(x, v)`; empty unless settled.
    pub section: Vec<(f64, f64)>,
    /// Half the range of x over that window.
    pub amplitude: f64,
    /// The least and the greatest x over that window, at every step (`(0, 0)` unless
    /// settled).
    pub x_range: (f64, f64),
    /// Time spent sticking over that window (paper mode: its proxy).
    pub stick_time: f64,
}

impl Settled {
    fn outside(status: Status) -> Settled {
        Settled {
            status,
            section: Vec::new(),
            amplitude: 0.0,
            x_range: (0.0, 0.0),
            stick_time: 0.0,
        }
    }

    pub fn bounded(&self) -> bool {
        self.status == Status::Settled
    }

    /// The start's label in the well partition: [`RIGHT`] when x stayed positive over the
    /// settled window, [`LEFT`] when negative, [`CROSSING`] when it took both signs (or
    /// touched 0); [`UNBOUNDED`] or [`UNSETTLED`] as in the attractor partition.
    pub fn well_label(&self) -> u32 {
        match self.status {
            Status::Unbounded => UNBOUNDED,
            Status::Unsettled => UNSETTLED,
            Status::Settled if self.x_range.0 > 0.0 => RIGHT,
            Status::Settled if self.x_range.1 < 0.0 => LEFT,
            Status::Settled => CROSSING,
        }
    }
}

/// An attractor as read from one window of a section.
#[derive(Debug, Clone, PartialEq)]
pub struct Reading {
    /// 0 when aperiodic (or of a period above `p_max`).
    pub period: u32,
    pub well: Well,
    /// The p points of a periodic window, or the whole window.
    pub points: Vec<(f64, f64)>,
    pub amplitude: f64,
}

impl Reading {
    /// The least and the greatest x and v of its points.
    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        self.points.iter().fold(
            (
                (f64::INFINITY, f64::NEG_INFINITY),
                (f64::INFINITY, f64::NEG_INFINITY),
            ),
            |(x, v), p| ((x.0.min(p.0), x.1.max(p.0)), (v.0.min(p.1), v.1.max(p.1))),
        )
    }
}

/// How readings are told apart: the period rule, and the tolerance of two sections as a
/// fraction of the larger of their amplitudes and `floor`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Matching {
    pub rule: PeriodRule,
    /// The least scale of the tolerance: a start that settles on an equilibrium has an
    /// amplitude that keeps shrinking, so a tolerance relative to it alone never matches.
    pub floor: f64,
    pub tolerance: f64,
}

impl Matching {
    /// For starts in a box whose larger side is `extent`: the floor is a tenth of it.
    pub fn new(rule: PeriodRule, extent: f64, tolerance: f64) -> Matching {
        Matching {
            rule,
            floor: 0.1 * extent,
            tolerance,
        }
    }

    pub fn read(&self, section: &[(f64, f64)], amplitude: f64) -> Reading {
        let (xs, vs): (Vec<f64>, Vec<f64>) = section.iter().copied().unzip();
        let p = repeat_period(&xs, &vs, amplitude.max(self.floor), &self.rule);
        let points = if p > 0 {
            section[section.len() - p as usize..].to_vec()
        } else {
            section.to_vec()
        };
        Reading {
            period: p,
            well: Well::of(section),
            points,
            amplitude,
        }
    }

    /// Whether a start read as `r[0]`, `r[1]`, `r[2]` over three consecutive windows of
    /// `w` points each (`section`, the three in order) has settled.
    ///
    /// Aperiodic readings: when each is [`Matching::same`] as the next. Periodic ones (all
    /// three periodic, the last two the same attractor): when the cycle no longer drifts, judged from the mean
    /// position of each of its p phases in each window, so that a bounded jitter of the
    /// section (a stick that chatters) averages out. With d1 and d2 the largest moves of a
    /// phase's mean from the first window to the second and from the second to the third,
    /// it has settled when the cycle converges (d2 < d1) and the distance still to go,
    /// d2 q / (1 - q) with q = d2 / d1, is below half the matching tolerance, or when it
    /// does not converge but moves by less than 0.005 of it (a bounded jitter). A cycle that converges slowly (near a
    /// bifurcation) moves little per window but has far to go: taken as settled, it would
    /// split one attractor into many along its slow direction.
    pub fn settled(&self, r: [&Reading; 3], section: &[(f64, f64)]) -> bool {
        if r.iter().all(|x| x.period == 0) {
            return self.same(r[0], r[1]) && self.same(r[1], r[2]);
        }
        // All three periodic: a first window still in its transient would make the first
        // move large and the convergence look fast.
        if r.iter().any(|x| x.period == 0) || !self.same(r[1], r[2]) {
            return false;
        }
        let p = r[2].period as usize;
        let w = section.len() / 3;
        let scale = r.iter().map(|x| x.amplitude).fold(self.floor, f64::max);
        let tol = self.tolerance * scale;
        // The mean of phase j (strobe index = j mod p) over window k.
        let mean = |k: usize, j: usize| {
            let pts: Vec<(f64, f64)> = (k * w..(k + 1) * w)
                .filter(|i| i % p == j)
                .map(|i| section[i])
                .collect();
            let n = pts.len().max(1) as f64;
            pts.iter()
                .fold((0.0, 0.0), |a, q| (a.0 + q.0 / n, a.1 + q.1 / n))
        };
        let moved = |k: usize| {
            (0..p)
                .map(|j| {
                    let (a, b) = (mean(k, j), mean(k + 1, j));
                    (a.0 - b.0).abs().max((a.1 - b.1).abs())
                })
                .fold(0.0, f64::max)
        };
        let (d1, d2) = (moved(0), moved(1));
        if d2 >= d1 {
            // Not converging: settled only if it does not move (a bounded jitter).
            return d2 <= 1e-6 * tol;
        }
        let q = d2 / d1;
        d2 * q / (1.0 - q) <= 0.5 * tol
    }

    /// Whether `a` and `b` are one attractor. Periodic readings are compared as sets of
    /// points, whatever period was read: a start still settling onto a cycle may read as
    /// a multiple of its period.
    pub fn same(&self, a: &Reading, b: &Reading) -> bool {
        if (a.period == 0) != (b.period == 0) {
            return false;
        }
        if a.period == 0 {
            // Where an aperiodic window lies, not its points: the ranges of its sections
            // overlap (a chaotic attractor that crosses into the other well now and then
            // is one attractor, whichever wells a window happened to visit), and its
            // amplitude is within a factor of 2 (a start still spiralling in reads
            // aperiodic too, with a range that keeps shrinking).
            let ((ax, av), (bx, bv)) = (a.ranges(), b.ranges());
            let overlap = |p: (f64, f64), q: (f64, f64)| p.0 <= q.1 && q.0 <= p.1;
            let (lo, hi) = (a.amplitude.min(b.amplitude), a.amplitude.max(b.amplitude));
            return overlap(ax, bx) && overlap(av, bv) && hi <= 2.0 * lo;
        }
        if a.well != b.well {
            return false;
        }
        let scale = self.tolerance * a.amplitude.max(b.amplitude).max(self.floor);
        let near = |q: &(f64, f64), set: &[(f64, f64)]| {
            set.iter()
                .any(|r| (q.0 - r.0).abs() <= scale && (q.1 - r.1).abs() <= scale)
        };
        a.points.iter().all(|q| near(q, &b.points)) && b.points.iter().all(|q| near(q, &a.points))
    }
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
    /// 1-based, in order of first appearance (0 is unbounded, [`UNSETTLED`] unsettled).
    pub id: u32,
    /// The reading of its first start.
    pub reading: Reading,
    /// Whether its first start stuck in the settled window.
    pub sticks: bool,
    /// Starts that settled on it.
    pub starts: u64,
}

/// The attractor table, grown start by start.
#[derive(Debug, Clone, PartialEq)]
pub struct Attractors {
    pub matching: Matching,
    pub found: Vec<Attractor>,
    pub unbounded: u64,
    pub unsettled: u64,
}

impl Attractors {
    pub fn new(matching: Matching) -> Attractors {
        Attractors {
            matching,
            found: Vec::new(),
            unbounded: 0,
            unsettled: 0,
        }
    }

    /// The id of the attractor `s` settled on ([`UNBOUNDED`], [`UNSETTLED`]), adding it
    /// when new.
    pub fn identify(&mut self, s: &Settled) -> u32 {
        match s.status {
            Status::Unbounded => {
                self.unbounded += 1;
                return UNBOUNDED;
            }
            Status::Unsettled => {
                self.unsettled += 1;
                return UNSETTLED;
            }
            Status::Settled => {}
        }
        let reading = self.matching.read(&s.section, s.amplitude);
        let m = self.matching;
        if let Some(a) = self.found.iter_mut().find(|a| m.same(&a.reading, &reading)) {
            a.starts += 1;
            return a.id;
        }
        let id = self.found.len() as u32 + 1;
        self.found.push(Attractor {
            id,
            reading,
            sticks: s.stick_time > 0.0,
            starts: 1,
        });
        id
    }
}

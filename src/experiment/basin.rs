//! The `basin` kind: at each value of the sweep (or at the one point), where every start of
//! the grid settles (for the values drawn), which attractors there are, the basin entropy
//! and the ball test of the grid, and the uncertainty exponent from nested lattices on
//! random lines. A part is one value. Each of these is given for both partitions of the
//! starts ([`Partition`]): by attractor and by well, from the same trajectories.
//!
//! At each value the attractor table is grown in a fixed order, the grid's starts first
//! (in start order) and then the exponent's lattice points (in the order the estimator asks
//! for them), so ids do not depend on threads or batches.

use crate::basin::entropy::{ball_test, basin_entropy, BallTest, Entropy};
use crate::basin::uncertainty::{estimate_partitions, Estimate};
use crate::basin::{settle_batch, Attractors, Settled, CROSSING, LEFT, RIGHT, UNSETTLED};
use crate::classify::LANES;
use crate::manifest::basin::BasinConfig;
use crate::model::Point;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The side, in cells of the grid of starts, of the boxes of S_b and S_bb.
pub const ENTROPY_BOX: usize = 5;
/// The radius, in cells, of the ball test's discs, and how many it averages.
pub const BALL_RADIUS: usize = 5;
pub const BALLS: usize = 1000;

/// Which partition of the starts a result is of.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Partition {
    /// By the attractor a start settles on.
    Attractors,
    /// By the well it ends in: right, left, or crossing ([`Settled::well_label`]).
    Wells,
}

impl Partition {
    pub const ALL: [Partition; 2] = [Partition::Attractors, Partition::Wells];

    pub fn as_str(self) -> &'static str {
        match self {
            Partition::Attractors => "attractors",
            Partition::Wells => "wells",
        }
    }
}

impl std::fmt::Display for Partition {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The well partition's labels in the order of `well_grid_starts`.
pub const WELL_LABELS: [(u32, &str); 3] =
    [(RIGHT, "right"), (LEFT, "left"), (CROSSING, "crossing")];

/// The attractors at one value (`/stickslip/attractors`): one entry per attractor in
/// parallel arrays, and its section points flattened with the index of their attractor
/// (arrays of arrays are not read by every viewer).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AttractorsMsg {
    /// The value's index `k` in `1..=n` (1 without a sweep).
    pub k: u64,
    /// The swept value (0 without a sweep).
    pub value: f64,
    pub v_star: f64,
    pub gamma: f64,
    /// Whether the grid of starts was computed at this value.
    pub drawn: bool,
    /// Starts identified at this value: the grid's (when drawn) and the uncertainty probes.
    pub starts: u64,
    /// Of those, the starts that left the bounds (attractor 0).
    pub unbounded: u64,
    /// Of those, the starts that had not settled by `settle.t_max` (on no attractor).
    pub unsettled: u64,
    /// Unsettled starts of the grid (0 when not drawn).
    pub grid_unsettled: u64,
    /// The basin entropy over boxes of `entropy_box` cells of the grid, and the boundary
    /// basin entropy; the ball test's discs, their mean entropy, its standard error and
    /// verdict ("not drawn" and zeros when the grid was not computed).
    pub entropy_box: u64,
    pub s_b: f64,
    pub s_bb: f64,
    pub ball_radius: u64,
    pub ball_balls: u64,
    pub ball_s_bb: f64,
    pub ball_sigma: f64,
    pub ball_test: String,
    /// The same for the well partition, and its starts of the grid in the right well, the
    /// left and crossing ([`WELL_LABELS`]; zeros when not drawn).
    pub well_s_b: f64,
    pub well_s_bb: f64,
    pub well_ball_s_bb: f64,
    pub well_ball_sigma: f64,
    pub well_ball_test: String,
    pub well_grid_starts: Vec<u64>,
    pub id: Vec<u64>,
    pub period: Vec<u64>,
    pub well: Vec<String>,
    pub sticks: Vec<bool>,
    /// Starts of the grid on each attractor (0 when not drawn).
    pub grid_starts: Vec<u64>,
    /// Share of the grid's starts on each attractor (0 when not drawn).
    pub share: Vec<f64>,
    pub point_attractor: Vec<u64>,
    pub point_x: Vec<f64>,
    pub point_v: Vec<f64>,
}

/// The uncertainty exponent at one value (`/stickslip/uncertainty`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UncertaintyMsg {
    pub partition: Partition,
    pub k: u64,
    pub value: f64,
    pub v_star: f64,
    pub gamma: f64,
    /// Lines drawn, the trajectories they cost, and how many of those had not settled.
    pub lines: u64,
    pub trajectories: u64,
    pub unsettled: u64,
    pub epsilons: Vec<f64>,
    /// Uncertain starts found at each epsilon, the estimated fraction f(eps), and whether
    /// the fit used the epsilon.
    pub uncertain: Vec<u64>,
    pub fraction: Vec<f64>,
    pub used: Vec<bool>,
    /// The slope between each epsilon and the next (0 where a fraction is 0).
    pub local_slope: Vec<f64>,
    /// Whether an exponent could be fitted (at least two epsilons used).
    pub fitted: bool,
    /// The uncertainty exponent (not the model's or the verdict's alpha), and its 95%
    /// interval; 0 when not fitted.
    pub uncertainty_exponent: f64,
    pub interval_low: f64,
    pub interval_high: f64,
    /// `2 - exponent`: the dimension of the basin boundary in the plane of starts.
    pub boundary_dimension: f64,
}

/// One value's results.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BasinPart {
    pub attractors: AttractorsMsg,
    /// The attractor of every start of the grid, in start order (empty when not drawn).
    pub grid: Vec<u32>,
    /// The well label of every start of the grid ([`Settled::well_label`]).
    pub wells: Vec<u32>,
    /// The exponent of the attractor partition, and of the well partition.
    pub uncertainty: Option<UncertaintyMsg>,
    pub well_uncertainty: Option<UncertaintyMsg>,
}

/// One partition's basin entropy and ball test, as a report reads them.
pub struct Mixing<'a> {
    pub s_b: f64,
    pub s_bb: f64,
    pub ball_s_bb: f64,
    pub ball_sigma: f64,
    pub ball_test: &'a str,
}

impl BasinPart {
    /// The grid's labels in partition `p`.
    pub fn labels(&self, p: Partition) -> &[u32] {
        match p {
            Partition::Attractors => &self.grid,
            Partition::Wells => &self.wells,
        }
    }

    /// The exponent of partition `p`.
    pub fn fit(&self, p: Partition) -> Option<&UncertaintyMsg> {
        match p {
            Partition::Attractors => self.uncertainty.as_ref(),
            Partition::Wells => self.well_uncertainty.as_ref(),
        }
    }

    pub fn mixing(&self, p: Partition) -> Mixing<'_> {
        let a = &self.attractors;
        match p {
            Partition::Attractors => Mixing {
                s_b: a.s_b,
                s_bb: a.s_bb,
                ball_s_bb: a.ball_s_bb,
                ball_sigma: a.ball_sigma,
                ball_test: &a.ball_test,
            },
            Partition::Wells => Mixing {
                s_b: a.well_s_b,
                s_bb: a.well_s_bb,
                ball_s_bb: a.well_ball_s_bb,
                ball_sigma: a.well_ball_sigma,
                ball_test: &a.well_ball_test,
            },
        }
    }
}

fn settle_all(
    c: &BasinConfig,
    p: &crate::classify::Problem,
    pt: Point,
    starts: &[(f64, f64)],
    tick: &(dyn Fn(u64) + Sync),
) -> Vec<Settled> {
    let (w, m) = (c.windows(), c.matching());
    starts
        .par_chunks(LANES)
        .flat_map_iter(|chunk| {
            let out = settle_batch(p, pt, chunk, &w, &m);
            tick(1);
            out
        })
        .collect()
}

fn uncertainty_msg(
    c: &BasinConfig,
    k: usize,
    pt: Point,
    partition: Partition,
    e: &Estimate,
) -> UncertaintyMsg {
    let a = e.exponent.unwrap_or(0.0);
    let (lo, hi) = e.interval.unwrap_or((0.0, 0.0));
    UncertaintyMsg {
        partition,
        k: k as u64,
        value: c.value(k).unwrap_or(0.0),
        v_star: pt.v_star,
        gamma: pt.gamma,
        lines: e.lines,
        trajectories: e.trajectories,
        unsettled: e.unsettled,
        epsilons: e.epsilons.clone(),
        uncertain: e.uncertain.clone(),
        fraction: e.fraction.clone(),
        used: e.used.clone(),
        local_slope: e.local_slope.iter().map(|s| s.unwrap_or(0.0)).collect(),
        fitted: e.exponent.is_some(),
        uncertainty_exponent: a,
        interval_low: lo,
        interval_high: hi,
        boundary_dimension: if e.exponent.is_some() { 2.0 - a } else { 0.0 },
    }
}

/// S_b, S_bb and the ball test of one partition's grid (`None` when not drawn); both
/// partitions' ball tests use the same discs.
fn mixing_of(c: &BasinConfig, k: usize, grid: &[u32]) -> Option<(Entropy, BallTest)> {
    if grid.is_empty() {
        return None;
    }
    let (nx, nv) = (c.starts.x.n, c.starts.v.n);
    let seed = c.uncertainty.as_ref().map_or(1, |u| u.seed);
    Some((
        basin_entropy(grid, nx, nv, ENTROPY_BOX),
        ball_test(grid, nx, nv, BALL_RADIUS, BALLS, seed ^ k as u64),
    ))
}

/// Compute value `k` (1-based).
pub fn compute(c: &BasinConfig, k: usize, tick: &(dyn Fn(u64) + Sync)) -> BasinPart {
    let pt = c.point(k);
    let p = c.problem();
    let drawn = c.draw.contains(&k);
    let mut table = Attractors::new(c.matching());
    let (grid, wells): (Vec<u32>, Vec<u32>) = if drawn {
        let starts: Vec<(f64, f64)> = (0..c.starts.len()).map(|i| c.starts.start(i)).collect();
        settle_all(c, &p, pt, &starts, tick)
            .iter()
            .map(|s| (table.identify(s), s.well_label()))
            .unzip()
    } else {
        (Vec::new(), Vec::new())
    };
    let fits = c.design().map(|d| {
        let b = &c.starts;
        let [attractors, wells] =
            estimate_partitions::<2>(&d, (b.x.min, b.x.max), (b.v.min, b.v.max), &mut |pts| {
                settle_all(c, &p, pt, pts, tick)
                    .iter()
                    .map(|s| [table.identify(s), s.well_label()])
                    .collect()
            });
        (
            uncertainty_msg(c, k, pt, Partition::Attractors, &attractors),
            uncertainty_msg(c, k, pt, Partition::Wells, &wells),
        )
    });
    let (uncertainty, well_uncertainty) = fits.unzip();
    let mixing = (mixing_of(c, k, &grid), mixing_of(c, k, &wells));
    BasinPart {
        attractors: attractors_msg(c, k, &table, (&grid, &wells), &mixing),
        grid,
        wells,
        uncertainty,
        well_uncertainty,
    }
}

/// The mixing measures of a drawn grid: its basin entropy and its ball test.
type Measures = Option<(Entropy, BallTest)>;

/// The message of value `k`: the attractors `table` found, with their shares of the drawn
/// `grid` (empty when `k` is not drawn) and of its `wells`, and the mixing measures of both
/// partitions.
fn attractors_msg(
    c: &BasinConfig,
    k: usize,
    table: &Attractors,
    (grid, wells): (&[u32], &[u32]),
    (mixing, well_mixing): &(Measures, Measures),
) -> AttractorsMsg {
    let pt = c.point(k);
    let drawn = c.draw.contains(&k);
    let grid_counts: Vec<u64> = (1..=table.found.len() as u32)
        .map(|id| grid.iter().filter(|&&g| g == id).count() as u64)
        .collect();
    let n_grid = grid.len().max(1) as f64;
    let found = &table.found;
    let mut point_attractor = Vec::new();
    let (mut point_x, mut point_v) = (Vec::new(), Vec::new());
    for a in found {
        // A few section points: a periodic attractor's p points, an aperiodic one's first 8.
        for &(x, v) in a.reading.points.iter().take(8) {
            point_attractor.push(a.id as u64);
            point_x.push(x);
            point_v.push(v);
        }
    }
    let pad = |v: Vec<u64>| -> Vec<u64> {
        v.into_iter()
            .chain(std::iter::repeat(0))
            .take(found.len())
            .collect()
    };
    let entropy = |m: &Measures| {
        m.as_ref()
            .map_or((0.0, 0.0, 0.0, 0.0, "not drawn"), |(e, b)| {
                (e.s_b, e.s_bb, b.s_bb, b.sigma, b.verdict.as_str())
            })
    };
    let (s_b, s_bb, ball_s_bb, ball_sigma, ball_verdict) = entropy(mixing);
    let (well_s_b, well_s_bb, well_ball_s_bb, well_ball_sigma, well_verdict) = entropy(well_mixing);
    let ball = mixing.as_ref().map(|m| &m.1);
    AttractorsMsg {
        k: k as u64,
        value: c.value(k).unwrap_or(0.0),
        v_star: pt.v_star,
        gamma: pt.gamma,
        drawn,
        starts: found.iter().map(|a| a.starts).sum::<u64>() + table.unbounded + table.unsettled,
        unbounded: table.unbounded,
        unsettled: table.unsettled,
        grid_unsettled: grid.iter().filter(|&&g| g == UNSETTLED).count() as u64,
        entropy_box: mixing.as_ref().map_or(0, |m| m.0.side as u64),
        s_b,
        s_bb,
        ball_radius: ball.map_or(0, |b| b.radius as u64),
        ball_balls: ball.map_or(0, |b| b.balls),
        ball_s_bb,
        ball_sigma,
        ball_test: ball_verdict.to_string(),
        well_s_b,
        well_s_bb,
        well_ball_s_bb,
        well_ball_sigma,
        well_ball_test: well_verdict.to_string(),
        well_grid_starts: WELL_LABELS
            .iter()
            .map(|&(l, _)| wells.iter().filter(|&&w| w == l).count() as u64)
            .collect(),
        id: found.iter().map(|a| a.id as u64).collect(),
        period: found.iter().map(|a| a.reading.period as u64).collect(),
        well: found
            .iter()
            .map(|a| a.reading.well.as_str().to_string())
            .collect(),
        sticks: found.iter().map(|a| a.sticks).collect(),
        grid_starts: pad(if drawn {
            grid_counts.clone()
        } else {
            Vec::new()
        }),
        share: if drawn {
            grid_counts
                .iter()
                .map(|&n| n as f64 / n_grid)
                .chain(std::iter::repeat(0.0))
                .take(found.len())
                .collect()
        } else {
            vec![0.0; found.len()]
        },
        point_attractor,
        point_x,
        point_v,
    }
}

/// Units of progress of value `k`: a batch of [`LANES`] starts each, the drawn grid's
/// starts if `k` is drawn and the exponent's budget (at most; it may stop short of it).
pub fn work(c: &BasinConfig, k: usize) -> u64 {
    let grid = if c.draw.contains(&k) {
        c.starts.len().div_ceil(LANES)
    } else {
        0
    };
    let probes = c
        .uncertainty
        .as_ref()
        .map_or(0, |u| (u.budget as usize).div_ceil(LANES));
    (grid + probes) as u64
}

/// Trajectory-steps of the whole work, at most: every start to `t_end`, the exponent's
/// whole budget at every value.
pub fn trajectory_steps(c: &BasinConfig) -> f64 {
    let steps = (c.settle.t_end / c.dynamics.integration.step).round();
    let grid = (c.draw.len() * c.starts.len()) as f64;
    let probes = c.uncertainty.as_ref().map_or(0.0, |u| u.budget as f64);
    steps * (grid + probes * c.values() as f64)
}

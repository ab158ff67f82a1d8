//! The `basin` kind: at each value of the sweep (or at the one point), where every start of
//! the grid settles (for the values drawn), which attractors there are, and the
//! uncertainty exponent from random starts. A part is one value.
//!
//! At each value the attractor table is grown in a fixed order, the grid's starts first
//! (in start order) and then the uncertainty probes (each random start, then its
//! neighbours at every epsilon), so ids do not depend on threads or batches.

use crate::basin::uncertainty::{draw_starts, fit, probes, uncertain};
use crate::basin::{settle_batch, Attractors, Settled};
use crate::classify::LANES;
use crate::manifest::basin::BasinConfig;
use crate::model::Point;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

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
    pub k: u64,
    pub value: f64,
    pub v_star: f64,
    pub gamma: f64,
    pub starts: u64,
    pub epsilons: Vec<f64>,
    /// Uncertain starts at each epsilon, and whether the fit used it.
    pub uncertain: Vec<u64>,
    pub used: Vec<bool>,
    /// Whether an exponent could be fitted (at least two epsilons used).
    pub fitted: bool,
    /// The uncertainty exponent (not the model's or the verdict's alpha), and its 95%
    /// bootstrap interval; 0 when not fitted.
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
    pub uncertainty: Option<UncertaintyMsg>,
}

fn settle_all(
    c: &BasinConfig,
    pt: Point,
    starts: &[(f64, f64)],
    tick: &(dyn Fn(u64) + Sync),
) -> Vec<Settled> {
    let p = c.problem();
    starts
        .par_chunks(LANES)
        .flat_map_iter(|chunk| {
            let out = settle_batch(&p, pt, chunk, c.settle.periods);
            tick(1);
            out
        })
        .collect()
}

/// Compute value `k` (1-based).
pub fn compute(c: &BasinConfig, k: usize, tick: &(dyn Fn(u64) + Sync)) -> BasinPart {
    let pt = c.point(k);
    let drawn = c.draw.contains(&k);
    let mut table = Attractors::new(c.dynamics.period, c.starts.extent(), c.settle.tolerance);
    let grid: Vec<u32> = if drawn {
        let starts: Vec<(f64, f64)> = (0..c.starts.len()).map(|i| c.starts.start(i)).collect();
        settle_all(c, pt, &starts, tick)
            .iter()
            .map(|s| table.identify(s))
            .collect()
    } else {
        Vec::new()
    };
    let grid_counts: Vec<u64> = (1..=table.found.len() as u32)
        .map(|id| grid.iter().filter(|&&g| g == id).count() as u64)
        .collect();
    let uncertainty = c.uncertainty.as_ref().map(|u| {
        let b = &c.starts;
        let starts = draw_starts(u.seed, u.starts, (b.x.min, b.x.max), (b.v.min, b.v.max));
        let probe = probes(&starts, &u.epsilons);
        let finals: Vec<u32> = settle_all(c, pt, &probe, tick)
            .iter()
            .map(|s| table.identify(s))
            .collect();
        let f = fit(&uncertain(&finals, u.epsilons.len()), &u.epsilons, u.seed);
        let (lo, hi) = f.interval.unwrap_or((0.0, 0.0));
        let a = f.exponent.unwrap_or(0.0);
        UncertaintyMsg {
            k: k as u64,
            value: c.value(k).unwrap_or(0.0),
            v_star: pt.v_star,
            gamma: pt.gamma,
            starts: u.starts as u64,
            epsilons: u.epsilons.clone(),
            uncertain: f.counts.clone(),
            used: (0..u.epsilons.len()).map(|e| f.used.contains(&e)).collect(),
            fitted: f.exponent.is_some(),
            uncertainty_exponent: a,
            interval_low: lo,
            interval_high: hi,
            boundary_dimension: if f.exponent.is_some() { 2.0 - a } else { 0.0 },
        }
    });
    let n_grid = grid.len().max(1) as f64;
    let found = &table.found;
    let mut point_attractor = Vec::new();
    let (mut point_x, mut point_v) = (Vec::new(), Vec::new());
    for a in found {
        // A few section points: a periodic attractor's p points, an aperiodic one's first 8.
        for &(x, v) in a.points.iter().take(8) {
            point_attractor.push(a.id as u64);
            point_x.push(x);
            point_v.push(v);
        }
    }
    BasinPart {
        attractors: AttractorsMsg {
            k: k as u64,
            value: c.value(k).unwrap_or(0.0),
            v_star: pt.v_star,
            gamma: pt.gamma,
            drawn,
            starts: found.iter().map(|a| a.starts).sum::<u64>() + table.unbounded,
            unbounded: table.unbounded,
            id: found.iter().map(|a| a.id as u64).collect(),
            period: found.iter().map(|a| a.period as u64).collect(),
            well: found.iter().map(|a| a.well.as_str().to_string()).collect(),
            sticks: found.iter().map(|a| a.sticks).collect(),
            grid_starts: if drawn {
                grid_counts
                    .iter()
                    .copied()
                    .chain(std::iter::repeat(0))
                    .take(found.len())
                    .collect()
            } else {
                vec![0; found.len()]
            },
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
        },
        grid,
        uncertainty,
    }
}

/// Units of progress: batches of starts over every value.
pub fn work(c: &BasinConfig) -> u64 {
    let grid = c.draw.len() * c.starts.len().div_ceil(LANES);
    let probes = c.uncertainty.as_ref().map_or(0, |u| {
        (u.starts * (1 + 2 * u.epsilons.len())).div_ceil(LANES) * c.values()
    });
    (grid + probes) as u64
}

/// Trajectory-steps of the whole work.
pub fn trajectory_steps(c: &BasinConfig) -> f64 {
    let steps = (c.settle.t_end / c.dynamics.integration.step).round();
    let grid = (c.draw.len() * c.starts.len()) as f64;
    let probes = c
        .uncertainty
        .as_ref()
        .map_or(0.0, |u| (u.starts * (1 + 2 * u.epsilons.len())) as f64);
    steps * (grid + probes * c.values() as f64)
}

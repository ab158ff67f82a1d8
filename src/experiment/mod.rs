//! The kinds of experiment beside the map: what each computes and what it records.
//!
//! A kind's work comes in named *parts* that are computed independently and checkpointed
//! one by one (`run::figure`): the friction curve is one part; an orbit diagram has three
//! (the sweep from the manifest's initial state, and the sweeps up and down that start
//! each value from the previous one's last section point); a portrait has one per point.
//! The parts then become the messages of one MCAP record ([`record`]), and the report reads
//! that record back alone. Every part is a pure function of the config: the same bits
//! whatever the thread count or the order in which parts are computed.
//!
//! A kind runs on the map's one run path (`run::Job`: cache, lock, checkpoints, shards,
//! provenance), while the map keeps its own record (`record`) and report; this module's
//! code is fingerprinted into [`FIGURE_ENGINE`](crate::manifest::kinds::FIGURE_ENGINE)
//! only, so working on a kind does not re-key a map.

pub mod basin;
pub mod channels;
pub mod friction;
pub mod onset;
pub mod orbit;
pub mod portrait;
pub mod record;

use crate::manifest::FigureConfig;
use serde::{Deserialize, Serialize};

/// One computed part of a kind's work.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Part {
    Friction(friction::FrictionMsg),
    Orbit(Vec<orbit::OrbitMsg>),
    Portrait(Box<portrait::Portrait>),
    Basin(Box<basin::BasinPart>),
}

/// The names of the parts of `config`, in record order.
pub fn parts(config: &FigureConfig) -> Vec<String> {
    match config {
        FigureConfig::Friction(_) => vec!["curve".into()],
        FigureConfig::Orbit(_) => orbit::Sweep::ALL
            .iter()
            .map(|s| s.as_str().to_string())
            .collect(),
        FigureConfig::Portrait(c) => (0..c.points.len()).map(|k| format!("point-{k}")).collect(),
        FigureConfig::Basin(c) => (1..=c.values()).map(|k| format!("value-{k}")).collect(),
    }
}

/// Units of progress of one part: the values of a sweep, else 1.
pub fn work(config: &FigureConfig) -> u64 {
    match config {
        FigureConfig::Orbit(c) => c.sweep.n as u64,
        FigureConfig::Friction(_) | FigureConfig::Portrait(_) => 1,
        FigureConfig::Basin(c) => basin::work(c),
    }
}

/// Trajectory-steps of the whole work, for the cost estimate of a run.
pub fn trajectory_steps(config: &FigureConfig) -> f64 {
    match config {
        FigureConfig::Friction(_) => 0.0,
        FigureConfig::Orbit(c) => {
            let steps = (c.dynamics.integration.t_end / c.dynamics.integration.step).round();
            // Two trajectories per value from the initial state, one section trace per
            // value in every sweep, at a full SIMD batch each for the sequential sweeps.
            let n = c.sweep.n as f64;
            steps * (3.0 * n + 2.0 * n * crate::classify::LANES as f64)
        }
        FigureConfig::Portrait(c) => {
            let steps = (c.dynamics.integration.t_end / c.dynamics.integration.step).round();
            steps * c.points.len() as f64 * crate::classify::LANES as f64
        }
        FigureConfig::Basin(c) => basin::trajectory_steps(c),
    }
}

/// Compute `part` of `config`; `tick(n)` reports `n` units of progress.
pub fn compute(config: &FigureConfig, part: &str, tick: &(dyn Fn(u64) + Sync)) -> Part {
    match config {
        FigureConfig::Friction(c) => {
            let out = friction::compute(c);
            tick(1);
            Part::Friction(out)
        }
        FigureConfig::Orbit(c) => {
            let sweep = orbit::Sweep::parse(part).expect("a part of an orbit is a sweep");
            Part::Orbit(orbit::compute(c, sweep, tick))
        }
        FigureConfig::Portrait(c) => {
            let k: usize = part
                .strip_prefix("point-")
                .and_then(|k| k.parse().ok())
                .expect("a part of a portrait is a point");
            let out = portrait::compute(c, k);
            tick(1);
            Part::Portrait(Box::new(out))
        }
        FigureConfig::Basin(c) => {
            let k: usize = part
                .strip_prefix("value-")
                .and_then(|k| k.parse().ok())
                .expect("a part of a basin is a value");
            Part::Basin(Box::new(basin::compute(c, k, tick)))
        }
    }
}

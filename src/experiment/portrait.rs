//! Phase portraits: a few points, each classified and replayed in full, recorded with the
//! map's trajectory and section messages so that the viewer layout shows them too.

use crate::classify::classify_point;
use crate::manifest::kinds::PortraitConfig;
use crate::model::Point;
use crate::record::schema::{SectionMsg, TrajectoryMsg};
use crate::record::write::{section_msg, trajectory_msg};
use crate::replay::trace;
use serde::{Deserialize, Serialize};

/// One point's verdict (`/stickslip/portrait`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PortraitMsg {
    pub point: u64,
    pub label: String,
    pub v_star: f64,
    pub gamma: f64,
    /// The base map's 1-based node, or 0 when named by value.
    pub i: u64,
    pub j: u64,
    pub class: crate::classify::Class,
    pub amplitude: f64,
    pub threshold: f64,
    /// Divergence time, or -1 when the trajectories did not part.
    pub t_star: f64,
    pub stick_fraction: f64,
    pub stick_episodes: u64,
    /// The period of the reference's attractor (0: aperiodic), as a map reads it.
    pub period: u64,
}

/// Everything recorded of one point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Portrait {
    pub summary: PortraitMsg,
    pub trajectory: Vec<TrajectoryMsg>,
    pub section: SectionMsg,
}

pub fn compute(c: &PortraitConfig, k: usize) -> Portrait {
    let p = c.dynamics.problem();
    let pp = &c.points[k];
    let pt = Point {
        v_star: pp.v_star,
        gamma: pp.gamma,
    };
    let v = classify_point(&p, pt);
    let tr = trace(&p, pt, v.amplitude, c.decimate);
    let [i, j] = pp.node.map(|n| n.map(|x| x as u64)).unwrap_or([0, 0]);
    let threshold = v.threshold(&p.wandering);
    let trajectory = tr
        .samples
        .iter()
        .map(|s| trajectory_msg(k as u64, (i, j), s, threshold, p.time.k_transient))
        .collect();
    let section = section_msg(k as u64, (i, j), &tr.strobes);
    Portrait {
        summary: PortraitMsg {
            point: k as u64,
            label: pp.label.clone(),
            v_star: pp.v_star,
            gamma: pp.gamma,
            i,
            j,
            class: v.class,
            amplitude: v.amplitude,
            threshold,
            t_star: v.t_star(&p.time).unwrap_or(-1.0),
            stick_fraction: v.stick_fraction,
            stick_episodes: v.stick_episodes as u64,
            period: v.period as u64,
        },
        trajectory,
        section,
    }
}

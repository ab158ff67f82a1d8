//! Orbit (bifurcation) diagrams: the Poincaré section `x(2 pi m / omega)` over the observed
//! window at every value of a one-parameter sweep.
//!
//! Three sweeps are recorded. `initial` starts every value from the manifest's initial
//! state and classifies it by the wandering method, through the same batch kernel as a map,
//! so its verdicts equal a map's at the values they share. `up` and `down` are continuation
//! sweeps that show hysteresis: each value starts from the previous value's last section
//! point, a state at forcing phase 0 like `t = 0`, and a value whose trajectory leaves the
//! bounds makes the next one restart from the initial state. A continuation value is a
//! trace of one trajectory, so it is computed alone in a full SIMD batch: correct, but 32
//! times the work its lane needs.

use crate::classify::{classify_batch, Problem, Workspace, LANES};
use crate::manifest::kinds::OrbitConfig;
use crate::model::Point;
use crate::replay::{trace_batch, Trace, TRACE_POINTS};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The three sweeps of a diagram.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sweep {
    Initial,
    Up,
    Down,
}

impl Sweep {
    pub const ALL: [Sweep; 3] = [Sweep::Initial, Sweep::Up, Sweep::Down];

    pub fn as_str(self) -> &'static str {
        match self {
            Sweep::Initial => "initial",
            Sweep::Up => "up",
            Sweep::Down => "down",
        }
    }

    pub fn parse(s: &str) -> Option<Sweep> {
        Sweep::ALL.into_iter().find(|w| w.as_str() == s)
    }
}

/// One value of one sweep (`/stickslip/orbit`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OrbitMsg {
    pub sweep: String,
    /// The value's index `k` in `1..=n`.
    pub k: u64,
    pub value: f64,
    /// The state it started from.
    pub start_x: f64,
    pub start_v: f64,
    /// Whether a continuation sweep had to restart from the initial state here.
    pub restarted: bool,
    /// The section over the observed window: `m`, `x` and `v` at `t = 2 pi m / omega`.
    pub m: Vec<u64>,
    pub x: Vec<f64>,
    pub v: Vec<f64>,
    /// The wandering verdict (sweep `initial` only; written as "" for the others).
    #[serde(with = "class_or_empty")]
    pub class: Option<crate::classify::Class>,
    pub amplitude: f64,
    pub stick_fraction: f64,
    /// The period of the attractor the section settles on (0: aperiodic or longer than
    /// `period.p_max`), read as a map reads it.
    pub period: u64,
}

/// The problem and point at sweep value `value`, starting from `(x0, v0)`.
fn problem_at(c: &OrbitConfig, base: &Problem, value: f64, x0: f64, v0: f64) -> (Problem, Point) {
    let (model, pt) = c.at_value(value);
    let p = if c.shares_model() {
        Problem {
            x0,
            v0,
            ..base.clone()
        }
    } else {
        Problem::new(model, base.time, base.wandering, x0, v0).with_method(base.method)
    };
    (p, pt)
}

/// The reference's section of `items` under `p` (a trace without the neighbour's use).
fn sections(p: &Problem, items: &[(Point, f64)]) -> Vec<Trace> {
    trace_batch(p, items, p.time.n_steps.max(1))
}

pub fn compute(c: &OrbitConfig, sweep: Sweep, tick: &(dyn Fn(u64) + Sync)) -> Vec<OrbitMsg> {
    let base = c.dynamics.problem();
    let n = c.sweep.n;
    match sweep {
        Sweep::Initial => from_initial(c, &base, tick),
        Sweep::Up => continuation(c, &base, sweep, 1..=n, tick),
        Sweep::Down => continuation(c, &base, sweep, (1..=n).rev(), tick),
    }
}

fn msg(sweep: Sweep, k: usize, value: f64, start: (f64, f64), tr: &Trace) -> OrbitMsg {
    OrbitMsg {
        sweep: sweep.as_str().into(),
        k: k as u64,
        value,
        start_x: start.0,
        start_v: start.1,
        restarted: false,
        m: tr.strobes.iter().map(|s| s.m as u64).collect(),
        x: tr.strobes.iter().map(|s| s.x).collect(),
        v: tr.strobes.iter().map(|s| s.v).collect(),
        class: None,
        amplitude: 0.0,
        stick_fraction: 0.0,
        period: 0,
    }
}

/// Every value from the initial state, classified. Values share a batch when they share a
/// model (a sweep of v_star or gamma); otherwise each has its own problem.
fn from_initial(c: &OrbitConfig, base: &Problem, tick: &(dyn Fn(u64) + Sync)) -> Vec<OrbitMsg> {
    let ks: Vec<usize> = (1..=c.sweep.n).collect();
    let batch = if c.shares_model() { LANES } else { 1 };
    let start = (base.x0, base.v0);
    ks.par_chunks(batch)
        .flat_map_iter(|chunk| {
            let value = |k: usize| c.sweep.value(k);
            let (p, _) = problem_at(c, base, value(chunk[0]), start.0, start.1);
            let pts: Vec<Point> = chunk.iter().map(|&k| c.at_value(value(k)).1).collect();
            let verdicts = classify_batch(&p, &pts, &mut Workspace::new(&p.time));
            let items: Vec<(Point, f64)> = pts
                .iter()
                .zip(&verdicts)
                .map(|(pt, v)| (*pt, v.amplitude))
                .collect();
            let traces: Vec<_> = items
                .chunks(TRACE_POINTS)
                .flat_map(|it| sections(&p, it))
                .collect();
            tick(chunk.len() as u64);
            chunk
                .iter()
                .zip(verdicts)
                .zip(traces)
                .map(|((&k, v), tr)| OrbitMsg {
                    class: Some(v.class),
                    amplitude: v.amplitude,
                    stick_fraction: v.stick_fraction,
                    period: v.period as u64,
                    ..msg(Sweep::Initial, k, value(k), start, &tr)
                })
                .collect::<Vec<_>>()
        })
        .collect()
}

/// The samples a continuation value's amplitude is taken from: one in this many.
const AMPLITUDE_DECIMATE: usize = 50;

/// Half the range of the reference's x over the observed window (from the samples kept),
/// the verdict's A.
fn window_amplitude(tr: &Trace, k1: usize) -> f64 {
    let (lo, hi) = tr
        .samples
        .iter()
        .filter(|s| s.k >= k1)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), s| {
            (a.min(s.x), b.max(s.x))
        });
    if lo <= hi {
        0.5 * (hi - lo)
    } else {
        0.0
    }
}

/// The values `ks` in order, each from the last section point of the one before.
fn continuation(
    c: &OrbitConfig,
    base: &Problem,
    sweep: Sweep,
    ks: impl Iterator<Item = usize>,
    tick: &(dyn Fn(u64) + Sync),
) -> Vec<OrbitMsg> {
    let initial = (base.x0, base.v0);
    let mut start = initial;
    let mut restarted = false;
    let mut out = Vec::new();
    for k in ks {
        let value = c.sweep.value(k);
        let (p, pt) = problem_at(c, base, value, start.0, start.1);
        // Every 50th sample, for the amplitude that the period's tolerance is relative to
        // (keeping every sample made the sweeps two and a half times slower).
        let mut tr = trace_batch(&p, &[(pt, 0.0)], AMPLITUDE_DECIMATE).remove(0);
        let reached_end = tr.samples.last().is_some_and(|s| s.k == p.time.n_steps);
        let amplitude = window_amplitude(&tr, p.time.k_transient);
        tr.samples.clear();
        let xs: Vec<f64> = tr.strobes.iter().map(|s| s.x).collect();
        let vs: Vec<f64> = tr.strobes.iter().map(|s| s.v).collect();
        out.push(OrbitMsg {
            restarted,
            period: if reached_end {
                crate::attractor::period(&xs, &vs, amplitude, &p.period) as u64
            } else {
                0
            },
            ..msg(sweep, k, value, start, &tr)
        });
        match tr.strobes.last() {
            Some(s) if reached_end => {
                start = (s.x, s.v);
                restarted = false;
            }
            _ => {
                start = initial;
                restarted = true;
            }
        }
        tick(1);
    }
    out
}

/// An orbit message's class as the record writes it: the class's name, or "" for a value
/// that was not classified (the continuations).
mod class_or_empty {
    use crate::classify::Class;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(c: &Option<Class>, s: S) -> Result<S::Ok, S::Error> {
        match c {
            Some(c) => c.serialize(s),
            None => s.serialize_str(""),
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Class>, D::Error> {
        let text = String::deserialize(d)?;
        if text.is_empty() {
            return Ok(None);
        }
        Class::deserialize(serde::de::value::StrDeserializer::<D::Error>::new(&text)).map(Some)
    }
}

//! Writing a run's record.

use super::channels::{to_json, Channels};
use super::jsonschema::channels_for;
use super::schema::*;
use super::Result;
use crate::classify::{Class, Verdict};
use crate::manifest::{Config, ENGINE};
use crate::melnikov;
use crate::replay::{Sample, Strobe, Trace};
use rayon::prelude::*;
use std::collections::{BTreeMap, BTreeSet};
use std::io::{Seek, Write};

/// Messages serialised in parallel before they are written in order.
const ENCODE_WINDOW: usize = 1 << 16;

/// The messages of one trajectory sample or strobe: `(topic, log time, bytes)`.
type Encoded = Vec<(&'static str, u64, Vec<u8>)>;

/// Samples of the Melnikov curve written to `/stickslip/melnikov`.
const MELNIKOV_SAMPLES: usize = 1000;

/// Everything a run hands to the record.
pub struct RunData<'a> {
    pub config: &'a Config,
    pub key: &'a str,
    /// One verdict per grid point, in id order.
    pub verdicts: &'a [Verdict],
    /// The recorded points, in id order, with their traces.
    pub traces: &'a [(usize, Trace)],
}

/// The message of point `id`.
pub fn point_msg(config: &Config, id: usize, v: &Verdict, recorded: bool) -> PointMsg {
    let grid = config.grid();
    let (i, j) = grid.ij(id);
    let p = grid.point(id);
    let tg = config.time_grid();
    let gamma_c = melnikov::gamma_c(&config.model, p.v_star);
    PointMsg {
        point: id as u64,
        i: i as u64,
        j: j as u64,
        v_star: p.v_star,
        gamma: p.gamma,
        class: v.class,
        class_id: v.class.code() as u64,
        chaotic: v.class == Class::Chaotic,
        diverged: v.k_star.is_some(),
        t_star: v.t_star(&tg).unwrap_or(0.0),
        amplitude: v.amplitude,
        max_separation: v.max_separation,
        threshold: config.wandering.alpha * v.amplitude,
        gamma_melnikov: gamma_c,
        above_melnikov: p.gamma > gamma_c,
        recorded,
        stick_fraction: v.stick_fraction,
        stick_episodes: v.stick_episodes as u64,
        period: v.period as u64,
        lyapunov: v.indicators.lyapunov,
        lyapunov_chaotic: config
            .indicators
            .and_then(|i| i.lyapunov)
            .and_then(|l| v.indicators.lyapunov.map(|x| x > l.threshold)),
        lyapunov_d0_small: v.indicators.lyapunov_d0.map(|d| d[0]),
        lyapunov_d0_large: v.indicators.lyapunov_d0.map(|d| d[1]),
        k01: v.indicators.k01,
        k01_chaotic: config
            .indicators
            .and_then(|i| i.zero_one)
            .and_then(|z| v.indicators.k01.map(|k| k > z.threshold)),
        chaos_type: ChaosType::of(v.class, v.sticks()),
    }
}

fn nanos(t: f64) -> u64 {
    (t * 1e9).round() as u64
}

/// The map: cell (0, 0) is centred on node (1, 1) = (dv, dg), so the grid's corner is at
/// half a cell; beside the cells, the verdicts of the recorded points.
fn map_msg(config: &Config, data: &RunData, recorded: &BTreeSet<usize>) -> MapMsg {
    let grid = config.grid();
    let tg = config.time_grid();
    let (dv, dg) = (
        grid.v_star.max / grid.v_star.n as f64,
        grid.gamma.max / grid.gamma.n as f64,
    );
    let cells: Vec<f32> = data
        .verdicts
        .iter()
        .flat_map(|v| {
            [
                v.class.code() as f32,
                v.t_star(&tg).unwrap_or(-1.0) as f32,
                v.amplitude as f32,
                v.period as f32,
            ]
        })
        .collect();
    MapMsg {
        grid: GridMsg::float32(
            "map",
            0,
            [0.5 * dv, 0.5 * dg],
            [dv, dg],
            grid.v_star.n,
            &["class", "t_star", "amplitude", "period"],
            &cells,
        ),
        recorded: recorded
            .iter()
            .map(|&id| point_msg(config, id, &data.verdicts[id], true))
            .collect(),
    }
}

/// The Poincaré section of a recorded point as arrays (`/stickslip/section`).
pub fn section_msg(point: u64, (i, j): (u64, u64), strobes: &[Strobe]) -> SectionMsg {
    SectionMsg {
        point,
        i,
        j,
        m: strobes.iter().map(|s| s.m as u64).collect(),
        t: strobes.iter().map(|s| s.t).collect(),
        x: strobes.iter().map(|s| s.x).collect(),
        v: strobes.iter().map(|s| s.v).collect(),
        x_neighbour: strobes.iter().map(|s| s.x_n).collect(),
        v_neighbour: strobes.iter().map(|s| s.v_n).collect(),
    }
}

/// The x axis of a section's plots (`/stickslip/section_x`).
pub fn section_x_msg(s: &SectionMsg) -> SectionXMsg {
    SectionXMsg {
        point: s.point,
        x: s.x.clone(),
        x_neighbour: s.x_neighbour.clone(),
    }
}

/// One recorded sample of a point's two trajectories (`/stickslip/trajectory`), with the
/// point's wandering threshold and the first sample of the observed window.
pub fn trajectory_msg(
    point: u64,
    (i, j): (u64, u64),
    s: &Sample,
    threshold: f64,
    k_transient: usize,
) -> TrajectoryMsg {
    TrajectoryMsg {
        point,
        i,
        j,
        k: s.k as u64,
        t: s.t,
        x: s.x,
        v: s.v,
        x_neighbour: s.x_n,
        v_neighbour: s.v_n,
        separation: (s.x - s.x_n).abs(),
        threshold,
        observed: s.k >= k_transient,
    }
}

/// One stroboscopic sample of a recorded point (`/stickslip/poincare`).
pub fn poincare_msg(point: u64, (i, j): (u64, u64), s: &Strobe) -> PoincareMsg {
    PoincareMsg {
        point,
        i,
        j,
        m: s.m as u64,
        t: s.t,
        x: s.x,
        v: s.v,
        x_neighbour: s.x_n,
        v_neighbour: s.v_n,
    }
}

/// The plots' messages of one sample time (`/stickslip/samples` and `/stickslip/samples_x`)
/// from the trajectory messages of the recorded points at that time, in point order.
pub fn samples_msgs(at: &[&TrajectoryMsg]) -> (SamplesMsg, SamplesXMsg) {
    let (k, t, observed) = at
        .first()
        .map_or((0, 0.0, false), |s| (s.k, s.t, s.observed));
    let y = SamplesMsg {
        k,
        t,
        observed,
        points: at
            .iter()
            .map(|s| SamplePoint {
                point: s.point,
                separation: s.separation,
                threshold: s.threshold,
                x: s.x,
                v: s.v,
                v_neighbour: s.v_neighbour,
            })
            .collect(),
    };
    let x = SamplesXMsg {
        k,
        observed,
        points: at
            .iter()
            .map(|s| SamplePointX {
                point: s.point,
                x: s.x,
                x_neighbour: s.x_neighbour,
            })
            .collect(),
    };
    (y, x)
}

fn melnikov_msg(config: &Config) -> MelnikovMsg {
    let m = &config.model;
    let v_max = config.grid.v_star.max;
    let cusp = melnikov::cusp(m);
    let v_star = melnikov::curve_speeds(m, v_max, MELNIKOV_SAMPLES);
    MelnikovMsg {
        gamma_c: v_star.iter().map(|&v| melnikov::gamma_c(m, v)).collect(),
        v_star,
        cusp_v_star: cusp,
        gamma_c_at_cusp: melnikov::gamma_c(m, cusp),
    }
}

/// A message of the time-merged stream: `(log time, what, recorded point, sample)`, `what`
/// being 0 for a trajectory sample, 1 for a strobe and 2 for the plots' message of a
/// sample time (whose point is unused).
type Timed = (u64, u8, u32, u32);

/// Trajectories, strobes and the plots' samples of all recorded points, merged by log time
/// so that time never runs backwards within a channel; ties go by point.
fn timed_order(traces: &[(usize, Trace)]) -> Vec<Timed> {
    let mut order: Vec<Timed> = Vec::new();
    for (n, (_, tr)) in traces.iter().enumerate() {
        order.extend(
            tr.samples
                .iter()
                .enumerate()
                .map(|(s, x)| (nanos(x.t), 0, n as u32, s as u32)),
        );
        order.extend(
            tr.strobes
                .iter()
                .enumerate()
                .map(|(s, x)| (nanos(x.t), 1, n as u32, s as u32)),
        );
    }
    // One message of the plots per sample time, after that time's trajectory messages.
    let sample_times = traces.iter().map(|(_, tr)| tr.samples.len()).max();
    for s in 0..sample_times.unwrap_or(0) {
        let first = traces.iter().find(|(_, tr)| tr.samples.len() > s);
        if let Some((_, tr)) = first {
            order.push((nanos(tr.samples[s].t), 2, 0, s as u32));
        }
    }
    order.sort_unstable();
    order
}

/// The messages of one entry of [`timed_order`].
fn encode_timed(data: &RunData, &(log_time, what, n, s): &Timed) -> Result<Encoded> {
    let config = data.config;
    let (grid, k_transient) = (config.grid(), config.time_grid().k_transient);
    let ij = |id: usize| {
        let (i, j) = grid.ij(id);
        (i as u64, j as u64)
    };
    let threshold = |id: usize| config.wandering.alpha * data.verdicts[id].amplitude;
    let (id, tr) = &data.traces[n as usize];
    let s = s as usize;
    Ok(match what {
        0 => {
            let msg = trajectory_msg(
                *id as u64,
                ij(*id),
                &tr.samples[s],
                threshold(*id),
                k_transient,
            );
            vec![(TOPIC_TRAJECTORY, log_time, to_json(TOPIC_TRAJECTORY, &msg)?)]
        }
        2 => {
            let at: Vec<TrajectoryMsg> = data
                .traces
                .iter()
                .filter(|(_, tr)| tr.samples.len() > s)
                .map(|(id, tr)| {
                    trajectory_msg(
                        *id as u64,
                        ij(*id),
                        &tr.samples[s],
                        threshold(*id),
                        k_transient,
                    )
                })
                .collect();
            let (y, x) = samples_msgs(&at.iter().collect::<Vec<_>>());
            vec![
                (TOPIC_SAMPLES, log_time, to_json(TOPIC_SAMPLES, &y)?),
                (TOPIC_SAMPLES_X, log_time, to_json(TOPIC_SAMPLES_X, &x)?),
            ]
        }
        _ => {
            let msg = poincare_msg(*id as u64, ij(*id), &tr.strobes[s]);
            vec![(TOPIC_POINCARE, log_time, to_json(TOPIC_POINCARE, &msg)?)]
        }
    })
}

/// Write the time-merged stream of the recorded points ([`timed_order`]). It is serialised
/// in parallel a window at a time (memory stays bounded) and written in order, each window
/// while the next one is serialised: the writer's compression runs on one core, so
/// serialising and then writing left the other cores idle for a third of it.
fn put_timed<W: Write + Seek + Send>(out: &mut Channels<W>, data: &RunData) -> Result<()> {
    let order = timed_order(data.traces);
    let mut pending: Vec<Encoded> = Vec::new();
    let windows = order.chunks(ENCODE_WINDOW).map(Some).chain([None]);
    for window in windows {
        let (written, encoded) = rayon::join(
            || -> Result<()> {
                for (topic, log_time, bytes) in pending.drain(..).flatten() {
                    out.put(topic, log_time, &bytes)?;
                }
                Ok(())
            },
            || -> Result<Vec<Encoded>> {
                window.map_or(Ok(Vec::new()), |w| {
                    w.par_iter().map(|e| encode_timed(data, e)).collect()
                })
            },
        );
        written?;
        pending = encoded?;
    }
    Ok(())
}

/// Write the record of a run to `w`. The bytes depend only on `data` and the code.
pub fn write<W: Write + Seek + Send>(w: W, data: &RunData) -> Result<W> {
    let config = data.config;
    let mut out = Channels::create(w, ENGINE, channels_for(config))?;

    let recorded: BTreeSet<usize> = data.traces.iter().map(|(id, _)| *id).collect();
    for (id, v) in data.verdicts.iter().enumerate() {
        let msg = point_msg(config, id, v, recorded.contains(&id));
        out.put_json(TOPIC_POINT, 0, &msg)?;
    }
    let grid = config.grid();
    let ij = |id: usize| {
        let (i, j) = grid.ij(id);
        (i as u64, j as u64)
    };
    for (id, tr) in data.traces {
        let msg = section_msg(*id as u64, ij(*id), &tr.strobes);
        out.put_json(TOPIC_SECTION, 0, &msg)?;
        let x = section_x_msg(&msg);
        out.put_json(TOPIC_SECTION_X, 0, &x)?;
    }
    let melnikov = melnikov_msg(config);
    out.put_json(TOPIC_MELNIKOV, 0, &melnikov)?;
    let melnikov_x = MelnikovXMsg {
        v_star: melnikov.v_star,
    };
    out.put_json(TOPIC_MELNIKOV_X, 0, &melnikov_x)?;
    out.put_json(TOPIC_MAP, 0, &map_msg(config, data, &recorded))?;

    put_timed(&mut out, data)?;

    let config_json = serde_json::to_string(config).expect("config serialises");
    let mut meta = BTreeMap::new();
    meta.insert("key".to_string(), data.key.to_string());
    meta.insert("engine".to_string(), ENGINE.to_string());
    meta.insert("config".to_string(), config_json);
    meta.insert("format_version".to_string(), FORMAT_VERSION.to_string());
    meta.insert("points".to_string(), data.verdicts.len().to_string());
    meta.insert("recorded_points".to_string(), data.traces.len().to_string());
    let pretty = serde_json::to_vec_pretty(config).expect("config serialises");
    out.finish(METADATA_NAME, meta, Some(pretty))
}

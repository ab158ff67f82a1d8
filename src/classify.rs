//! The wandering-trajectory verdict (paper condition 4, docs/numerics.md §4).
//!
//! A point costs at most two integrations: the reference trajectory once, keeping its
//! observed window of `x`, then the neighbour, compared sample by sample against the
//! kept window and stopped as soon as it has diverged. Points are classified in batches
//! of [`LANES`] so the kernel runs in SIMD lanes; a batch stops when all its lanes are
//! decided.
//!
//! [`crate::replay`] replays points with both trajectories side by side for recording,
//! with the same step, forcing table and strobe times as the passes here.

use crate::attractor::{period, PeriodRule};
use crate::integrate::event::EventLanes;
use crate::integrate::{Aligned, Batch, Forcing, Lanes, Method, PaperLanes, TimeGrid};
use crate::model::{Model, Point};

/// Grid points advanced together by the kernel.
pub const LANES: usize = 32;

/// A state with `|x|` or `|v|` above this (or not finite) is taken as a blow-up.
pub const BOUND: f64 = 1e6;

/// How often (in samples) a batch checks whether all its lanes are decided.
const STOP_CHECK: usize = 64;

/// Settings of the classifier.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wandering {
    /// Divergence threshold as a fraction of the amplitude (`alpha` of condition 4).
    pub alpha: f64,
    /// Initial offset of the neighbour as a fraction of the amplitude.
    pub delta_rel: f64,
}

/// What a point was found to be. Records spell it in lower case; a record with any other
/// spelling is refused when read.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Class {
    Regular,
    Chaotic,
    /// One of the trajectories left every bound (see [`BOUND`]).
    Unbounded,
    /// The event integrator met more than 64 events in one step (docs/numerics.md §6, guard).
    Zeno,
}

impl std::fmt::Display for Class {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl Class {
    pub fn as_str(self) -> &'static str {
        match self {
            Class::Regular => "regular",
            Class::Chaotic => "chaotic",
            Class::Unbounded => "unbounded",
            Class::Zeno => "zeno",
        }
    }

    /// Numeric code used in maps: 0 regular, 1 chaotic, 2 unbounded, 3 zeno.
    pub fn code(self) -> u8 {
        match self {
            Class::Regular => 0,
            Class::Chaotic => 1,
            Class::Unbounded => 2,
            Class::Zeno => 3,
        }
    }

    pub fn from_code(code: u8) -> Option<Class> {
        [
            Class::Regular,
            Class::Chaotic,
            Class::Unbounded,
            Class::Zeno,
        ]
        .into_iter()
        .find(|c| c.code() == code)
    }
}

/// The verdict for one grid point.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Verdict {
    pub class: Class,
    /// Characteristic amplitude `A` of the reference over the observed window.
    pub amplitude: f64,
    /// Largest `|x - x~|` over the observed window, up to and including divergence.
    pub max_separation: f64,
    /// First sample of the observed window where `|x - x~| > alpha A`.
    pub k_star: Option<usize>,
    /// Share of the observed window the reference spends sticking (paper mode: the
    /// share of steps over which `y` changes sign or is zero).
    pub stick_fraction: f64,
    /// Sticks of the reference that begin in the observed window (paper mode: runs of
    /// steps over which `y` changes sign or is zero).
    pub stick_episodes: u32,
    /// The period of the reference's attractor, from its Poincaré section over the observed
    /// window ([`crate::attractor::period`]); 0 when aperiodic, longer than `p_max`, or not
    /// chaotic-or-regular.
    pub period: u32,
    /// The indicators the manifest asked for (filled in by the run, not the classifier).
    pub indicators: crate::indicators::values::Values,
}

impl Verdict {
    pub fn threshold(&self, w: &Wandering) -> f64 {
        w.alpha * self.amplitude
    }

    pub fn t_star(&self, tg: &TimeGrid) -> Option<f64> {
        self.k_star.map(|k| tg.t(k))
    }

    /// Whether the reference sticks in the observed window: a chaotic point that does is
    /// stick-slip chaos, one that does not is slip-slip chaos.
    pub fn sticks(&self) -> bool {
        self.stick_fraction > 0.0
    }
}

/// The shared inputs of a map: model, method, time grid, forcing table, classifier,
/// start state.
#[derive(Debug, Clone)]
pub struct Problem {
    pub model: Model,
    pub method: Method,
    pub time: TimeGrid,
    pub forcing: Forcing,
    pub wandering: Wandering,
    /// How the period of the reference's attractor is read.
    pub period: PeriodRule,
    pub x0: f64,
    pub v0: f64,
}

impl Problem {
    /// A paper-mode (`rk4`) problem; see [`Problem::with_method`].
    pub fn new(model: Model, time: TimeGrid, wandering: Wandering, x0: f64, v0: f64) -> Self {
        let forcing = Forcing::new(model.omega, &time);
        Problem {
            model,
            method: Method::Rk4,
            time,
            forcing,
            wandering,
            period: PeriodRule::default(),
            x0,
            v0,
        }
    }

    pub fn with_period(self, period: PeriodRule) -> Self {
        Problem { period, ..self }
    }

    pub fn with_method(self, method: Method) -> Self {
        Problem { method, ..self }
    }

    pub(crate) fn batch<const L: usize>(&self, v_star: [f64; L], gamma: [f64; L]) -> Batch<'_, L> {
        Batch {
            model: &self.model,
            time: &self.time,
            forcing: &self.forcing,
            v_star,
            gamma,
        }
    }
}

/// Scratch memory of one worker: the reference's observed window and its Poincaré
/// section, reused across batches so the hot loop allocates nothing. The window is
/// reserved, not zeroed: pass 1 writes every sample before pass 2 reads it, and zeroing
/// 12.8 MB (Fig. 3) for every rayon split cost 4% of a 16 x 16 map (callgrind).
pub struct Workspace {
    window: Vec<Aligned<[f64; LANES]>>,
    section: Vec<([f64; LANES], [f64; LANES])>,
}

impl Workspace {
    pub fn new(tg: &TimeGrid) -> Self {
        Workspace {
            window: Vec::with_capacity(tg.window_len()),
            section: Vec::new(),
        }
    }
}

/// `1.0` for true, `0.0` for false: the lanes' flags, kept in f64 lanes and raised with
/// `max` (see the pass-2 comparison in [`passes`]).
#[inline(always)]
fn flag(b: bool) -> f64 {
    if b {
        1.0
    } else {
        0.0
    }
}

#[inline(always)]
pub(crate) fn out_of_bounds(x: f64, v: f64) -> bool {
    // `&`, not `&&`: both compares in every lane, with no branch to split the vector.
    !((x.abs() <= BOUND) & (v.abs() <= BOUND))
}

/// Classify up to [`LANES`] points. Missing lanes are padded with the last point and
/// their results dropped.
pub fn classify_batch(p: &Problem, points: &[Point], ws: &mut Workspace) -> Vec<Verdict> {
    assert!(!points.is_empty() && points.len() <= LANES);
    let last = points[points.len() - 1];
    let mut v_star = [last.v_star; LANES];
    let mut gamma = [last.gamma; LANES];
    for (l, pt) in points.iter().enumerate() {
        v_star[l] = pt.v_star;
        gamma[l] = pt.gamma;
    }
    let lanes = batch_kernel(p, &v_star, &gamma, &mut ws.window, &mut ws.section);
    lanes.into_iter().take(points.len()).collect()
}

/// Classify one point (a batch of one).
pub fn classify_point(p: &Problem, point: Point) -> Verdict {
    classify_batch(p, &[point], &mut Workspace::new(&p.time))[0]
}

crate::simd_dispatch! {
    /// The two passes over one full batch, compiled for each instruction set of
    /// [`crate::integrate::simd`] (the results are the same on each; only the speed differs).
    fn batch_kernel(p: &Problem, v_star: &[f64; LANES], gamma: &[f64; LANES], window: &mut Vec<Aligned<[f64; LANES]>>, section: &mut Vec<([f64; LANES], [f64; LANES])>) -> [Verdict; LANES] => by_method
}

#[inline(always)]
fn by_method<const G: usize>(
    p: &Problem,
    v_star: &[f64; LANES],
    gamma: &[f64; LANES],
    window: &mut Vec<Aligned<[f64; LANES]>>,
    section: &mut Vec<([f64; LANES], [f64; LANES])>,
) -> [Verdict; LANES] {
    match p.method {
        Method::Rk4 => passes::<PaperLanes<LANES>>(p, v_star, gamma, window, section),
        Method::Rk4Event => passes::<EventLanes<LANES, G>>(p, v_star, gamma, window, section),
    }
}

/// The strobe times `t = 2 pi m / omega` that fall in `[t_k, t_k+1)` (at the last sample,
/// `t <= t_N`), from strobe `*m` on; advances `*m` past them. The reference pass and the
/// replay take the section at the same times, so the recorded section is the one the
/// period was read from.
#[inline(always)]
pub(crate) fn strobes_in_step(
    tg: &TimeGrid,
    strobe_period: f64,
    k: usize,
    m: &mut usize,
    mut at: impl FnMut(usize, f64),
) {
    let t = tg.t(k);
    loop {
        let ts = *m as f64 * strobe_period;
        let before_next = if k == tg.n_steps {
            ts <= t
        } else {
            ts < tg.t(k + 1)
        };
        if !before_next {
            break;
        }
        at(*m, ts);
        *m += 1;
    }
}

/// The first strobe index at or after the start of the observed window.
pub(crate) fn first_strobe(tg: &TimeGrid, strobe_period: f64) -> usize {
    (tg.t(tg.k_transient) / strobe_period).ceil() as usize
}

#[inline(always)]
fn passes<S: Lanes<LANES>>(
    p: &Problem,
    v_star: &[f64; LANES],
    gamma: &[f64; LANES],
    window: &mut Vec<Aligned<[f64; LANES]>>,
    section: &mut Vec<([f64; LANES], [f64; LANES])>,
) -> [Verdict; LANES] {
    let b = p.batch(*v_star, *gamma);
    let tg = &p.time;
    let (n, k1) = (tg.n_steps, tg.k_transient);
    let strobe_period = 2.0 * std::f64::consts::PI / p.model.omega;
    let mut strobe_m = first_strobe(tg, strobe_period);
    section.clear();
    window.clear();

    // Pass 1: the reference, keeping x over the observed window.
    let mut x = Aligned([p.x0; LANES]);
    let mut v = Aligned([p.v0; LANES]);
    let mut lanes = S::start(&b, &x, &v, k1);
    let mut lo = Aligned([f64::INFINITY; LANES]);
    let mut hi = Aligned([f64::NEG_INFINITY; LANES]);
    // Blow-up flags are 0.0/1.0 in f64 lanes (as in `PaperLanes`): bool lanes beside the
    // f64 state kept these checks out of the vector registers.
    let mut bad = Aligned([0.0f64; LANES]);
    for k in 0..=n {
        for l in 0..LANES {
            bad[l] = bad[l].max(flag(out_of_bounds(x[l], v[l])));
        }
        if k >= k1 {
            window.push(x);
            for l in 0..LANES {
                lo[l] = lo[l].min(x[l]);
                hi[l] = hi[l].max(x[l]);
            }
        }
        strobes_in_step(tg, strobe_period, k, &mut strobe_m, |_, ts| {
            section.push(lanes.peek(&b, k, &x, &v, ts));
        });
        if k == n {
            break;
        }
        lanes.step(&b, k, &mut x, &mut v);
    }
    let mut zeno = lanes.failed();
    let (stick_time, stick_episodes) = lanes.stick();
    let window_time = tg.t(n) - tg.t(k1.min(n));
    let mut amp = [0.0f64; LANES];
    let mut thr = [0.0; LANES];
    for l in 0..LANES {
        amp[l] = if bad[l] != 0.0 {
            0.0
        } else {
            0.5 * (hi[l] - lo[l])
        };
        thr[l] = p.wandering.alpha * amp[l];
    }

    // Pass 2: the neighbour, compared against the kept window; stops when all lanes are
    // decided. `k_star` is kept as f64 (exact for any sample index) so the loop stays in
    // one lane type.
    const NOT_YET: f64 = -1.0;
    let mut x = Aligned([0.0; LANES]);
    for l in 0..LANES {
        x[l] = p.x0 + p.wandering.delta_rel * amp[l];
    }
    let mut v = Aligned([p.v0; LANES]);
    let mut lanes = S::start(&b, &x, &v, usize::MAX);
    let mut k_star = Aligned([NOT_YET; LANES]);
    let mut max_sep = Aligned([0.0f64; LANES]);
    let mut bad2 = bad;
    for k in 0..=n {
        // Only undecided lanes can still blow up: a lane that diverged keeps being
        // stepped while its batch-mates run on, and that must not change its verdict.
        for l in 0..LANES {
            let blew_up = (k_star[l] == NOT_YET) & out_of_bounds(x[l], v[l]);
            bad2[l] = bad2[l].max(flag(blew_up));
        }
        if k >= k1 {
            let r = &window[k - k1];
            // Each update is a `max` with a value that leaves a closed lane as it was
            // (`max_sep >= 0`, `k_star >= NOT_YET`), not a store under a condition: the
            // compiler makes a conditional store, or a select of the old value, into a
            // masked store, which AVX2 machines run far slower than a blend (it took
            // about a fifth of the AVX2 kernel, perf annotate).
            for l in 0..LANES {
                let sep = (x[l] - r[l]).abs();
                let open = k_star[l] == NOT_YET;
                max_sep[l] = max_sep[l].max(if open { sep } else { 0.0 });
                let crossed = if open & (sep > thr[l]) {
                    k as f64
                } else {
                    NOT_YET
                };
                k_star[l] = k_star[l].max(crossed);
            }
            if (k - k1) % STOP_CHECK == 0
                && (0..LANES).all(|l| k_star[l] != NOT_YET || bad2[l] != 0.0)
            {
                break;
            }
        }
        if k == n {
            break;
        }
        lanes.step(&b, k, &mut x, &mut v);
    }
    let failed2 = lanes.failed();
    for l in 0..LANES {
        // A cascade in the neighbour before it diverged leaves it undecided.
        zeno[l] |= failed2[l] && k_star[l] == NOT_YET;
    }

    std::array::from_fn(|l| {
        let class = if zeno[l] {
            Class::Zeno
        } else if bad2[l] != 0.0 {
            Class::Unbounded
        } else if k_star[l] != NOT_YET {
            Class::Chaotic
        } else {
            Class::Regular
        };
        let valid = matches!(class, Class::Chaotic | Class::Regular);
        Verdict {
            class,
            amplitude: if valid { amp[l] } else { 0.0 },
            max_separation: if valid { max_sep[l] } else { 0.0 },
            k_star: if valid && k_star[l] != NOT_YET {
                Some(k_star[l] as usize)
            } else {
                None
            },
            stick_fraction: if valid && window_time > 0.0 {
                stick_time[l] / window_time
            } else {
                0.0
            },
            stick_episodes: if valid { stick_episodes[l] } else { 0 },
            period: if valid {
                let xs: Vec<f64> = section.iter().map(|s| s.0[l]).collect();
                let vs: Vec<f64> = section.iter().map(|s| s.1[l]).collect();
                period(&xs, &vs, amp[l], &p.period)
            } else {
                0
            },
            indicators: Default::default(),
        }
    })
}

//! The integrators: classical fixed-step RK4 ([`rk4`], paper mode) and RK4 with an exact
//! stick phase ([`event`], `rk4-event`), on one time grid and one forcing table.
//!
//! There is exactly one copy of the step ([`rk4_step`]); both methods use it, and differ
//! only in how the Coulomb part of friction is taken (by the sign of `y` at every stage,
//! or fixed by the slip mode) and in what happens at `y = 0`. Batches of grid points advance
//! together through [`step_lanes`], a loop over fixed-size arrays that the compiler turns
//! into SIMD code; each lane does the same IEEE operations in the same order as a scalar
//! call, so a point's trajectory is bit-for-bit the same whatever batch, lane width or
//! CPU it runs on. No fused multiply-add is used anywhere (Rust never contracts `a*b+c`
//! by itself), which keeps AVX-512, AVX2 and SSE2 machines in agreement.
//!
//! The forcing `cos(omega t)` depends only on time, so it is tabulated once per run at the
//! three stage times of every step ([`Forcing`]) instead of being evaluated for every
//! point. The table uses the `libm` crate's `cos`, not the platform's, so the values do
//! not depend on the C library of the machine.

pub mod event;
pub mod rk4;
pub mod simd;

pub use rk4::{
    rk4_step, rk4_step_tangent, step_lanes, tangent_lanes, BySign, Coulomb, Fixed, PaperLanes,
};

use crate::model::Model;

/// Which integrator a problem uses (`integration.method`).
/// The default is paper mode, the method of the paper's figures.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize, serde::Deserialize,
)]
pub enum Method {
    /// `"rk4"`: paper mode, `sgn(y)` inside a fixed step (docs/numerics.md §1-5).
    #[serde(rename = "rk4")]
    #[default]
    Rk4,
    /// `"rk4-event"`: slip modes, located events and an exact stick phase (docs/numerics.md §6).
    #[serde(rename = "rk4-event")]
    Rk4Event,
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl Method {
    pub fn as_str(self) -> &'static str {
        match self {
            Method::Rk4 => "rk4",
            Method::Rk4Event => "rk4-event",
        }
    }
}

/// The time discretisation of the contract (§3): `N = round(t_end / h)` steps,
/// `t_k = k h`, observed window `k_1..=N` with `k_1 = round(t_transient / h)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeGrid {
    pub h: f64,
    pub n_steps: usize,
    pub k_transient: usize,
}

impl TimeGrid {
    pub fn new(h: f64, t_end: f64, t_transient: f64) -> Self {
        TimeGrid {
            h,
            n_steps: (t_end / h).round() as usize,
            k_transient: (t_transient / h).round() as usize,
        }
    }

    /// Time of sample `k`, as a product (never accumulated).
    #[inline(always)]
    pub fn t(&self, k: usize) -> f64 {
        k as f64 * self.h
    }

    /// Number of samples in the observed window `k_1..=N`.
    pub fn window_len(&self) -> usize {
        self.n_steps + 1 - self.k_transient.min(self.n_steps + 1)
    }
}

/// `cos(omega t)` at `t_k`, `t_k + h/2` and `t_k + h` for every step `k`.
#[derive(Debug, Clone)]
pub struct Forcing {
    stages: Vec<[f64; 3]>,
}

impl Forcing {
    pub fn new(omega: f64, tg: &TimeGrid) -> Self {
        let h = tg.h;
        let stages = (0..tg.n_steps)
            .map(|k| {
                let t = tg.t(k);
                [
                    libm::cos(omega * t),
                    libm::cos(omega * (t + 0.5 * h)),
                    libm::cos(omega * (t + h)),
                ]
            })
            .collect();
        Forcing { stages }
    }

    /// The three stage values of step `k`.
    #[inline(always)]
    pub fn stage(&self, k: usize) -> [f64; 3] {
        self.stages[k]
    }
}

/// `T` (lanes of `f64`) on a 64-byte boundary. The kernels load and store four or eight
/// neighbouring lanes at once; on a boundary no such access straddles two cache lines,
/// which an array of `f64` on the stack or the heap (8-byte aligned) does not promise, so
/// the speed of a build would depend on where its stack frame happens to put each array.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C, align(64))]
pub struct Aligned<T>(pub T);

impl<T> std::ops::Deref for Aligned<T> {
    type Target = T;
    #[inline(always)]
    fn deref(&self) -> &T {
        &self.0
    }
}

impl<T> std::ops::DerefMut for Aligned<T> {
    #[inline(always)]
    fn deref_mut(&mut self) -> &mut T {
        &mut self.0
    }
}

/// What a batch of `L` lanes shares: model, time grid and forcing table, and each lane's
/// grid point (the lanes first, on a 64-byte boundary: see [`Aligned`]).
#[repr(C, align(64))]
pub struct Batch<'a, const L: usize> {
    pub v_star: [f64; L],
    pub gamma: [f64; L],
    pub model: &'a Model,
    pub time: &'a TimeGrid,
    pub forcing: &'a Forcing,
}

/// `L` trajectories advanced together by one method; the classifier and the traces are
/// written once against this and run with either method.
pub trait Lanes<const L: usize>: Sized {
    /// Lanes starting at `(x, v)` at time 0. Stick statistics are kept for the steps from
    /// sample `stats_from` on (`usize::MAX`: none).
    fn start(b: &Batch<L>, x: &[f64; L], v: &[f64; L], stats_from: usize) -> Self;

    /// Advance every lane from sample `k` to sample `k + 1`. The lanes the kernels load
    /// and store at every step are [`Aligned`] by their type, so that no caller can hand
    /// them an array at whatever offset its stack frame gives.
    fn step(
        &mut self,
        b: &Batch<L>,
        k: usize,
        x: &mut Aligned<[f64; L]>,
        v: &mut Aligned<[f64; L]>,
    );

    /// [`Lanes::step`] carrying a tangent vector `(dx, dv)` per lane, by the variational
    /// equations of the method (with the saltation jump at events). The state is the same
    /// bits as `step`'s; no stick statistics are kept.
    fn step_tangent(
        &mut self,
        b: &Batch<L>,
        k: usize,
        state: (&mut Aligned<[f64; L]>, &mut Aligned<[f64; L]>),
        tangent: (&mut Aligned<[f64; L]>, &mut Aligned<[f64; L]>),
    );

    /// The state at time `ts` in `[t_k, t_k+1)`, reached from sample `k` without changing
    /// the lanes (for stroboscopic samples between two grid times).
    fn peek(
        &self,
        b: &Batch<L>,
        k: usize,
        x: &[f64; L],
        v: &[f64; L],
        ts: f64,
    ) -> ([f64; L], [f64; L]);

    /// Lanes that stopped because their integration broke down (a Zeno-like cascade).
    fn failed(&self) -> [bool; L];

    /// Per lane, since `stats_from`: time spent sticking and the number of sticks that
    /// began. Paper mode gives its proxy (see [`PaperLanes`]).
    fn stick(&self) -> ([f64; L], [u32; L]);
}

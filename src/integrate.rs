//! The integrator: classical fixed-step RK4, one scalar step, applied lane by lane.
//!
//! There is exactly one copy of the step ([`rk4_step`]). Batches of grid points advance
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

use crate::model::Model;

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

/// One RK4 step of size `h` for one trajectory; `c` holds `cos(omega t)` at the start,
/// middle and end of the step.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn rk4_step(
    m: &Model,
    v_star: f64,
    gamma: f64,
    x: f64,
    v: f64,
    h: f64,
    c: [f64; 3],
) -> (f64, f64) {
    let h2 = 0.5 * h;
    let k1x = v;
    let k1v = m.accel(x, v, v_star, gamma, c[0]);
    let k2x = v + h2 * k1v;
    let k2v = m.accel(x + h2 * k1x, k2x, v_star, gamma, c[1]);
    let k3x = v + h2 * k2v;
    let k3v = m.accel(x + h2 * k2x, k3x, v_star, gamma, c[1]);
    let k4x = v + h * k3v;
    let k4v = m.accel(x + h * k3x, k4x, v_star, gamma, c[2]);
    let h6 = h / 6.0;
    (
        x + h6 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x),
        v + h6 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v),
    )
}

/// Advance `L` trajectories one step; lane `l` has belt speed `v_star[l]` and forcing
/// amplitude `gamma[l]`.
#[inline(always)]
pub fn step_lanes<const L: usize>(
    m: &Model,
    v_star: &[f64; L],
    gamma: &[f64; L],
    x: &mut [f64; L],
    v: &mut [f64; L],
    h: f64,
    c: [f64; 3],
) {
    for l in 0..L {
        let (nx, nv) = rk4_step(m, v_star[l], gamma[l], x[l], v[l], h, c);
        x[l] = nx;
        v[l] = nv;
    }
}

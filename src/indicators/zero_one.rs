//! The 0-1 test for chaos (Gottwald and Melbourne 2009, the correlation method with the
//! modified mean square displacement). The observable is `x` once per forcing period after
//! the transient, over its own observation length: the Fig. 3 window has only about 48
//! periods, far too few.

use crate::classify::{Problem, LANES};
use crate::integrate::{Forcing, TimeGrid};
use crate::model::Point;
use crate::replay::section_batch;
use rand_chacha::rand_core::{RngCore, SeedableRng};

/// `x * x`: `f64::powi` is documented as free to round differently by platform.
fn square(x: f64) -> f64 {
    x * x
}

/// `count` values of c in (pi/5, 4 pi/5) from a ChaCha8 stream seeded with `seed` (its
/// output is fixed for a seed, so K is reproducible).
pub fn c_values(seed: u64, count: usize) -> Vec<f64> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let pi = std::f64::consts::PI;
    (0..count)
        .map(|_| {
            let u = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
            pi / 5.0 + (3.0 * pi / 5.0) * u
        })
        .collect()
}

/// How flat a displacement must be to count as no growth (K = 0): its spread about its mean
/// at most `FLAT n_cut` times the size of the terms it is the difference of. That is about
/// 50 times its round-off, which scales with the observable and grows with the observation
/// (2e-18 N of that size: 2e-15 at N = 1000). A period-1 orbit still converging (a spread
/// of 1e-12 of the size) is growth, however small; a bound in absolute terms would call a
/// constant observable of 10 growing.
pub const FLAT: f64 = 1e-15;

/// `K_c` for one `c`: the correlation of the displacement with the lag, 0 when the
/// displacement is flat (a constant observable).
pub fn k_c(phi: &[f64], c: f64) -> f64 {
    let (d, size) = displacement(phi, c);
    growth(&d, size)
}

/// The modified mean square displacement `D_c(s)` for the lags `s = 1..=n_cut`
/// (`n_cut = N/10`), and the size of the terms it is the difference of: the largest
/// `M_c(s) + V_osc(s)`, the scale of its round-off.
pub fn displacement(phi: &[f64], c: f64) -> (Vec<f64>, f64) {
    let n = phi.len();
    let n_cut = (n / 10).max(2);
    let (mut p, mut q) = (vec![0.0; n + 1], vec![0.0; n + 1]);
    for (j, &f) in phi.iter().enumerate() {
        // The `libm` crate's, not the platform's: glibc's `sin` and `cos` differ by CPU.
        // `sincos` shares one argument reduction and gives `sin`'s and `cos`'s bits.
        let (sin, cos) = libm::sincos((j + 1) as f64 * c);
        p[j + 1] = p[j] + f * cos;
        q[j + 1] = q[j] + f * sin;
    }
    let mean = phi.iter().sum::<f64>() / n as f64;
    let mut size = 0.0f64;
    let d = (1..=n_cut)
        .map(|s| {
            let terms = n - s;
            let m: f64 = (1..=terms)
                .map(|j| square(p[j + s] - p[j]) + square(q[j + s] - q[j]))
                .sum::<f64>()
                / terms as f64;
            let osc = mean * mean * (1.0 - libm::cos(s as f64 * c)) / (1.0 - libm::cos(c));
            size = size.max(m + osc);
            m - osc
        })
        .collect();
    (d, size)
}

/// The correlation of `d` with the lag `1..=d.len()`; 0 when `d` is flat: its root mean
/// square spread about its mean at most [`FLAT`] `d.len()` times `size`.
pub fn growth(d: &[f64], size: f64) -> f64 {
    let lags: Vec<f64> = (1..=d.len()).map(|s| s as f64).collect();
    let n = d.len() as f64;
    let (ma, mb) = (lags.iter().sum::<f64>() / n, d.iter().sum::<f64>() / n);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in lags.iter().zip(d) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma) * (x - ma);
        sbb += (y - mb) * (y - mb);
    }
    if sbb <= square(FLAT * n * size) * n || saa == 0.0 {
        0.0
    } else {
        sab / (saa * sbb).sqrt()
    }
}

/// K: the median of `K_c` over `cs`.
pub fn k_median(phi: &[f64], cs: &[f64]) -> f64 {
    let mut k: Vec<f64> = cs.iter().map(|&c| k_c(phi, c)).collect();
    k.sort_by(f64::total_cmp);
    let n = k.len();
    if n % 2 == 1 {
        k[n / 2]
    } else {
        0.5 * (k[n / 2 - 1] + k[n / 2])
    }
}

/// `p` with its time grid extended to the transient plus `periods` forcing periods (and
/// its forcing table with it), for the observation.
pub fn observation_problem(p: &Problem, periods: usize) -> Problem {
    let period = 2.0 * std::f64::consts::PI / p.model.omega;
    let t1 = p.time.t(p.time.k_transient);
    let time = TimeGrid::new(p.time.h, t1 + (periods as f64 + 1.0) * period, t1);
    Problem {
        time,
        forcing: Forcing::new(p.model.omega, &time),
        ..p.clone()
    }
}

/// `x` at `t = 2 pi m / omega` for the first `periods` m after the transient, for each point
/// (`None` when a trajectory left every bound first), stepped in SIMD batches with the
/// problem's own integrator.
pub fn observe(long: &Problem, points: &[Point], periods: usize) -> Vec<Option<Vec<f64>>> {
    points
        .chunks(LANES)
        .flat_map(|chunk| section_batch(long, chunk))
        .map(|mut x| {
            (x.len() >= periods).then(|| {
                x.truncate(periods);
                x
            })
        })
        .collect()
}

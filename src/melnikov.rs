//! The Melnikov threshold (paper eq. 2, docs/numerics.md §5), closed form and quadrature.
//!
//! The homoclinic orbit of `x'' = a x - b x^3` is `x_h = sqrt(2a/b) sech(sqrt(a) t)`. The
//! Melnikov function is `M(t0) = gamma F sin(omega t0) - J(v_star)`, so chaos is possible
//! above `gamma_c = |J| / F`. The closed form carries the corrections the contract makes to
//! the printed eq. (2) (`sqrt(a)` in the sech argument and the `T0` term, and `|J|`); the
//! quadrature integrates along `x_h` directly and is the independent check of it, for any
//! parameters.

use crate::model::Model;

/// The forcing integral `F = omega sqrt(2/b) pi sech(pi omega / (2 sqrt a))`.
pub fn forcing_integral(m: &Model) -> f64 {
    let sa = m.a.sqrt();
    m.omega * (2.0 / m.b).sqrt() * std::f64::consts::PI
        / libm::cosh(std::f64::consts::PI * m.omega / (2.0 * sa))
}

/// The belt speed at the cusp, `a / sqrt(2b)`: the largest speed on the homoclinic orbit.
pub fn cusp(m: &Model) -> f64 {
    m.a / (2.0 * m.b).sqrt()
}

/// The friction integral `J(v_star) = integral of v_h T(v_h - v_star) dt` in closed form.
pub fn friction_integral(m: &Model, v_star: f64) -> f64 {
    let (a, b) = (m.a, m.b);
    let smooth = m.beta * 16.0 * libm::pow(a, 3.5) / (35.0 * b * b)
        - (m.alpha - 3.0 * m.beta * v_star * v_star) * 4.0 * libm::pow(a, 1.5) / (3.0 * b);
    let stick = if v_star < cusp(m) {
        let r = (1.0 - 2.0 * b * v_star * v_star / (a * a)).sqrt();
        let x_plus = ((a / b) * (1.0 + r)).sqrt();
        let x_minus = ((a / b) * (1.0 - r)).max(0.0).sqrt();
        2.0 * m.t0 * (x_plus - x_minus)
    } else {
        0.0
    };
    smooth + stick
}

/// The critical forcing amplitude `gamma_c(v_star) = |J| / F`.
pub fn gamma_c(m: &Model, v_star: f64) -> f64 {
    friction_integral(m, v_star).abs() / forcing_integral(m)
}

/// `samples` belt speeds evenly over `(0, v_max]`, with the cusp added when it lies
/// inside, so a drawn threshold shows its sharp minimum.
pub fn curve_speeds(m: &Model, v_max: f64, samples: usize) -> Vec<f64> {
    let mut v: Vec<f64> = (1..=samples)
        .map(|k| v_max * k as f64 / samples as f64)
        .collect();
    let c = cusp(m);
    if c < v_max {
        v.push(c);
        v.sort_by(f64::total_cmp);
        v.dedup();
    }
    v
}

/// `(F, J)` by composite Simpson quadrature along the homoclinic orbit on
/// `|t| <= span / sqrt(a)` with about `intervals` sub-intervals in all. `F` is taken as
/// `|integral of v_h sin(omega t) dt|`, the amplitude of the forcing term of `M`.
///
/// The friction integrand jumps where `v_h(t) = v_star` (the Coulomb part changes sign),
/// so the range is split there (sign changes found on a coarse grid, then bisected) and
/// each smooth piece gets its own Simpson rule: the error stays that of Simpson's rule
/// instead of O(dt) at the jumps.
pub fn quadrature(m: &Model, v_star: f64, span: f64, intervals: usize) -> (f64, f64) {
    let sa = m.a.sqrt();
    let amp = (2.0 * m.a / m.b).sqrt();
    let v_h = |t: f64| {
        let u = sa * t;
        -amp * sa * libm::tanh(u) / libm::cosh(u)
    };
    let t_max = span / sa;
    const COARSE: usize = 4096;
    let mut cuts = vec![-t_max];
    let at = |i: usize| -t_max + 2.0 * t_max * i as f64 / COARSE as f64;
    for i in 0..COARSE {
        let (mut lo, mut hi) = (at(i), at(i + 1));
        let (glo, ghi) = (v_h(lo) - v_star, v_h(hi) - v_star);
        if ghi == 0.0 {
            // The jump is on the search grid itself (a zero at `lo` was cut as the `hi`
            // before it).
            cuts.push(hi);
            continue;
        }
        if glo == 0.0 || (glo > 0.0) == (ghi > 0.0) {
            continue;
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if (v_h(mid) - v_star > 0.0) == (glo > 0.0) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        cuts.push(0.5 * (lo + hi));
    }
    cuts.push(t_max);
    let (mut f, mut j) = (0.0, 0.0);
    for w in cuts.windows(2) {
        let (t0, t1) = (w[0], w[1]);
        let n = ((intervals as f64 * (t1 - t0) / (2.0 * t_max)).ceil() as usize).max(2);
        let n = n + n % 2;
        let dt = (t1 - t0) / n as f64;
        // The friction side is that of the piece's midpoint, so the jump is never sampled.
        let side = m.coulomb(v_h(0.5 * (t0 + t1)) - v_star);
        let (mut fp, mut jp) = (0.0, 0.0);
        for i in 0..=n {
            let t = t0 + i as f64 * dt;
            let wgt = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            let vh = v_h(t);
            fp += wgt * vh * libm::sin(m.omega * t);
            jp += wgt * vh * m.friction_with(side, vh - v_star);
        }
        f += fp * dt / 3.0;
        j += jp * dt / 3.0;
    }
    (f.abs(), j)
}

/// Span (in units of `1/sqrt(a)`) and sub-intervals of the quadrature behind
/// [`gamma_c_quadrature`]: `sech` has fallen to 1e-17 at the ends.
pub const QUADRATURE_SPAN: f64 = 40.0;
pub const QUADRATURE_INTERVALS: usize = 20_000;

/// The threshold from the quadrature of the Melnikov integral, independent of the
/// closed form [`gamma_c`].
pub fn gamma_c_quadrature(m: &Model, v_star: f64) -> f64 {
    let (f, j) = quadrature(m, v_star, QUADRATURE_SPAN, QUADRATURE_INTERVALS);
    j.abs() / f
}

/// One row of the threshold table: belt speed, closed form, quadrature.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Row {
    pub v_star: f64,
    pub gamma_c: f64,
    pub gamma_c_quadrature: f64,
}

impl Row {
    pub fn difference(&self) -> f64 {
        self.gamma_c_quadrature - self.gamma_c
    }
}

/// The threshold at every belt speed of `speeds`, by both routes.
pub fn table(m: &Model, speeds: impl IntoIterator<Item = f64>) -> Vec<Row> {
    speeds
        .into_iter()
        .map(|v_star| Row {
            v_star,
            gamma_c: gamma_c(m, v_star),
            gamma_c_quadrature: gamma_c_quadrature(m, v_star),
        })
        .collect()
}

//! The Melnikov threshold (paper eq. 2, numerics contract §5), closed form and quadrature.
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
        / (std::f64::consts::PI * m.omega / (2.0 * sa)).cosh()
}

/// The belt speed at the cusp, `a / sqrt(2b)`: the largest speed on the homoclinic orbit.
pub fn cusp(m: &Model) -> f64 {
    m.a / (2.0 * m.b).sqrt()
}

/// The friction integral `J(v_star) = integral of v_h T(v_h - v_star) dt` in closed form.
pub fn friction_integral(m: &Model, v_star: f64) -> f64 {
    let (a, b) = (m.a, m.b);
    let smooth = m.beta * 16.0 * a.powf(3.5) / (35.0 * b * b)
        - (m.alpha - 3.0 * m.beta * v_star * v_star) * 4.0 * a.powf(1.5) / (3.0 * b);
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
/// `|t| <= span / sqrt(a)` with `intervals` (even) sub-intervals. `F` is taken as
/// `|integral of v_h sin(omega t) dt|`, the amplitude of the forcing term of `M`.
pub fn quadrature(m: &Model, v_star: f64, span: f64, intervals: usize) -> (f64, f64) {
    let intervals = intervals + intervals % 2;
    let sa = m.a.sqrt();
    let amp = (2.0 * m.a / m.b).sqrt();
    let v_h = |t: f64| {
        let u = sa * t;
        -amp * sa * u.tanh() / u.cosh()
    };
    let t_max = span / sa;
    let dt = 2.0 * t_max / intervals as f64;
    let (mut f, mut j) = (0.0, 0.0);
    for i in 0..=intervals {
        let t = -t_max + i as f64 * dt;
        let w = if i == 0 || i == intervals {
            1.0
        } else if i % 2 == 1 {
            4.0
        } else {
            2.0
        };
        let vh = v_h(t);
        f += w * vh * (m.omega * t).sin();
        j += w * vh * m.friction(vh - v_star);
    }
    (f.abs() * dt / 3.0, j * dt / 3.0)
}

//! The Melnikov threshold: the closed form against the quadrature along the homoclinic
//! orbit, the contract's values for Fig. 3, and the speeds its curve is drawn at.

use stickslip::melnikov;
use stickslip::model::Model;

#[test]
fn the_closed_form_matches_the_quadrature() {
    for (a, b) in [(1.0, 1.0), (2.0, 0.5)] {
        let m = Model {
            a,
            b,
            ..Model::FIG3
        };
        let cusp = melnikov::cusp(&m);
        for v_star in [0.05, 0.3, 0.6 * cusp, 0.95 * cusp, 1.2 * cusp, 2.0] {
            let (f, j) = melnikov::quadrature(&m, v_star, 40.0, 2_000_000);
            let fc = melnikov::forcing_integral(&m);
            let jc = melnikov::friction_integral(&m, v_star);
            assert!(
                (f - fc).abs() < 1e-6 * fc,
                "a={a} b={b} v*={v_star}: F {f} vs {fc}"
            );
            assert!(
                (j - jc).abs() < 2e-5 * jc.abs().max(1.0),
                "a={a} b={b} v*={v_star}: J {j} vs {jc}"
            );
        }
    }
}

#[test]
fn the_threshold_has_the_contract_values_for_fig3() {
    let m = Model::FIG3;
    let g = |v: f64| melnikov::gamma_c(&m, v);
    assert!((g(1e-12) - 0.764).abs() < 5e-4, "{}", g(1e-12));
    assert!((g(0.5) - 0.648).abs() < 5e-4, "{}", g(0.5));
    assert!(
        (g(1.0 / 2f64.sqrt()) - 0.440).abs() < 5e-4,
        "{}",
        g(1.0 / 2f64.sqrt())
    );
    assert!((g(1.1) - 1.551).abs() < 5e-4, "{}", g(1.1));
    // eq. (2) as printed, divided by sqrt(2/b), for a = 1.
    let printed = |v: f64| {
        let (a, b, al, be, t0, w) = (1.0f64, 1.0f64, 0.3, 0.3, 0.3, 2.0f64);
        let s = (0.25 - b / (2.0 * a * a) * v * v).sqrt();
        let rhs = 16.0 / 35.0 * be * a.powi(4) / (b * (2.0 * a * b).sqrt())
            - 4.0 / 3.0 * (al - 3.0 * be * v * v) * a * a / (2.0 * a * b).sqrt()
            + 2.0 * t0 * a * ((0.5 + s).sqrt() - (0.5 - s).sqrt());
        rhs / (std::f64::consts::PI * w / (std::f64::consts::PI * w / 2.0).cosh())
    };
    for v in [0.1, 0.4, 0.7] {
        assert!(
            (g(v) - printed(v)).abs() < 1e-12,
            "v*={v}: {} vs printed {}",
            g(v),
            printed(v)
        );
    }
}

/// The smooth part of the friction integral (docs/numerics.md §5), written out: what `J` is
/// where the homoclinic orbit never reaches the belt speed.
fn smooth_part(m: &Model, v: f64) -> f64 {
    let (a, b) = (m.a, m.b);
    16.0 * m.beta * a.powf(3.5) / (35.0 * b * b)
        - 4.0 * (m.alpha - 3.0 * m.beta * v * v) * a.powf(1.5) / (3.0 * b)
}

#[test]
fn the_friction_integral_has_no_stick_term_from_the_cusp_on() {
    // Mutant: the stick term taken at the cusp too, where 1 - 2 b v*^2 / a^2 is round-off
    // (its square root NaN or 1e-8).
    for (a, b) in [(1.0, 1.0), (2.0, 0.5)] {
        let m = Model {
            a,
            b,
            ..Model::FIG3
        };
        let cusp = melnikov::cusp(&m);
        assert_eq!(cusp, a / (2.0 * b).sqrt());
        for v in [cusp, 1.2 * cusp] {
            let (j, plain) = (melnikov::friction_integral(&m, v), smooth_part(&m, v));
            assert!(
                (j - plain).abs() <= 1e-15 * plain.abs(),
                "a={a} v*={v}: {j} vs {plain}"
            );
        }
        // Below the cusp the stick term is positive and vanishes towards it.
        let below = |v: f64| melnikov::friction_integral(&m, v) - smooth_part(&m, v);
        assert!(below(0.5 * cusp) > 0.1, "{}", below(0.5 * cusp));
        assert!(below(cusp * (1.0 - 1e-9)) > 0.0 && below(cusp * (1.0 - 1e-9)) < 1e-3);
    }
}

#[test]
fn the_curve_is_drawn_at_even_speeds_and_at_the_cusp_inside() {
    let m = Model::FIG3;
    let cusp = melnikov::cusp(&m);
    let even = |v_max: f64, n: usize| -> Vec<f64> {
        (1..=n).map(|k| v_max * k as f64 / n as f64).collect()
    };
    // Inside: the cusp joins the even speeds, in order.
    let v = melnikov::curve_speeds(&m, 1.1, 10);
    let mut want = even(1.1, 10);
    want.insert(6, cusp);
    assert_eq!(v, want);
    assert!((v[0] - 0.11).abs() < 1e-15 && v[10] == 1.1, "{v:?}");
    // Outside (and at the end of the range): the even speeds alone.
    assert_eq!(melnikov::curve_speeds(&m, 0.5, 7), even(0.5, 7));
    assert_eq!(melnikov::curve_speeds(&m, cusp, 4), even(cusp, 4));
}

#[test]
fn the_quadrature_spans_its_range_in_units_of_one_over_sqrt_a() {
    // Mutant: the range |t| <= span sqrt(a) instead of span / sqrt(a). With a = 4 and a span
    // of 1 the range is |t| <= 1/2, over which the forcing integral is written out here.
    let m = Model {
        a: 4.0,
        ..Model::FIG3
    };
    let (f, _) = melnikov::quadrature(&m, 0.3, 1.0, 20_000);
    let sa = m.a.sqrt();
    let v_h = |t: f64| -(2.0 * m.a / m.b).sqrt() * sa * (sa * t).tanh() / (sa * t).cosh();
    let n = 20_000;
    let (lo, dt) = (-0.5, 1.0 / n as f64);
    let plain: f64 = (0..=n)
        .map(|i| {
            let t = lo + i as f64 * dt;
            let w = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            w * v_h(t) * (m.omega * t).sin()
        })
        .sum::<f64>()
        * dt
        / 3.0;
    assert!(
        (f - plain.abs()).abs() < 1e-9 * plain.abs(),
        "{f} vs {}",
        plain.abs()
    );
}

#[test]
fn the_reports_quadrature_agrees_with_the_closed_form_to_1e_11() {
    // The reports print the largest difference over the grid speeds (7.8e-12 for Fig. 3);
    // a quadrature that lost its order (fewer or uneven sub-intervals, a jump sampled)
    // would pass the coarse tolerances above but not this.
    let m = Model::FIG3;
    let worst = melnikov::table(&m, (1..=100).map(|k| 1.1 * k as f64 / 100.0))
        .iter()
        .map(|r| r.difference().abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-11, "{worst:e}");
}

#[test]
fn a_jump_on_a_point_of_the_coarse_search_grid_still_splits_the_quadrature() {
    // When v_h equals v* exactly at a point of the 4096-point search grid, no interval of
    // that grid shows a sign change, and the quadrature skipped the jump: a Simpson piece
    // spanned it and gamma_c was 0.061 off. For Fig. 3 (a = 1) that grid is
    // t = -40 + 80 i / 4096; i = 2000 is t = -0.9375, on the rising side of v_h.
    let m = Model::FIG3;
    let t: f64 = -40.0 + 80.0 * 2000.0 / 4096.0;
    assert_eq!(t, -0.9375);
    let v_star = -(2.0 * m.a / m.b).sqrt() * t.tanh() / t.cosh();
    assert!(v_star > 0.3 && v_star < melnikov::cusp(&m), "{v_star}");
    let d = melnikov::gamma_c_quadrature(&m, v_star) - melnikov::gamma_c(&m, v_star);
    assert!(d.abs() < 1e-11, "{d:e}");
}

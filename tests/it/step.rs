//! The RK4 step of paper mode: its order, its energy drift, the time grid it runs on, and
//! the tangent step as the derivative of the step, and the lanes in groups against the scalar step.

use stickslip::integrate::{rk4_step, rk4_step_tangent, BySign, Coulomb, Fixed, Forcing, TimeGrid};
use stickslip::model::{Model, Point};

/// Integrate from (x0, v0) to t_end with step h using the crate's step and forcing table.
fn solve(m: &Model, p: Point, x0: f64, v0: f64, h: f64, t_end: f64) -> (f64, f64) {
    let tg = TimeGrid::new(h, t_end, 0.0);
    let f = Forcing::new(m.omega, &tg);
    let (mut x, mut v) = (x0, v0);
    for k in 0..tg.n_steps {
        (x, v) = rk4_step(m, BySign, p.v_star, p.gamma, x, v, h, f.stage(k));
    }
    (x, v)
}

/// The time grid of the contract (§3): N = round(t_end / h), k_1 = round(t_transient / h),
/// and the observed window `k_1..=N` (whose length sizes the classifier's buffer and the
/// memory estimate) is empty once the transient reaches past the end.
#[test]
fn the_observed_window_holds_the_samples_from_k1_to_n() {
    let h = 0.003;
    for (t_end, t_transient, n, k1) in [
        (300.0, 150.0, 100_000, 50_000),
        (3.0, 0.0, 1000, 0),
        (3.0, 3.0 - 0.25 * h, 1000, 1000),
        (3.0, 3.0 + h, 1000, 1001),
        (3.0, 6.0, 1000, 2000),
    ] {
        let tg = TimeGrid::new(h, t_end, t_transient);
        assert_eq!(
            (tg.n_steps, tg.k_transient),
            (n, k1),
            "{t_end} {t_transient}"
        );
        assert_eq!(tg.window_len(), (k1..=n).count(), "{t_end} {t_transient}");
    }
}

#[test]
fn rk4_converges_at_fourth_order_on_a_smooth_forced_case() {
    // Smooth: no Coulomb term and the belt far from the velocities reached, so T is a
    // polynomial; forcing on.
    let m = Model {
        t0: 0.0,
        epsilon: 0.2,
        ..Model::FIG3
    };
    let p = Point {
        v_star: 0.0,
        gamma: 0.5,
    };
    let (xr, vr) = solve(&m, p, 1.0, 0.4, 1e-4, 10.0);
    let err = |h: f64| {
        let (x, v) = solve(&m, p, 1.0, 0.4, h, 10.0);
        ((x - xr).powi(2) + (v - vr).powi(2)).sqrt()
    };
    let (e1, e2, e3) = (err(0.02), err(0.01), err(0.005));
    for ratio in [e1 / e2, e2 / e3] {
        let order = ratio.log2();
        assert!(
            (3.7..4.3).contains(&order),
            "observed order {order} (errors {e1:e} {e2:e} {e3:e})"
        );
    }
}

#[test]
fn energy_is_conserved_to_fourth_order_without_perturbation() {
    let m = Model {
        epsilon: 0.0,
        ..Model::FIG3
    };
    let p = Point {
        v_star: 0.3,
        gamma: 1.0,
    };
    let e0 = m.energy(1.0, 0.4);
    let drift = |h: f64| {
        let (x, v) = solve(&m, p, 1.0, 0.4, h, 50.0);
        (m.energy(x, v) - e0).abs()
    };
    let (d1, d2) = (drift(0.02), drift(0.01));
    assert!(d2 < 1e-7, "drift {d2:e} at h = 0.01");
    let order = (d1 / d2).log2();
    // Fourth order at least (the drift of this orbit falls slightly faster, about h^4.8).
    assert!(
        (3.7..5.5).contains(&order),
        "energy drift order {order} ({d1:e}, {d2:e})"
    );
    // At the step of the contract the drift is at round-off level.
    assert!(drift(0.003) < 1e-9);
}

/// Under the Coulomb rule `coulomb`, the tangent step from `s` along `e` equals central
/// differences of `rk4_step` (to their error), and its state is `rk4_step`'s bit for bit.
#[allow(clippy::too_many_arguments)]
fn assert_tangent_is_derivative<C: Coulomb>(
    m: &Model,
    coulomb: C,
    p: Point,
    s: (f64, f64),
    e: (f64, f64),
    h: f64,
    c: [f64; 3],
) {
    let step = |k: f64| {
        rk4_step(
            m,
            coulomb,
            p.v_star,
            p.gamma,
            s.0 + k * e.0,
            s.1 + k * e.1,
            h,
            c,
        )
    };
    let d = 1e-6;
    let (hi, lo) = (step(d), step(-d));
    let fd = ((hi.0 - lo.0) / (2.0 * d), (hi.1 - lo.1) / (2.0 * d));
    let (state, t) = rk4_step_tangent(m, coulomb, p.v_star, p.gamma, s, e, h, c);
    assert_eq!(state, step(0.0), "{p:?} {s:?}");
    for (ours, theirs) in [(t.0, fd.0), (t.1, fd.1)] {
        assert!(
            (ours - theirs).abs() < 1e-8,
            "{p:?} {s:?} along {e:?}: tangent {t:?}, differences {fd:?}"
        );
    }
}

/// RK4 run on the variational equations beside the state is the derivative of the RK4 map
/// itself, so the tangent step must agree with central differences of `rk4_step` (to their
/// error, 1.4e-10 at worst here), and its state must be `rk4_step`'s bit for bit. The model
/// has no coefficient equal to 1 and the velocities |y| != 1, so that no factor can be dropped
/// unseen; `y` keeps its sign through the step, where `sgn(y)` is constant, and in the last
/// case it has the sign opposite to `v + v*`'s.
#[test]
fn the_tangent_step_is_the_derivative_of_the_step() {
    let m = Model {
        a: 1.3,
        b: 0.7,
        alpha: 0.4,
        beta: 0.2,
        t0: 0.3,
        omega: 2.0,
        epsilon: 0.6,
    };
    let c = [0.9, 0.7, 0.4];
    let h = 0.05;
    let cases = [
        (0.3, 0.8, 0.2, 0.9),
        (-1.2, -0.5, 0.4, 0.3),
        (1.5, 2.1, 0.7, 1.2),
        (0.5, 0.1, 0.7, 0.4),
    ];
    for (x, v, v_star, gamma) in cases {
        let p = Point { v_star, gamma };
        let side = (v - v_star).signum() * m.t0;
        for e in [(1.0, 0.0), (0.0, 1.0), (0.6, -0.8)] {
            assert_tangent_is_derivative(&m, BySign, p, (x, v), e, h, c);
            assert_tangent_is_derivative(&m, Fixed(side), p, (x, v), e, h, c);
        }
    }
}

/// `step_lanes` takes lanes in groups of `GROUP` and a remainder one by one; every lane must
/// be the bits of `rk4_step` with that lane's own rule, wherever it falls.
#[test]
fn lanes_in_groups_and_the_remainder_are_the_bits_of_the_scalar_step() {
    use stickslip::integrate::rk4::GROUP;
    use stickslip::integrate::{step_lanes, Aligned};
    const L: usize = 2 * GROUP + 3;
    let m = Model::FIG3;
    let f = Forcing::new(m.omega, &TimeGrid::new(0.003, 1.0, 0.0));
    let lane = |l: usize| l as f64 / L as f64;
    let v_star: [f64; L] = std::array::from_fn(|l| 0.05 + 0.5 * lane(l));
    let gamma: [f64; L] = std::array::from_fn(|l| 0.2 + lane(l));
    let x0: [f64; L] = std::array::from_fn(|l| -1.2 + 2.0 * lane(l));
    // Some lanes start on the belt (y = 0), where sgn gives 0.
    let v0: [f64; L] = std::array::from_fn(|l| if l % 4 == 1 { v_star[l] } else { 0.7 - lane(l) });
    let fixed: [Fixed; L] = std::array::from_fn(|l| Fixed([0.3, -0.3, 0.0][l % 3]));
    for k in [0, 7] {
        let c = f.stage(k);
        let (mut x, mut v) = (Aligned(x0), Aligned(v0));
        step_lanes(&m, &[BySign; L], &v_star, &gamma, &mut x, &mut v, 0.003, c);
        let (mut xf, mut vf) = (Aligned(x0), Aligned(v0));
        step_lanes(&m, &fixed, &v_star, &gamma, &mut xf, &mut vf, 0.003, c);
        for l in 0..L {
            let want = rk4_step(&m, BySign, v_star[l], gamma[l], x0[l], v0[l], 0.003, c);
            assert_eq!(
                (x[l].to_bits(), v[l].to_bits()),
                (want.0.to_bits(), want.1.to_bits()),
                "paper mode, lane {l}"
            );
            let want = rk4_step(&m, fixed[l], v_star[l], gamma[l], x0[l], v0[l], 0.003, c);
            assert_eq!(
                (xf[l].to_bits(), vf[l].to_bits()),
                (want.0.to_bits(), want.1.to_bits()),
                "slip mode, lane {l}"
            );
        }
    }
}

/// The lanes the kernels load four or eight at a time start on 64-byte boundaries: the
/// batch's parameters, both methods' per-lane state, and the arrays the kernels keep on the
/// stack (`integrate::Aligned`). An 8-byte-aligned array lets a build's stack layout split
/// those loads across cache lines, which moved the speed of Fig. 3 by about 10% with a
/// change elsewhere in the crate (docs/performance.md).
#[test]
fn the_lane_arrays_start_on_cache_line_boundaries() {
    use std::mem::{align_of, offset_of};
    use stickslip::classify::LANES;
    use stickslip::integrate::event::EventLanes;
    use stickslip::integrate::simd::STICK_GROUP_AVX2;
    use stickslip::integrate::{Aligned, Batch, PaperLanes};
    assert_eq!(align_of::<Aligned<[f64; LANES]>>(), 64);
    assert_eq!(align_of::<Batch<'static, LANES>>(), 64);
    assert_eq!(offset_of!(Batch<'static, LANES>, v_star) % 64, 0);
    assert_eq!(offset_of!(Batch<'static, LANES>, gamma) % 64, 0);
    assert_eq!(align_of::<PaperLanes<LANES>>(), 64);
    assert_eq!(align_of::<EventLanes<LANES, STICK_GROUP_AVX2>>(), 64);
    // Every row of a vector of lanes, as the observed window is kept.
    let rows = vec![Aligned([0.0f64; LANES]); 3];
    for r in &rows {
        assert_eq!(r.0.as_ptr() as usize % 64, 0);
    }
}

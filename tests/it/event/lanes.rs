//! The lane shortcut against the exact scalar step, bit for bit: on Fig. 3 points, on a leave
//! that only the shortcut's test at a step's middle sees, and on a slip step that ends
//! exactly on the belt speed.

use super::{run_lane, H, STICKING};
use crate::common::fig3_problem;
use stickslip::integrate::event::Params;
use stickslip::integrate::{rk4_step, Method, TimeGrid};
use stickslip::model::{Model, Point};
use stickslip::replay::trace;

#[test]
fn the_lane_kernel_gives_the_scalar_integrator_bit_for_bit() {
    // Short runs of several Fig. 3 points: the trace runs the SIMD lane path (fast path plus
    // resolved events); the scalar loop runs `advance` on every step.
    let mut p = fig3_problem(300.0, 150.0, Method::Rk4Event);
    p.time = TimeGrid::new(H, 30.0, 15.0);
    p.forcing = stickslip::integrate::Forcing::new(p.model.omega, &p.time);
    for pt in [
        STICKING,
        Point {
            v_star: 0.11,
            gamma: 0.9,
        },
        Point {
            v_star: 0.55,
            gamma: 0.3,
        },
    ] {
        let tr = trace(&p, pt, 0.5, 1);
        let params = Params::new(p.model, pt);
        let mut k = 0;
        run_lane(&params, p.x0, p.v0, H, p.time.n_steps, |_, x, v, _, _| {
            k += 1;
            let s = &tr.samples[k];
            assert_eq!((s.x, s.v), (x, v), "point {pt:?}, sample {k}");
        });
    }
}

/// A batch whose lanes stick at different times: two sticking points among slipping ones, so
/// that some of the lane groups the per-step check takes together hold a sticking lane and
/// others do not. Each lane must still be its own scalar integration, bit for bit.
#[test]
fn a_batch_of_sticking_and_slipping_lanes_gives_each_lane_its_scalar_integration() {
    use stickslip::replay::{trace_batch, TRACE_POINTS};
    let mut p = fig3_problem(300.0, 150.0, Method::Rk4Event);
    p.time = TimeGrid::new(H, 30.0, 15.0);
    p.forcing = stickslip::integrate::Forcing::new(p.model.omega, &p.time);
    // A belt faster than the mass ever moves: it slips on one side throughout.
    let slipping = Point {
        v_star: 1.05,
        gamma: 0.1,
    };
    let points: Vec<Point> = (0..TRACE_POINTS)
        .map(|l| {
            if l == 5 || l == 14 {
                STICKING
            } else {
                slipping
            }
        })
        .collect();
    let items: Vec<(Point, f64)> = points.iter().map(|&pt| (pt, 0.5)).collect();
    let traces = trace_batch(&p, &items, 1);
    for (l, (pt, tr)) in points.iter().zip(&traces).enumerate() {
        let params = Params::new(p.model, *pt);
        let mut k = 0;
        let mut sticks = 0;
        run_lane(&params, p.x0, p.v0, H, p.time.n_steps, |_, x, v, _, log| {
            k += 1;
            sticks += log.stick_starts;
            let s = &tr.samples[k];
            assert_eq!((s.x, s.v), (x, v), "lane {l} ({pt:?}), sample {k}");
        });
        assert_eq!(
            sticks > 0,
            *pt == STICKING,
            "lane {l} ({pt:?}) sticks {sticks} times"
        );
    }
}

/// A stick whose force passes the limit only around the middle of one step. F = 3x - x^3
/// peaks at x = 1, which the stuck mass reaches at step 10's middle; the limit lies just
/// under the peak, above F at every step's ends. Only the lane shortcut's test at the middle
/// of a step sees this leave, and the lane must take it as `advance` does.
#[test]
fn the_lane_kernel_sees_a_force_that_passes_the_limit_only_at_a_steps_middle() {
    use stickslip::classify::{Problem, Wandering};
    let (h, v_star): (f64, f64) = (0.01, 0.5);
    // F at the peak is 2, and 2 - 3 dx^2 at dx = v* h / 2 from it: the limit is between.
    let limit = 2.0 - 1.5 * (0.5 * v_star * h).powi(2);
    let model = Model {
        a: 3.0,
        b: 1.0,
        alpha: 0.0,
        beta: 0.0,
        t0: limit,
        omega: 1.0,
        epsilon: 1.0,
    };
    let pt = Point { v_star, gamma: 0.0 };
    let x0 = 1.0 - v_star * 10.5 * h;
    let p = Problem::new(
        model,
        TimeGrid::new(h, 0.3, 0.1),
        Wandering {
            alpha: 1.0 / 3.0,
            delta_rel: 0.005,
        },
        x0,
        v_star,
    )
    .with_method(Method::Rk4Event);
    let params = Params::new(model, pt);
    let f = |x: f64| 3.0 * x - x * x * x;
    let tr = trace(&p, pt, 0.5, 1);
    let mut k = 0;
    let mut first_event = None;
    run_lane(&params, x0, v_star, h, p.time.n_steps, |t, x, v, _, log| {
        k += 1;
        if log.events > 0 && first_event.is_none() {
            first_event = Some((k, log.stick_time));
        }
        let s = &tr.samples[k];
        assert_eq!((s.x, s.v), (x, v), "sample {k} (t = {t})");
    });
    let ends = [x0 + v_star * 10.0 * h, x0 + v_star * 11.0 * h];
    assert!(
        ends.iter().all(|&x| f(x) < limit),
        "F at the ends of step 10"
    );
    // Step 10 is the 11th; it sticks until the leave, before its middle.
    let (k, stuck) = first_event.expect("the stick ends");
    assert!(
        k == 11 && stuck > 0.0 && stuck < 0.5 * h,
        "left in step {k} after {stuck}"
    );
}

/// The lane shortcut's side of the same edge: a slip step that ends with `v` exactly `v*`
/// (`y = +0`) is an event of that step. Without friction's smooth part (alpha = beta = 0)
/// the slip's right-hand side does not hold `v*`, so `v*` can be put on the velocity the
/// step ends with. The mass sticks there, and in the next step the spring's pull passes
/// eps T0 at about 0.3 h, so it leaves: one step on the belt's speed in the wrong mode
/// (still slipping) would have slipped through all of it instead.
#[test]
fn the_lane_kernel_takes_a_slip_step_ending_exactly_on_the_belt_speed_as_an_event() {
    use stickslip::classify::{Problem, Wandering};
    let h = 0.01;
    let m = Model {
        a: 1.0,
        b: 0.0,
        alpha: 0.0,
        beta: 0.0,
        t0: 0.3,
        omega: 1.0,
        epsilon: 1.0,
    };
    let (x0, v0) = (0.3 - 0.3 * h - h, 1.0);
    let coulomb = stickslip::integrate::Fixed(m.t0);
    let (_, v_end) = rk4_step(&m, coulomb, 0.0, 0.0, x0, v0, h, [1.0; 3]);
    let pt = Point {
        v_star: v_end,
        gamma: 0.0,
    };
    let p = Problem::new(
        m,
        TimeGrid::new(h, 0.05, 0.02),
        Wandering {
            alpha: 1.0 / 3.0,
            delta_rel: 0.005,
        },
        x0,
        v0,
    )
    .with_method(Method::Rk4Event);
    let tr = trace(&p, pt, 0.5, 1);
    let mut logs = Vec::new();
    let mut k = 0;
    run_lane(
        &Params::new(m, pt),
        x0,
        v0,
        h,
        p.time.n_steps,
        |t, x, v, _, log| {
            k += 1;
            logs.push(*log);
            let s = &tr.samples[k];
            assert_eq!((s.x, s.v), (x, v), "sample {k} (t = {t})");
        },
    );
    assert_eq!(
        (logs[0].events, logs[0].last_event),
        (1, h),
        "{:?}",
        logs[0]
    );
    let stuck = logs[1].stick_time;
    assert!(
        logs[1].events == 1 && stuck > 0.2 * h && stuck < 0.4 * h,
        "{:?}",
        logs[1]
    );
}

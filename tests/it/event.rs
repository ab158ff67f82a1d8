//! The `rk4-event` integrator against answers known in closed form, against an
//! independent implementation of numerics.md §6, and against the two edges of the
//! paper-mode contract that an integrator landing on `y = 0` exposes.

use crate::common::{event_reference, fig3_problem};

use rayon::prelude::*;

use stickslip::classify::{classify_point, Class};
use stickslip::integrate::event::{
    advance, advance_tangent, locate, locate_up, Mode, Params, StepLog, Zeno, EVENT_TOL,
    MAX_EVENTS_PER_STEP,
};
use stickslip::integrate::{rk4_step, BySign, Method, TimeGrid};
use stickslip::model::{Model, Point};
use stickslip::replay::trace;

const H: f64 = 3e-3;

/// Integrate one lane with the scalar event integrator over `steps` steps of `h`,
/// calling `each` after every step with (t, x, v, mode, log of the step); `t` is the end
/// of the step as the integrator takes it, `k h + h`.
fn run_lane(
    p: &Params,
    x0: f64,
    v0: f64,
    h: f64,
    steps: usize,
    mut each: impl FnMut(f64, f64, f64, &Mode, &StepLog),
) -> Mode {
    let mut mode = p.start(x0, v0);
    let (mut x, mut v) = (x0, v0);
    for k in 0..steps {
        let t = k as f64 * h;
        let mut log = StepLog::default();
        (x, v) = advance(p, &mut mode, x, v, t, h, &mut log).expect("no cascade");
        each(t + h, x, v, &mode, &log);
    }
    mode
}

/// Fig. 3 node (50, 30): a regular stick-slip cycle, one stick per forcing period.
const STICKING: Point = Point {
    v_star: 0.55,
    gamma: 0.45,
};

#[test]
fn unforced_mass_moving_with_the_belt_sticks_and_leaves_where_the_spring_exceeds_static_friction() {
    let m = Model::FIG3;
    for v_star in [0.05, 0.2, 0.7] {
        let p = Params::new(m, Point { v_star, gamma: 0.0 });
        let x0 = 1.0; // a x - b x^3 = 0 here
        assert!(p.start(x0, v_star).sticking());
        // x - x^3 falls as x grows; leave where x^3 - x = eps T0 (bisection, independent).
        let (mut lo, mut hi) = (1.0f64, 2.0f64);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid * mid * mid - mid < m.static_limit() {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let want = (lo - x0) / v_star;
        let mut left = None;
        run_lane(
            &p,
            x0,
            v_star,
            H,
            (2.0 * want / H) as usize,
            |_, _, _, mode, log| {
                if left.is_none() && !mode.sticking() {
                    left = Some(log.last_event);
                }
            },
        );
        let got = left.expect("the mass leaves stick");
        assert!(
            (got - want).abs() < 1e-9,
            "v* = {v_star}: left stick at t = {got}, expected {want}"
        );
    }
}

/// Stick and slip durations of the steady cycle of `x'' = -k x - Fk sgn(y)` on a belt at
/// `v*`, static friction `Fs > Fk`. Derivation: stick ends at `x = Fs/k` (`F = -k x`
/// reaches `-Fs`); the slip is a half-turn of an oscillation of frequency `w = sqrt(k)`
/// about `Fk/k` starting at offset `D = (Fs - Fk)/k` with velocity `v*`, i.e.
/// `u = (R/w) sin(w t + phi)` with `tan phi = w D / v*`; it ends when `v = v*` again, at
/// `w t = 2 pi - 2 phi = pi + 2 atan(v* / (w D))`, at offset `-D`; the stick then carries
/// the mass `2 D` at `v*`.
#[test]
fn linear_oscillator_with_static_above_kinetic_friction_has_the_known_cycle() {
    for (k, fs, fk, v_star) in [
        (1.0, 0.5, 0.3, 0.2),
        (4.0, 0.5, 0.3, 0.2),
        (2.0, 1.0, 0.2, 0.5),
    ] {
        let model = Model {
            a: -k,
            b: 0.0,
            alpha: 0.0,
            beta: 0.0,
            t0: fk,
            omega: 1.0,
            epsilon: 1.0,
        };
        let mut p = Params::new(model, Point { v_star, gamma: 0.0 });
        p.limit = fs;
        let w = f64::sqrt(k);
        let d = (fs - fk) / k;
        let stick = 2.0 * d / v_star;
        let slip = (std::f64::consts::PI + 2.0 * (v_star / (w * d)).atan()) / w;
        // Start where a stick begins.
        let x0 = fk / k - d;
        let mut events = Vec::new();
        let h = 1e-3;
        let mut was_sticking = true;
        run_lane(
            &p,
            x0,
            v_star,
            h,
            (3.5 * (stick + slip) / h) as usize,
            |_, _, _, mode, log| {
                if mode.sticking() != was_sticking {
                    events.push(log.last_event);
                    was_sticking = mode.sticking();
                }
            },
        );
        assert!(events.len() >= 5, "events {events:?}");
        // events: leave, stick, leave, stick, ...
        let mut t_prev = 0.0;
        for (n, &t) in events.iter().enumerate() {
            let (want, what) = if n % 2 == 0 {
                (stick, "stick")
            } else {
                (slip, "slip")
            };
            assert!(
                (t - t_prev - want).abs() < 1e-8,
                "k = {k}: {what} {n} lasted {}, expected {want}",
                t - t_prev
            );
            t_prev = t;
        }
    }
}

#[test]
fn during_stick_the_mass_moves_with_the_belt_exactly_and_the_stick_rule_always_holds() {
    let m = Model::FIG3;
    let p = Params::new(m, STICKING);
    let mut stuck = 0;
    let mut start: Option<(f64, f64)> = None;
    run_lane(&p, 1.0, 0.4, H, 20_000, |t, x, v, mode, _| {
        let y = v - p.point.v_star;
        if mode.sticking() {
            stuck += 1;
            assert_eq!(v, p.point.v_star, "t = {t}: v differs from v* in stick");
            assert_eq!(
                x,
                mode.x_e + p.point.v_star * (t - mode.t_e),
                "x not linear"
            );
            let f = m.applied(x, p.point.gamma, libm::cos(m.omega * t));
            assert!(
                f.abs() <= m.static_limit(),
                "t = {t}: |F| = {} in stick",
                f.abs()
            );
            if let Some((xe, te)) = start {
                if te == mode.t_e {
                    assert_eq!(xe, mode.x_e);
                }
            }
            start = Some((mode.x_e, mode.t_e));
        } else {
            assert!(
                mode.side * y >= 0.0,
                "t = {t}: slip on side {} with y = {y}",
                mode.side
            );
        }
    });
    assert!(stuck > 1000, "the point should stick: {stuck} samples");
}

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

#[test]
fn energy_balance_over_stick_slip_cycles() {
    // E = v^2/2 - a x^2/2 + b x^4/4 changes by the work of forcing and friction; during
    // stick the friction force is the applied force F that it holds.
    let m = Model::FIG3;
    let p = Params::new(m, STICKING);
    let h = 1e-4;
    let steps = (2.0 * std::f64::consts::PI / h) as usize; // two forcing periods
    let (x0, v0) = (1.0, 0.4);
    let power = |t: f64, x: f64, v: f64, mode: &Mode| {
        let c = libm::cos(m.omega * t);
        let friction = if mode.sticking() {
            m.applied(x, p.point.gamma, c)
        } else {
            m.epsilon * m.friction_with(mode.side * m.t0, v - p.point.v_star)
        };
        v * (m.epsilon * p.point.gamma * c - friction)
    };
    // Trapezoid rule; a step with an event has a jump in friction inside it, which costs
    // O(h) in that step only.
    let mut work = 0.0;
    let start = p.start(x0, v0);
    let mut prev = (0.0, x0, v0, power(0.0, x0, v0, &start));
    let mut sticks = 0;
    run_lane(&p, x0, v0, h, steps, |t, x, v, mode, log| {
        let pw = power(t, x, v, mode);
        sticks += log.stick_starts;
        work += 0.5 * (prev.3 + pw) * (t - prev.0);
        prev = (t, x, v, pw);
    });
    let (_, x1, v1, _) = prev;
    let de = m.energy(x1, v1) - m.energy(x0, v0);
    assert!(sticks >= 1, "the cycle should stick");
    assert!(
        (de - work).abs() < 1e-3 * work.abs().max(de.abs()).max(0.1),
        "energy change {de} against work {work}"
    );
}

#[test]
fn chattering_is_gone_at_a_sticking_point() {
    let m = Model::FIG3;
    let p = Params::new(m, STICKING);
    let period = std::f64::consts::PI; // 2 pi / omega
    let steps = (20.0 * period / H) as usize;
    let mut events = 0;
    run_lane(&p, 1.0, 0.4, H, steps, |_, _, _, _, log| {
        events += log.events
    });
    // rk4 mode at the same point: sign changes of y, step by step.
    let (mut x, mut v) = (1.0, 0.4);
    let mut changes = 0;
    let mut y_prev = v - STICKING.v_star;
    for k in 0..steps {
        let t = k as f64 * H;
        let c = [
            libm::cos(m.omega * t),
            libm::cos(m.omega * (t + 0.5 * H)),
            libm::cos(m.omega * (t + H)),
        ];
        (x, v) = rk4_step(&m, BySign, STICKING.v_star, STICKING.gamma, x, v, H, c);
        let y = v - STICKING.v_star;
        changes += u32::from(y * y_prev <= 0.0);
        y_prev = y;
    }
    let per_period = |n: u32| n as f64 / 20.0;
    // One stick per period: it begins and it ends.
    assert!(
        per_period(events) <= 2.0,
        "{} mode changes per forcing period",
        per_period(events)
    );
    // Measured: about 5.4 sign changes per period in rk4 mode here.
    assert!(
        per_period(changes) > 2.0 * per_period(events),
        "rk4 mode: {} sign changes per period, event mode {}",
        per_period(changes),
        per_period(events)
    );
}

#[test]
fn events_are_located_to_the_tolerance() {
    // Every slip-to-stick event lands on y = 0 with the position of a partial step that
    // ends within EVENT_TOL of the root: check that y changes sign across the bracket.
    let m = Model::FIG3;
    let p = Params::new(m, STICKING);
    let mut checked = 0;
    let mut mode = p.start(1.0, 0.4);
    let (mut x, mut v) = (1.0, 0.4);
    for k in 0..20_000 {
        let t = k as f64 * H;
        let before = (mode, x, v);
        let mut log = StepLog::default();
        (x, v) = advance(&p, &mut mode, x, v, t, H, &mut log).unwrap();
        if log.events == 1 && mode.sticking() && !before.0.sticking() {
            let s = before.0.side;
            let e = log.last_event - t;
            let y_at = |tau: f64| {
                let c = [
                    libm::cos(m.omega * t),
                    libm::cos(m.omega * (t + 0.5 * tau)),
                    libm::cos(m.omega * (t + tau)),
                ];
                rk4_step(
                    &m,
                    stickslip::integrate::Fixed(s * m.t0),
                    p.point.v_star,
                    p.point.gamma,
                    before.1,
                    before.2,
                    tau,
                    c,
                )
                .1 - p.point.v_star
            };
            // The contract's tolerance is 1e-12; `e` itself carries the rounding of
            // `(t + e) - t`, well below that.
            const { assert!(EVENT_TOL <= 1e-12) };
            assert!(s * y_at(e + 1e-12) <= 0.0, "the event is before the root");
            assert!(s * y_at(e - 1e-12) > 0.0, "the event is after the root");
            checked += 1;
        }
    }
    assert!(checked > 5, "{checked} events checked");
}

#[test]
fn a_mass_at_rest_is_regular_and_friction_vanishes_at_zero_relative_speed() {
    // The divergence test is a strict `>`: with A = 0 the separation 0 is not above 0.
    // And sgn(0) = 0: a mass at rest on a belt at rest feels no friction, so it stays.
    let m = Model {
        epsilon: 0.0,
        ..Model::FIG3
    };
    let mut p = fig3_problem(300.0, 150.0, Method::Rk4);
    p.model = m;
    p.x0 = 0.0;
    p.v0 = 0.0;
    p.time = TimeGrid::new(H, 30.0, 15.0);
    p.forcing = stickslip::integrate::Forcing::new(m.omega, &p.time);
    let v = classify_point(
        &p,
        Point {
            v_star: 0.5,
            gamma: 0.5,
        },
    );
    assert_eq!((v.class, v.amplitude), (Class::Regular, 0.0));

    assert_eq!(Model::FIG3.friction(0.0), 0.0);
    assert_eq!(Model::FIG3.coulomb(0.0), 0.0);
    // With eps = 1, on a belt at rest: T(0) must be 0 or the mass starts to move.
    for method in [Method::Rk4, Method::Rk4Event] {
        let mut p = p.clone().with_method(method);
        p.model = Model::FIG3;
        let v = classify_point(
            &p,
            Point {
                v_star: 0.0,
                gamma: 0.0,
            },
        );
        assert_eq!(
            (v.class, v.amplitude),
            (Class::Regular, 0.0),
            "{method:?}: a mass at rest on a belt at rest moved"
        );
    }
}

#[test]
fn fig3_points_keep_their_verdicts_with_the_exact_stick_phase() {
    let p = fig3_problem(300.0, 150.0, Method::Rk4Event);
    let chaotic = classify_point(
        &p,
        Point {
            v_star: 0.11,
            gamma: 0.9,
        },
    );
    assert_eq!(chaotic.class, Class::Chaotic);
    let regular = classify_point(&p, STICKING);
    assert_eq!(regular.class, Class::Regular);
    assert!(regular.sticks(), "(50, 30) is a stick-slip cycle");
    assert!(
        regular.stick_episodes >= 40,
        "{} sticks",
        regular.stick_episodes
    );
    // (80, 20) is a regular cycle that never reaches the belt speed.
    let never = classify_point(
        &p,
        Point {
            v_star: 0.88,
            gamma: 0.3,
        },
    );
    assert_eq!(never.class, Class::Regular);
    assert_eq!((never.stick_fraction, never.stick_episodes), (0.0, 0));
    assert!(
        !never.sticks(),
        "a cycle that never sticks is not stick-slip"
    );
}

#[test]
fn the_kernel_agrees_with_an_independent_implementation_of_the_contract() {
    // Every 5th node in v* and 10th in gamma of the Fig. 3 grid (200 points), full length. numerics.md §6: two
    // correct implementations that differ in how they locate events agree on about 99.8%
    // of the verdicts; near domain edges either may flip.
    let p = fig3_problem(300.0, 150.0, Method::Rk4Event);
    let nodes: Vec<(usize, usize)> = (1..=20)
        .flat_map(|i| (1..=10).map(move |j| (5 * i - 2, 10 * j - 2)))
        .collect();
    let results: Vec<_> = nodes
        .par_iter()
        .map(|&(i, j)| {
            let pt = Point {
                v_star: 1.1 * i as f64 / 100.0,
                gamma: 1.5 * j as f64 / 100.0,
            };
            (
                (i, j),
                classify_point(&p, pt),
                event_reference::event_reference_verdict(&p, pt),
            )
        })
        .collect();
    let mut disagree = Vec::new();
    let mut sticking = 0;
    let mut close = 0;
    let mut regular = 0;
    for (node, k, r) in &results {
        sticking += usize::from(r.stick_fraction > 0.0);
        if (k.class == Class::Chaotic) != r.chaotic {
            disagree.push(*node);
            continue;
        }
        if !r.chaotic {
            // Measured: all but one regular point within 4e-10 (amplitude) and 7e-9 (stick
            // fraction); node (23, 88) differs by 1.2e-5 in amplitude.
            let (da, ds) = (
                (k.amplitude - r.amplitude).abs(),
                (k.stick_fraction - r.stick_fraction).abs(),
            );
            regular += 1;
            close += usize::from(da < 1e-8 && ds < 1e-7);
            assert!(
                da < 1e-4 && ds < 1e-4,
                "{node:?}: amplitude {da:e}, stick fraction {ds:e} apart"
            );
        }
    }
    assert!(
        close * 100 >= regular * 99,
        "{close} of {regular} regular points agree to 1e-8"
    );
    assert!(sticking > 50, "{sticking} of 200 points stick");
    assert!(
        disagree.len() <= 2,
        "{} of 200 verdicts differ: {disagree:?}",
        disagree.len()
    );
}

/// Node (30, 30) of Fig. 3 (v* = 0.33, gamma = 0.45) at the start of step 213910, in stick:
/// its parameters, mode, x and time. From x0 = 1, v0 = 0.4; every start tried from x0 = 0.98
/// to 1.05 had met the same bits here (the stick phases had merged them).
fn node_30_30_at_step_213910() -> (Params, Mode, f64, f64) {
    let p = Params::new(
        Model::FIG3,
        Point {
            v_star: 0.33,
            gamma: 0.45,
        },
    );
    let mode = Mode::stick(1.070348046250996, 641.628580570818);
    (p, mode, 1.1038164578810519, 213910.0 * H)
}

/// Node (30, 30) of Fig. 3 leaves a stick 1.9e-9 before the end of step 213910 (t = 641.73),
/// where a partial step that short cannot move `v` off `v_star` in f64. The lane must end
/// that step in slip on the side of the force, and leave `y = 0` in the next: taking the
/// unmoved end as a return to `y = 0` repeated the event 65 times and called the point Zeno.
#[test]
fn a_stick_ending_just_before_the_step_ends_is_no_cascade() {
    let (p, mut mode, x, t) = node_30_30_at_step_213910();
    let (pt, v) = (p.point, p.point.v_star);
    let mut log = StepLog::default();
    let (x, v) = advance(&p, &mut mode, x, v, t, H, &mut log).expect("no cascade");
    assert_eq!((mode.side, v, log.events), (-1.0, pt.v_star, 1), "{mode:?}");
    assert!(log.last_event > t + H - 1e-8 && log.last_event < t + H);
    assert!((log.stick_time - (log.last_event - t)).abs() < 1e-12);
    let mut log = StepLog::default();
    let (_, v) = advance(&p, &mut mode, x, v, t + H, H, &mut log).expect("no cascade");
    assert_eq!((mode.side, log.events), (-1.0, 0), "{mode:?}");
    assert!(v < pt.v_star, "left y = 0 towards side -1: v {v}");
}

/// The tangent over that step: carried through the stick (dv = 0), kept by the leave (the
/// acceleration is continuous there, so the saltation matrix is I) and moved only by the
/// 1.9e-9 of slip left in the step, so it is (1, 0) to within 1e-7.
#[test]
fn the_tangent_over_a_stick_ending_just_before_the_step_ends_moves_only_over_the_rest() {
    let (p, mut mode, x, t) = node_30_30_at_step_213910();
    let mut log = StepLog::default();
    let mut d = (1.0, 0.0);
    advance_tangent(&p, &mut mode, x, p.point.v_star, t, H, &mut log, &mut d).expect("no cascade");
    assert_eq!((mode.side, log.events), (-1.0, 1), "{mode:?}");
    assert!(
        (d.0 - 1.0).abs() < 1e-7 && d.1.abs() < 1e-7,
        "tangent {d:?} after a slip of {:e}",
        t + H - log.last_event
    );
}

/// The same point classified to t = 700: regular, with what the independent implementation
/// of numerics.md §6 measures, whether alpha leaves the neighbour undecided or (below
/// delta_rel) has it diverge at the first observed sample.
#[test]
fn a_point_that_leaves_a_stick_at_the_end_of_a_step_keeps_its_verdict() {
    use stickslip::classify::{Problem, Wandering};
    let pt = Point {
        v_star: 0.33,
        gamma: 0.45,
    };
    for alpha in [1.0 / 3.0, 0.001] {
        let p = Problem::new(
            Model::FIG3,
            TimeGrid::new(0.003, 700.0, 150.0),
            Wandering {
                alpha,
                delta_rel: 0.005,
            },
            1.0,
            0.4,
        )
        .with_method(Method::Rk4Event);
        let v = classify_point(&p, pt);
        let r = event_reference::event_reference_verdict(&p, pt);
        let expected = if r.chaotic {
            Class::Chaotic
        } else {
            Class::Regular
        };
        assert_eq!(v.class, expected, "alpha {alpha}");
        assert!((v.amplitude - r.amplitude).abs() < 1e-8, "alpha {alpha}");
        assert!(
            (v.stick_fraction - r.stick_fraction).abs() < 1e-7,
            "alpha {alpha}"
        );
        assert!(v.stick_fraction > 0.0 && v.stick_episodes > 0);
    }
}

/// A static limit below kinetic friction (`limit < |F| < eps T0`) has no motion at `y = 0`:
/// the rule says slip towards F, and the friction of that side drives the mass straight
/// back. The guard ends the step as a cascade instead of looping.
#[test]
fn static_friction_below_kinetic_chatters_into_the_guard() {
    let pt = Point {
        v_star: 0.2,
        gamma: 0.0,
    };
    let mut p = Params::new(Model::FIG3, pt);
    p.limit = 0.5 * Model::FIG3.static_limit();
    // F = x - x^3 = 0.2 lies between the limit 0.15 and kinetic friction 0.3.
    let x0 = 0.2085;
    let f = x0 - x0 * x0 * x0;
    assert!(f > p.limit && f < Model::FIG3.static_limit(), "F {f}");
    let mut mode = p.start(x0, pt.v_star);
    assert_eq!(mode.side, 1.0);
    let mut log = StepLog::default();
    let r = advance(&p, &mut mode, x0, pt.v_star, 0.0, H, &mut log);
    assert_eq!(r, Err(Zeno));
    assert!(log.events > MAX_EVENTS_PER_STEP);
}

/// Where the regula falsi point of `locate` rounds onto an end of its bracket, because `g`
/// there is tiny against `g` at the other end, the step bisects instead; otherwise the
/// bracket stops shrinking (the Illinois halving needs about 940 steps to move it) and the
/// search returns the far end. A step function puts its root at 0.3 either way round.
#[test]
fn locate_bisects_where_the_secant_point_rounds_onto_an_end_of_the_bracket() {
    let root = 0.3;
    for (above, below) in [(1.0, -1e-300), (1e-300, -1.0)] {
        let g = |tau: f64| if tau < root { above } else { below };
        let e = locate(0.0, above, 1.0, below, g);
        assert!(
            (root..=root + EVENT_TOL).contains(&e),
            "g = {above} then {below}: root at {e}, not 0.3"
        );
    }
}

/// The guard counts "more than 64 events in one step" (numerics §6). With no friction and
/// a spring `x'' = -x`, each partial RK4 step from a turning point `(X, 0)` has
/// `v = -X (tau - tau^3 / 6)`, so `v = v* = 0` again at `tau = sqrt 6` exactly, where
/// `x = -X / 2`: one slip-slip crossing every `sqrt 6`. A step of 64.5 of them holds 64
/// events and is integrated; one of 65.5 is a cascade.
#[test]
fn a_step_of_64_events_is_integrated_and_one_of_65_is_a_cascade() {
    let model = Model {
        a: -1.0,
        b: 0.0,
        alpha: 0.0,
        beta: 0.0,
        t0: 0.0,
        omega: 1.0,
        epsilon: 1.0,
    };
    let p = Params::new(
        model,
        Point {
            v_star: 0.0,
            gamma: 0.0,
        },
    );
    let apart = 6f64.sqrt();
    let run = |events: f64| {
        let mut mode = p.start(1.0, 0.0);
        let mut log = StepLog::default();
        let r = advance(
            &p,
            &mut mode,
            1.0,
            0.0,
            0.0,
            (events + 0.5) * apart,
            &mut log,
        );
        (r, log)
    };
    let (r, log) = run(64.0);
    let (x, v) = r.expect("64 events are not a cascade");
    assert_eq!(log.events, MAX_EVENTS_PER_STEP);
    assert!((log.last_event - 64.0 * apart).abs() < 1e-9, "{log:?}");
    // 2^-64 after the 64 halvings, then the half interval: 1 - 1.5 / 2 + 1.5^2 / 24.
    let want = 0.34375 * 0.5f64.powi(64);
    assert!((x - want).abs() < 1e-9 * want && v < 0.0, "({x:e}, {v:e})");
    let (r, log) = run(65.0);
    assert_eq!((r, log.events), (Err(Zeno), MAX_EVENTS_PER_STEP + 1));
}

/// The same cascade under the lane kernel and the classifier: with a step of 65.5 crossings
/// the point is `zeno`, and one of 64.5 is not.
#[test]
fn a_point_whose_step_holds_65_events_is_classified_zeno() {
    use stickslip::classify::{Problem, Wandering};
    let model = Model {
        a: -1.0,
        b: 0.0,
        alpha: 0.0,
        beta: 0.0,
        t0: 0.0,
        omega: 1.0,
        epsilon: 1.0,
    };
    let pt = Point {
        v_star: 0.0,
        gamma: 0.0,
    };
    let class = |events: f64| {
        let h = (events + 0.5) * 6f64.sqrt();
        let p = Problem::new(
            model,
            TimeGrid::new(h, 4.0 * h, 2.0 * h),
            Wandering {
                alpha: 1.0 / 3.0,
                delta_rel: 0.005,
            },
            1.0,
            0.0,
        )
        .with_method(Method::Rk4Event);
        classify_point(&p, pt).class
    };
    assert_eq!(class(65.0), Class::Zeno);
    assert_ne!(class(64.0), Class::Zeno);
}

/// A stick ends at the first point past its start with `|F|` above the limit (numerics §6),
/// not at a point where `|F|` only equals it. Two sticks that begin where `F` is at the limit,
/// on a spring that then pushes `F` up (`F = x + gamma cos t`, `x = v* t`): they leave within
/// [`EVENT_TOL`] after the start, not at it, towards `F`. With limit 0 (T0 = 0) the force at
/// the start is 0 and gives no side; only a point past it does.
#[test]
fn a_stick_begun_at_the_limit_leaves_after_its_start_towards_the_force_that_follows() {
    for (t0, gamma) in [(0.5, 0.5), (0.0, 0.0)] {
        let model = Model {
            a: 1.0,
            b: 0.0,
            alpha: 0.0,
            beta: 0.0,
            t0,
            omega: 1.0,
            epsilon: 1.0,
        };
        let p = Params::new(
            model,
            Point {
                v_star: 0.25,
                gamma,
            },
        );
        let mut mode = Mode::stick(0.0, 0.0);
        let mut log = StepLog::default();
        advance(&p, &mut mode, 0.0, 0.25, 0.0, 1.0, &mut log).unwrap();
        assert_eq!((mode.side, log.events), (1.0, 1), "limit {t0}: {mode:?}");
        assert!(
            log.last_event > 0.0 && log.last_event <= EVENT_TOL,
            "limit {t0}: left at {:e}",
            log.last_event
        );
        assert_eq!(log.stick_time, log.last_event, "limit {t0}");
    }
}

/// Where `|F|` stays exactly at the limit for a while (`g = |F| - limit = 0`), the lane is
/// still stuck: `locate_up` returns the first point where `g > 0`, and `locate` alone would
/// stop at the first point of the search with `g = 0`.
#[test]
fn a_force_resting_on_the_limit_does_not_end_the_stick() {
    let edge = 0.3;
    let g = |tau: f64| if tau < edge { 0.0 } else { 1.0 };
    for (lo, hi) in [(0.0, 1.0), (0.1, 0.35)] {
        let e = locate_up(lo, g(lo), hi, g(hi), g);
        assert!(
            (edge..=edge + EVENT_TOL).contains(&e) && g(e) > 0.0,
            "[{lo}, {hi}]: left at {e}, not at 0.3"
        );
    }
    assert_eq!(
        locate_up(0.5, g(0.5), 1.0, g(1.0), g),
        0.5,
        "g > 0 at the start"
    );
}

/// The stick rule at its edge (numerics §6: stick while `|F| <= eps T0`). With no spring, F is
/// the forcing `gamma cos t`, so `|F|` touches the limit 0.5 exactly at t = 0 when gamma = 0.5:
/// a stick whose step has that instant at its middle or at its end goes on. With gamma = 1 the
/// stick that began at t = pi/2 - 0.3 ends where F = -0.5 (t = 2 pi / 3), towards F: slip on
/// side -1, one event in the step. (At the step's start reflected, t - e, F is +0.90.)
#[test]
fn a_stick_holds_while_the_force_touches_the_limit_and_leaves_towards_the_force() {
    let model = Model {
        a: 0.0,
        b: 0.0,
        alpha: 0.0,
        beta: 0.0,
        t0: 0.5,
        omega: 1.0,
        epsilon: 1.0,
    };
    let touching = Params::new(
        model,
        Point {
            v_star: 0.25,
            gamma: 0.5,
        },
    );
    for (t, at) in [(-0.5, "middle"), (-1.0, "end")] {
        let mut mode = Mode::stick(0.0, t);
        let mut log = StepLog::default();
        let (x, v) = advance(&touching, &mut mode, 0.0, 0.25, t, 1.0, &mut log).unwrap();
        assert!(
            mode.sticking() && log.events == 0,
            "|F| = eps T0 at the step's {at}: left the stick ({mode:?}, {log:?})"
        );
        assert_eq!((x, v, log.stick_time), (0.25, 0.25, 1.0), "at the {at}");
    }
    let leaving = Params::new(
        model,
        Point {
            v_star: 0.25,
            gamma: 1.0,
        },
    );
    let t = std::f64::consts::FRAC_PI_2 - 0.3;
    let mut mode = Mode::stick(0.0, t);
    let mut log = StepLog::default();
    advance(&leaving, &mut mode, 0.0, 0.25, t, 1.0, &mut log).unwrap();
    let want = 2.0 * std::f64::consts::FRAC_PI_3;
    assert_eq!((mode.side, log.events), (-1.0, 1), "{mode:?}, {log:?}");
    assert!(
        (log.last_event - want).abs() < 1e-9,
        "left at {}, not {want}",
        log.last_event
    );
}

/// A slip step that ends with `v` exactly `v*` has reached `y = 0` at its end: one event
/// there, and the rule at zero picks the next mode. Friction is off (eps = 0), so the belt
/// speed can be put on the velocity the step ends with without changing the step; each
/// start then slips against its spring's pull, on side +1 and on side -1.
#[test]
fn a_slip_step_ending_exactly_on_the_belt_speed_is_an_event_at_its_end() {
    let m = Model {
        epsilon: 0.0,
        ..Model::FIG3
    };
    for x0 in [-0.5, 0.5] {
        let c = [1.0, libm::cos(m.omega * 0.5 * H), libm::cos(m.omega * H)];
        let v_end = rk4_step(
            &m,
            stickslip::integrate::Fixed(0.0),
            0.0,
            0.0,
            x0,
            1.0,
            H,
            c,
        )
        .1;
        let p = Params::new(
            m,
            Point {
                v_star: v_end,
                gamma: 0.0,
            },
        );
        let mut mode = p.start(x0, 1.0);
        let side = mode.side;
        assert_eq!(side, if x0 < 0.0 { 1.0 } else { -1.0 });
        let mut log = StepLog::default();
        let (_, v) = advance(&p, &mut mode, x0, 1.0, 0.0, H, &mut log).unwrap();
        assert_eq!(v, v_end);
        assert_eq!(
            (log.events, log.last_event, mode.side),
            (1, H, -side),
            "x0 = {x0}: {log:?}, {mode:?}"
        );
    }
}

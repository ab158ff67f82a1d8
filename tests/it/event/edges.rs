//! The exact ties and the guard of numerics.md §6: forces that touch or rest on the limit,
//! a slip step ending exactly on the belt speed, a stick left just before a step ends, the
//! secant point rounding onto a bracket's end, and the count of 64 events in a step.

use super::H;
use crate::common::event_reference;
use stickslip::classify::{classify_point, Class};
use stickslip::integrate::event::{
    advance, advance_tangent, locate, locate_up, Mode, Params, StepLog, Zeno, EVENT_TOL,
    MAX_EVENTS_PER_STEP,
};
use stickslip::integrate::{rk4_step, Method, TimeGrid};
use stickslip::model::{Model, Point};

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

/// `x'' = -x`: no friction, no forcing, the belt at rest.
fn crossing_every_sqrt_6() -> (Model, Point) {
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
    (model, pt)
}

/// The guard counts "more than 64 events in one step" (numerics §6). With no friction and
/// a spring `x'' = -x`, each partial RK4 step from a turning point `(X, 0)` has
/// `v = -X (tau - tau^3 / 6)`, so `v = v* = 0` again at `tau = sqrt 6` exactly, where
/// `x = -X / 2`: one slip-slip crossing every `sqrt 6`. A step of 64.5 of them holds 64
/// events and is integrated; one of 65.5 is a cascade.
#[test]
fn a_step_of_64_events_is_integrated_and_one_of_65_is_a_cascade() {
    let (model, pt) = crossing_every_sqrt_6();
    let p = Params::new(model, pt);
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
    let (model, pt) = crossing_every_sqrt_6();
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

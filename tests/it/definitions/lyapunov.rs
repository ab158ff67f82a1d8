//! The Lyapunov exponent: the renormalisation interval, the averaging window, the tangent's
//! start, and Benettin's two-trajectory estimate, each against the method written out.

use crate::common::fig3_problem;
use stickslip::classify::Problem;
use stickslip::indicators::lyapunov;
use stickslip::integrate::event::{advance_tangent, Params, StepLog};
use stickslip::integrate::{rk4_step_tangent, BySign};
use stickslip::integrate::{Method, TimeGrid};
use stickslip::model::Point;

/// Whether sample `j` is a renormalisation point: the window's first sample, every
/// `stride` samples after it, and its last.
fn renormalises(tg: &TimeGrid, stride: usize, j: usize) -> bool {
    j == tg.k_transient
        || j == tg.n_steps
        || (j > tg.k_transient && (j - tg.k_transient).is_multiple_of(stride))
}

/// The exponent written out for a one-step map `step(k, state, tangent)`: the tangent `d`
/// renormalised at [`renormalises`] points, the logarithms of the growth summed over the
/// intervals inside the window, divided by its length.
fn exponent_written_out(
    p: &Problem,
    every: f64,
    mut d: (f64, f64),
    mut step: impl FnMut(usize, (f64, f64), &mut (f64, f64)) -> (f64, f64),
) -> f64 {
    let tg = &p.time;
    let stride = (every / tg.h).round() as usize;
    let mut s = (p.x0, p.v0);
    let mut sum = 0.0;
    for k in 0..tg.n_steps {
        s = step(k, s, &mut d);
        let j = k + 1;
        if renormalises(tg, stride, j) {
            let norm = d.0.hypot(d.1);
            if j > tg.k_transient {
                sum += norm.ln();
            }
            d = (d.0 / norm, d.1 / norm);
        }
    }
    sum / ((tg.n_steps - tg.k_transient) as f64 * tg.h)
}

/// The paper-mode exponent written out, from the diagonal.
fn exponent_plain(p: &Problem, pt: Point, every: f64) -> f64 {
    let diagonal = (
        std::f64::consts::FRAC_1_SQRT_2,
        std::f64::consts::FRAC_1_SQRT_2,
    );
    exponent_written_out(p, every, diagonal, |k, s, d| {
        let (s, t) = rk4_step_tangent(
            &p.model,
            BySign,
            pt.v_star,
            pt.gamma,
            s,
            *d,
            p.time.h,
            p.forcing.stage(k),
        );
        *d = t;
        s
    })
}

#[test]
fn the_exponent_renormalises_every_interval_and_averages_over_the_window_only() {
    // Mutants: renormalising off the interval, counting the transient, another divisor, and
    // (with no transient, where the first interval counts) another starting tangent.
    for (p, pt, every) in [
        (
            Point {
                v_star: 0.11,
                gamma: 0.9,
            },
            1.0,
        ),
        (
            Point {
                v_star: 0.11,
                gamma: 0.9,
            },
            0.5,
        ),
        (
            Point {
                v_star: 0.88,
                gamma: 0.3,
            },
            2.0,
        ),
        (
            Point {
                v_star: 0.11,
                gamma: 0.9,
            },
            1.0,
        ),
    ]
    .into_iter()
    .zip([30.0, 30.0, 30.0, 0.0])
    .map(|((pt, every), t_transient)| (fig3_problem(60.0, t_transient, Method::Rk4), pt, every))
    {
        let ours = lyapunov::variational(&p, pt, every).expect("bounded");
        let plain = exponent_plain(&p, pt, every);
        assert!(
            (ours - plain).abs() < 1e-12,
            "{pt:?} every {every}: {ours} against {plain}"
        );
    }
    // The window matters: the same point over another window gives another exponent.
    let pt = Point {
        v_star: 0.11,
        gamma: 0.9,
    };
    let a = lyapunov::variational(&fig3_problem(60.0, 30.0, Method::Rk4), pt, 1.0).unwrap();
    let b = lyapunov::variational(&fig3_problem(60.0, 20.0, Method::Rk4), pt, 1.0).unwrap();
    assert!((a - b).abs() > 1e-3, "{a} against {b}");
}

/// The exponent under `rk4-event` written out with `advance_tangent`, from the tangent `d`.
fn exponent_plain_event(p: &Problem, pt: Point, every: f64, d: (f64, f64)) -> f64 {
    let params = Params::new(p.model, pt);
    let mut mode = params.start(p.x0, p.v0);
    exponent_written_out(p, every, d, |k, (x, v), d| {
        let mut log = StepLog::default();
        advance_tangent(&params, &mut mode, x, v, p.time.t(k), p.time.h, &mut log, d)
            .expect("no cascade")
    })
}

/// A start that `rk4-event` puts in stick (v0 = v*, |F| <= eps T0) begins its tangent along
/// x, since dv is 0 in stick; every other start, and every start under `rk4` (which never
/// sticks), along the diagonal. With no transient the first interval counts, so the
/// starting tangent shows in the exponent.
#[test]
fn a_start_in_stick_begins_its_tangent_along_x_under_rk4_event_only() {
    let diagonal = (
        std::f64::consts::FRAC_1_SQRT_2,
        std::f64::consts::FRAC_1_SQRT_2,
    );
    // x0 = 1, v0 = 0.4: F = eps gamma = 0.15 at the start, within eps T0 = 0.3.
    let sticking = Point {
        v_star: 0.4,
        gamma: 0.15,
    };
    let slipping = Point {
        v_star: 0.11,
        gamma: 0.9,
    };
    let event = fig3_problem(60.0, 0.0, Method::Rk4Event);
    assert!(Params::new(event.model, sticking)
        .start(event.x0, event.v0)
        .sticking());
    for (pt, d) in [(sticking, (1.0, 0.0)), (slipping, diagonal)] {
        let ours = lyapunov::variational(&event, pt, 1.0).expect("bounded");
        let plain = exponent_plain_event(&event, pt, 1.0, d);
        let other = exponent_plain_event(&event, pt, 1.0, (d.1, d.0 + d.1));
        assert!(
            (ours - plain).abs() < 1e-12,
            "{pt:?}: {ours} against {plain}"
        );
        assert!((ours - other).abs() > 1e-6, "{pt:?}: the start shows");
    }
    let rk4 = fig3_problem(60.0, 0.0, Method::Rk4);
    let ours = lyapunov::variational(&rk4, sticking, 1.0).expect("bounded");
    let plain = exponent_plain(&rk4, sticking, 1.0);
    assert!((ours - plain).abs() < 1e-12, "rk4: {ours} against {plain}");
}

/// The transient is not renormalised, so over a long one the tangent of a chaotic point
/// overflows (e^(0.45 t) passes f64::MAX near t = 1580, and is NaN by t = 2000) and that of a
/// strongly contracting regular point sinks to the smallest subnormal (e^(-0.7 t), near
/// t = 1060, where rounding keeps it). Either way the window starts from a unit tangent and
/// measures the exponent of the window alone; dividing by a NaN norm gave -715 here.
#[test]
fn a_tangent_that_overflows_or_sinks_in_the_transient_starts_the_window_afresh() {
    let p = fig3_problem(2100.0, 2000.0, Method::Rk4);
    for (pt, lo, hi) in [
        (
            Point {
                v_star: 0.11,
                gamma: 0.9,
            },
            0.1,
            1.0,
        ),
        (
            Point {
                v_star: 1.1,
                gamma: 1.5,
            },
            -1.0,
            -0.3,
        ),
    ] {
        let l = lyapunov::variational(&p, pt, 1.0).expect("bounded");
        assert!(l > lo && l < hi, "{pt:?}: exponent {l}");
    }
}

/// Benettin's estimate written out: the neighbour starts `d0` away in x, and at the window's
/// first sample, every `every` time units after it and at its last sample it is put back at
/// `d0` along the separation (or in x, when the two have merged in f64); the logarithms of
/// the growth inside the window are averaged. A pair merged inside the window has no growth
/// to measure, so no estimate.
fn two_trajectory_plain(p: &Problem, pt: Point, d0: f64, every: f64) -> Option<f64> {
    let tg = &p.time;
    let stride = (every / tg.h).round() as usize;
    let step = |(x, v): (f64, f64), k: usize| {
        stickslip::integrate::rk4_step(
            &p.model,
            BySign,
            pt.v_star,
            pt.gamma,
            x,
            v,
            tg.h,
            p.forcing.stage(k),
        )
    };
    let (mut a, mut b) = ((p.x0, p.v0), (p.x0 + d0, p.v0));
    let mut sum = 0.0;
    for k in 0..tg.n_steps {
        (a, b) = (step(a, k), step(b, k));
        let j = k + 1;
        if renormalises(tg, stride, j) {
            let (dx, dv) = (b.0 - a.0, b.1 - a.1);
            let dist = dx.hypot(dv);
            if j > tg.k_transient {
                if dist == 0.0 {
                    return None;
                }
                sum += (dist / d0).ln();
            }
            b = if dist > 0.0 {
                (a.0 + dx * (d0 / dist), a.1 + dv * (d0 / dist))
            } else {
                (a.0 + d0, a.1)
            };
        }
    }
    Some(sum / ((tg.n_steps - tg.k_transient) as f64 * tg.h))
}

/// The two-trajectory estimate is Benettin's method as written out above: where the
/// neighbour starts, where it is renormalised and how the separation is measured. With no
/// transient the first interval counts, so the starting offset shows too.
#[test]
fn the_two_trajectory_estimate_starts_d0_away_and_renormalises_every_interval() {
    for (pt, t_transient, d0, every) in [
        (
            Point {
                v_star: 0.11,
                gamma: 0.9,
            },
            0.0,
            1e-8,
            1.0,
        ),
        (
            Point {
                v_star: 0.11,
                gamma: 0.9,
            },
            30.0,
            1e-6,
            0.5,
        ),
        (
            Point {
                v_star: 0.88,
                gamma: 0.3,
            },
            0.0,
            1e-8,
            2.0,
        ),
    ] {
        let p = fig3_problem(60.0, t_transient, Method::Rk4);
        let ours = lyapunov::two_trajectory(&p, pt, d0, every).expect("bounded");
        let plain = two_trajectory_plain(&p, pt, d0, every).expect("never merged");
        assert!(
            (ours - plain).abs() < 1e-12,
            "{pt:?} from t {t_transient}, d0 {d0}, every {every}: {ours} against {plain}"
        );
    }
    // A strongly contracting point (exponent -0.7) over 40 time units: the pair merges in
    // f64 (1e-8 e^-28 is far below an ulp of x), so that interval's growth cannot be
    // measured and there is no estimate. Over 20-unit intervals (1e-8 e^-14) it can.
    let pt = Point {
        v_star: 1.1,
        gamma: 1.5,
    };
    let p = fig3_problem(60.0, 0.0, Method::Rk4);
    assert_eq!(two_trajectory_plain(&p, pt, 1e-8, 40.0), None);
    assert_eq!(lyapunov::two_trajectory(&p, pt, 1e-8, 40.0), None);
    let ours = lyapunov::two_trajectory(&p, pt, 1e-8, 20.0).expect("bounded");
    let plain = two_trajectory_plain(&p, pt, 1e-8, 20.0).expect("never merged");
    assert!((ours - plain).abs() < 1e-12, "{ours} against {plain}");
    assert!(ours < -0.3 && ours > -1.0, "{ours}");
    // Merged in the transient (to t = 40), where no growth counts, the pair is put back d0
    // away in x, and the window's one interval (20 units) measures a growth.
    let p = fig3_problem(60.0, 40.0, Method::Rk4);
    let ours = lyapunov::two_trajectory(&p, pt, 1e-8, 40.0).expect("bounded");
    let plain = two_trajectory_plain(&p, pt, 1e-8, 40.0).expect("not merged in the window");
    assert!((ours - plain).abs() < 1e-12, "{ours} against {plain}");
}

/// A tangent that overflows within one renormalisation interval inside the window is NaN
/// by its end: its growth cannot be measured in f64, so there is no exponent. At (0.11, 0.9)
/// with one interval of 2000 time units (e^(0.45 t) passes f64::MAX near t = 1580) the floor
/// this replaced gave ln(MIN_POSITIVE) / 2000 = -0.354.
#[test]
fn a_tangent_that_overflows_inside_the_window_leaves_no_exponent() {
    let pt = Point {
        v_star: 0.11,
        gamma: 0.9,
    };
    let p = fig3_problem(2000.0, 0.0, Method::Rk4);
    assert_eq!(lyapunov::variational(&p, pt, 2000.0), None);
    assert_eq!(lyapunov::variational_batch(&p, &[pt], 2000.0), vec![None]);
    // Renormalised every time unit it is measured.
    let l = lyapunov::variational(&p, pt, 1.0).expect("bounded");
    assert!(l > 0.1, "{l}");
}

/// A neighbour that leaves every bound while its reference stays bounded leaves no
/// two-trajectory estimate. With a softening friction (beta = -0.03) the wandering test's
/// neighbour of (0.0385, 0.8025), 0.005 amplitudes away, runs away; so does this
/// estimate's, started there and renormalised only at the window's ends.
#[test]
fn a_neighbour_that_leaves_every_bound_leaves_no_two_trajectory_estimate() {
    use stickslip::classify::{classify_point, Class, Wandering};
    let pt = Point {
        v_star: 0.0385,
        gamma: 0.8025,
    };
    let base = fig3_problem(60.0, 30.0, Method::Rk4);
    let p = Problem {
        model: stickslip::model::Model {
            beta: -0.03,
            ..base.model
        },
        ..base
    };
    let reference = classify_point(
        &Problem {
            wandering: Wandering {
                alpha: 1.0 / 3.0,
                delta_rel: 0.0,
            },
            ..p.clone()
        },
        pt,
    );
    assert_ne!(reference.class, Class::Unbounded);
    assert_eq!(classify_point(&p, pt).class, Class::Unbounded);
    let d0 = 0.005 * reference.amplitude;
    assert_eq!(lyapunov::two_trajectory(&p, pt, d0, 30.0), None);
}

fn assert_no_exponent(p: &Problem, pt: Point) {
    let what = p.method;
    assert_eq!(lyapunov::variational(p, pt, 1.0), None, "{what:?}");
    assert_eq!(
        lyapunov::variational_batch(p, &[pt], 1.0),
        vec![None],
        "{what:?}"
    );
}

/// An exponent over a window of no length (a transient to t_N, which the library allows and
/// a manifest does not) is no exponent: `None`, not 0/0.
#[test]
fn an_exponent_over_a_window_of_no_length_is_none() {
    let pt = Point {
        v_star: 0.11,
        gamma: 0.9,
    };
    for method in [Method::Rk4, Method::Rk4Event] {
        let p = fig3_problem(3.0, 3.0, method);
        assert_eq!(p.time.k_transient, p.time.n_steps);
        assert_no_exponent(&p, pt);
    }
    let p = fig3_problem(3.0, 3.0, Method::Rk4);
    assert_eq!(lyapunov::two_trajectory(&p, pt, 1e-8, 1.0), None);
}

/// A point whose trajectory leaves every bound has no exponent, by either estimate. With a
/// softening friction (beta < 0), (0.011, 0.7275) runs away within 60 time units.
#[test]
fn a_trajectory_that_leaves_every_bound_has_no_exponent() {
    use stickslip::classify::{classify_point, Class};
    let pt = Point {
        v_star: 0.011,
        gamma: 0.7275,
    };
    for method in [Method::Rk4, Method::Rk4Event] {
        let p = fig3_problem(60.0, 30.0, method);
        let p = Problem {
            model: stickslip::model::Model {
                beta: -0.03,
                ..p.model
            },
            ..p
        };
        assert_eq!(classify_point(&p, pt).class, Class::Unbounded, "{method:?}");
        assert_no_exponent(&p, pt);
        if method == Method::Rk4 {
            assert_eq!(lyapunov::two_trajectory(&p, pt, 1e-8, 1.0), None);
        }
    }
}

/// The bound holds for each coordinate alone: one step from a start with v past the bound
/// gives no exponent, though x stays far inside it (about 6000 after the step). Without
/// friction the step stays finite, so the bound alone decides.
#[test]
fn a_velocity_past_the_bound_alone_gives_no_exponent() {
    let pt = Point {
        v_star: 0.11,
        gamma: 0.9,
    };
    let h = 3e-3;
    for method in [Method::Rk4, Method::Rk4Event] {
        let frictionless = stickslip::model::Model {
            t0: 0.0,
            alpha: 0.0,
            beta: 0.0,
            ..stickslip::model::Model::FIG3
        };
        let p = Problem::new(
            frictionless,
            stickslip::integrate::TimeGrid::new(h, h, 0.0),
            fig3_problem(3.0, 1.5, method).wandering,
            1.0,
            2e6,
        )
        .with_method(method);
        assert_eq!(p.time.n_steps, 1);
        assert_no_exponent(&p, pt);
    }
}

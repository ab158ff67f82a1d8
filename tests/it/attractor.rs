//! The period of a point's attractor: the reading rule on made-up sections, and known
//! answers on Fig. 3 and on the orbit diagram along gamma at v* = 0.11.

use crate::common::*;
use stickslip::attractor::{period, PeriodRule};
use stickslip::classify::classify_point;
use stickslip::integrate::Method;
use stickslip::model::Point;

const RULE: PeriodRule = PeriodRule {
    p_max: 8,
    tolerance: 1e-2,
};

/// A section of `n` points repeating `cycle`, with `jitter` (a fraction of the scale 1)
/// added in a fixed pattern.
fn section(cycle: &[(f64, f64)], n: usize, jitter: f64) -> (Vec<f64>, Vec<f64>) {
    (0..n)
        .map(|i| {
            let (x, v) = cycle[i % cycle.len()];
            let e = jitter * [0.3, -0.45, 0.1, 0.45, -0.2][i % 5];
            (x + e, v - e)
        })
        .unzip()
}

#[test]
fn the_period_is_the_smallest_repeat_of_the_sections_second_half() {
    let three = [(0.1, 0.5), (0.7, -0.2), (-0.4, 0.3)];
    let (x, v) = section(&three, 48, 0.0);
    assert_eq!(period(&x, &v, 1.0, &RULE), 3);
    // Jitter within the tolerance keeps it; jitter above it does not.
    let (x, v) = section(&three, 48, 0.009);
    assert_eq!(period(&x, &v, 1.0, &RULE), 3);
    let (x, v) = section(&three, 48, 0.03);
    assert_eq!(period(&x, &v, 1.0, &RULE), 0);
    // ... and the tolerance is relative to the amplitude.
    assert_eq!(period(&x, &v, 4.0, &RULE), 3);
    // A fixed point is period 1, not 2 or 3.
    let (x, v) = section(&[(0.2, 0.1)], 48, 0.0);
    assert_eq!(period(&x, &v, 1.0, &RULE), 1);
    // A transient in the first half does not count.
    let (mut x, v) = section(&three, 48, 0.0);
    for xi in x.iter_mut().take(23) {
        *xi += 0.5;
    }
    assert_eq!(period(&x, &v, 1.0, &RULE), 3);
    // Longer than p_max, or too few points to see two repeats: aperiodic.
    let nine: Vec<(f64, f64)> = (0..9).map(|k| (k as f64 * 0.1, 0.0)).collect();
    let (x, v) = section(&nine, 48, 0.0);
    assert_eq!(period(&x, &v, 1.0, &RULE), 0);
    assert_eq!(
        period(&x, &v, 1.0, &PeriodRule { p_max: 9, ..RULE }),
        9,
        "48 points hold two repeats of 9 in their second half"
    );
    let (x, v) = section(&three, 10, 0.0);
    assert_eq!(
        period(&x, &v, 1.0, &RULE),
        0,
        "5 points cannot show 3 twice"
    );
    let (mut x, v) = section(&three, 48, 0.0);
    x[40] = f64::NAN;
    assert_eq!(period(&x, &v, 1.0, &RULE), 0);
}

#[test]
fn fig3_points_have_their_known_periods() {
    let p = fig3_problem(300.0, 150.0, Method::Rk4);
    let at = |i: usize, j: usize| {
        classify_point(
            &p,
            Point {
                v_star: 1.1 * i as f64 / 100.0,
                gamma: 1.5 * j as f64 / 100.0,
            },
        )
        .period
    };
    // A one-point section: (80, 20) and (50, 30); chaotic and aperiodic: (10, 60).
    assert_eq!(at(80, 20), 1);
    assert_eq!(at(50, 30), 1);
    assert_eq!(at(10, 60), 0);
    // The orbit diagram along gamma at v* = 0.11 (Fig. 3's column 10) has a period-2
    // window near gamma = 0.25 and a period-3 one above gamma = 1.22.
    let col = |gamma: f64| {
        classify_point(
            &p,
            Point {
                v_star: 0.11,
                gamma,
            },
        )
        .period
    };
    assert_eq!(col(0.255), 2);
    assert_eq!(col(1.35), 3);
    // With the exact stick phase, the slip-slip "chaotic" point (12, 50) is a period-1
    // cycle: its sensitivity is the neighbour's, not chaos of the reference.
    let e = classify_point(
        &fig3_problem(300.0, 150.0, Method::Rk4Event),
        Point {
            v_star: 0.132,
            gamma: 0.75,
        },
    );
    assert_eq!((e.class.as_str(), e.period), ("chaotic", 1));
}

#[test]
fn bad_period_settings_are_named() {
    let d = Dir::new();
    let base = small_manifest(2, 2, 30.0);
    for (set, field) in [
        (r#""p_max": 0"#, "period.p_max"),
        (r#""p_max": 65"#, "period.p_max"),
        (r#""tolerance": 0.0"#, "period.tolerance"),
        (r#""tolerance": 0.7"#, "period.tolerance"),
    ] {
        let text = base.replacen(
            "\"record\"",
            &format!("\"period\": {{ {set} }},\n  \"record\""),
            1,
        );
        d.write("m.json", &text);
        let o = d.run(&["run", "m.json"]);
        assert_eq!(o.status.code(), Some(2), "{set}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains("m.json") && e.contains(field), "{set}: {e}");
        assert!(!d.path().join("results").exists(), "{set}: nothing written");
    }
}

/// The manifest's period rule is the one the classifier reads: the period-3 window at
/// v* = 0.11, gamma = 1.35 is aperiodic with p_max = 2.
#[test]
fn the_manifests_period_rule_reaches_the_classifier() {
    let d = Dir::new();
    let text = small_manifest(2, 2, 30.0).replacen(
        "\"record\"",
        "\"period\": { \"p_max\": 2, \"tolerance\": 0.02 },\n  \"record\"",
        1,
    );
    let path = d.write("m.json", &text);
    let m = stickslip::manifest::Manifest::load(&path).unwrap();
    let rule = m.config.problem().period;
    assert_eq!((rule.p_max, rule.tolerance), (2, 0.02));
    let p3 = Point {
        v_star: 0.11,
        gamma: 1.35,
    };
    let p = fig3_problem(300.0, 150.0, Method::Rk4);
    assert_eq!(classify_point(&p, p3).period, 3);
    let short = p.with_period(PeriodRule { p_max: 2, ..RULE });
    assert_eq!(classify_point(&short, p3).period, 0);
}

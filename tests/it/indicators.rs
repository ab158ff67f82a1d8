//! Chaos indicators against known answers: a damped linear oscillator, saltation matrices
//! against finite differences of the event flow, the logistic map for the 0-1 test, and
//! Fig. 3 points.

use stickslip::classify::{classify_point, Class, Problem, Wandering};
use stickslip::indicators::{lyapunov, zero_one};
use stickslip::integrate::event::{advance, advance_tangent, Mode, Params, StepLog};
use stickslip::integrate::{Method, TimeGrid};
use stickslip::model::{Model, Point};

const H: f64 = 3e-3;

fn problem(model: Model, t_end: f64, method: Method, x0: f64, v0: f64) -> Problem {
    Problem::new(
        model,
        TimeGrid::new(H, t_end, t_end / 2.0),
        Wandering {
            alpha: 1.0 / 3.0,
            delta_rel: 0.005,
        },
        x0,
        v0,
    )
    .with_method(method)
}

#[test]
fn a_damped_linear_oscillator_has_exponent_minus_half_the_damping() {
    // x'' + c x' + k x = 0 as the model: a = -k, b = 0, T(y) = -alpha y with alpha = -c,
    // belt at rest and no Coulomb part. Underdamped: the largest exponent is -c/2.
    for (k, c) in [(1.0, 0.2), (4.0, 0.5)] {
        let m = Model {
            a: -k,
            b: 0.0,
            alpha: -c,
            beta: 0.0,
            t0: 0.0,
            omega: 1.0,
            epsilon: 1.0,
        };
        let pt = Point {
            v_star: 0.0,
            gamma: 0.0,
        };
        for method in [Method::Rk4, Method::Rk4Event] {
            let p = problem(m, 600.0, method, 1.0, 0.0);
            let l = lyapunov::variational(&p, pt, 1.0).unwrap();
            assert!((l + c / 2.0).abs() < 0.01, "{method:?} k={k} c={c}: {l}");
            if method == Method::Rk4 {
                let b = lyapunov::two_trajectory(&p, pt, 1e-8, 1.0).unwrap();
                assert!(
                    (b + c / 2.0).abs() < 0.01,
                    "two-trajectory k={k} c={c}: {b}"
                );
            }
        }
    }
}

/// From the start of a step with an event of the kind `pick` selects, the tangent map of
/// that step against finite differences of `advance`.
fn saltation_matches_finite_differences(pick: impl Fn(&Mode, &Mode) -> bool, what: &str) {
    let m = Model::FIG3;
    let p = Params::new(
        m,
        Point {
            v_star: 0.11,
            gamma: 0.9,
        },
    );
    let mut mode = p.start(1.0, 0.4);
    let (mut x, mut v) = (1.0, 0.4);
    let mut checked = 0;
    for k in 0..200_000 {
        let t = k as f64 * H;
        let before = (mode, x, v);
        let mut log = StepLog::default();
        (x, v) = advance(&p, &mut mode, x, v, t, H, &mut log).unwrap();
        if log.events != 1 || !pick(&before.0, &mode) {
            continue;
        }
        // The perturbed starts must begin in the same mode, away from y = 0.
        let y0 = before.2 - p.point.v_star;
        if before.0.sticking() || y0.abs() < 1e-4 {
            continue;
        }
        let eps = 1e-8;
        for (ex, ev) in [(1.0, 0.0), (0.0, 1.0)] {
            let mut d = (ex, ev);
            let mut md = before.0;
            let mut lg = StepLog::default();
            let z =
                advance_tangent(&p, &mut md, before.1, before.2, t, H, &mut lg, &mut d).unwrap();
            let mut mp = before.0;
            let mut lp = StepLog::default();
            let zp = advance(
                &p,
                &mut mp,
                before.1 + eps * ex,
                before.2 + eps * ev,
                t,
                H,
                &mut lp,
            )
            .unwrap();
            assert_eq!(
                mp.sticking(),
                md.sticking(),
                "{what}: the perturbed start changed mode"
            );
            let fd = ((zp.0 - z.0) / eps, (zp.1 - z.1) / eps);
            let tol = 1e-4 * (1.0 + d.0.abs() + d.1.abs());
            assert!(
                (fd.0 - d.0).abs() < tol && (fd.1 - d.1).abs() < tol,
                "{what} at t = {t}, direction ({ex}, {ev}): tangent {d:?}, finite differences {fd:?}"
            );
        }
        checked += 1;
        if checked == 5 {
            return;
        }
    }
    panic!("{what}: only {checked} events found");
}

#[test]
fn the_saltation_matrix_of_a_slip_slip_crossing_matches_finite_differences() {
    saltation_matches_finite_differences(
        |a, b| !a.sticking() && !b.sticking() && a.side != b.side,
        "slip-slip crossing",
    );
}

#[test]
fn the_saltation_matrix_of_stick_entry_matches_finite_differences() {
    saltation_matches_finite_differences(|a, b| !a.sticking() && b.sticking(), "slip to stick");
}

fn logistic(r: f64, n: usize) -> Vec<f64> {
    let mut x = 0.3;
    for _ in 0..1000 {
        x = r * x * (1.0 - x);
    }
    (0..n)
        .map(|_| {
            x = r * x * (1.0 - x);
            x
        })
        .collect()
}

#[test]
fn the_zero_one_test_tells_the_chaotic_logistic_map_from_the_periodic_one() {
    let cs = zero_one::c_values(1, 100);
    assert!(cs
        .iter()
        .all(|&c| c > std::f64::consts::PI / 5.0 && c < 4.0 * std::f64::consts::PI / 5.0));
    assert_eq!(
        cs,
        zero_one::c_values(1, 100),
        "seeded: the same c values every time"
    );
    let chaotic = zero_one::k_median(&logistic(4.0, 1000), &cs);
    let periodic = zero_one::k_median(&logistic(3.2, 1000), &cs);
    assert!(chaotic > 0.9, "r = 4: K = {chaotic}");
    assert!(periodic < 0.1, "r = 3.2: K = {periodic}");
    assert_eq!(
        zero_one::k_median(&vec![0.7; 1000], &cs),
        0.0,
        "constant samples"
    );
}

#[test]
fn fig3_points_are_chaotic_and_regular_by_every_indicator() {
    for method in [Method::Rk4Event, Method::Rk4] {
        let p = problem(Model::FIG3, 300.0, method, 1.0, 0.4);
        let long = zero_one::observation_problem(&p, 1000);
        let cs = zero_one::c_values(1, 100);
        let chaotic = Point {
            v_star: 0.11,
            gamma: 0.9,
        };
        let regular = Point {
            v_star: 0.88,
            gamma: 0.3,
        };
        assert_eq!(classify_point(&p, chaotic).class, Class::Chaotic);
        assert_eq!(classify_point(&p, regular).class, Class::Regular);
        let l_c = lyapunov::variational(&p, chaotic, 1.0).unwrap();
        let l_r = lyapunov::variational(&p, regular, 1.0).unwrap();
        assert!(l_c > 0.02, "{method:?} (10, 60): exponent {l_c}");
        assert!(l_r < 0.02, "{method:?} (80, 20): exponent {l_r}");
        let series = zero_one::observe(&long, &[chaotic, regular], 1000);
        let k_c = zero_one::k_median(series[0].as_ref().unwrap(), &cs);
        let k_r = zero_one::k_median(series[1].as_ref().unwrap(), &cs);
        assert!(k_c > 0.5, "{method:?} (10, 60): K = {k_c}");
        assert!(k_r < 0.5, "{method:?} (80, 20): K = {k_r}");
    }
}

mod pipeline {
    use crate::common::*;

    fn with_indicators(method: &str) -> String {
        small_manifest(6, 6, 60.0)
            .replace("\"method\": \"rk4\"", &format!("\"method\": \"{method}\""))
            .replace(
                "\"record\":",
                r#""indicators": { "lyapunov": { "every": 1.0 }, "zero_one": { "periods": 100 } },
  "record":"#,
            )
    }

    #[test]
    fn indicators_add_columns_fields_and_a_report_section_and_leave_other_keys_alone() {
        let d = Dir::new();
        d.write("plain.json", &small_manifest(6, 6, 60.0));
        let canonical = stdout(&d.run(&["key", "plain.json", "--canonical"]));
        assert!(
            !canonical.contains("indicators"),
            "absent indicators are not in the key"
        );
        for method in ["rk4-event", "rk4"] {
            d.write("m.json", &with_indicators(method));
            let o = d.run(&["run", "m.json"]);
            assert!(o.status.success(), "{}", stderr(&o));
            assert!(d.run(&["report", "m.json"]).status.success());
            let map = String::from_utf8(d.read("reports/small/map.csv")).unwrap();
            let header: Vec<&str> = map.lines().next().unwrap().split(',').collect();
            assert_eq!(
                header[14], "chaos_type",
                "new columns come after the existing ones"
            );
            let want: &[&str] = if method == "rk4" {
                &[
                    "lyapunov",
                    "lyapunov_chaotic",
                    "lyapunov_d0_small",
                    "lyapunov_d0_large",
                    "lyapunov_d0_ratio",
                    "k01",
                    "k01_chaotic",
                ]
            } else {
                &["lyapunov", "lyapunov_chaotic", "k01", "k01_chaotic"]
            };
            assert_eq!(
                header[15], "period",
                "the period column comes before the indicators"
            );
            assert_eq!(&header[16..], want);
            for line in map.lines().skip(1) {
                let c: Vec<&str> = line.split(',').collect();
                let l: f64 = c[16].parse().unwrap();
                assert_eq!(c[17], if l > 0.02 { "1" } else { "0" }, "{line}");
                let k: f64 = c[header.len() - 2].parse().unwrap();
                assert!((-1.0..=1.0).contains(&k), "{line}");
            }
            let md = String::from_utf8(d.read("reports/small/report.md")).unwrap();
            assert!(
                md.contains("## Indicators") && md.contains("Agreement matrix"),
                "{md}"
            );
            assert!(md.contains("| 0-1 test |"), "{md}");
            assert!(d.path().join("reports/small/indicators.svg").is_file());
            if method == "rk4" {
                assert!(md.contains("two-trajectory artefact"), "{md}");
            }
        }
    }

    #[test]
    fn bad_indicator_settings_are_named() {
        let d = Dir::new();
        for (from, to, want) in [
            (
                "\"every\": 1.0",
                "\"every\": 0.0",
                "indicators.lyapunov.every",
            ),
            (
                "\"periods\": 100",
                "\"periods\": 3",
                "indicators.zero_one.periods",
            ),
            ("\"every\": 1.0", "\"evry\": 1.0", "did you mean `every`?"),
        ] {
            d.write("m.json", &with_indicators("rk4-event").replace(from, to));
            let o = d.run(&["run", "m.json"]);
            assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
            assert!(stderr(&o).contains(want), "{}", stderr(&o));
            assert!(!d.path().join("results").exists());
        }
    }
}

/// The exponent in SIMD lanes (what a run computes) is the scalar variational exponent bit
/// for bit, on a batch that mixes chaotic, regular, sticking and slip-slip points of Fig. 3,
/// under both methods and on every instruction set the CPU has.
#[test]
fn the_lane_exponent_is_the_scalar_exponent_bit_for_bit() {
    use stickslip::integrate::simd::{self, SimdPath};
    let grid = stickslip::grid::Grid {
        v_star: stickslip::grid::Axis { max: 1.1, n: 100 },
        gamma: stickslip::grid::Axis { max: 1.5, n: 100 },
    };
    let nodes = [
        (10, 60),
        (80, 20),
        (50, 30),
        (24, 46),
        (12, 50),
        (8, 3),
        (1, 1),
        (33, 79),
        (27, 85),
        (5, 51),
        (60, 90),
        (100, 100),
        (2, 51),
        (36, 70),
        (20, 66),
        (14, 6),
    ];
    let points: Vec<Point> = nodes
        .iter()
        .map(|&(i, j)| grid.point(grid.id(i, j)))
        .collect();
    for method in [Method::Rk4, Method::Rk4Event] {
        let p = problem(Model::FIG3, 300.0, method, 1.0, 0.4);
        let p = Problem {
            time: TimeGrid::new(H, 300.0, 150.0),
            forcing: stickslip::integrate::Forcing::new(2.0, &TimeGrid::new(H, 300.0, 150.0)),
            ..p
        };
        let scalar: Vec<Option<u64>> = points
            .iter()
            .map(|&pt| lyapunov::variational(&p, pt, 1.0).map(f64::to_bits))
            .collect();
        for path in SimdPath::NAMES.iter().filter_map(|n| SimdPath::parse(n)) {
            if !path.supported() {
                continue;
            }
            simd::force(path).unwrap();
            let lanes: Vec<Option<u64>> = lyapunov::variational_batch(&p, &points, 1.0)
                .into_iter()
                .map(|e| e.map(f64::to_bits))
                .collect();
            assert_eq!(lanes, scalar, "{method:?} on {}", path.as_str());
        }
        simd::force(SimdPath::best()).unwrap();
    }
}

/// The 0-1 test's observation, one trajectory per lane, gives each point the section
/// `trace_batch` gives it, also when the point sharing its pair of lanes leaves the bounds.
#[test]
fn a_section_batch_is_each_points_own_section() {
    use stickslip::classify::LANES;
    use stickslip::replay::{section_batch, trace_batch};
    for method in [Method::Rk4, Method::Rk4Event] {
        let p = problem(Model::FIG3, 60.0, method, 1.0, 0.4);
        let mut points: Vec<Point> = (0..LANES)
            .map(|l| Point {
                v_star: 0.03 * (l + 1) as f64,
                gamma: 0.9 - 0.02 * l as f64,
            })
            .collect();
        // Lane 20 is paired with lane 4; this forcing throws it out of the bounds.
        points[20].gamma = 1e9;
        let batch = section_batch(&p, &points);
        for (l, pt) in points.iter().enumerate() {
            let own = trace_batch(&p, &[(*pt, 0.0)], p.time.n_steps).remove(0);
            let want: Vec<u64> = own.strobes.iter().map(|s| s.x.to_bits()).collect();
            let got: Vec<u64> = batch[l].iter().map(|x| x.to_bits()).collect();
            assert_eq!(got, want, "{method:?}, lane {l}");
        }
        assert!(
            batch[20].len() < batch[4].len(),
            "lane 20 left the bounds early"
        );
        assert!(!batch[4].is_empty());
    }
}

/// What a manifest's `indicators` give each point: the variational exponent under either
/// method, the two-trajectory estimates (at each `d0`, as `two_trajectory` gives them) under
/// `rk4` only, and K when asked for.
#[test]
fn prepared_indicators_give_the_two_trajectory_estimates_under_rk4_only() {
    use stickslip::indicators::{Indicators, Prepared};
    let spec: Indicators = serde_json::from_str(r#"{"lyapunov": {}}"#).unwrap();
    let l = spec.lyapunov.unwrap();
    let pts = [
        Point {
            v_star: 0.11,
            gamma: 0.9,
        },
        Point {
            v_star: 0.55,
            gamma: 0.3,
        },
    ];
    for method in [Method::Rk4, Method::Rk4Event] {
        let p = crate::common::fig3_problem(60.0, 30.0, method);
        let values = Prepared::new(&p, spec).values(&p, &pts);
        for (v, &pt) in values.iter().zip(&pts) {
            assert_eq!(v.lyapunov, lyapunov::variational(&p, pt, l.every));
            assert_eq!(v.k01, None);
            let d0 = match method {
                Method::Rk4 => Some([
                    lyapunov::two_trajectory(&p, pt, l.d0[0], l.every).unwrap(),
                    lyapunov::two_trajectory(&p, pt, l.d0[1], l.every).unwrap(),
                ]),
                Method::Rk4Event => None,
            };
            assert_eq!(v.lyapunov_d0, d0, "{method:?} {pt:?}");
        }
    }
}

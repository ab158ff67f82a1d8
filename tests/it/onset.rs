//! The onset map: its manifest's errors, the bracket of gamma_f from the values' two
//! witnesses, a record whose columns disagree with its values, a real column below any
//! onset, and the committed map against the committed basins-gamma scan.

use crate::basin::kind::basin;
use crate::common::*;
use serde_json::json;
use stickslip::experiment::basin::{BasinPart, Partition};
use stickslip::experiment::onset::{columns, BELOW_RANGE, BRACKET, NONE_IN_RANGE};
use stickslip::experiment::Figure;
use stickslip::kinds::basin::Basin;
use stickslip::manifest::basin::BasinConfig;

fn root() -> std::path::PathBuf {
    crate::common::root()
}

const ONSET: &str = r#", "onset": { "v_star": [0.11, 0.3], "ratio": { "min": 0.8, "max": 1.2, "n": 3 } }, "uncertainty": { "epsilon_max": 0.03, "budget": 300, "min_uncertain": 5 }"#;

fn config(d: &Dir, extra: &str) -> BasinConfig {
    d.write("o.json", &basin(extra));
    Figure::<Basin>::load(&d.path().join("o.json"))
        .expect("an onset manifest")
        .config
}

/// A value whose exponent's interval is `(lo, hi)` and whose grid has S_bb `s_bb` and the
/// ball test `ball`, in both partitions; `aperiodic` adds an aperiodic attractor.
fn value(
    c: &BasinConfig,
    k: usize,
    (lo, hi): (f64, f64),
    s_bb: f64,
    ball: &str,
    aperiodic: bool,
) -> BasinPart {
    let pt = c.point(k);
    let fit = |p: &str| {
        json!({"partition": p, "k": k, "value": pt.gamma, "v_star": pt.v_star, "gamma": pt.gamma,
               "lines": 1, "trajectories": 10, "unsettled": 0, "epsilons": [], "uncertain": [],
               "fraction": [], "used": [], "local_slope": [], "fitted": true,
               "uncertainty_exponent": 0.5 * (lo + hi), "interval_low": lo, "interval_high": hi,
               "boundary_dimension": 2.0 - 0.5 * (lo + hi)})
    };
    let n = c.starts.len();
    serde_json::from_value(json!({
        "attractors": {"k": k, "value": pt.gamma, "v_star": pt.v_star, "gamma": pt.gamma,
            "drawn": true, "starts": n, "unbounded": 0, "unsettled": 0, "grid_unsettled": 0,
            "entropy_box": 5, "s_b": 0.1, "s_bb": s_bb, "ball_radius": 5, "ball_balls": 10,
            "ball_s_bb": 0.5, "ball_sigma": 0.01, "ball_test": ball,
            "well_s_b": 0.1, "well_s_bb": s_bb, "well_ball_s_bb": 0.5, "well_ball_sigma": 0.01,
            "well_ball_test": ball, "well_grid_starts": [n, 0, 0],
            "id": [1], "period": [if aperiodic { 0 } else { 1 }], "well": ["right"],
            "sticks": [true], "grid_starts": [n], "share": [1.0],
            "point_attractor": [], "point_x": [], "point_v": []},
        "grid": vec![1; n], "wells": vec![1; n],
        "uncertainty": fit("attractors"), "well_uncertainty": fit("wells"),
    }))
    .expect("a value")
}

const SMOOTH: (f64, f64) = (0.99, 1.01);
const FRACTAL: (f64, f64) = (0.80, 0.85);

#[test]
fn a_column_brackets_its_first_value_that_both_witnesses_call_fractal() {
    let d = Dir::new();
    let c = config(&d, ONSET);
    assert_eq!(c.values(), 6);
    let parts = vec![
        // Column 1: smooth, then the exponent alone (S_bb below ln 2, ball smooth), then both.
        value(&c, 1, SMOOTH, 0.5, "smooth", false),
        value(&c, 2, FRACTAL, 0.5, "smooth", false),
        value(&c, 3, FRACTAL, 0.5, "fractal", true),
        // Column 2: fractal from the first value by the exponent and the log 2 criterion.
        value(&c, 4, FRACTAL, 0.8, "smooth", false),
        value(&c, 5, SMOOTH, 0.8, "fractal", false),
        value(&c, 6, FRACTAL, 0.8, "smooth", false),
    ];
    let cols = columns(&c, &parts);
    assert_eq!(cols.len(), 2);
    let (one, two) = (&cols[0], &cols[1]);
    assert_eq!((one.v_star, two.v_star), (0.11, 0.3));
    let g = |k: usize| c.point(k).gamma;
    assert_eq!(one.wells.onset, BRACKET);
    assert_eq!(
        (one.wells.gamma_f_low, one.wells.gamma_f_high),
        (g(2), g(3))
    );
    assert!((one.wells.ratio_low - 1.0).abs() < 1e-12, "{:?}", one.wells);
    assert!(
        (one.wells.ratio_high - 1.2).abs() < 1e-12,
        "{:?}",
        one.wells
    );
    assert_eq!(one.wells.fractal, [false, false, true]);
    assert_eq!(
        one.wells.exponent_from,
        g(2),
        "the exponent alone says fractal first"
    );
    assert_eq!((one.wells.sbb_from, one.wells.ball_from), (0.0, g(3)));
    assert!(one.aperiodic && one.gamma_a == g(3), "{one:?}");
    assert_eq!(two.attractors.onset, BELOW_RANGE);
    assert_eq!(two.attractors.gamma_f_high, g(4));
    assert_eq!(two.attractors.fractal, [true, false, true]);
    assert_eq!(
        two.attractors.smooth_above, 1,
        "a smooth value above the onset is counted"
    );
    assert!(!two.aperiodic && two.gamma_a == 0.0);
    // Both partitions read the same witnesses here.
    assert_eq!(one.wells, one.attractors);
}

#[test]
fn a_column_whose_values_all_lie_below_the_onset_reports_no_onset_in_range() {
    let d = Dir::new();
    let c = config(&d, ONSET);
    let parts: Vec<BasinPart> = (1..=6)
        .map(|k| {
            value(
                &c,
                k,
                if k == 2 { FRACTAL } else { SMOOTH },
                0.9,
                "fractal",
                false,
            )
        })
        .collect();
    let cols = columns(&c, &parts);
    assert_eq!(cols[1].wells.onset, NONE_IN_RANGE);
    assert_eq!(
        (cols[1].wells.gamma_f_low, cols[1].wells.gamma_f_high),
        (0.0, 0.0)
    );
    assert_eq!(
        cols[0].wells.onset, BRACKET,
        "only the second column is smooth"
    );
    // An interval that touches 1 is not below it.
    let parts: Vec<BasinPart> = (1..=6)
        .map(|k| value(&c, k, (0.9, 0.99995), 0.9, "fractal", false))
        .collect();
    assert!(columns(&c, &parts)
        .iter()
        .all(|m| m.wells.onset == NONE_IN_RANGE));
    assert!(Partition::ALL.len() == 2);
}

/// A real column, far below the threshold (0.3 to 0.5 of gamma_c at v* = 0.11, where each
/// well holds one cycle): the map runs, reports "no onset in range", and reruns to the
/// same bytes.
#[test]
fn a_real_column_below_the_threshold_has_no_onset_and_the_report_says_so() {
    let d = Dir::new();
    d.write(
        "o.json",
        &basin(r#", "onset": { "v_star": [0.11], "ratio": { "min": 0.3, "max": 0.5, "n": 3 } }, "uncertainty": { "epsilon_max": 0.03, "budget": 400, "min_uncertain": 5 }"#),
    );
    let o = d.run(&["run", "o.json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = d.run(&["report", "o.json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = String::from_utf8(d.read("reports/b/onset.csv")).unwrap();
    let row: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(row[0], "0.11");
    assert_eq!(row[2], NONE_IN_RANGE, "{csv}");
    let md = String::from_utf8(d.read("reports/b/report.md")).unwrap();
    assert!(md.contains("no onset in range"), "{md}");
    for f in [
        "onset.svg",
        "onset_values.csv",
        "uncertainty.csv",
        "wells.svg",
    ] {
        assert!(d.path().join("reports/b").join(f).exists(), "{f}");
    }
    let o = d.run(&["verify", "o.json"]);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// A record whose `/stickslip/onset` says another bracket than its own values give is not
/// believed: the report refuses it, naming the topic.
#[test]
fn a_record_whose_columns_disagree_with_its_values_is_refused() {
    use stickslip::experiment::record;
    let d = Dir::new();
    let c = config(&d, ONSET);
    let parts: Vec<BasinPart> = (1..=6)
        .map(|k| value(&c, k, SMOOTH, 0.5, "smooth", false))
        .collect();
    let bytes = record::write::<Basin, _>(std::io::Cursor::new(Vec::new()), "k", &c, &parts)
        .unwrap()
        .into_inner();
    let rec = record::read::<Basin>(&bytes).expect("a record of its own values");
    assert_eq!(rec.config, c);
    d.write_bytes("good.mcap", &bytes);
    // Valid CRCs, the same values, and a first column that claims an onset.
    crate::verify::forge_with(
        &d,
        "good.mcap",
        "forged.mcap",
        stickslip::manifest::kinds::FIGURE_ENGINE,
        |topic, v| {
            if topic == "/stickslip/onset" && v["column"] == 1 {
                v["wells"]["onset"] = BRACKET.into();
            }
        },
    );
    let e = record::read::<Basin>(&d.read("forged.mcap")).expect_err("columns of other values");
    assert!(e.to_string().contains("/stickslip/onset"), "{e}");
    // The forgery is the only change: the same rewrite without it reads.
    crate::verify::forge_with(
        &d,
        "good.mcap",
        "copy.mcap",
        stickslip::manifest::kinds::FIGURE_ENGINE,
        |_, _| {},
    );
    assert!(record::read::<Basin>(&d.read("copy.mcap")).is_ok());
}

/// A CSV file as a header and rows; `get(row, column)` by the column's name.
struct Table {
    head: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Table {
    fn read(path: &str) -> Table {
        let text = std::fs::read_to_string(root().join(path)).unwrap();
        let mut lines = text
            .lines()
            .map(|l| l.split(',').map(String::from).collect());
        Table {
            head: lines.next().unwrap(),
            rows: lines.collect(),
        }
    }

    fn get<'a>(&self, row: &'a [String], name: &str) -> &'a str {
        &row[self.head.iter().position(|h| h == name).expect(name)]
    }

    fn num(&self, row: &[String], name: &str) -> Option<f64> {
        self.get(row, name).parse().ok()
    }
}

/// The committed onset map's column at v* = 0.11 against the committed basins-gamma scan
/// at the same v* (13 values, finer in gamma), partition by partition, from the same two
/// witnesses. They agree when their brackets overlap ("no onset in range" reaching down
/// to the last value whose interval holds 1 and can tell 1 from 0.9), or, where they do not, when the
/// values that disagree are within one step of the scan and their exponents' intervals
/// overlap: the same exponent measured twice, on either side of the criterion's cut.
#[test]
fn the_committed_onset_at_v_011_agrees_with_the_basins_gamma_scan() {
    let onset = Table::read("reports/onset/onset.csv");
    let values = Table::read("reports/onset/onset_values.csv");
    let scan = Table::read("reports/basins-gamma/uncertainty.csv");
    let row = onset
        .rows
        .iter()
        .find(|r| r[0] == "0.11")
        .expect("a column at v* = 0.11");
    let step = 0.025 + 1e-9;
    for (p, prefix) in [("wells", "well"), ("attractors", "attractor")] {
        // The scan's values (gamma, fractal by both witnesses, interval), in order.
        let scanned: Vec<(f64, bool, (f64, f64))> = scan
            .rows
            .iter()
            .filter(|r| r[0] == p)
            .map(|r| {
                let (lo, hi) = (
                    scan.num(r, "interval_low").unwrap_or(f64::NAN),
                    scan.num(r, "interval_high").unwrap_or(f64::NAN),
                );
                let s_bb = scan.num(r, "s_bb").unwrap();
                let fractal = hi < 1.0 - stickslip::experiment::onset::AT_ONE
                    && (s_bb > std::f64::consts::LN_2 || scan.get(r, "ball_test") == "fractal");
                (scan.num(r, "gamma").unwrap(), fractal, (lo, hi))
            })
            .collect();
        let first = scanned.iter().position(|v| v.1);
        let (s_lo, s_hi) = match first {
            Some(0) => (0.0, scanned[0].0),
            Some(i) => (scanned[i - 1].0, scanned[i].0),
            None => (scanned.last().unwrap().0, f64::INFINITY),
        };
        // The onset map's values of the column whose interval holds 1 and can tell 1 from
        // 0.9 (a half-width of at most 0.05).
        let smooth: Vec<(f64, (f64, f64))> = values
            .rows
            .iter()
            .filter(|r| values.get(r, "v_star") == "0.11")
            .filter_map(|r| {
                let lo = values.num(r, &format!("{prefix}_interval_low"))?;
                let hi = values.num(r, &format!("{prefix}_interval_high"))?;
                let at_one = stickslip::experiment::onset::AT_ONE;
                (lo <= 1.0 + at_one && 1.0 - at_one <= hi && hi - lo <= 0.1)
                    .then(|| (values.num(r, "gamma").unwrap(), (lo, hi)))
            })
            .collect();
        let (o_lo, o_hi) = match onset.get(row, &format!("{prefix}_onset")) {
            NONE_IN_RANGE => (smooth.last().map_or(0.0, |v| v.0), f64::INFINITY),
            _ => (
                onset.num(row, &format!("{prefix}_gamma_f_low")).unwrap(),
                onset.num(row, &format!("{prefix}_gamma_f_high")).unwrap(),
            ),
        };
        if o_lo < s_hi && s_lo < o_hi {
            continue;
        }
        // No overlap: every smooth value of the onset map above a fractal one of the scan
        // (or a fractal scan value below a smooth one) is the same measurement, cut apart.
        let mut pairs = 0;
        for &(g, (lo, hi)) in smooth.iter().filter(|v| v.0 >= s_hi) {
            for &(sg, _, (slo, shi)) in scanned.iter().filter(|v| v.1 && v.0 <= g) {
                assert!(
                    g - sg <= step && lo <= shi && slo <= hi,
                    "{p}: smooth at {g} here ([{lo}, {hi}]) but fractal at {sg} in the scan ([{slo}, {shi}]): the brackets ({o_lo}, {o_hi}] and ({s_lo}, {s_hi}] disagree"
                );
                pairs += 1;
            }
        }
        assert!(
            pairs > 0,
            "{p}: the brackets ({o_lo}, {o_hi}] and ({s_lo}, {s_hi}] do not overlap"
        );
    }
}

#[test]
fn bad_onset_manifests_are_named_and_write_nothing() {
    let u = r#", "uncertainty": { "budget": 300 }"#;
    // An `onset` block of these columns and ratio, then `rest`.
    let onset = |v_star: &str, ratio: &str, rest: &str| {
        format!(r#", "onset": {{ "v_star": [{v_star}], "ratio": {{ {ratio} }} }}{rest}"#)
    };
    let ratio = r#""min": 0.8, "max": 1.2, "n": 3"#;
    let cases = [
        (onset("0.8", ratio, u), "onset.v_star[0]"),
        (onset("0.0", ratio, u), "onset.v_star[0]"),
        (onset("0.2, 0.1", ratio, u), "onset.v_star[1]"),
        (onset("", ratio, u), "onset.v_star"),
        (
            onset("0.11", r#""min": 1.2, "max": 1.2, "n": 3"#, u),
            "onset.ratio.max",
        ),
        (
            onset("0.11", r#""min": 0.8, "max": 1.2, "n": 2"#, u),
            "onset.ratio.n",
        ),
        (
            onset("0.11", r#""min": 0.0, "max": 1.2, "n": 3"#, u),
            "onset.ratio.min",
        ),
        (
            onset("0.11", ratio, &format!(r#", "at": {{ "gamma": 0.5 }}{u}"#)),
            "at",
        ),
        (
            onset("0.11", ratio, &format!(r#", "draw": [1]{u}"#)),
            "draw",
        ),
        (onset("0.11", ratio, ""), "uncertainty"),
        (
            onset("0.11", r#""min": 0.8, "max": 1.2, "n": 3, "m": 1"#, u),
            "onset.ratio",
        ),
    ];
    for (extra, field) in cases {
        let d = Dir::new();
        d.write("o.json", &basin(&extra));
        let o = d.run(&["run", "o.json"]);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{field}: {e}");
        assert!(e.contains("o.json") && e.contains(field), "{field}: {e}");
        assert!(
            !d.path().join("results").exists(),
            "{field}: nothing written"
        );
    }
}

/// The values of an onset map as shards of its parts: any split merges to the bytes of a
/// single run, `run` merges a complete set by itself, a shard file is verified by part, and
/// a shard whose parts are filed under other names is refused with nothing written.
#[test]
fn an_onset_map_split_into_shards_merges_to_the_bytes_of_one_run() {
    let d = Dir::new();
    let text = basin(
        r#", "onset": { "v_star": [0.11], "ratio": { "min": 0.3, "max": 0.5, "n": 3 } }, "uncertainty": { "epsilon_max": 0.03, "budget": 300, "min_uncertain": 5 }"#,
    );
    d.write("o.json", &text);
    let key = d.key("o.json");
    let o = d.run(&["run", "o.json", "--results", "single"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let single = d.read(&format!("single/{key}.mcap"));
    for k in 1..=2 {
        let o = d.run(&[
            "run",
            "o.json",
            "--shard",
            &format!("{k}/2"),
            "--results",
            "r2",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let o = d.run(&["merge", "o.json", "--results", "r2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(d.read(&format!("r2/{key}.mcap")), single, "2 shards");
    // A complete set is merged by `run` itself, without computing.
    for k in 1..=3 {
        let o = d.run(&[
            "run",
            "o.json",
            "--shard",
            &format!("{k}/3"),
            "--results",
            "r3",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let o = d.run(&["run", "o.json", "--results", "r3"]);
    assert!(stderr(&o).contains("found all 3 shards"), "{}", stderr(&o));
    assert_eq!(d.read(&format!("r3/{key}.mcap")), single);
    // A shard file is verified part by part.
    let shard = format!("r2/{key}.shard-1-of-2.mcap");
    let o = d.run(&["verify", &shard]);
    assert!(o.status.success(), "{}", stdout(&o));
    assert!(
        stdout(&o).contains("verified 2 of the 2 parts"),
        "{}",
        stdout(&o)
    );
    // Shard 1 of 2 with its two parts' names swapped: valid CRCs, refused by name.
    crate::verify::forge_with(
        &d,
        &shard,
        "swapped.mcap",
        stickslip::manifest::kinds::FIGURE_ENGINE,
        |topic, v| {
            if topic == "/stickslip/shard_part" {
                let name = v["part"].as_str().unwrap().to_string();
                v["part"] = match name.as_str() {
                    "value-1" => "value-3".into(),
                    "value-3" => "value-1".into(),
                    _ => name.into(),
                };
            }
        },
    );
    std::fs::create_dir_all(d.path().join("bad")).unwrap();
    let bad = |name: &str| d.path().join(format!("bad/{key}.{name}.mcap"));
    std::fs::copy(d.path().join("swapped.mcap"), bad("shard-1-of-2")).unwrap();
    std::fs::copy(
        d.path().join(format!("r2/{key}.shard-2-of-2.mcap")),
        bad("shard-2-of-2"),
    )
    .unwrap();
    let o = d.run(&["merge", "o.json", "--results", "bad"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("shard-1-of-2.mcap damaged"),
        "{}",
        stderr(&o)
    );
    assert!(
        !d.path().join(format!("bad/{key}.mcap")).exists(),
        "nothing written"
    );
}

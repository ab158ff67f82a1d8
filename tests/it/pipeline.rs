//! End to end: run, report, re-read, on small manifests in temporary folders.

use crate::common::*;

#[test]
fn run_then_report_writes_the_four_files_from_the_record() {
    let d = Dir::new();
    d.write("m.json", &small_manifest(4, 3, 30.0));
    let o = d.run(&["run", "m.json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let key = d.key("m.json");
    assert_eq!(key.len(), 64);
    let mcap = format!("results/{key}.mcap");
    assert_eq!(stdout(&o).trim(), mcap);
    assert!(
        stderr(&o).contains("integrated 12 points"),
        "{}",
        stderr(&o)
    );

    let o = d.run(&["report", "m.json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    for f in ["map.csv", "grid.csv", "small.svg", "report.md"] {
        assert!(
            d.path().join("reports/small").join(f).is_file(),
            "{f} missing"
        );
    }
    let map = String::from_utf8(d.read("reports/small/map.csv")).unwrap();
    let mut lines = map.lines();
    assert!(lines
        .next()
        .unwrap()
        .starts_with("i,j,v_star,gamma,amplitude,t_star,chaotic,gamma_melnikov"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 12);
    // Every node once, 1-based, with its grid coordinates.
    let mut nodes: Vec<(usize, usize)> = rows
        .iter()
        .map(|r| (r[0].parse().unwrap(), r[1].parse().unwrap()))
        .collect();
    nodes.sort();
    let want: Vec<(usize, usize)> = (1..=4).flat_map(|i| (1..=3).map(move |j| (i, j))).collect();
    assert_eq!(nodes, want);
    for r in &rows {
        let i: f64 = r[0].parse().unwrap();
        let v: f64 = r[2].parse().unwrap();
        assert!((v - 1.1 * i / 4.0).abs() < 1e-12);
        // t_star empty exactly when not chaotic.
        assert_eq!(r[5].is_empty(), r[6] == "0", "{r:?}");
    }
    let grid = String::from_utf8(d.read("reports/small/grid.csv")).unwrap();
    let g: Vec<&str> = grid.lines().collect();
    assert_eq!(g.len(), 4);
    assert!(g[1].starts_with("1.5,"), "highest gamma first: {}", g[1]);
    let md = String::from_utf8(d.read("reports/small/report.md")).unwrap();
    assert!(md.contains(&key));
    assert!(md.contains("reconstruction"));
    assert!(md.contains("(small.svg)"));
    let svg = String::from_utf8(d.read("reports/small/small.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    assert!(svg.contains("polyline"));
}

#[test]
fn report_numbers_match_the_recorded_verdicts() {
    let d = Dir::new();
    d.write("m.json", &small_manifest(6, 6, 60.0));
    assert!(d.run(&["run", "m.json"]).status.success());
    assert!(d.run(&["report", "m.json"]).status.success());
    let key = d.key("m.json");
    let bytes = d.read(&format!("results/{key}.mcap"));
    let rec = stickslip::record::read(&bytes).unwrap();
    let map = String::from_utf8(d.read("reports/small/map.csv")).unwrap();
    let chaotic_csv = map
        .lines()
        .skip(1)
        .filter(|l| l.split(',').nth(6) == Some("1"))
        .count();
    let chaotic_rec = rec.points.iter().filter(|p| p.chaotic).count();
    assert_eq!(chaotic_csv, chaotic_rec);
    let md = String::from_utf8(d.read("reports/small/report.md")).unwrap();
    assert!(md.contains(&format!("| chaotic | {chaotic_rec} (")), "{md}");
    let early = rec
        .points
        .iter()
        .filter(|p| p.diverged && p.t_star == 30.0)
        .count();
    assert!(
        md.contains(&format!(
            "| chaotic with t* = 30 (apart already when the observed window opens) | {early} |"
        )),
        "{md}"
    );
    // The same verdicts as the library computes directly.
    let m = stickslip::manifest::Manifest::load(&d.path().join("m.json")).unwrap();
    let p = m.config.problem();
    let g = m.config.grid();
    for pm in &rec.points {
        let v = stickslip::classify::classify_point(&p, g.point(pm.point as usize));
        assert_eq!(v.amplitude, pm.amplitude);
        assert_eq!(v.class, pm.class);
    }
}

#[test]
fn report_without_a_run_says_how_to_run() {
    let d = Dir::new();
    d.write("m.json", &small_manifest(2, 2, 3.0));
    let o = d.run(&["report", "m.json"]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(
        e.contains("no results") && e.contains("stickslip run m.json"),
        "{e}"
    );
    assert!(!d.path().join("reports").exists());
}

#[test]
fn inspect_lists_topics_and_writes_a_point_as_csv() {
    let d = Dir::new();
    d.write("m.json", &small_manifest(4, 4, 30.0));
    assert!(d.run(&["run", "m.json"]).status.success());
    let file = format!("results/{}.mcap", d.key("m.json"));
    let o = d.run(&["inspect", &file]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = stdout(&o);
    for t in [
        "/stickslip/point",
        "/stickslip/trajectory",
        "/stickslip/poincare",
        "/stickslip/map",
        "/stickslip/melnikov",
    ] {
        assert!(s.contains(t), "{t} in {s}");
    }
    assert!(s.contains("points:  16"));
    // (1, 1) is listed in the manifest, so it is recorded.
    let o = d.run(&["inspect", &file, "--point", "1,1", "--csv"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = stdout(&o);
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(
        lines[0],
        "k,t,x,v,x_neighbour,v_neighbour,separation,threshold,observed"
    );
    // 10000 steps, every 20th sample and the last: 501 samples.
    assert_eq!(lines.len(), 1 + 501);
    assert!(lines[1].starts_with("0,0,1,0.4,"));
    let o = d.run(&["inspect", &file, "--point", "1,1", "--csv", "--poincare"]);
    assert!(o.status.success());
    assert!(stdout(&o).starts_with("m,t,x,v,"));
    let o = d.run(&["inspect", &file, "--point", "9,9"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("not on the 4 x 4 grid"));
}

/// Rows of a map.csv as header-keyed maps.
fn map_rows(text: &str) -> Vec<std::collections::BTreeMap<String, String>> {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    lines
        .map(|l| {
            header
                .iter()
                .zip(l.split(','))
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect()
        })
        .collect()
}

#[test]
fn an_event_map_reports_stick_columns_and_its_changes_against_rk4() {
    let d = Dir::new();
    let paper = small_manifest(12, 12, 90.0);
    let event = paper
        .replace("\"name\": \"small\"", "\"name\": \"small-event\"")
        .replace("\"method\": \"rk4\"", "\"method\": \"rk4-event\"");
    d.write("paper.json", &paper);
    d.write("event.json", &event);
    // Without the rk4 record the report has no comparison.
    assert!(d.run(&["run", "event.json"]).status.success());
    assert!(d.run(&["report", "event.json"]).status.success());
    let md = String::from_utf8(d.read("reports/small-event/report.md")).unwrap();
    assert!(!md.contains("Against the `rk4` map"));
    assert!(!d.path().join("reports/small-event/changes.svg").exists());

    assert!(d.run(&["run", "paper.json"]).status.success());
    assert!(d.run(&["report", "paper.json"]).status.success());
    let o = d.run(&["report", "event.json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(d.path().join("reports/small-event/changes.svg").is_file());
    let md = String::from_utf8(d.read("reports/small-event/report.md")).unwrap();
    let ev = map_rows(&String::from_utf8(d.read("reports/small-event/map.csv")).unwrap());
    let pa = map_rows(&String::from_utf8(d.read("reports/small/map.csv")).unwrap());
    assert_eq!(ev.len(), 144);
    let changed = ev
        .iter()
        .zip(&pa)
        .filter(|(a, b)| a["class"] != b["class"])
        .count();
    assert!(
        md.contains(&format!("| verdicts that change | {changed} (")),
        "{md}"
    );
    // Stick columns: a fraction in [0, 1], episodes, and the chaos type that follows.
    let mut sticking = 0;
    for r in &ev {
        let f: f64 = r["stick_fraction"].parse().unwrap();
        let e: u64 = r["stick_episodes"].parse().unwrap();
        assert!((0.0..=1.0).contains(&f), "{r:?}");
        sticking += usize::from(f > 0.0);
        let want = match (r["chaotic"].as_str(), f > 0.0) {
            ("1", true) => "stick-slip",
            ("1", false) => "slip-slip",
            _ => "none",
        };
        assert_eq!(r["chaos_type"], want, "{r:?}");
        if e > 0 {
            assert!(f > 0.0, "{r:?}");
        }
    }
    assert!(sticking > 10, "{sticking} of 144 points stick");
    let count = |kind: &str| ev.iter().filter(|r| r["chaos_type"] == kind).count();
    assert!(md.contains(&format!(
        "| stick-slip chaos (chaotic, the reference sticks in the window) | {} |",
        count("stick-slip")
    )));
    assert!(md.contains(&format!(
        "| points whose reference sticks in the window | {sticking} |"
    )));
    // The rk4 report says its stick columns are a proxy.
    let md = String::from_utf8(d.read("reports/small/report.md")).unwrap();
    assert!(md.contains("proxy"));
}

#[test]
fn melnikov_prints_the_threshold_at_every_grid_speed_both_ways() {
    let d = Dir::new();
    d.write("m.json", &small_manifest(7, 3, 30.0));
    let o = d.run(&["melnikov", "m.json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    let mut lines = out.lines();
    assert_eq!(
        lines.next(),
        Some("v_star,gamma_c,gamma_c_quadrature,difference")
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 7);
    for (i, r) in rows.iter().enumerate() {
        assert!((r[0] - 1.1 * (i + 1) as f64 / 7.0).abs() < 1e-12);
        assert!((r[3] - (r[2] - r[1])).abs() < 1e-15);
        assert!(r[3].abs() < 1e-9, "closed form and quadrature: {r:?}");
    }
    // Bad manifests get the errors of `run`.
    d.write(
        "bad.json",
        &small_manifest(7, 3, 30.0).replace("\"b\": 1.0", "\"b\": -1.0"),
    );
    let o = d.run(&["melnikov", "bad.json"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("model.b"), "{}", stderr(&o));
    assert!(stdout(&o).is_empty());
}

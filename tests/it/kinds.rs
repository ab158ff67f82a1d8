//! The kinds beside the map (friction, orbit, portrait): the shipped manifests, the
//! orbit diagram against Fig. 3, the pipeline (cache, checkpoints, determinism) and the
//! errors of bad manifests.

use crate::common;

use common::{stderr, stdout, Dir};
use stickslip::experiment::orbit::{compute, Sweep};
use stickslip::experiment::{Figure, Kind};
use stickslip::kinds::{orbit::Orbit, portrait::Portrait};
use stickslip::loaded::Loaded;

fn root() -> std::path::PathBuf {
    crate::common::root()
}

fn load<K: Kind>(name: &str) -> Figure<K> {
    Figure::load(&root().join("experiments").join(name)).unwrap()
}

/// The sweep from the initial state at v* = 0.11 gives, at the 100 gammas it shares with
/// Fig. 3's column i = 10, the verdicts and amplitudes of the committed Fig. 3 map (which
/// CI regenerates and compares byte for byte).
#[test]
fn the_gamma_orbit_diagram_agrees_with_fig3_column_10() {
    let fig = load::<Orbit>("orbit-gamma.json");
    let c = &fig.config;
    let sweep = compute(c, Sweep::Initial, &|_| {});
    let map = std::fs::read_to_string(root().join("reports/fig3/map.csv")).unwrap();
    let mut rows = map.lines();
    let head: Vec<&str> = rows.next().unwrap().split(',').collect();
    let col = |name: &str| head.iter().position(|h| *h == name).unwrap();
    let (ci, cj, cg, cc, ca) = (
        col("i"),
        col("j"),
        col("gamma"),
        col("class"),
        col("amplitude"),
    );
    let mut compared = 0;
    for row in rows {
        let f: Vec<&str> = row.split(',').collect();
        if f[ci] != "10" {
            continue;
        }
        let j: usize = f[cj].parse().unwrap();
        let m = &sweep[10 * j - 1];
        assert_eq!(m.k as usize, 10 * j);
        assert_eq!(
            m.value,
            f[cg].parse::<f64>().unwrap(),
            "gamma of node (10, {j})"
        );
        assert_eq!(
            m.class.map(|c| c.as_str()),
            Some(f[cc]),
            "verdict at node (10, {j})"
        );
        assert_eq!(
            m.amplitude.to_bits(),
            f[ca].parse::<f64>().unwrap().to_bits(),
            "amplitude at node (10, {j})"
        );
        compared += 1;
    }
    assert_eq!(compared, 100);
}

#[test]
fn the_shipped_figure_manifests_load_and_match_their_schema() {
    let schema: serde_json::Value = serde_json::from_slice(
        &std::fs::read(root().join("experiments/figure.schema.json")).unwrap(),
    )
    .unwrap();
    let v = jsonschema::validator_for(&schema).unwrap();
    let mut kinds = Vec::new();
    for name in [
        "fig2.json",
        "orbit-gamma.json",
        "orbit-vstar.json",
        "fig3-points.json",
    ] {
        let doc: serde_json::Value =
            serde_json::from_slice(&std::fs::read(root().join("experiments").join(name)).unwrap())
                .unwrap();
        assert!(v.is_valid(&doc), "{name} fails figure.schema.json");
        assert_eq!(doc["$schema"], "./figure.schema.json");
        match Loaded::load(&root().join("experiments").join(name)).unwrap() {
            Loaded::Figure(f) => kinds.push(f.kind()),
            _ => panic!("{name} is not a kind's manifest"),
        }
    }
    assert_eq!(kinds, ["friction", "orbit", "orbit", "portrait"]);
    // A map manifest is not a figure manifest.
    let fig3: serde_json::Value =
        serde_json::from_slice(&std::fs::read(root().join("experiments/fig3.json")).unwrap())
            .unwrap();
    assert!(!v.is_valid(&fig3));
    // It loads behind the same object as every other kind, under the registry's first name.
    match Loaded::load(&root().join("experiments/fig3.json")).unwrap() {
        Loaded::Figure(f) => assert_eq!(f.kind(), stickslip::kinds::NAMES[0]),
        Loaded::Study(_) => panic!("fig3.json loaded as a study"),
    }
}

pub(crate) const ORBIT: &str = r#"{
  "kind": "orbit", "name": "small-orbit",
  "model": { "a": 1.0, "b": 1.0, "alpha": 0.3, "beta": 0.3, "t0": 0.3, "omega": 2.0, "epsilon": 1.0 },
  "initial": { "x": 1.0, "v": 0.4 },
  "integration": { "method": "rk4-event", "step": 0.003, "t_end": 30.0, "t_transient": 15.0 },
  "sweep": { "parameter": "gamma", "max": 1.5, "n": 40 },
  "at": { "v_star": 0.11 }
}"#;

pub(crate) const PORTRAIT: &str = r#"{
  "kind": "portrait", "name": "small-points", "base": "map.json",
  "points": [ { "label": "a", "node": [1, 2] }, { "label": "b", "v_star": 0.5, "gamma": 0.3 } ],
  "decimate": 5
}"#;

pub(crate) const FRICTION: &str = r#"{
  "kind": "friction", "name": "law",
  "friction": { "t0": 0.3, "alpha": 0.3, "beta": 0.3 }, "y": { "min": -1.0, "max": 1.0, "n": 21 }
}"#;

fn setup() -> Dir {
    let d = Dir::new();
    d.write("map.json", &common::small_manifest(4, 4, 30.0));
    d.write("orbit.json", ORBIT);
    d.write("points.json", PORTRAIT);
    d.write("law.json", FRICTION);
    d
}

fn ok(o: &std::process::Output) {
    assert!(o.status.success(), "{}", stderr(o));
}

#[test]
fn each_kind_runs_reports_from_its_record_and_reruns_from_cache() {
    let d = setup();
    for (m, name, files) in [
        (
            "orbit.json",
            "small-orbit",
            ["small-orbit.svg", "orbit.csv", "report.md"],
        ),
        (
            "points.json",
            "small-points",
            ["small-points.svg", "points.csv", "report.md"],
        ),
        ("law.json", "law", ["law.svg", "friction.csv", "report.md"]),
    ] {
        ok(&d.run(&["run", m]));
        let key = d.key(m);
        let record = d.read(&format!("results/{key}.mcap"));
        assert!(d
            .files()
            .contains(&format!("results/{key}.provenance.json")));
        ok(&d.run(&["report", m]));
        let report: Vec<Vec<u8>> = files
            .iter()
            .map(|f| d.read(&format!("reports/{name}/{f}")))
            .collect();
        // A rerun integrates nothing and leaves the record as it was.
        let o = d.run(&["run", m]);
        ok(&o);
        assert!(
            stderr(&o).contains("(verified); no integration"),
            "{}",
            stderr(&o)
        );
        assert_eq!(d.read(&format!("results/{key}.mcap")), record);
        // The report comes from the record alone, the same bytes each time.
        ok(&d.run(&["report", m]));
        for (f, bytes) in files.iter().zip(&report) {
            assert_eq!(&d.read(&format!("reports/{name}/{f}")), bytes, "{f}");
        }
        assert!(!d.files().iter().any(|f| f.contains(".partial")));
        // `inspect` shows a kind's record, and refuses a grid point it does not have.
        let file = format!("results/{key}.mcap");
        let o = d.run(&["inspect", &file]);
        ok(&o);
        let kind = if m == "law.json" {
            "friction"
        } else if m == "orbit.json" {
            "orbit"
        } else {
            "portrait"
        };
        assert!(
            stdout(&o).contains(&format!("kind:    {kind}")),
            "{}",
            stdout(&o)
        );
        let o = d.run(&["inspect", &file, "--point", "1,1"]);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(
            stderr(&o).contains(&format!("`{kind}` record")),
            "{}",
            stderr(&o)
        );
    }
    let md = String::from_utf8(d.read("reports/law/report.md")).unwrap();
    assert!(md.contains("±0.577350"), "{md}");
    let svg = String::from_utf8(d.read("reports/law/law.svg")).unwrap();
    // The jump at y = 0 is drawn as the set [-T0, T0]: one vertical segment.
    assert_eq!(svg.matches("stroke-width=\"3\"").count(), 1, "{svg}");
    let csv = String::from_utf8(d.read("reports/small-points/points.csv")).unwrap();
    assert!(
        csv.lines()
            .nth(1)
            .unwrap()
            .starts_with("0,a,0.275,0.75,1,2,"),
        "{csv}"
    );
}

#[test]
fn a_kind_record_is_the_same_bytes_on_one_thread_and_two_and_after_a_damaged_checkpoint() {
    let d = setup();
    ok(&d.run(&["run", "orbit.json", "--threads", "1"]));
    let key = d.key("orbit.json");
    let one = d.read(&format!("results/{key}.mcap"));
    std::fs::remove_file(d.path().join(format!("results/{key}.mcap"))).unwrap();
    d.write(
        &format!("results/{key}.partial/up.json"),
        "{ not a checkpoint",
    );
    let o = d.run(&["run", "orbit.json", "--threads", "2"]);
    ok(&o);
    assert!(stderr(&o).contains("is not usable"), "{}", stderr(&o));
    assert_eq!(d.read(&format!("results/{key}.mcap")), one);
}

#[test]
fn a_killed_orbit_run_resumes_from_its_finished_sweeps_to_the_same_bytes() {
    let d = setup();
    let long = ORBIT.replace("\"n\": 40", "\"n\": 400");
    d.write("orbit.json", &long);
    ok(&d.run(&["run", "orbit.json"]));
    let key = d.key("orbit.json");
    let whole = d.read(&format!("results/{key}.mcap"));
    std::fs::remove_file(d.path().join(format!("results/{key}.mcap"))).unwrap();
    let mut child = d
        .cmd(&["run", "orbit.json", "--threads", "1"])
        .spawn()
        .unwrap();
    common::kill_after_checkpoints(
        &mut child,
        &d.path().join(format!("results/{key}.partial")),
        1,
    );
    let _ = child.wait();
    assert!(!d.path().join(format!("results/{key}.mcap")).exists());
    let o = d.run(&["run", "orbit.json"]);
    ok(&o);
    assert!(
        stderr(&o).contains("resumed 1 of 3 parts"),
        "{}",
        stderr(&o)
    );
    assert_eq!(d.read(&format!("results/{key}.mcap")), whole);
}

#[test]
fn a_damaged_kind_record_is_set_aside_and_recomputed() {
    let d = setup();
    ok(&d.run(&["run", "law.json"]));
    let key = d.key("law.json");
    let p = d.path().join(format!("results/{key}.mcap"));
    let good = std::fs::read(&p).unwrap();
    std::fs::write(&p, &good[..good.len() / 2]).unwrap();
    let o = d.run(&["run", "law.json"]);
    ok(&o);
    assert!(stderr(&o).contains("cannot be used"), "{}", stderr(&o));
    assert_eq!(std::fs::read(&p).unwrap(), good);
    assert!(d
        .path()
        .join(format!("results/{key}.mcap.damaged"))
        .exists());
}

/// Every bad manifest exits 2 with the file, the field and what is allowed, and writes
/// nothing.
#[test]
fn bad_manifests_of_each_kind_are_refused_with_the_field() {
    let cases: &[(&str, &str, &str, &[&str])] = &[
        (
            "law.json",
            "\"n\": 21",
            "\"n\": 1",
            &["`y.n` = 1 is out of range", "2 to 100000"],
        ),
        (
            "law.json",
            "\"min\": -1.0",
            "\"min\": 0.5",
            &["`y`", "min < 0 < max"],
        ),
        (
            "law.json",
            "\"t0\": 0.3",
            "\"t0\": -1",
            &["`friction.t0` = -1", "0 <= t0"],
        ),
        (
            "law.json",
            "\"kind\": \"friction\"",
            "\"kind\": \"fricton\"",
            &["`kind`", "\"friction\""],
        ),
        (
            "orbit.json",
            "\"parameter\": \"gamma\"",
            "\"parameter\": \"gama\"",
            &["`sweep.parameter`", "unknown variant `gama`", "`gamma`"],
        ),
        (
            "orbit.json",
            "\"at\": { \"v_star\": 0.11 }",
            "\"at\": {}",
            &["`at.v_star`", "fixed v_star"],
        ),
        (
            "orbit.json",
            "\"max\": 1.5",
            "\"max\": -1",
            &["`sweep.max` = -1", "min < max"],
        ),
        ("orbit.json", "\"n\": 40", "\"n\": 0", &["`sweep.n` = 0"]),
        (
            "orbit.json",
            "\"step\": 0.003",
            "\"step\": 0",
            &["`integration.step` = 0", "0 < step <= t_end"],
        ),
        (
            "orbit.json",
            "\"sweep\"",
            "\"swep\"",
            &["swep", "did you mean `sweep`?"],
        ),
        (
            "orbit.json",
            "\"parameter\": \"gamma\", \"max\": 1.5, \"n\": 40 },\n  \"at\": { \"v_star\": 0.11 }",
            "\"parameter\": \"a\", \"min\": -2, \"max\": 1.5, \"n\": 40 },\n  \"at\": { \"v_star\": 0.11, \"gamma\": 0.5 }",
            &["`sweep.min`", "model.a"],
        ),
        (
            "points.json",
            "[1, 2]",
            "[9, 2]",
            &["`points[0].node` = [9, 2]", "1 <= i <= 4"],
        ),
        (
            "points.json",
            "\"base\": \"map.json\",",
            "",
            &["`model`: missing", "`base` map manifest"],
        ),
        (
            "points.json",
            "\"base\": \"map.json\"",
            "\"base\": \"nope.json\"",
            &["`base`", "cannot read"],
        ),
        (
            "points.json",
            "\"label\": \"b\"",
            "\"label\": \"a\"",
            &["`points[1].label`", "unique"],
        ),
        (
            "points.json",
            "\"decimate\": 5",
            "\"decimate\": 0",
            &["`decimate` = 0"],
        ),
    ];
    for (file, from, to, wants) in cases {
        let d = setup();
        let text = std::fs::read_to_string(d.path().join(file)).unwrap();
        assert!(text.contains(from), "{file} has no {from}");
        d.write(file, &text.replacen(from, to, 1));
        let o = d.run(&["run", file]);
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{file} with {to}: {err}");
        assert!(err.contains(file), "{err}");
        for w in *wants {
            assert!(err.contains(w), "{file} with {to}: wanted {w:?} in {err}");
        }
        assert!(
            !d.path().join("results").exists() || d.files().iter().all(|f| !f.ends_with(".mcap"))
        );
        assert!(stdout(&o).is_empty());
    }
    // A map-only command names the kind it got.
    let d = setup();
    let o = d.run(&["melnikov", "orbit.json"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("`kind` = \"orbit\""), "{}", stderr(&o));
    // A kind's merge without shards names the files it wants and writes nothing.
    let o = d.run(&["merge", "orbit.json"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("there is no shard file"),
        "{}",
        stderr(&o)
    );
    assert!(!d.files().iter().any(|f| f.ends_with(".mcap")));
}

/// A portrait's threshold is the verdict's: alpha times the amplitude (condition 4), in its
/// summary and beside each trajectory sample, and a chaotic point's separation crosses it.
#[test]
fn a_portrait_records_the_wandering_threshold_alpha_times_the_amplitude() {
    let fig = load::<Portrait>("fig3-points.json");
    let c = &fig.config;
    let alpha = c.dynamics.problem().wandering.alpha;
    let p = stickslip::experiment::portrait::compute(c, 0);
    let s = &p.summary;
    assert_eq!(s.class, stickslip::classify::Class::Chaotic);
    assert!(s.amplitude > 0.0 && alpha > 0.0 && alpha != 1.0);
    assert_eq!(s.threshold.to_bits(), (alpha * s.amplitude).to_bits());
    assert!(p.trajectory.iter().all(|m| m.threshold == s.threshold));
    // t* is the time of the first observed sample past the threshold (the trajectory is
    // decimated, so its first such sample lies within `decimate` steps after t*).
    let h = c.dynamics.integration.step;
    let tg = c.dynamics.problem().time;
    let t_transient = tg.t(tg.k_transient);
    let first = p
        .trajectory
        .iter()
        .find(|m| m.observed && m.separation > s.threshold)
        .expect("a chaotic point's separation crosses its threshold");
    assert!(
        s.t_star > t_transient,
        "t* = {} after the transient",
        s.t_star
    );
    let after = first.t - s.t_star;
    assert!(
        (-1e-9..=c.decimate as f64 * h + 1e-9).contains(&after),
        "first crossing sample at {} for t* = {}",
        first.t,
        s.t_star
    );
}

/// `stickslip --help` and `stickslip run --help` name every kind the manifest loader knows
/// (the registry `kinds::NAMES`), so a new kind cannot be left out of them.
#[test]
fn the_help_names_every_kind() {
    let d = Dir::new();
    let help = String::from_utf8(d.run(&["--help"]).stdout).unwrap();
    let run = String::from_utf8(d.run(&["run", "--help"]).stdout).unwrap();
    // The binary under test is built under another name (tests/it/Cargo.toml): it must
    // still call itself what users type, and print the crate's version.
    assert!(help.contains("Usage: stickslip [OPTIONS]"), "{help}");
    assert!(run.contains("Usage: stickslip run "), "{run}");
    let version = String::from_utf8(d.run(&["--version"]).stdout).unwrap();
    assert_eq!(version.trim(), format!("stickslip {}", stickslip::VERSION));
    for kind in &stickslip::kinds::NAMES[1..] {
        assert!(
            help.contains(&format!("\"{kind}\"")),
            "{kind} not in --help: {help}"
        );
        assert!(run.contains(kind), "{kind} not in run --help: {run}");
    }
}

/// Fig. 2's turning point is a stationary point of the sampled friction law, and a minimum.
#[test]
fn the_turning_point_is_a_stationary_point_of_the_sampled_law() {
    use stickslip::experiment::friction::{law, turning_speed};
    let f = stickslip::manifest::kinds::FrictionLaw {
        t0: 0.3,
        alpha: 0.3,
        beta: 0.3,
    };
    let y = turning_speed(&f).unwrap();
    let m = law(&f);
    let h = 1e-6;
    let slope = (m.friction(y + h) - m.friction(y - h)) / (2.0 * h);
    assert!(slope.abs() < 1e-9, "slope {slope}");
    assert!(m.friction(y) < m.friction(y + 0.1) && m.friction(y) < m.friction(y - 0.1));
}

/// Every kind the manifest loader knows (the registry `kinds::NAMES`) has its branch in the
/// figure schema, and `make figures` runs a manifest of it, so a new kind cannot be left
/// out of either.
#[test]
fn every_kind_has_a_schema_branch_and_a_manifest_that_make_figures_runs() {
    let root = crate::common::root();
    let schema = std::fs::read_to_string(root.join("experiments/figure.schema.json")).unwrap();
    let make = std::process::Command::new("make")
        .args(["-n", "figures"])
        .current_dir(&root)
        .output()
        .expect("make");
    let figures = String::from_utf8(make.stdout).unwrap();
    let manifests: Vec<(String, String)> = std::fs::read_dir(root.join("experiments"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .map(|p| {
            let name = format!("experiments/{}", p.file_name().unwrap().to_string_lossy());
            (name, std::fs::read_to_string(&p).unwrap())
        })
        .collect();
    for kind in &stickslip::kinds::NAMES[1..] {
        assert!(
            schema.contains(&format!("\"const\": \"{kind}\"")),
            "figure.schema.json has no branch for {kind}"
        );
        let of_kind: Vec<&String> = manifests
            .iter()
            .filter(|(_, text)| text.contains(&format!("\"kind\": \"{kind}\"")))
            .map(|(name, _)| name)
            .collect();
        assert!(
            of_kind.iter().any(|m| figures.contains(m.as_str())),
            "make figures runs no manifest of kind {kind} (of {of_kind:?})"
        );
    }
}

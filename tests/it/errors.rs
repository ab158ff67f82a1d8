//! Bad input and faults: every manifest mistake ends in exit status 2 and one message that
//! names the field, the value and what is allowed, with nothing written; runtime faults
//! give clear errors and leave nothing that could pass for a result.

use crate::common::*;
use proptest::prelude::*;
use std::path::Path;
use stickslip::manifest::Manifest;

fn base() -> serde_json::Value {
    serde_json::from_str(&small_manifest(3, 3, 3.0)).unwrap()
}

fn set(v: &mut serde_json::Value, path: &[&str], x: serde_json::Value) {
    let mut at = v;
    for p in &path[..path.len() - 1] {
        at = &mut at[*p];
    }
    at[path[path.len() - 1]] = x;
}

/// `run`, `report` and `key` all refuse `text` with exit 2 and a message containing every
/// string of `want`, and create nothing.
fn refused(text: &str, want: &[&str]) {
    let d = Dir::new();
    d.write("m.json", text);
    refused_at(&d, "m.json", want);
}

fn refused_at(d: &Dir, name: &str, want: &[&str]) {
    let before = d.files();
    for cmd in ["run", "report", "key"] {
        let o = d.run(&[cmd, name]);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{cmd}: {e}");
        for w in want {
            assert!(e.contains(w), "{cmd}: expected {w:?} in {e:?}");
        }
        assert!(
            e.starts_with("error: ") && e.lines().count() == 1,
            "{cmd}: one line: {e:?}"
        );
        assert!(
            !e.contains("panicked") && !e.contains("RUST_BACKTRACE"),
            "{e}"
        );
        assert!(o.stdout.is_empty());
    }
    assert_eq!(d.files(), before, "nothing may be written");
}

fn refused_with(path: &[&str], value: serde_json::Value, want: &[&str]) {
    let mut v = base();
    set(&mut v, path, value);
    refused(&serde_json::to_string_pretty(&v).unwrap(), want);
}

#[test]
fn missing_file() {
    let d = Dir::new();
    refused_at(&d, "nope.json", &["nope.json", "No such file"]);
}

#[test]
fn a_directory() {
    let d = Dir::new();
    std::fs::create_dir(d.path().join("exp")).unwrap();
    refused_at(&d, "exp", &["exp is a directory"]);
}

#[test]
fn unreadable_file() {
    // Root reads any regular file, so use a socket, which no one can read as a file.
    let d = Dir::new();
    let _sock = std::os::unix::net::UnixListener::bind(d.path().join("m.json")).unwrap();
    refused_at(&d, "m.json", &["cannot read manifest m.json"]);
}

#[test]
fn empty_file() {
    refused("", &["m.json is empty"]);
    refused("  \n\t\n", &["m.json is empty"]);
}

#[test]
fn not_json_with_line_and_column() {
    refused(
        "{\n  \"name\": \"x\",\n  oops\n}",
        &["not valid JSON at line 3, column 3"],
    );
    refused("[1, 2", &["not valid JSON"]);
    refused("\u{feff}{}", &["not valid JSON at line 1"]);
}

#[test]
fn not_utf8() {
    let d = Dir::new();
    std::fs::write(d.path().join("m.json"), b"{\"name\": \"\xff\xfe\"}").unwrap();
    refused_at(&d, "m.json", &["not UTF-8", "line 1"]);
}

#[test]
fn wrong_type() {
    refused_with(
        &["model", "a"],
        "one".into(),
        &["`model.a`", "invalid type: string \"one\", expected f64"],
    );
    refused_with(
        &["grid", "v_star"],
        3.into(),
        &["`grid.v_star`", "invalid type"],
    );
    refused_with(
        &["record", "points"],
        serde_json::json!([[1]]),
        &["`record.points[0]`"],
    );
}

#[test]
fn unknown_key_with_a_suggestion() {
    let mut v = base();
    let it = v["integration"].as_object_mut().unwrap();
    let step = it.remove("step").unwrap();
    it.insert("stpe".into(), step);
    refused(
        &v.to_string(),
        &[
            "`integration.stpe`",
            "unknown field `stpe`",
            "did you mean `step`?",
        ],
    );
    let mut v = base();
    v["modle"] = v["model"].clone();
    refused(&v.to_string(), &["`modle`", "unknown field"]);
}

#[test]
fn missing_required_key() {
    let mut v = base();
    v.as_object_mut().unwrap().remove("initial");
    refused(&v.to_string(), &["`initial`", "missing field `initial`"]);
    let mut v = base();
    v["grid"]["gamma"].as_object_mut().unwrap().remove("n");
    refused(&v.to_string(), &["`grid.gamma.n`", "missing field `n`"]);
}

#[test]
fn non_finite_and_absurd_numbers() {
    let text = small_manifest(3, 3, 3.0).replace("\"omega\": 2.0", "\"omega\": 1e999");
    refused(&text, &["`model.omega`", "number out of range"]);
    refused_with(
        &["model", "a"],
        1e9.into(),
        &["`model.a` = 1000000000", "0 < a <= 1e6"],
    );
    refused_with(
        &["initial", "x"],
        (-2e7).into(),
        &["`initial.x`", "|x| <= 1e6"],
    );
    refused_with(
        &["model", "t0"],
        (-0.1).into(),
        &["`model.t0` = -0.1", "0 <= t0"],
    );
    refused_with(
        &["model", "omega"],
        0.into(),
        &["`model.omega` = 0", "0 < omega"],
    );
}

#[test]
fn grid_counts() {
    refused_with(
        &["grid", "v_star", "n"],
        0.into(),
        &["`grid.v_star.n` = 0", "whole number from 1 to 100000"],
    );
    refused_with(
        &["grid", "gamma", "n"],
        2.5.into(),
        &["`grid.gamma.n`", "whole number", "2.5"],
    );
    refused_with(
        &["grid", "gamma", "n"],
        (-3).into(),
        &["`grid.gamma.n`", "whole number"],
    );
    refused_with(
        &["grid", "gamma", "max"],
        0.into(),
        &["`grid.gamma.max` = 0", "0 < max"],
    );
    let mut v = base();
    set(&mut v, &["grid", "v_star", "n"], 20000.into());
    set(&mut v, &["grid", "gamma", "n"], 20000.into());
    refused(
        &v.to_string(),
        &["`grid` = 20000 x 20000 = 400000000 points", "at most 10^8"],
    );
}

/// A map of 25 million points is refused from its size alone: under a 768 MiB limit on the
/// address space, where a run that named every point before its estimate aborted.
#[test]
fn a_run_too_long_is_refused_with_its_estimate_unless_allowed() {
    let mut v = base();
    set(&mut v, &["grid", "v_star", "n"], 5000.into());
    set(&mut v, &["grid", "gamma", "n"], 5000.into());
    set(&mut v, &["integration", "t_end"], 300.0.into());
    set(&mut v, &["integration", "t_transient"], 150.0.into());
    let d = Dir::new();
    d.write("m.json", &v.to_string());
    let o = std::process::Command::new("sh")
        .args(["-c", "ulimit -v 786432 && exec \"$0\" run m.json", BIN])
        .current_dir(d.path())
        .output()
        .expect("run stickslip under a memory limit");
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("estimated at") && e.contains("trajectory-steps") && e.contains("--allow-long"),
        "{e}"
    );
    assert_eq!(d.files(), vec!["m.json".to_string()]);
    // `key` still works: only running is refused.
    assert!(d.run(&["key", "m.json"]).status.success());
}

/// A 1000 x 1000 copy of Fig. 3 that keeps its stride [10, 10] would write about 2 GiB of
/// trajectories: refused before anything is written, naming what makes it large, unless
/// `--allow-large`; a shard of it is held to the size of the merged record.
#[test]
fn a_run_whose_record_is_too_large_is_refused_unless_allowed() {
    let fig3 =
        std::fs::read_to_string(crate::common::root().join("experiments/fig3.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&fig3).unwrap();
    set(&mut v, &["grid", "v_star", "n"], 1000.into());
    set(&mut v, &["grid", "gamma", "n"], 1000.into());
    let d = Dir::new();
    d.write("m.json", &v.to_string());
    for args in [&["run", "m.json"][..], &["run", "m.json", "--shard", "1/4"]] {
        let o = d.run(args);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        for want in [
            "a record of about 2.",
            "10053 recorded points",
            "record.stride",
            "2001 samples per point",
            "--allow-large",
        ] {
            assert!(e.contains(want), "{want:?} in {args:?}: {e}");
        }
        assert_eq!(d.files(), vec!["m.json".to_string()]);
    }
}

/// A portrait, an orbit diagram or a basin whose parts would not fit in memory is refused
/// before anything is computed, even with `--allow-long`, naming the manifest and the fields
/// to change, with nothing written: each sample of a portrait, each section point of an
/// orbit diagram and each start of a basin is held until the record is written.
#[test]
fn a_kind_whose_parts_would_not_fit_in_memory_is_refused() {
    let d = Dir::new();
    for base in ["fig3.json", "fig3-event.json"] {
        let text = std::fs::read_to_string(crate::common::root().join("experiments").join(base));
        d.write(base, &text.unwrap());
    }
    let read = |name: &str| -> serde_json::Value {
        let path = crate::common::root().join("experiments").join(name);
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
    };
    let long = serde_json::json!({ "method": "rk4-event", "step": 0.003, "t_end": 3000.0, "t_transient": 150.0 });
    let mut portrait = read("fig3-points.json");
    portrait["decimate"] = 1.into();
    portrait["integration"] = long.clone();
    let mut orbit = read("orbit-gamma.json");
    orbit["sweep"]["n"] = 100_000.into();
    orbit["integration"] = long;
    let mut onset = read("onset.json");
    onset["starts"]["x"]["n"] = 2000.into();
    onset["starts"]["v"]["n"] = 2000.into();
    let written = vec![
        "fig3-event.json".to_string(),
        "fig3.json".to_string(),
        "m.json".to_string(),
    ];
    for (m, want) in [
        (
            portrait,
            ["about 10.3 GiB of memory", "integration.t_end", "decimate"],
        ),
        (
            orbit,
            [
                "about 102.0 GiB of memory",
                "integration.t_transient",
                "sweep.n",
            ],
        ),
        (
            onset,
            ["about 34.9 GiB of memory", "starts.x.n", "fewer values"],
        ),
    ] {
        d.write("m.json", &m.to_string());
        let o = d.run(&["run", "--threads", "2", "--allow-long", "m.json"]);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{e}");
        assert!(e.contains("m.json: this run would need"), "{e}");
        for w in want {
            assert!(e.contains(w), "{w:?}: {e}");
        }
        assert_eq!(d.files(), written);
    }
}

/// The memory estimate counts the observed window `k_1..=N`, 32 lanes of 8 bytes a sample
/// on each thread, beside 24 bytes a step for the forcing: with N = 1e8 steps on one
/// thread a whole window needs 26.1 GiB, half of one 14.2 GiB, and a window of two samples
/// is small enough that only the time limit refuses the run.
#[test]
fn a_run_too_big_is_refused_with_its_memory_counting_the_observed_window() {
    let d = Dir::new();
    for (t_transient, want) in [
        (0.0, "about 26.1 GiB of memory"),
        (5e5, "about 14.2 GiB of memory"),
        (1e6 - 0.01, "estimated at 7442 s"),
    ] {
        let mut v = base();
        set(&mut v, &["grid", "v_star", "n"], 61.into());
        set(&mut v, &["grid", "gamma", "n"], 61.into());
        set(&mut v, &["integration", "step"], 0.01.into());
        set(&mut v, &["integration", "t_end"], 1e6.into());
        set(&mut v, &["integration", "t_transient"], t_transient.into());
        d.write("m.json", &v.to_string());
        let o = d.run(&["run", "--threads", "1", "m.json"]);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{e}");
        assert!(e.contains(want), "t_transient {t_transient}: {e}");
        assert_eq!(d.files(), vec!["m.json".to_string()]);
    }
}

#[test]
fn step_and_times() {
    refused_with(
        &["integration", "step"],
        0.into(),
        &["`integration.step` = 0", "0 < step <= t_end"],
    );
    refused_with(
        &["integration", "step"],
        (-0.01).into(),
        &["`integration.step` = -0.01"],
    );
    refused_with(
        &["integration", "step"],
        5.0.into(),
        &["`integration.step` = 5", "step <= t_end"],
    );
    refused_with(
        &["integration", "step"],
        1e-10.into(),
        &["`integration.step`", "at most 1e9"],
    );
    refused_with(
        &["integration", "t_transient"],
        3.0.into(),
        &[
            "`integration.t_transient` = 3",
            "0 <= t_transient < t_end (3)",
        ],
    );
    refused_with(
        &["integration", "t_transient"],
        (-1.0).into(),
        &["`integration.t_transient` = -1"],
    );
    refused_with(
        &["integration", "t_end"],
        0.into(),
        &["`integration.t_end` = 0", "0 < t_end"],
    );
}

#[test]
fn classifier_settings() {
    refused_with(
        &["wandering", "alpha"],
        2.0.into(),
        &["`wandering.alpha` = 2", "0 < alpha < 2"],
    );
    refused_with(
        &["wandering", "alpha"],
        0.into(),
        &["`wandering.alpha` = 0"],
    );
    refused_with(
        &["wandering", "delta_rel"],
        0.into(),
        &["`wandering.delta_rel` = 0", "0 < delta_rel <= 1"],
    );
    refused_with(
        &["wandering", "delta_rel"],
        (-0.005).into(),
        &["`wandering.delta_rel` = -0.005"],
    );
}

#[test]
fn model_needs_positive_b_and_a() {
    refused_with(
        &["model", "b"],
        0.into(),
        &["`model.b` = 0", "0 < b <= 1e6", "Melnikov"],
    );
    refused_with(&["model", "b"], (-1).into(), &["`model.b` = -1"]);
    refused_with(&["model", "a"], 0.into(), &["`model.a` = 0"]);
}

#[test]
fn unsupported_method() {
    refused_with(
        &["integration", "method"],
        "euler".into(),
        &[
            "`integration.method`",
            "unknown variant `euler`",
            "`rk4` or `rk4-event`",
        ],
    );
}

#[test]
fn record_settings_and_name() {
    refused_with(
        &["record", "points"],
        serde_json::json!([[1, 1], [4, 1]]),
        &["`record.points[1]` = [4, 1]", "1 <= i <= 3"],
    );
    refused_with(
        &["record", "decimate"],
        0.into(),
        &["`record.decimate` = 0"],
    );
    refused_with(
        &["name"],
        "../escape".into(),
        &["`name` = \"../escape\"", "A-Z"],
    );
    refused_with(&["name"], "".into(), &["`name`"]);
}

#[test]
fn a_write_error_leaves_no_result() {
    // results/ cannot be created: a file is in the way.
    let d = Dir::new();
    d.write("m.json", &small_manifest(3, 3, 3.0));
    d.write("results", "not a folder");
    let o = d.run(&["run", "m.json"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("results"), "{}", stderr(&o));

    // The disk fills up while a checkpoint is written (the temporary name points at /dev/full).
    let d = Dir::new();
    d.write("m.json", &small_manifest(3, 3, 3.0));
    let key = d.key("m.json");
    let partial = d.path().join(format!("results/{key}.partial"));
    std::fs::create_dir_all(&partial).unwrap();
    std::os::unix::fs::symlink("/dev/full", partial.join("block-000000.json.tmp")).unwrap();
    let o = d.run(&["run", "m.json"]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(
        e.contains("block-000000.json") && e.contains("No space left"),
        "{e}"
    );
    assert!(!d.path().join(format!("results/{key}.mcap")).exists());
    assert!(!partial.join("block-000000.json").exists());
    // Once there is room again the run completes.
    let o = d.run(&["run", "m.json"]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn a_blow_up_is_counted_as_unbounded_and_the_run_goes_on() {
    let mut v = base();
    set(&mut v, &["model", "beta"], (-1.0).into());
    set(&mut v, &["integration", "t_end"], 30.0.into());
    set(&mut v, &["integration", "t_transient"], 15.0.into());
    let d = Dir::new();
    d.write("m.json", &v.to_string());
    assert!(d.run(&["run", "m.json"]).status.success());
    assert!(d.run(&["report", "m.json"]).status.success());
    let md = String::from_utf8(d.read("reports/small/report.md")).unwrap();
    assert!(md.contains("| unbounded (left every bound) | 9 |"), "{md}");
    let map = String::from_utf8(d.read("reports/small/map.csv")).unwrap();
    assert_eq!(map.lines().filter(|l| l.contains(",unbounded,")).count(), 9);
    // The record stays valid JSON with finite numbers.
    let bytes = d.read(&format!("results/{}.mcap", d.key("m.json")));
    stickslip::record::read(&bytes).unwrap();
}

#[test]
fn the_manifest_schema_accepts_fig3_and_rejects_what_the_loader_rejects() {
    let root = crate::common::root();
    let schema: serde_json::Value = serde_json::from_slice(
        &std::fs::read(root.join("experiments/manifest.schema.json")).unwrap(),
    )
    .unwrap();
    let v = jsonschema::validator_for(&schema).unwrap();
    for entry in std::fs::read_dir(root.join("experiments")).unwrap() {
        let p = entry.unwrap().path();
        if p.file_name()
            .unwrap()
            .to_string_lossy()
            .ends_with(".schema.json")
        {
            continue;
        }
        let doc: serde_json::Value = serde_json::from_slice(&std::fs::read(&p).unwrap()).unwrap();
        if doc.get("study").is_some() {
            continue; // tests/study.rs checks studies against their schema
        }
        if doc.get("kind").is_some_and(|k| k != "map") {
            continue; // tests/kinds.rs checks the other kinds against theirs
        }
        assert!(v.is_valid(&doc), "{} fails the schema", p.display());
        Manifest::load(&p).unwrap();
        assert_eq!(
            doc["$schema"],
            "./manifest.schema.json",
            "{} references the schema",
            p.display()
        );
    }
    let bad: &[(&[&str], serde_json::Value)] = &[
        (&["grid", "v_star", "n"], 0.into()),
        (&["wandering", "alpha"], 2.into()),
        (&["model", "b"], 0.into()),
        (&["integration", "method"], "euler".into()),
        (&["integration", "stpe"], 1.into()),
        (&["record", "decimate"], 0.into()),
        (&["name"], "a b".into()),
    ];
    for (path, value) in bad {
        let mut doc = base();
        set(&mut doc, path, value.clone());
        assert!(!v.is_valid(&doc), "schema accepts {path:?} = {value}");
        assert!(Manifest::parse(Path::new("m.json"), doc.to_string().as_bytes()).is_err());
    }
}

fn json_value() -> impl Strategy<Value = serde_json::Value> {
    let leaf = prop_oneof![
        Just(serde_json::Value::Null),
        any::<bool>().prop_map(serde_json::Value::from),
        any::<i64>().prop_map(serde_json::Value::from),
        any::<f64>()
            .prop_filter("finite", |x| x.is_finite())
            .prop_map(serde_json::Value::from),
        "[a-z_$]{0,8}".prop_map(serde_json::Value::from),
    ];
    leaf.prop_recursive(4, 48, 6, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..6).prop_map(serde_json::Value::Array),
            prop::collection::btree_map(
                prop_oneof![
                    Just("model".to_string()),
                    Just("grid".to_string()),
                    Just("n".to_string()),
                    Just("step".to_string()),
                    "[a-z_]{1,8}"
                ],
                inner,
                0..6
            )
            .prop_map(|m| serde_json::Value::Object(m.into_iter().collect())),
        ]
    })
}

/// Every leaf path of a JSON value.
fn leaves(v: &serde_json::Value, at: Vec<String>, out: &mut Vec<Vec<String>>) {
    match v {
        serde_json::Value::Object(m) => {
            for (k, x) in m {
                let mut p = at.clone();
                p.push(k.clone());
                leaves(x, p, out);
            }
        }
        _ => out.push(at),
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn the_loader_never_panics_on_bytes(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        let _ = Manifest::parse(Path::new("fuzz.json"), &bytes);
    }

    #[test]
    fn the_loader_never_panics_on_json(v in json_value()) {
        let _ = Manifest::parse(Path::new("fuzz.json"), v.to_string().as_bytes());
    }

    #[test]
    fn a_changed_leaf_is_accepted_only_within_range(which in any::<prop::sample::Index>(), value in json_value()) {
        let mut doc = base();
        let mut paths = Vec::new();
        leaves(&doc, Vec::new(), &mut paths);
        let path = which.get(&paths).clone();
        let refs: Vec<&str> = path.iter().map(String::as_str).collect();
        set(&mut doc, &refs, value);
        if let Ok(m) = Manifest::parse(Path::new("fuzz.json"), doc.to_string().as_bytes()) {
            let c = &m.config;
            prop_assert!(c.grid.v_star.n >= 1 && c.grid.gamma.n >= 1);
            prop_assert!(c.integration.step > 0.0 && c.integration.step <= c.integration.t_end);
            prop_assert!(c.integration.t_transient >= 0.0 && c.integration.t_transient < c.integration.t_end);
            prop_assert!(c.wandering.alpha > 0.0 && c.wandering.alpha < 2.0);
            prop_assert!(c.model.b > 0.0 && c.model.omega > 0.0);
            prop_assert_eq!(m.key().len(), 64);
        }
    }
}

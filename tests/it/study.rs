//! Studies end to end: keys per variant, reuse of an existing results file, one report
//! for the study, and clear errors for bad study files.

use crate::common::*;

fn study(base: &str, variants: &str) -> String {
    format!(
        r#"{{ "study": "s", "title": "A study", "base": "{base}",
  "claim": {{ "text": "alpha does not matter", "min_jaccard": 0.5 }},
  "variants": {variants} }}"#
    )
}

const ALPHAS: &str = r#"[
  { "label": "alpha=1/3", "set": { "wandering.alpha": 0.3333333333333333 } },
  { "label": "alpha=3/4", "set": { "wandering.alpha": 0.75 } } ]"#;

#[test]
fn a_variant_equal_to_a_manifest_is_that_manifests_results_file() {
    let d = Dir::new();
    d.write("m.json", &small_manifest(6, 6, 60.0));
    d.write("s.json", &study("m.json", ALPHAS));
    let key = d.key("m.json");
    let o = d.run(&["key", "s.json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let lines: Vec<String> = stdout(&o).lines().map(str::to_string).collect();
    assert_eq!(lines.len(), 2);
    assert_eq!(lines[0], format!("{key} alpha=1/3"));
    let other = lines[1].split(' ').next().unwrap().to_string();
    assert_ne!(other, key);

    assert!(d.run(&["run", "m.json"]).status.success());
    let o = d.run(&["run", "s.json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains(&format!(
            "[alpha=1/3] used results/{key}.mcap (verified); no integration"
        )),
        "{e}"
    );
    assert_eq!(e.matches("integrated 36 points").count(), 1, "{e}");
    // A second run integrates nothing at all.
    let o = d.run(&["run", "s.json"]);
    assert!(!stderr(&o).contains("integrated"), "{}", stderr(&o));
    assert!(d.path().join(format!("results/{other}.mcap")).is_file());
}

#[test]
fn a_study_report_has_the_summary_the_figure_and_every_variants_map() {
    let d = Dir::new();
    d.write("m.json", &small_manifest(8, 8, 60.0));
    d.write("s.json", &study("m.json", ALPHAS));
    // Before the run: the report says what to run and writes nothing.
    let o = d.run(&["report", "s.json"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("stickslip run s.json"),
        "{}",
        stderr(&o)
    );
    assert!(!d.path().join("reports").exists());

    assert!(d.run(&["run", "s.json"]).status.success());
    let o = d.run(&["report", "s.json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    for f in [
        "summary.csv",
        "s.svg",
        "report.md",
        "alpha_1_3/map.csv",
        "alpha_3_4/map.csv",
    ] {
        assert!(d.path().join("reports/s").join(f).is_file(), "{f} missing");
    }
    let summary = String::from_utf8(d.read("reports/s/summary.csv")).unwrap();
    let rows: Vec<Vec<&str>> = summary.lines().map(|l| l.split(',').collect()).collect();
    assert_eq!(
        rows[0][..5],
        ["label", "key", "chaotic", "agreement", "jaccard"]
    );
    assert_eq!(
        rows[1][3..5],
        ["1.0000", "1.0000"],
        "the first against itself"
    );
    // The numbers follow from the two maps.
    let maps: Vec<Vec<(String, String)>> = ["alpha_1_3", "alpha_3_4"]
        .iter()
        .map(|v| {
            let text = String::from_utf8(d.read(&format!("reports/s/{v}/map.csv"))).unwrap();
            text.lines()
                .skip(1)
                .map(|l| {
                    let c: Vec<&str> = l.split(',').collect();
                    (c[6].to_string(), c[8].to_string())
                })
                .collect()
        })
        .collect();
    let chaotic = |m: &Vec<(String, String)>| m.iter().filter(|r| r.0 == "1").count();
    assert_eq!(rows[1][2], chaotic(&maps[0]).to_string());
    assert_eq!(rows[2][2], chaotic(&maps[1]).to_string());
    let equal = maps[0]
        .iter()
        .zip(&maps[1])
        .filter(|(a, b)| a.1 == b.1)
        .count();
    let both = maps[0]
        .iter()
        .zip(&maps[1])
        .filter(|(a, b)| a.0 == "1" && b.0 == "1")
        .count();
    let either = maps[0]
        .iter()
        .zip(&maps[1])
        .filter(|(a, b)| a.0 == "1" || b.0 == "1")
        .count();
    assert_eq!(rows[2][3], format!("{:.4}", equal as f64 / 64.0));
    let j = if either == 0 {
        1.0
    } else {
        both as f64 / either as f64
    };
    assert_eq!(rows[2][4], format!("{j:.4}"));
    let md = String::from_utf8(d.read("reports/s/report.md")).unwrap();
    assert!(md.contains("> alpha does not matter"));
    assert!(
        md.contains(if j >= 0.5 {
            "It holds"
        } else {
            "It does not hold"
        }),
        "{md}"
    );
    assert!(md.contains("(s.svg)"));
    // Byte-identical when made again.
    let before = d.read("reports/s/report.md");
    assert!(d.run(&["report", "s.json"]).status.success());
    assert_eq!(d.read("reports/s/report.md"), before);
}

/// `run`, `report` and `key` refuse the study with exit 2, one line naming `want`, and
/// write nothing.
fn refused(d: &Dir, want: &[&str]) {
    let before = d.files();
    for cmd in ["run", "report", "key"] {
        let o = d.run(&[cmd, "s.json"]);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{cmd}: {e}");
        assert!(e.starts_with("error: ") && e.lines().count() == 1, "{e}");
        for w in want {
            assert!(e.contains(w), "{cmd}: expected {w:?} in {e:?}");
        }
        assert!(o.stdout.is_empty());
    }
    assert_eq!(d.files(), before, "nothing may be written");
}

fn with_study(text: &str) -> Dir {
    let d = Dir::new();
    d.write("m.json", &small_manifest(4, 4, 30.0));
    d.write("s.json", text);
    d
}

#[test]
fn a_missing_base_is_named() {
    let d = with_study(&study("nope.json", ALPHAS));
    refused(
        &d,
        &[
            "s.json",
            "`base`",
            "nope.json",
            "relative to the study's folder",
        ],
    );
}

#[test]
fn a_base_that_is_a_study_is_refused() {
    let d = with_study(&study("m.json", ALPHAS));
    d.write("t.json", &study("s.json", ALPHAS).replace("\"s\"", "\"t\""));
    std::fs::rename(d.path().join("t.json"), d.path().join("s2.json")).unwrap();
    std::fs::rename(d.path().join("s.json"), d.path().join("inner.json")).unwrap();
    let text = std::fs::read_to_string(d.path().join("s2.json"))
        .unwrap()
        .replace("\"s.json\"", "\"inner.json\"");
    d.write("s.json", &text);
    refused(&d, &["`base`", "inner.json", "is itself a study"]);
}

#[test]
fn an_unknown_path_gets_a_suggestion() {
    let d = with_study(&study(
        "m.json",
        r#"[ { "label": "a", "set": { "wandering.alpha": 0.5 } },
             { "label": "b", "set": { "wandering.alpah": 0.5 } } ]"#,
    ));
    refused(
        &d,
        &[
            "s.json",
            "`variants[1].set.\"wandering.alpah\"`",
            "unknown field",
            "did you mean `wandering.alpha`?",
        ],
    );
}

#[test]
fn a_bad_value_is_named_by_its_place_in_the_study() {
    let d = with_study(&study(
        "m.json",
        r#"[ { "label": "a", "set": {} }, { "label": "b", "set": { "wandering.alpha": 5 } } ]"#,
    ));
    refused(
        &d,
        &[
            "s.json",
            "`variants[1].set.\"wandering.alpha\"` = 5",
            "0 < alpha < 2",
        ],
    );
}

#[test]
fn duplicate_labels_and_an_empty_list_are_refused() {
    let d = with_study(&study(
        "m.json",
        r#"[ { "label": "a", "set": {} }, { "label": "a", "set": { "wandering.alpha": 0.5 } } ]"#,
    ));
    refused(&d, &["`variants[1].label`", "\"a\"", "unique"]);
    let d = with_study(&study(
        "m.json",
        r#"[ { "label": "a/b", "set": {} }, { "label": "a=b", "set": { "wandering.alpha": 0.5 } } ]"#,
    ));
    refused(&d, &["`variants[1].label`", "a_b"]);
    let d = with_study(&study("m.json", "[]"));
    refused(&d, &["`variants`", "empty"]);
}

#[test]
fn unknown_keys_of_the_study_file_itself_are_refused() {
    let d = with_study(&study("m.json", ALPHAS).replace("\"title\"", "\"titel\""));
    refused(
        &d,
        &["s.json", "unknown field `titel`", "did you mean `title`?"],
    );
}

#[test]
fn the_study_schema_accepts_the_shipped_studies() {
    let root = crate::common::root();
    let schema: serde_json::Value =
        serde_json::from_slice(&std::fs::read(root.join("experiments/study.schema.json")).unwrap())
            .unwrap();
    let v = jsonschema::validator_for(&schema).expect("a valid schema");
    let mut n = 0;
    for e in std::fs::read_dir(root.join("experiments")).unwrap() {
        let p = e.unwrap().path();
        let j: serde_json::Value = serde_json::from_slice(&std::fs::read(&p).unwrap()).unwrap();
        if j.get("study").is_some() {
            assert!(v.is_valid(&j), "{} fails the study schema", p.display());
            let o = std::process::Command::new(BIN)
                .args(["key", p.to_str().unwrap()])
                .output()
                .unwrap();
            assert!(o.status.success(), "{}: {}", p.display(), stderr(&o));
            n += 1;
        }
    }
    assert!(n >= 5);
    let mut bad = serde_json::from_str::<serde_json::Value>(&study("m.json", ALPHAS)).unwrap();
    bad["variants"] = serde_json::json!([]);
    assert!(!v.is_valid(&bad));
}

//! The golden records (`experiments/golden-*.json`) recomputed from scratch: every number
//! of their committed CSV files, byte for byte. CI's `make golden` regenerates the same
//! reports and diffs all of `reports/`; this test puts the numbers under `make test` too,
//! so that a change to the engine paths only these records cover (`rk4-event` with the
//! exponent and the 0-1 test, the basin kind) fails where cargo-mutants and a developer
//! look first. The Markdown is left out: it names the engine's source fingerprint, which
//! moves with any edit, and CI compares it.

use crate::common::{stderr, Dir};

fn root() -> std::path::PathBuf {
    crate::common::root()
}

/// Run and report `name` in a scratch folder holding a copy of `experiments/`, then compare
/// each committed `reports/<name>/*.csv` with the one written there.
fn recompute(name: &str) {
    let d = Dir::new();
    for e in std::fs::read_dir(root().join("experiments")).unwrap() {
        let p = e.unwrap().path();
        let file = p.file_name().unwrap().to_str().unwrap().to_string();
        d.write(
            &format!("experiments/{file}"),
            &std::fs::read_to_string(&p).unwrap(),
        );
    }
    let manifest = format!("experiments/{name}.json");
    for verb in ["run", "report"] {
        let o = d.run(&[verb, &manifest]);
        assert!(o.status.success(), "{verb} {name}: {}", stderr(&o));
    }
    let committed = root().join("reports").join(name);
    let mut csvs: Vec<_> = std::fs::read_dir(&committed)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "csv"))
        .collect();
    csvs.sort();
    assert!(!csvs.is_empty(), "{name}: no committed CSV");
    for p in csvs {
        let file = p.file_name().unwrap().to_str().unwrap();
        let fresh = String::from_utf8(d.read(&format!("reports/{name}/{file}"))).unwrap();
        let kept = std::fs::read_to_string(&p).unwrap();
        if fresh != kept {
            let (n, (a, b)) = kept
                .lines()
                .zip(fresh.lines())
                .enumerate()
                .find(|(_, (a, b))| a != b)
                .unwrap_or((0, ("(lengths differ)", "")));
            panic!(
                "reports/{name}/{file} is not what the engine computes now; first difference \
                 at line {}:\n  committed: {a}\n  computed:  {b}\n(if the change is meant, \
                 `make golden` rewrites the reports: commit them with it)",
                n + 1
            );
        }
    }
}

#[test]
fn the_event_integrator_with_both_indicators_reproduces_its_golden_record() {
    recompute("golden-indicators");
}

#[test]
#[ignore = "slow tier: the basin golden record, two values to t = 300 (CI also diffs it by make golden)"]
fn the_basin_kind_reproduces_its_golden_record() {
    recompute("golden-basin");
}

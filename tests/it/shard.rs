//! Shards end to end: separate processes with different thread counts merge to the bytes
//! of a single run; a merge refuses missing, damaged, foreign and mixed shards and writes
//! nothing; Slurm array variables map onto shards; a killed shard resumes.

use crate::common::*;

struct Setup {
    d: Dir,
    key: String,
    single: Vec<u8>,
}

fn setup(nv: usize, ng: usize, t_end: f64) -> Setup {
    setup_with(&small_manifest(nv, ng, t_end))
}

fn setup_with(manifest: &str) -> Setup {
    let d = Dir::new();
    d.write("m.json", manifest);
    let key = d.key("m.json");
    assert!(d
        .run(&["run", "m.json", "--results", "single"])
        .status
        .success());
    let single = d.read(&format!("single/{key}.mcap"));
    Setup { d, key, single }
}

fn shard(d: &Dir, k: usize, n: usize, threads: usize) {
    let o = d.run(&[
        "run",
        "m.json",
        "--shard",
        &format!("{k}/{n}"),
        "--threads",
        &threads.to_string(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn shards_in_separate_processes_merge_to_the_bytes_of_a_single_run() {
    let s = setup(12, 10, 60.0);
    // Any order, any thread count.
    shard(&s.d, 3, 3, 2);
    shard(&s.d, 1, 3, 1);
    shard(&s.d, 2, 3, 3);
    let o = s.d.run(&["merge", "m.json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(s.d.read(&format!("results/{}.mcap", s.key)), s.single);
    // A report of the merged file equals one of the single run.
    assert!(s.d.run(&["report", "m.json"]).status.success());
    assert!(s
        .d
        .run(&["report", "m.json", "--results", "single", "--reports", "r2"])
        .status
        .success());
    assert_eq!(
        s.d.read("reports/small/report.md"),
        s.d.read("r2/small/report.md")
    );
}

#[test]
fn run_without_shard_merges_a_complete_set_by_itself() {
    let s = setup(8, 8, 60.0);
    shard(&s.d, 1, 2, 1);
    shard(&s.d, 2, 2, 2);
    let o = s.d.run(&["run", "m.json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("merging them instead of integrating"),
        "{}",
        stderr(&o)
    );
    assert!(!stderr(&o).contains("integrated"), "{}", stderr(&o));
    assert_eq!(s.d.read(&format!("results/{}.mcap", s.key)), s.single);
}

/// `merge` fails with exit 1, names every string of `want`, and writes no record.
fn merge_refused(s: &Setup, want: &[&str]) {
    let o = s.d.run(&["merge", "m.json"]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    for w in want {
        assert!(e.contains(w), "expected {w:?} in {e}");
    }
    assert!(e.contains("nothing was written"), "{e}");
    assert!(!s.d.path().join(format!("results/{}.mcap", s.key)).exists());
}

#[test]
fn merge_refuses_missing_damaged_foreign_and_mixed_shards() {
    let s = setup(8, 8, 60.0);
    merge_refused(&s, &["no shard file", "--shard K/N"]);
    shard(&s.d, 1, 3, 1);
    shard(&s.d, 3, 3, 1);
    merge_refused(&s, &["shard 2/3 is missing"]);

    // A shard of another manifest under this key's name.
    let other = Dir::new();
    other.write(
        "m.json",
        &small_manifest(8, 8, 60.0).replace("\"x\": 1.0", "\"x\": 0.9"),
    );
    assert!(other
        .run(&["run", "m.json", "--shard", "2/3"])
        .status
        .success());
    let okey = other.key("m.json");
    let name = |k: &str| format!("results/{k}.shard-2-of-3.mcap");
    std::fs::copy(
        other.path().join(name(&okey)),
        s.d.path().join(name(&s.key)),
    )
    .unwrap();
    merge_refused(&s, &["shard-2-of-3.mcap belongs to another key"]);

    // A damaged shard: one flipped byte in the middle.
    shard(&s.d, 2, 3, 1); // set aside the foreign one and compute the real one
    let p = s.d.path().join(name(&s.key));
    let mut bytes = std::fs::read(&p).unwrap();
    let mid = bytes.len() / 2;
    bytes[mid] ^= 0x55;
    std::fs::write(&p, bytes).unwrap();
    merge_refused(&s, &["shard-2-of-3.mcap damaged"]);

    // Shards of two splits.
    shard(&s.d, 2, 3, 1);
    shard(&s.d, 1, 2, 1);
    merge_refused(&s, &["2 different splits (N = 2, 3)"]);
    // Once the stray split is gone the merge goes through.
    std::fs::remove_file(
        s.d.path()
            .join(format!("results/{}.shard-1-of-2.mcap", s.key)),
    )
    .unwrap();
    assert!(s.d.run(&["merge", "m.json"]).status.success());
    assert_eq!(s.d.read(&format!("results/{}.mcap", s.key)), s.single);
    // Nothing the user computed was deleted: the foreign and the damaged shard are kept.
    let aside =
        s.d.files()
            .into_iter()
            .filter(|f| f.contains(".damaged"))
            .count();
    assert_eq!(aside, 2, "{:?}", s.d.files());
}

fn slurm(d: &Dir, vars: &[(&str, &str)]) -> std::process::Output {
    let mut c = d.cmd(&["run", "m.json"]);
    for (k, v) in vars {
        c.env(k, v);
    }
    c.output().unwrap()
}

#[test]
fn a_slurm_array_task_is_a_shard_and_other_arrays_are_refused() {
    let s = setup(8, 8, 60.0);
    for (id, min) in [("0", "0"), ("1", "0")] {
        let o = slurm(
            &s.d,
            &[
                ("SLURM_ARRAY_TASK_ID", id),
                ("SLURM_ARRAY_TASK_MIN", min),
                ("SLURM_ARRAY_TASK_MAX", "1"),
                ("SLURM_ARRAY_TASK_COUNT", "2"),
                ("SLURM_CPUS_PER_TASK", "1"),
            ],
        );
        assert!(o.status.success(), "{}", stderr(&o));
        let k = id.parse::<usize>().unwrap() + 1;
        assert!(
            stdout(&o).contains(&format!("shard-{k}-of-2.mcap")),
            "{}",
            stdout(&o)
        );
        assert!(stderr(&o).contains("on 1 threads"), "{}", stderr(&o));
    }
    assert!(s.d.run(&["merge", "m.json"]).status.success());
    assert_eq!(s.d.read(&format!("results/{}.mcap", s.key)), s.single);
    // --array=1-7:3 (a step): tasks 1, 4, 7.
    let o = slurm(
        &s.d,
        &[
            ("SLURM_ARRAY_TASK_ID", "4"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
            ("SLURM_ARRAY_TASK_MAX", "7"),
            ("SLURM_ARRAY_TASK_COUNT", "3"),
        ],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("not a plain contiguous range"),
        "{}",
        stderr(&o)
    );
    let o = s.d.run(&["run", "m.json", "--shard", "4/3"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("1 <= K <= N"), "{}", stderr(&o));
    // A thread count Slurm gives that is not one is refused, naming the variable.
    for bad in ["two", "0"] {
        let o = slurm(&s.d, &[("SLURM_CPUS_PER_TASK", bad)]);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains("SLURM_CPUS_PER_TASK"), "{}", stderr(&o));
    }
}

#[test]
fn a_killed_shard_resumes_to_the_same_bytes() {
    let s = setup_with(&sparse(&small_manifest(40, 40, 60.0), 8));
    let partial =
        s.d.path()
            .join(format!("results/{}.shard-1-of-2.partial", s.key));
    let mut child =
        s.d.cmd(&["run", "m.json", "--shard", "1/2", "--threads", "1"])
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
    kill_after_checkpoints(&mut child, &partial, 1);
    let o =
        s.d.run(&["run", "m.json", "--shard", "1/2", "--threads", "2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("resumed "), "{}", stderr(&o));
    shard(&s.d, 2, 2, 2);
    assert!(s.d.run(&["merge", "m.json"]).status.success());
    assert_eq!(s.d.read(&format!("results/{}.mcap", s.key)), s.single);
}

fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::{Digest, Sha256};
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

use crate::common::provenance_prop as prop;

#[test]
fn every_run_writes_provenance_beside_its_file_with_the_hashes_of_inputs_and_outputs() {
    let s = setup(8, 8, 60.0);
    let doc: serde_json::Value =
        serde_json::from_slice(&s.d.read(&format!("single/{}.provenance.json", s.key))).unwrap();
    assert_eq!(doc["@type"], "CreateAction");
    assert_eq!(doc["instrument"]["name"], "stickslip");
    assert_eq!(doc["result"][0]["sha256"], sha256_hex(&s.single));
    assert_eq!(doc["object"][0]["sha256"], sha256_hex(&s.d.read("m.json")));
    assert_eq!(prop(&doc, "key").unwrap(), &serde_json::json!(s.key));
    assert!(prop(&doc, "simd").is_some() && prop(&doc, "host").is_some());
    assert!(doc["startTime"].as_str().unwrap().ends_with('Z'));
    // Shards and merges too, with the shard and the shard files as inputs.
    shard(&s.d, 1, 2, 1);
    shard(&s.d, 2, 2, 2);
    let doc: serde_json::Value = serde_json::from_slice(
        &s.d.read(&format!("results/{}.shard-2-of-2.provenance.json", s.key)),
    )
    .unwrap();
    assert_eq!(prop(&doc, "shard").unwrap(), "2/2");
    assert_eq!(prop(&doc, "threads").unwrap(), 2);
    assert!(s.d.run(&["merge", "m.json"]).status.success());
    let doc: serde_json::Value =
        serde_json::from_slice(&s.d.read(&format!("results/{}.provenance.json", s.key))).unwrap();
    assert_eq!(doc["object"].as_array().unwrap().len(), 3);
    // The record itself carries none of it: the merged bytes equal the single run's.
    assert_eq!(s.d.read(&format!("results/{}.mcap", s.key)), s.single);
}

#[test]
fn explain_names_the_field_that_makes_two_keys_differ() {
    let d = Dir::new();
    d.write("a.json", &small_manifest(4, 4, 30.0));
    d.write(
        "b.json",
        &small_manifest(4, 4, 30.0).replace("\"delta_rel\": 0.005", "\"delta_rel\": 0.01"),
    );
    d.write(
        "c.json",
        &small_manifest(4, 4, 30.0).replace("\"title\": \"A small map\"", "\"title\": \"Other\""),
    );
    let o = d.run(&["explain", "a.json", "b.json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("The keys differ."), "{out}");
    assert!(
        out.contains("wandering.delta_rel: 0.005 in A, 0.01 in B"),
        "{out}"
    );
    assert!(out.contains("Resolved fields that differ (1)"), "{out}");
    assert!(out.contains("The engine is the same"), "{out}");
    // A title is not part of the key.
    let o = d.run(&["explain", "a.json", "c.json"]);
    assert!(stdout(&o).contains("Same key"), "{}", stdout(&o));
    // Against its own results file, and against a shard of another manifest.
    assert!(d.run(&["run", "a.json"]).status.success());
    let key = d.key("a.json");
    let o = d.run(&["explain", "a.json", &format!("results/{key}.mcap")]);
    assert!(stdout(&o).contains("Same key"), "{}", stdout(&o));
    assert!(d.run(&["run", "b.json", "--shard", "1/2"]).status.success());
    let bkey = d.key("b.json");
    let o = d.run(&[
        "explain",
        "a.json",
        &format!("results/{bkey}.shard-1-of-2.mcap"),
    ]);
    assert!(stdout(&o).contains("(shard file)"), "{}", stdout(&o));
    assert!(stdout(&o).contains("wandering.delta_rel"), "{}", stdout(&o));
    // A bad manifest is a usage error.
    d.write("bad.json", "{");
    assert_eq!(
        d.run(&["explain", "a.json", "bad.json"]).status.code(),
        Some(2)
    );
    d.write(
        "s.json",
        r#"{ "study": "s", "base": "a.json", "variants": [ { "label": "x", "set": {} } ] }"#,
    );
    let o = d.run(&["explain", "s.json", "a.json"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("a study stands for several keys"),
        "{}",
        stderr(&o)
    );
}

/// Rewrite the shard file at `path` with `change` applied to each part message (its key,
/// its part's name and the verdict as `data`), with valid CRCs and the shard's own metadata.
fn forge_shard(path: &std::path::Path, change: impl Fn(&mut serde_json::Value)) {
    use stickslip::record::channels::Channels;
    use stickslip::record::schema::METADATA_NAME;
    use stickslip::run::figure_shard::TOPIC_PART;
    let bytes = std::fs::read(path).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let chan = summary.channels.values().next().unwrap().clone();
    let schema = serde_json::from_slice(&chan.schema.as_ref().unwrap().data).unwrap();
    let cursor = std::io::Cursor::new(Vec::new());
    let channels = vec![(TOPIC_PART, "stickslip.ShardPart", schema)];
    let mut w = Channels::create(cursor, stickslip::manifest::ENGINE, channels).unwrap();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let mut v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
        change(&mut v);
        w.put(TOPIC_PART, m.log_time, &serde_json::to_vec(&v).unwrap())
            .unwrap();
    }
    let meta = stickslip::record::read::metadata(&bytes).unwrap();
    let forged = w.finish(METADATA_NAME, meta, None).unwrap().into_inner();
    std::fs::write(path, forged).unwrap();
}

/// A shard whose verdicts no classifier of its config could give (a divergence after the
/// end of the run, a period beyond what a verdict holds), with valid CRCs, is refused by
/// `merge` and `verify`, naming the point and the field: a merge writes the record from
/// those verdicts, and that record would not read back.
#[test]
fn a_shard_whose_verdicts_no_run_could_give_is_refused() {
    let s = setup(8, 8, 60.0);
    type Change = fn(&mut serde_json::Value);
    let cases: [(Change, &str); 2] = [
        (
            |v| v["k_star"] = 1_000_000_000u64.into(),
            "(id 32)\": k_star 1000000000 is outside the observed window",
        ),
        (
            |v| v["period"] = (1u64 << 32).into(),
            "invalid value: integer `4294967296`, expected u32",
        ),
    ];
    for (change, said) in cases {
        shard(&s.d, 1, 2, 1);
        shard(&s.d, 2, 2, 1);
        let name = format!("results/{}.shard-2-of-2.mcap", s.key);
        let path = s.d.path().join(&name);
        forge_shard(&path, |v| {
            if v["part"].as_str().unwrap().ends_with("(id 32)") {
                change(&mut v["data"])
            }
        });
        let o = s.d.run(&["verify", &name]);
        assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
        assert!(stderr(&o).contains(said), "{}", stderr(&o));
        merge_refused(&s, &[said]);
        std::fs::remove_file(&path).unwrap();
    }
}

/// `inspect` of a map's shard file tells its kind, split and how many of the grid's points
/// it holds; `--point` refuses it (a shard holds no trajectories) with exit status 2.
#[test]
fn inspect_tells_a_shard_and_refuses_a_point_of_it() {
    let s = setup(8, 8, 30.0);
    shard(&s.d, 2, 3, 1);
    let name = format!("results/{}.shard-2-of-3.mcap", s.key);
    let o = s.d.run(&["inspect", &name]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    // 64 points in batches of 32: shard 2 of 3 owns the second batch.
    assert!(out.contains("kind:    map"), "{out}");
    assert!(out.contains("shard:   2/3, 32 of the 64 points"), "{out}");
    assert!(out.contains(&format!("key:     {}", s.key)), "{out}");
    let o = s.d.run(&["inspect", &name, "--point", "1,1"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("this is a shard file"),
        "{}",
        stderr(&o)
    );
}

//! `stickslip verify` recomputes a sample of a file and names every point and field that
//! differs, on files forged with valid CRCs (written by the record's own shard writer).

use crate::common::*;
use stickslip::classify::Class;
use stickslip::kinds::map::Map;
use stickslip::run::figure_shard::{read_shard, write_shard};

/// A 40 x 40 map run as one shard, and the path of its shard file.
fn shard_of(d: &Dir) -> String {
    d.write("m.json", &small_manifest(40, 40, 30.0));
    let o = d.run(&["run", "m.json", "--shard", "1/1"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let key = stdout(&d.run(&["key", "m.json"])).trim().to_string();
    format!("results/{key}.shard-1-of-1.mcap")
}

/// Rewrite the shard at `path` into `out` with `change` applied to its verdicts.
fn forge(
    d: &Dir,
    path: &str,
    out: &str,
    change: impl Fn(&mut [(usize, stickslip::classify::Verdict)]),
) {
    let rec = read_shard::<Map>(&d.read(path)).expect("a shard");
    let mut verdicts = rec.parts.clone();
    change(&mut verdicts);
    let held: Vec<_> = verdicts.iter().map(|(id, v)| (*id, v)).collect();
    let w = write_shard::<Map, _>(
        std::io::Cursor::new(Vec::new()),
        &rec.config,
        &rec.key,
        (rec.k, rec.n),
        &held,
    )
    .expect("written");
    d.write_bytes(out, &w.into_inner());
}

#[test]
fn an_honest_file_verifies_and_a_forged_one_is_named_point_and_field() {
    let d = Dir::new();
    let shard = shard_of(&d);
    let o = d.run(&["verify", &shard, "--sample", "1600"]);
    assert!(o.status.success(), "{}{}", stdout(&o), stderr(&o));
    assert!(
        stdout(&o).contains("verified 1600 of the 1600 points"),
        "{}",
        stdout(&o)
    );
    // The merged results file verifies too, with the default sample.
    assert!(d.run(&["merge", "m.json"]).status.success());
    let o = d.run(&["verify", "m.json"]);
    assert!(o.status.success(), "{}{}", stdout(&o), stderr(&o));
    assert!(
        stdout(&o).contains("verified 459 of the 1600 points"),
        "{}",
        stdout(&o)
    );

    // One verdict flipped, one amplitude changed in its last bit: valid CRCs, same key.
    forge(&d, &shard, "forged.mcap", |v| {
        let flip = &mut v[100].1;
        flip.class = if flip.class == Class::Chaotic {
            Class::Regular
        } else {
            Class::Chaotic
        };
        let a = &mut v[777].1.amplitude;
        *a = f64::from_bits(a.to_bits() ^ 1);
    });
    let before = d.read("forged.mcap");
    let o = d.run(&["verify", "forged.mcap", "--sample", "1600"]);
    assert_eq!(o.status.code(), Some(1), "{}", stdout(&o));
    let out = stdout(&o);
    let node = |id: usize| format!("({}, {}) (id {id})", id % 40 + 1, id / 40 + 1);
    assert!(
        out.contains(&format!("point {}: `class`", node(100))),
        "{out}"
    );
    assert!(
        out.contains(&format!("point {}: `amplitude`", node(777))),
        "{out}"
    );
    assert!(
        stderr(&o).contains("2 of the 1600 points checked differ"),
        "{}",
        stderr(&o)
    );
    assert_eq!(
        d.read("forged.mcap"),
        before,
        "verify never changes the file"
    );
}

/// Rewrite the map record at `path` into `out` with `change` applied to each message (as
/// JSON), keeping its channels, metadata and attachment: valid CRCs, the same key.
fn forge_record(d: &Dir, path: &str, out: &str, change: impl Fn(&str, &mut serde_json::Value)) {
    forge_with(d, path, out, stickslip::manifest::ENGINE, change)
}

/// [`forge_record`] for a record whose header names `library` (a kind's engine).
pub(crate) fn forge_with(
    d: &Dir,
    path: &str,
    out: &str,
    library: &str,
    change: impl Fn(&str, &mut serde_json::Value),
) {
    use stickslip::record::channels::Channels;
    let bytes = d.read(path);
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let mut chans: Vec<_> = summary.channels.values().cloned().collect();
    chans.sort_by_key(|c| c.id);
    let leak = |s: &str| -> &'static str { Box::leak(s.to_string().into_boxed_str()) };
    let channels = chans
        .iter()
        .map(|c| {
            let s = c.schema.as_ref().unwrap();
            let schema = serde_json::from_slice(&s.data).unwrap();
            (leak(&c.topic), leak(&s.name), schema)
        })
        .collect();
    let cursor = std::io::Cursor::new(Vec::new());
    let mut w = Channels::create(cursor, library, channels).unwrap();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let mut v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
        change(&m.channel.topic, &mut v);
        let body = serde_json::to_vec(&v).unwrap();
        w.put(leak(&m.channel.topic), m.log_time, &body).unwrap();
    }
    let meta = stickslip::record::read::metadata(&bytes).unwrap();
    // A shard file has no attachment.
    let config = summary
        .attachment_indexes
        .first()
        .map(|index| mcap::read::attachment(&bytes, index).unwrap().data.to_vec());
    let name = stickslip::record::schema::METADATA_NAME;
    let forged = w.finish(name, meta, config).unwrap().into_inner();
    d.write_bytes(out, &forged);
}

#[test]
fn a_changed_trajectory_sample_of_a_recorded_point_is_named() {
    let d = Dir::new();
    d.write("m.json", &small_manifest(20, 20, 10.0));
    assert!(d.run(&["run", "m.json"]).status.success());
    let key = stdout(&d.run(&["key", "m.json"])).trim().to_string();
    let file = format!("results/{key}.mcap");
    let rec = stickslip::record::read(&d.read(&file)).unwrap();
    let traced = rec.points.iter().filter(|p| p.recorded).count();
    let target = rec
        .points
        .iter()
        .find(|p| p.recorded && p.point > 100)
        .unwrap();
    let (id, node) = (target.point, format!("({}, {})", target.i, target.j));

    // The forger itself changes nothing that verify sees.
    forge_record(&d, &file, "same.mcap", |_, _| {});
    let o = d.run(&["verify", "same.mcap", "--sample", "400"]);
    assert!(o.status.success(), "{}{}", stdout(&o), stderr(&o));
    assert!(
        stdout(&o).contains(&format!(
            "({traced} of them recorded, with their trajectories"
        )),
        "{}",
        stdout(&o)
    );

    // One sample of one recorded trajectory, x changed in its last bit.
    let k = 40;
    forge_record(&d, &file, "forged.mcap", |topic, v| {
        if topic == "/stickslip/trajectory" && v["point"] == id && v["k"] == k {
            let x = v["x"].as_f64().unwrap();
            v["x"] = serde_json::json!(f64::from_bits(x.to_bits() ^ 1));
        }
    });
    let o = d.run(&["verify", "forged.mcap", "--sample", "400"]);
    assert_eq!(o.status.code(), Some(1), "{}", stdout(&o));
    let want = format!("point {node} (id {id}): `trajectory k={k}: x`");
    assert!(stdout(&o).contains(&want), "{want} in {}", stdout(&o));
    assert!(
        stderr(&o).contains("1 of the 400 points checked differs"),
        "{}",
        stderr(&o)
    );

    // What the viewers plot of it: its entry in one message of each plot topic.
    for (topic, field) in [
        ("/stickslip/samples", "separation"),
        ("/stickslip/samples_x", "x_neighbour"),
    ] {
        forge_record(&d, &file, "plotted.mcap", |t, v| {
            if t == topic && v["k"] == k {
                for p in v["points"].as_array_mut().unwrap() {
                    if p["point"] == id {
                        let x = p[field].as_f64().unwrap();
                        p[field] = serde_json::json!(f64::from_bits(x.to_bits() ^ 1));
                    }
                }
            }
        });
        let o = d.run(&["verify", "plotted.mcap", "--sample", "400"]);
        assert_eq!(o.status.code(), Some(1), "{topic}: {}", stdout(&o));
        let series = topic.trim_start_matches("/stickslip/");
        let want = format!("point {node} (id {id}): `{series} k={k}: {field}`");
        assert!(stdout(&o).contains(&want), "{want} in {}", stdout(&o));
    }
}

#[test]
fn the_default_sample_catches_one_percent_of_verdicts_flipped() {
    let d = Dir::new();
    let shard = shard_of(&d);
    // 16 of 1600 verdicts (1%), spread over the grid.
    forge(&d, &shard, "forged.mcap", |v| {
        for k in (0..1600).step_by(100) {
            let p = &mut v[k + 37].1;
            p.class = if p.class == Class::Chaotic {
                Class::Regular
            } else {
                Class::Chaotic
            };
        }
    });
    let o = d.run(&["verify", "forged.mcap"]);
    assert_eq!(o.status.code(), Some(1), "{}{}", stdout(&o), stderr(&o));
    assert!(stdout(&o).contains("`class`"), "{}", stdout(&o));
}

#[test]
fn bad_arguments_and_other_kinds_are_refused() {
    let d = Dir::new();
    d.write("m.json", &small_manifest(4, 4, 30.0));
    assert_eq!(
        d.run(&["verify", "m.json", "--sample", "0"]).status.code(),
        Some(2)
    );
    // A manifest without results: exit 1, naming the missing file.
    let o = d.run(&["verify", "m.json"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("results/"), "{}", stderr(&o));
    let o = d.run(&["verify", "nope.json"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

/// The JSON body of the provenance a verify wrote beside `file`.
fn verify_provenance(d: &Dir, file: &str) -> serde_json::Value {
    let p = file.replace(".mcap", ".verify.json");
    serde_json::from_slice(&d.read(&p)).expect("a verify's provenance")
}

fn sha256(bytes: &[u8]) -> String {
    use sha2::{Digest, Sha256};
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

#[test]
fn every_kind_verifies_by_part_and_a_forged_part_is_named() {
    let d = Dir::new();
    d.write("map.json", &small_manifest(4, 4, 30.0));
    d.write("orbit.json", crate::kinds::ORBIT);
    d.write("points.json", crate::kinds::PORTRAIT);
    d.write("law.json", crate::kinds::FRICTION);
    d.write(
        "b.json",
        &crate::basin::kind::basin(r#", "at": { "v_star": 0.11, "gamma": 0.74 }"#),
    );
    for (m, parts) in [
        ("orbit.json", 3),
        ("points.json", 2),
        ("law.json", 1),
        ("b.json", 1),
    ] {
        assert!(d.run(&["run", m]).status.success(), "{m}");
        let o = d.run(&["verify", m]);
        assert!(o.status.success(), "{m}: {}{}", stdout(&o), stderr(&o));
        let noun = if parts == 1 { "part" } else { "parts" };
        let want = format!("verified {parts} of the {parts} {noun}");
        assert!(stdout(&o).contains(&want), "{m}: {}", stdout(&o));
    }
    let library = stickslip::manifest::kinds::FIGURE_ENGINE;
    // One section point of the sweep up, in its last bit.
    let file = format!("results/{}.mcap", d.key("orbit.json"));
    forge_with(&d, &file, "orbit-forged.mcap", library, |topic, v| {
        if topic == "/stickslip/orbit" && v["sweep"] == "up" && v["k"] == 3 {
            let x = v["x"][2].as_f64().unwrap();
            v["x"][2] = serde_json::json!(f64::from_bits(x.to_bits() ^ 1));
        }
    });
    let o = d.run(&["verify", "orbit-forged.mcap"]);
    assert_eq!(o.status.code(), Some(1), "{}", stdout(&o));
    assert!(stdout(&o).contains("part up: `[2].x[2]`"), "{}", stdout(&o));
    assert!(
        stderr(&o).contains("1 of the 3 parts checked differs"),
        "{}",
        stderr(&o)
    );
    // A sample of one part checks one sweep only.
    for seed in ["1", "2", "3", "4"] {
        let o = d.run(&[
            "verify",
            "orbit-forged.mcap",
            "--sample",
            "1",
            "--seed",
            seed,
        ]);
        match o.status.success() {
            true => assert!(
                stdout(&o).contains("verified 1 of the 3 parts"),
                "{}",
                stdout(&o)
            ),
            false => assert!(
                stderr(&o).contains("1 of the 1 part checked differs"),
                "{}",
                stderr(&o)
            ),
        }
    }
    // A portrait's stick share, and a basin's attractor table.
    let file = format!("results/{}.mcap", d.key("points.json"));
    forge_with(&d, &file, "points-forged.mcap", library, |topic, v| {
        if topic == "/stickslip/portrait" && v["point"] == 1 {
            v["stick_fraction"] = serde_json::json!(0.5);
        }
    });
    let o = d.run(&["verify", "points-forged.mcap"]);
    assert_eq!(o.status.code(), Some(1), "{}", stdout(&o));
    assert!(
        stdout(&o).contains("part point-1: `summary.stick_fraction` is 0.5"),
        "{}",
        stdout(&o)
    );
    let file = format!("results/{}.mcap", d.key("b.json"));
    forge_with(&d, &file, "b-forged.mcap", library, |topic, v| {
        if topic == "/stickslip/attractors" {
            v["unbounded"] = serde_json::json!(v["unbounded"].as_u64().unwrap() + 1);
        }
    });
    let o = d.run(&["verify", "b-forged.mcap"]);
    assert_eq!(o.status.code(), Some(1), "{}", stdout(&o));
    assert!(
        stdout(&o).contains("part value-1: `attractors.unbounded`"),
        "{}",
        stdout(&o)
    );
}

#[test]
fn run_and_report_verify_a_cached_file_before_they_reuse_it() {
    let d = Dir::new();
    d.write("m.json", &small_manifest(40, 40, 10.0));
    assert!(d.run(&["run", "m.json"]).status.success());
    let file = format!("results/{}.mcap", d.key("m.json"));
    let honest = d.read(&file);
    // Every amplitude changed in its last bit, with the threshold the writer derives from it
    // (alpha A): valid CRCs, the same key and config, every message consistent.
    forge_record(&d, &file, "forged.mcap", |topic, v| {
        if topic == "/stickslip/point" {
            let a = f64::from_bits(v["amplitude"].as_f64().unwrap().to_bits() ^ 1);
            v["amplitude"] = serde_json::json!(a);
            v["threshold"] = serde_json::json!(0.3333333333333333 * a);
        }
    });
    let forged = d.read("forged.mcap");
    d.write_bytes(&file, &forged);
    // Without --verify the forgery passes the checks of CRC, key and config.
    let o = d.run(&["run", "m.json"]);
    assert!(
        stderr(&o).contains("(verified); no integration"),
        "{}",
        stderr(&o)
    );

    let o = d.run(&["report", "m.json", "--verify"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stdout(&o).contains("`amplitude`"), "{}", stdout(&o));
    assert!(stderr(&o).contains("no report written"), "{}", stderr(&o));
    assert!(!d.path().join("reports").exists(), "no report is written");
    let p = verify_provenance(&d, &file);
    assert_eq!(p["@type"], "CheckAction");
    assert_eq!(p["object"]["sha256"], sha256(&forged));
    assert_eq!(p["result"]["value"], "differs");
    assert_eq!(p["result"]["sample"], 459);
    assert_eq!(p["result"]["seed"], 1);

    let o = d.run(&["run", "m.json", "--verify=100"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("differ from this binary's results"),
        "{}",
        stderr(&o)
    );
    assert_eq!(d.read(&file), honest, "recomputed");
    assert_eq!(d.read(&format!("{file}.unverified")), forged, "kept aside");
    let o = d.run(&["run", "m.json", "--verify"]);
    assert!(
        stderr(&o).contains("verified 459 of the 1600 points"),
        "{}",
        stderr(&o)
    );
    assert!(
        stderr(&o).contains("(verified); no integration"),
        "{}",
        stderr(&o)
    );
    let o = d.run(&["report", "m.json", "--verify=50"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let p = verify_provenance(&d, &file);
    assert_eq!(p["object"]["sha256"], sha256(&honest));
    assert_eq!(p["result"]["value"], "agrees");
    assert_eq!(p["result"]["checked"], 50);
    // --verify takes its value after `=` only, and at least 1.
    assert_eq!(
        d.run(&["run", "m.json", "--verify=0"]).status.code(),
        Some(2)
    );
}

#[test]
fn shards_computed_on_every_simd_path_verify_on_another_and_merge_verified() {
    use stickslip::integrate::simd::SimdPath;
    let d = Dir::new();
    d.write("m.json", &small_manifest(40, 40, 30.0));
    let paths: Vec<&str> = SimdPath::NAMES
        .into_iter()
        .filter(|n| SimdPath::parse(n).unwrap().supported())
        .collect();
    let n = paths.len();
    let key = d.key("m.json");
    for (k, path) in paths.iter().enumerate() {
        let shard = format!("{}/{n}", k + 1);
        let o = d.run_env(
            &["run", "m.json", "--shard", &shard],
            "STICKSLIP_SIMD",
            path,
        );
        assert!(o.status.success(), "{}", stderr(&o));
        // Each shard is recomputed on the next path and agrees bit for bit.
        let other = paths[(k + 1) % n];
        let file = format!("results/{key}.shard-{}-of-{n}.mcap", k + 1);
        let o = d.run_env(
            &["verify", &file, "--sample", "1600"],
            "STICKSLIP_SIMD",
            other,
        );
        assert!(o.status.success(), "{} on {other}: {}", file, stdout(&o));
        assert_eq!(verify_provenance(&d, &file)["result"]["value"], "agrees");
    }
    let o = d.run(&["merge", "m.json", "--verify"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stderr(&o).matches("verified ").count(), n, "{}", stderr(&o));
    let merged = d.read(&format!("results/{key}.mcap"));
    let single = Dir::new();
    single.write("m.json", &small_manifest(40, 40, 30.0));
    assert!(single.run(&["run", "m.json"]).status.success());
    assert_eq!(merged, single.read(&format!("results/{key}.mcap")));

    // A shard with one verdict forged stops a verified merge, which writes nothing.
    let first = format!("results/{key}.shard-1-of-{n}.mcap");
    forge(&d, &first, &first, |v| {
        for p in v.iter_mut() {
            p.1.amplitude = f64::from_bits(p.1.amplitude.to_bits() ^ 1);
        }
    });
    std::fs::remove_file(d.path().join(format!("results/{key}.mcap"))).unwrap();
    let o = d.run(&["merge", "m.json", "--verify=20"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("did not verify"), "{}", stderr(&o));
    assert!(!d.path().join(format!("results/{key}.mcap")).exists());
}

/// The record at `path` copied by the mcap crate's own writer with `opts`: every message,
/// the metadata and the attachment.
fn rewrite(d: &Dir, path: &str, opts: mcap::WriteOptions) -> Vec<u8> {
    rewrite_bytes(&d.read(path), opts, |_| {})
}

/// `bytes` written again with `opts`, the `stickslip` metadata record changed by `change`
/// (every CRC valid, every message the same).
fn rewrite_bytes(
    bytes: &[u8],
    opts: mcap::WriteOptions,
    change: impl Fn(&mut std::collections::BTreeMap<String, String>),
) -> Vec<u8> {
    let summary = mcap::Summary::read(bytes).unwrap().unwrap();
    let mut w = opts.create(std::io::Cursor::new(Vec::new())).unwrap();
    for m in mcap::MessageStream::new(bytes).unwrap() {
        w.write(&m.unwrap()).unwrap();
    }
    for index in &summary.metadata_indexes {
        let mut m = mcap::read::metadata(bytes, index).unwrap();
        if m.name == stickslip::record::schema::METADATA_NAME {
            change(&mut m.metadata);
        }
        w.write_metadata(&m).unwrap();
    }
    for index in &summary.attachment_indexes {
        w.attach(&mcap::read::attachment(bytes, index).unwrap())
            .unwrap();
    }
    w.finish().unwrap();
    w.into_inner().into_inner()
}

/// A record whose chunks are not indexed, or whose summary has no statistics, is read in
/// one pass instead of chunk by chunk, to the same points and traces.
#[test]
fn a_record_without_a_chunk_index_or_statistics_reads_the_same_in_one_pass() {
    use stickslip::record::read::read_traced;
    let d = Dir::new();
    d.write("m.json", &small_manifest(20, 20, 30.0));
    assert!(d.run(&["run", "m.json"]).status.success());
    let file = format!("results/{}.mcap", d.key("m.json"));
    let original = d.read(&file);
    let (rec, _) = read_traced(&original, &Default::default()).unwrap();
    let traced: std::collections::BTreeSet<u64> = rec
        .points
        .iter()
        .filter(|p| p.recorded)
        .map(|p| p.point)
        .collect();
    let (want, want_traces) = read_traced(&original, &traced).unwrap();
    assert!(!want_traces.is_empty());
    for (name, opts) in [
        (
            "unindexed",
            mcap::WriteOptions::new().emit_chunk_indexes(false),
        ),
        ("no-stats", mcap::WriteOptions::new().emit_statistics(false)),
        (
            "small-chunks",
            mcap::WriteOptions::new().chunk_size(Some(4096)),
        ),
    ] {
        let bytes = rewrite(&d, &file, opts);
        let (got, traces) = read_traced(&bytes, &traced).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(got.points, want.points, "{name}");
        assert_eq!(got.counts, want.counts, "{name}");
        assert_eq!(traces, want_traces, "{name}");
        let out = format!("{name}.mcap");
        d.write_bytes(&out, &bytes);
        let o = d.run(&["verify", &out, "--sample", "100"]);
        assert!(o.status.success(), "{name}: {}{}", stdout(&o), stderr(&o));
    }
}

/// `bytes` with the `stickslip` metadata record changed by `change`: a record as someone
/// else's writer may have made it.
fn with_metadata(
    bytes: &[u8],
    change: impl Fn(&mut std::collections::BTreeMap<String, String>),
) -> Vec<u8> {
    rewrite_bytes(bytes, mcap::WriteOptions::new(), change)
}

/// `bytes` with the recorded config changed by `change`.
fn with_config(bytes: &[u8], change: impl Fn(&mut serde_json::Value)) -> Vec<u8> {
    with_metadata(bytes, |meta| {
        let mut c: serde_json::Value = serde_json::from_str(&meta["config"]).unwrap();
        change(&mut c);
        meta.insert("config".into(), c.to_string());
    })
}

/// `verify` (run as `verify_args`) and `inspect` both refuse foreign.mcap with exit 1, as an
/// invalid config, naming `field`.
fn assert_refused(d: &Dir, verify_args: &[&str], field: &str) {
    for args in [verify_args, &["inspect", "foreign.mcap"][..]] {
        let o = d.run(args);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {e}");
        assert!(
            e.contains("foreign.mcap") && e.contains("the record's config is invalid"),
            "{args:?}: {e}"
        );
        assert!(e.contains(field), "{field}, {args:?}: {e}");
    }
}

/// A record whose config no manifest may have is refused by every command that reads
/// records, naming the field and its range: exit 1, no panic, no allocation of what it
/// asks for, and the file left as it was.
#[test]
fn a_record_with_an_invalid_config_is_refused_naming_the_field() {
    let d = Dir::new();
    d.write("m.json", &small_manifest(4, 4, 30.0));
    assert!(d.run(&["run", "m.json"]).status.success());
    let original = d.read(&format!("results/{}.mcap", d.key("m.json")));
    let cases: [(&str, &str, serde_json::Value); 5] = [
        ("integration", "method", "bogus".into()),
        (
            "grid",
            "gamma",
            serde_json::json!({ "max": 1.5, "n": 4_000_000_000u64 }),
        ),
        ("integration", "step", 0.0.into()),
        ("integration", "t_end", 1e300.into()),
        ("record", "decimate", 0.into()),
    ];
    for (section, field, value) in cases {
        let bytes = with_config(&original, |c| c[section][field] = value.clone());
        d.write_bytes("foreign.mcap", &bytes);
        assert_refused(
            &d,
            &["verify", "foreign.mcap", "--sample", "5"],
            &format!("`{section}."),
        );
        assert_eq!(
            d.read("foreign.mcap"),
            bytes,
            "the refused record is left as it was"
        );
    }
    // Another format version is refused, naming both.
    let bytes = with_metadata(&original, |meta| {
        meta.insert("format_version".into(), "99".into());
    });
    d.write_bytes("foreign.mcap", &bytes);
    let o = d.run(&["verify", "foreign.mcap", "--sample", "5"]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(
        e.contains("format version 99") && e.contains("reads version"),
        "{e}"
    );
}

/// A point message whose class is not one of the four, or any of whose derived fields is
/// not what the writer makes of the point's own verdict under the record's config (its
/// class code, flags and chaos type, its node, its threshold, its Melnikov side, its
/// divergence time, an indicator's verdict, whether it is traced), is refused by `verify`,
/// `inspect` and `report`, naming the point and the field; a report counts and places points
/// by those fields.
#[test]
fn a_record_whose_point_messages_contradict_themselves_is_refused() {
    use serde_json::Value;
    let d = Dir::new();
    d.write("m.json", &small_manifest(4, 4, 30.0));
    assert!(d.run(&["run", "m.json"]).status.success());
    let path = format!("results/{}.mcap", d.key("m.json"));
    fn flip(v: &mut Value, f: &str) {
        v[f] = Value::Bool(!v[f].as_bool().unwrap());
    }
    fn scale(v: &mut Value, f: &str) {
        v[f] = (v[f].as_f64().unwrap() * 1.5 + 0.25).into();
    }
    type Change = fn(&mut Value);
    let derived: [(&str, Change, &str); 10] = [
        (
            "above_melnikov",
            |v| flip(v, "above_melnikov"),
            "point 5: above_melnikov",
        ),
        (
            "recorded",
            |v| flip(v, "recorded"),
            "point 5: recorded false",
        ),
        ("threshold", |v| scale(v, "threshold"), "point 5: threshold"),
        (
            "gamma_melnikov",
            |v| scale(v, "gamma_melnikov"),
            "point 5: gamma_melnikov",
        ),
        ("v_star", |v| scale(v, "v_star"), "point 5: v_star"),
        ("gamma", |v| scale(v, "gamma"), "point 5: gamma "),
        ("i", |v| v["i"] = 3.into(), "point 5: i 3"),
        (
            "diverged",
            |v| {
                v["diverged"] = true.into();
                v["t_star"] = 0.0.into();
            },
            "point 5: t_star 0 is outside the observed window",
        ),
        (
            "lyapunov_chaotic",
            |v| v["lyapunov_chaotic"] = true.into(),
            "point 5: lyapunov_chaotic true, where the writer makes (absent)",
        ),
        // Equal as numbers, not as what a CSV prints.
        (
            "t_star",
            |v| {
                v["diverged"] = false.into();
                v["t_star"] = (-0.0).into();
            },
            "point 5: t_star -0.0, where the writer makes 0.0",
        ),
    ];
    // `verify` and `inspect` refuse foreign.mcap, naming the file and `said`.
    let refused = |field: &str, said: &str| {
        for args in [
            &["verify", "foreign.mcap", "--sample", "16"][..],
            &["inspect", "foreign.mcap"],
        ] {
            let o = d.run(args);
            let e = stderr(&o);
            assert_eq!(o.status.code(), Some(1), "{field}, {args:?}: {e}");
            assert!(
                e.contains("foreign.mcap") && e.contains(said),
                "{field}, {args:?}: {e}"
            );
        }
    };
    for (field, change, said) in derived {
        forge_record(&d, &path, "foreign.mcap", |topic, v| {
            if topic == "/stickslip/point" && v["point"] == 5 {
                change(v);
            }
        });
        refused(field, said);
    }
    // `report` reads the record it would draw with the same checks.
    forge_record(&d, &path, "forged.mcap", |topic, v| {
        if topic == "/stickslip/point" && v["point"] == 5 {
            flip(v, "above_melnikov");
        }
    });
    let original = d.read(&path);
    std::fs::rename(d.path().join("forged.mcap"), d.path().join(&path)).unwrap();
    let o = d.run(&["report", "m.json"]);
    let e = stderr(&o);
    assert_ne!(o.status.code(), Some(0), "{e}");
    assert!(e.contains("point 5: above_melnikov"), "{e}");
    assert!(
        !d.path().join("reports/small").exists(),
        "no report is written from it"
    );
    d.write_bytes(&path, &original);
    let cases: [(&str, serde_json::Value, &str); 4] = [
        ("class", "bogus".into(), "unknown variant `bogus`"),
        ("class_id", 3.into(), "point 5: class_id 3"),
        (
            "chaotic",
            serde_json::Value::Bool(true),
            "point 5: chaotic true",
        ),
        (
            "chaos_type",
            "stick-slip".into(),
            "point 5: chaos_type stick-slip",
        ),
    ];
    for (field, value, said) in cases {
        forge_record(&d, &path, "foreign.mcap", |topic, v| {
            if topic == "/stickslip/point" && v["point"] == 5 {
                v[field] = value.clone();
            }
        });
        let before = d.read("foreign.mcap");
        refused(field, said);
        assert_eq!(
            d.read("foreign.mcap"),
            before,
            "the refused record is left as it was"
        );
    }
}

/// A foreign record whose config is valid and whose key matches it, but whose recomputation
/// would allocate hundreds of GiB (t_end = 2.9e6, at most 1e9 steps), is refused before anything is
/// integrated, naming the estimate; the same goes for `--sample` of every point.
#[test]
fn a_record_too_costly_to_recompute_is_refused_before_integrating() {
    let d = Dir::new();
    d.write("m.json", &small_manifest(4, 4, 30.0));
    assert!(d.run(&["run", "m.json"]).status.success());
    let original = d.read(&format!("results/{}.mcap", d.key("m.json")));
    let mut v: serde_json::Value = serde_json::from_str(&small_manifest(4, 4, 30.0)).unwrap();
    v["integration"]["t_end"] = 2.9e6.into();
    let m = stickslip::manifest::Manifest::parse(
        std::path::Path::new("m.json"),
        v.to_string().as_bytes(),
    )
    .unwrap();
    let (config, key) = (serde_json::to_string(&m.config).unwrap(), m.key());
    let bytes = with_metadata(&original, |meta| {
        meta.insert("config".into(), config.clone());
        meta.insert("key".into(), key.clone());
    });
    d.write_bytes("foreign.mcap", &bytes);
    let o = d.run(&["verify", "foreign.mcap", "--sample", "5"]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(
        e.contains("foreign.mcap")
            && e.contains("recomputing 5 points of it is estimated at")
            && e.contains("integration.t_end"),
        "{e}"
    );
    assert_eq!(
        d.read("foreign.mcap"),
        bytes,
        "the refused record is left as it was"
    );
}

/// The same for a kind's record: a basin whose recorded settle.t_max is below its t_end.
#[test]
fn a_kind_record_with_an_invalid_config_is_refused_naming_the_field() {
    let d = Dir::new();
    d.write(
        "b.json",
        &crate::basin::kind::basin(r#", "at": { "v_star": 0.11, "gamma": 0.74 }"#),
    );
    assert!(d.run(&["run", "b.json"]).status.success());
    let original = d.read(&format!("results/{}.mcap", d.key("b.json")));
    let bytes = with_config(&original, |c| c["settle"]["t_max"] = 1.0.into());
    d.write_bytes("foreign.mcap", &bytes);
    assert_refused(&d, &["verify", "foreign.mcap"], "`settle.t_max`");
}

/// Every shipped manifest, the maps' included, passes its own check when read back from a
/// record (the maps' shard files hold their config in the kinds' form).
#[test]
fn a_shipped_kind_config_passes_the_check_of_a_record() {
    let dir = crate::common::root().join("experiments");
    let mut seen = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        if p.to_string_lossy().ends_with(".schema.json") {
            continue;
        }
        struct RoundTrip;
        impl stickslip::kinds::OnFigure for RoundTrip {
            type Out = Result<(), String>;
            fn on<K: stickslip::experiment::Kind>(
                self,
                f: stickslip::experiment::Figure<K>,
            ) -> Self::Out {
                let text = stickslip::experiment::config_json::<K>(&f.config);
                let back = stickslip::experiment::recorded_config::<K>(&text)?;
                (back == f.config)
                    .then_some(())
                    .ok_or_else(|| format!("read back as {back:?}"))
            }
        }
        if let Ok(stickslip::manifest::study::Experiment::Kind(file)) =
            stickslip::manifest::study::Experiment::load(&p)
        {
            stickslip::kinds::with_figure(&file, RoundTrip)
                .unwrap()
                .unwrap_or_else(|m| panic!("{}: {m}", p.display()));
            seen += 1;
        }
    }
    assert!(seen >= 14, "{seen}");
}

/// Two JSON messages are compared leaf by leaf, bit for bit (0.0 against -0.0 differs), each
/// difference named by its path; arrays of other lengths by their length.
#[test]
fn leaves_are_compared_bit_for_bit_and_named_by_their_path() {
    use serde_json::json;
    use stickslip::run::verify::diff_values;
    let mut out = Vec::new();
    let a = json!({ "x": [1.0, 0.0], "s": { "c": "chaotic" } });
    let b = json!({ "x": [1.0, -0.0], "s": { "c": "regular" } });
    diff_values("", &a, &b, &mut out);
    assert_eq!(
        out,
        [
            ("s.c".into(), "\"chaotic\"".into(), "\"regular\"".into()),
            ("x[1]".into(), "0.0".into(), "-0.0".into())
        ]
    );
    let mut out = Vec::new();
    diff_values("p", &json!([1, 2]), &json!([1]), &mut out);
    assert_eq!(out, [("p.length".into(), "2".into(), "1".into())]);
}

/// `--verify` without a count recomputes the default sample, whose text the CLI passes to clap.
#[test]
fn a_bare_verify_recomputes_the_default_sample() {
    use stickslip::run::verify::{DEFAULT_SAMPLE, DEFAULT_SAMPLE_TEXT};
    assert_eq!(DEFAULT_SAMPLE_TEXT.parse::<usize>(), Ok(DEFAULT_SAMPLE));
}

/// A record whose summary indexes its metadata record at an offset that, added to the
/// length, wraps past 2^64 (a damaged or forged file from elsewhere) is an error of the
/// metadata reader that names the index, and `verify` and `inspect` exit with status 1, not
/// a panic. The MCAP
/// reader adds the two unchecked; the fuzzer found the panic.
#[test]
fn a_metadata_index_pointing_outside_the_file_is_an_error_not_a_panic() {
    let d = Dir::new();
    let root = crate::common::root();
    for name in ["map", "orbit"] {
        let mut bytes =
            std::fs::read(root.join(format!("tests/fuzz/records/{name}.mcap"))).unwrap();
        // The MetadataIndex record (opcode 0x0d): record length, offset, length, then its
        // name `stickslip` as a u32 length and the bytes.
        let tag = b"\x09\x00\x00\x00stickslip";
        let at = (0..bytes.len() - tag.len())
            .find(|&p| p >= 25 && bytes[p - 25] == 0x0d && &bytes[p..p + tag.len()] == tag)
            .expect("a metadata index");
        let length = u64::from_le_bytes(bytes[at - 8..at].try_into().unwrap());
        let offset = u64::MAX - length + 2; // offset + length wraps to 1
        bytes[at - 16..at - 8].copy_from_slice(&offset.to_le_bytes());
        let e = stickslip::record::read::metadata(&bytes).expect_err("an index outside");
        assert!(e.to_string().contains("points outside the file"), "{e}");
        // The summary's CRC no longer holds, which the commands report once they get past
        // reading the metadata.
        let file = format!("{name}.mcap");
        d.write_bytes(&file, &bytes);
        for args in [
            vec!["verify", file.as_str()],
            vec!["inspect", file.as_str()],
        ] {
            let o = d.run(&args);
            let err = stderr(&o);
            assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
            assert!(
                err.contains(&file) && !err.contains("panicked"),
                "{args:?}: {err}"
            );
        }
    }
}

/// The records of a map's summary section: (opcode, offset of the body) of each.
fn summary_records(bytes: &[u8]) -> Vec<(u8, usize)> {
    let footer = bytes.len() - 8 - 29;
    let mut at = u64::from_le_bytes(bytes[footer + 9..footer + 17].try_into().unwrap()) as usize;
    let mut out = Vec::new();
    while at < footer {
        let len = u64::from_le_bytes(bytes[at + 1..at + 9].try_into().unwrap()) as usize;
        out.push((bytes[at], at + 9));
        at += 9 + len;
    }
    out
}

#[test]
fn a_chunk_index_pointing_outside_the_file_is_an_error_not_a_panic() {
    let d = Dir::new();
    let root = crate::common::root();
    let good = std::fs::read(root.join("tests/fuzz/records/map.mcap")).unwrap();
    // A ChunkIndex (opcode 0x08): start and end times, then the chunk's offset and length.
    let (_, body) = *summary_records(&good)
        .iter()
        .find(|(op, _)| *op == 0x08)
        .expect("a chunk index");
    let offset = u64::from_le_bytes(good[body + 16..body + 24].try_into().unwrap());
    for (what, length) in [
        ("wraps past 2^64", u64::MAX - offset + 2),
        ("is shorter than a record header", 3),
        ("runs past the end", good.len() as u64),
    ] {
        let mut bytes = good.clone();
        bytes[body + 24..body + 32].copy_from_slice(&length.to_le_bytes());
        // A summary CRC of 0 means "not computed", so the file stays as valid as MCAP asks.
        let crc_at = bytes.len() - 8 - 4;
        bytes[crc_at..crc_at + 4].copy_from_slice(&[0; 4]);
        let e = stickslip::record::read::read(&bytes).expect_err(what);
        assert!(
            e.to_string()
                .contains(&format!("the index of the chunk at offset {offset}")),
            "{what}: {e}"
        );
        let file = "map.mcap";
        d.write_bytes(file, &bytes);
        for args in [vec!["verify", file], vec!["inspect", file]] {
            let o = d.run(&args);
            let err = stderr(&o);
            assert_eq!(o.status.code(), Some(1), "{what}, {args:?}: {err}");
            assert!(
                err.contains(file) && !err.contains("panicked"),
                "{what}, {args:?}: {err}"
            );
        }
    }
}

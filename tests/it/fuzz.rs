//! A seeded, structure-aware mutation fuzzer for every reader of untrusted input: records
//! (the map's, a shard's, each kind's, a kind's shard's) and manifests, kinds and studies. Coverage-guided
//! fuzzers (cargo-fuzz, cargo-afl) need a nightly toolchain or an instrumenting compiler this
//! project does not ask its users for, so the mutations know the formats instead: a record
//! is rewritten through the official MCAP writer with its JSON messages, its metadata or its
//! summary changed (valid CRCs, so the readers get past the envelope), or damaged byte by
//! byte; a manifest's JSON has values swapped for extremes, wrong types, deleted keys.
//!
//! Every input must end in `Ok` or `Err`: a panic is caught, its input saved under
//! `target/fuzz-crashes/`, and the test fails naming them; an abort (an allocation that
//! fails) ends the test binary, which fails the run as well. The budget is `FUZZ_SECONDS`
//! per target (default 30, `make fuzz` gives 600) and the seed `FUZZ_SEED` (default 1),
//! so a failure is reproduced by running again with the same seed and a budget as long.
//! The corpus is `tests/fuzz/` (records and small manifests) and `experiments/`.

use super::common::*;
use rand_chacha::rand_core::{RngCore, SeedableRng};
use serde_json::Value;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

type Rng = rand_chacha::ChaCha8Rng;

fn budget() -> Duration {
    let s = std::env::var("FUZZ_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok());
    Duration::from_secs_f64(s.unwrap_or(30.0))
}

fn seed() -> u64 {
    std::env::var("FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1)
}

fn below(rng: &mut Rng, n: usize) -> usize {
    (rng.next_u64() % n.max(1) as u64) as usize
}

fn one_in(rng: &mut Rng, k: u64) -> bool {
    rng.next_u64().is_multiple_of(k)
}

fn root() -> PathBuf {
    crate::common::root()
}

/// Values that sit on or past the edges of every range a manifest or record has.
fn extreme(rng: &mut Rng) -> Value {
    let pool: [Value; 20] = [
        0.into(),
        (-1).into(),
        1.into(),
        2.into(),
        1e300.into(),
        (-1e300).into(),
        1e-300.into(),
        (-0.0).into(),
        4_000_000_000u64.into(),
        u64::MAX.into(),
        (i64::MIN).into(),
        9_007_199_254_740_993u64.into(),
        "".into(),
        "bogus".into(),
        "rk4-event".into(),
        Value::Bool(true),
        Value::Null,
        Value::Array(vec![]),
        serde_json::json!({}),
        serde_json::json!([[1, 1], [1000000, 1]]),
    ];
    pool[below(rng, pool.len())].clone()
}

/// The paths of every node of `v`, as keys and indices.
fn nodes(v: &Value, at: &mut Vec<Vec<Value>>, path: Vec<Value>) {
    at.push(path.clone());
    match v {
        Value::Object(o) => o.iter().for_each(|(k, c)| {
            let mut p = path.clone();
            p.push(k.clone().into());
            nodes(c, at, p)
        }),
        Value::Array(a) => a.iter().enumerate().for_each(|(i, c)| {
            let mut p = path.clone();
            p.push(i.into());
            nodes(c, at, p)
        }),
        _ => {}
    }
}

fn node_mut<'a>(v: &'a mut Value, path: &[Value]) -> &'a mut Value {
    path.iter().fold(v, |v, k| match k {
        Value::String(s) => &mut v[s.as_str()],
        Value::Number(n) => &mut v[n.as_u64().unwrap() as usize],
        _ => unreachable!(),
    })
}

/// One to three structural changes to `v`: a node replaced by an extreme, scaled, turned
/// into a string, removed from its object, or an array's element repeated.
fn mutate_json(rng: &mut Rng, v: &mut Value) {
    for _ in 0..1 + below(rng, 3) {
        let mut at = Vec::new();
        nodes(v, &mut at, Vec::new());
        let path = at[below(rng, at.len())].clone();
        match below(rng, 6) {
            0 | 1 => *node_mut(v, &path) = extreme(rng),
            2 => {
                let n = node_mut(v, &path);
                if let Some(x) = n.as_f64() {
                    *n = (x * [1e6, -1.0, 1e-9, 0.5][below(rng, 4)]).into();
                }
            }
            3 => {
                let n = node_mut(v, &path);
                *n = n.to_string().into();
            }
            4 => {
                if let Some((last, parent)) = path.split_last() {
                    if let (Value::Object(o), Value::String(k)) = (node_mut(v, parent), last) {
                        o.remove(k);
                    }
                }
            }
            _ => {
                if let Value::Array(a) = node_mut(v, &path) {
                    if let Some(first) = a.first().cloned() {
                        a.extend(std::iter::repeat_n(first, 1 + below(rng, 50)));
                    }
                }
            }
        }
    }
}

/// Byte-level damage: flips, a truncation, or a run of 0xff (a huge length field).
fn mutate_bytes(rng: &mut Rng, b: &mut Vec<u8>) {
    match below(rng, 3) {
        0 => {
            for _ in 0..1 + below(rng, 8) {
                let i = below(rng, b.len());
                b[i] ^= 1 << below(rng, 8);
            }
        }
        1 => b.truncate(below(rng, b.len())),
        _ => {
            let i = below(rng, b.len().saturating_sub(8));
            let n = 8.min(b.len() - i);
            b[i..i + n].fill(0xff);
        }
    }
}

/// `bytes` rewritten by the MCAP writer with one structural change: a message's JSON, the
/// metadata's config or another metadata field, a message dropped or repeated, or the
/// summary's chunk index or statistics left out.
fn rewrite_record(rng: &mut Rng, bytes: &[u8]) -> Vec<u8> {
    let summary = mcap::Summary::read(bytes).unwrap().unwrap();
    let messages: Vec<mcap::Message> = mcap::MessageStream::new(bytes)
        .unwrap()
        .map(Result::unwrap)
        .collect();
    let what = below(rng, 5);
    let target = below(rng, messages.len());
    let opts = mcap::WriteOptions::new()
        .emit_chunk_indexes(what != 3 || one_in(rng, 2))
        .emit_statistics(what != 3 || one_in(rng, 2))
        .compression(Some(mcap::Compression::Zstd));
    let mut w = opts.create(std::io::Cursor::new(Vec::new())).unwrap();
    for (k, m) in messages.iter().enumerate() {
        let mut m = m.clone();
        if k == target {
            match what {
                0 => {
                    let mut v: Value = serde_json::from_slice(&m.data).unwrap_or(Value::Null);
                    mutate_json(rng, &mut v);
                    m.data = serde_json::to_vec(&v).unwrap().into();
                }
                1 => continue,
                2 => {
                    w.write(&m).unwrap();
                }
                _ => {}
            }
        }
        w.write(&m).unwrap();
    }
    for index in &summary.metadata_indexes {
        let mut meta = mcap::read::metadata(bytes, index).unwrap();
        if what == 4 {
            let keys: Vec<String> = meta.metadata.keys().cloned().collect();
            let key = &keys[below(rng, keys.len())];
            let text = meta.metadata[key].clone();
            let changed = match serde_json::from_str::<Value>(&text) {
                Ok(mut v) if v.is_object() => {
                    mutate_json(rng, &mut v);
                    v.to_string()
                }
                _ => extreme(rng).to_string(),
            };
            meta.metadata.insert(key.clone(), changed);
        }
        w.write_metadata(&meta).unwrap();
    }
    for index in &summary.attachment_indexes {
        w.attach(&mcap::read::attachment(bytes, index).unwrap())
            .unwrap();
    }
    w.finish().unwrap();
    w.into_inner().into_inner()
}

/// Runs `f` on `input`, and saves the input when it panics. Returns whether it panicked.
fn survives(target: &str, n: usize, ext: &str, input: &[u8], f: impl FnOnce()) -> bool {
    if catch_unwind(AssertUnwindSafe(f)).is_ok() {
        return true;
    }
    let dir = root().join("target/fuzz-crashes");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join(format!("{target}-{}-{n}.{ext}", seed())), input).unwrap();
    false
}

/// The records the fuzzer mutates (`tests/fuzz/records/`), each of which must read: a
/// corpus of an older record format would have every mutant refused at the version check.
fn record_corpus() -> Vec<Vec<u8>> {
    let names = [
        "map",
        "shard",
        "friction",
        "orbit",
        "basin",
        "onset",
        "kind-shard",
    ];
    names
        .iter()
        .map(|n| {
            let bytes = std::fs::read(root().join(format!("tests/fuzz/records/{n}.mcap"))).unwrap();
            let read = match stickslip::record::read(&bytes) {
                Ok(_) => Ok(()),
                Err(map) => stickslip::loaded::read_any(&bytes, false)
                    .or_else(|_| stickslip::loaded::read_any(&bytes, true))
                    .map_err(|kind| format!("as a map: {map}; as a kind or a shard: {kind}")),
            };
            if let Err(e) = read {
                panic!("tests/fuzz/records/{n}.mcap does not read ({e}): run its manifest (its attachment) again");
            }
            bytes
        })
        .collect()
}

/// The fuzzer's corpus reads with this binary (checked in the default tier, so that a new
/// record format is not found by the slow tier alone).
#[test]
fn the_record_corpus_reads() {
    assert_eq!(record_corpus().len(), 7);
}

/// Every record reader, and `verify` of two units where the config is the corpus's own (a
/// changed config is read and checked, never integrated; a kind's record is verified one
/// time in 32, as its parts take a second or more): each mutated record must be read or
/// refused, never panic.
#[test]
#[ignore = "fuzzing: make test-slow (FUZZ_SECONDS each, default 30) or make fuzz"]
fn fuzz_the_record_readers_and_verify() {
    let corpus = record_corpus();
    let d = Dir::new();
    let file = d.path().join("input.mcap");
    let mut rng = Rng::seed_from_u64(seed());
    let (start, mut n, mut crashes) = (Instant::now(), 0, 0);
    while start.elapsed() < budget() {
        let which = below(&mut rng, corpus.len());
        let base = &corpus[which];
        let structural = !one_in(&mut rng, 4);
        let mut input = if structural {
            rewrite_record(&mut rng, base)
        } else {
            base.clone()
        };
        if !structural {
            mutate_bytes(&mut rng, &mut input);
        }
        let unchanged_config = stickslip::record::read::metadata(&input)
            .ok()
            .zip(stickslip::record::read::metadata(base).ok())
            .is_some_and(|(a, b)| a.get("config") == b.get("config"));
        // A kind's part takes a second or more to recompute; the map's points milliseconds.
        let verify = unchanged_config && (which < 2 || one_in(&mut rng, 32));
        std::fs::write(&file, &input).unwrap();
        let ok = survives("records", n, "mcap", &input, || {
            let _ = stickslip::record::read(&input);
            let _ = stickslip::loaded::read_any(&input, false);
            let _ = stickslip::loaded::read_any(&input, true);
            if verify {
                let _ = stickslip::run::verify::verify(&file, 2, n as u64, false);
            }
        });
        crashes += usize::from(!ok);
        n += 1;
    }
    eprintln!(
        "fuzz records: {n} inputs in {:.0?}, {crashes} panicked",
        start.elapsed()
    );
    assert_eq!(crashes, 0, "inputs saved under target/fuzz-crashes/");
    assert!(n >= 100, "only {n} inputs in the budget");
}

/// Manifests, kinds and studies: each shipped manifest and the corpus's small ones,
/// mutated, must load or be refused with an error, never panic. A study's base manifests
/// are read from the same folder, so each input is written beside copies of them.
#[test]
#[ignore = "fuzzing: make test-slow (FUZZ_SECONDS each, default 30) or make fuzz"]
fn fuzz_the_manifest_kind_and_study_parsers() {
    let d = Dir::new();
    let mut corpus: Vec<Value> = Vec::new();
    for dir in ["experiments", "tests/fuzz/manifests"] {
        for e in std::fs::read_dir(root().join(dir)).unwrap() {
            let p = e.unwrap().path();
            let name = p.file_name().unwrap().to_str().unwrap().to_string();
            let text = std::fs::read_to_string(&p).unwrap();
            std::fs::write(d.path().join(&name), &text).unwrap();
            if !name.ends_with(".schema.json") {
                corpus.push(serde_json::from_str(&text).unwrap());
            }
        }
    }
    let file = d.path().join("input.json");
    let mut rng = Rng::seed_from_u64(seed());
    let (start, mut n, mut crashes) = (Instant::now(), 0, 0);
    while start.elapsed() < budget() {
        let mut v = corpus[below(&mut rng, corpus.len())].clone();
        mutate_json(&mut rng, &mut v);
        let mut input = serde_json::to_vec_pretty(&v).unwrap();
        if one_in(&mut rng, 8) {
            mutate_bytes(&mut rng, &mut input);
        }
        std::fs::write(&file, &input).unwrap();
        let ok = survives("manifests", n, "json", &input, || {
            if let Ok(e) = stickslip::loaded::Loaded::load(Path::new(&file)) {
                // What a run computes first from a loaded manifest: its keys and estimate.
                let _ = e.keys();
                match &e {
                    stickslip::loaded::Loaded::Study(s) => {
                        for v in &s.variants {
                            use stickslip::experiment::Kind;
                            use stickslip::kinds::map::Map;
                            let _ = Map::size(&v.manifest.config);
                            let _ = Map::trajectory_steps(&v.manifest.config);
                        }
                    }
                    stickslip::loaded::Loaded::Figure(f) => {
                        let _ = f.trajectory_steps();
                        let _ = f.slots();
                    }
                }
            }
        });
        crashes += usize::from(!ok);
        n += 1;
    }
    eprintln!(
        "fuzz manifests: {n} inputs in {:.0?}, {crashes} panicked",
        start.elapsed()
    );
    assert_eq!(crashes, 0, "inputs saved under target/fuzz-crashes/");
    assert!(n >= 100, "only {n} inputs in the budget");
}

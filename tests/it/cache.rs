//! The cache: keys, reruns that cost nothing, byte-identical outputs, verification of
//! cached files, resumption after `kill -9`, and the lock.

use crate::common::*;

#[test]
fn key_ignores_spelling_order_and_descriptions_but_not_parameters() {
    let d = Dir::new();
    let base = small_manifest(4, 3, 30.0);
    d.write("a.json", &base);
    let k = d.key("a.json");
    // Same content: compact, keys reordered, numbers spelled differently, other title.
    let mut v: serde_json::Value = serde_json::from_str(&base).unwrap();
    v["title"] = "something else".into();
    v["description"] = "a note".into();
    v["name"] = "renamed".into();
    let text = serde_json::to_string(&v)
        .unwrap()
        .replace("\"a\":1.0", "\"a\":1")
        .replace("\"b\":1.0", "\"b\":1e0")
        .replace("\"omega\":2.0", "\"omega\":2.000")
        .replace("\"n\":4", "\"n\":4.0");
    assert!(text.contains("\"b\":1e0"), "{text}");
    d.write("b.json", &text);
    assert_eq!(d.key("b.json"), k);
    // The defaults are part of the key: leaving out a defaulted key changes nothing.
    let mut w = v.clone();
    w["integration"].as_object_mut().unwrap().remove("method");
    d.write("c.json", &w.to_string());
    assert_eq!(d.key("c.json"), k);

    let changes: &[(&[&str], serde_json::Value)] = &[
        (&["model", "a"], 1.0000001.into()),
        (&["model", "epsilon"], 0.5.into()),
        (&["initial", "v"], 0.41.into()),
        (&["grid", "v_star", "n"], 5.into()),
        (&["grid", "gamma", "max"], 1.4.into()),
        (&["integration", "step"], 0.002.into()),
        (&["integration", "t_transient"], 10.0.into()),
        (&["wandering", "alpha"], 0.5.into()),
        (&["wandering", "delta_rel"], 0.01.into()),
        (&["record", "decimate"], 10.into()),
        (&["record", "edge_points"], 0.into()),
    ];
    let mut seen = std::collections::BTreeSet::new();
    for (path, value) in changes {
        let mut w = v.clone();
        let mut at = &mut w;
        for p in *path {
            at = &mut at[*p];
        }
        *at = value.clone();
        d.write("d.json", &w.to_string());
        let k2 = d.key("d.json");
        assert_ne!(k2, k, "changing {path:?} must change the key");
        assert!(seen.insert(k2));
    }
    let o = d.run(&["key", "a.json", "--canonical"]);
    let canon = stdout(&o);
    assert!(canon.starts_with("{\"config\":{"), "{canon}");
    assert!(canon.contains("\"engine\":\"stickslip-"));
    use sha2::Digest;
    let digest = sha2::Sha256::digest(canon.trim_end().as_bytes());
    let hex: String = digest.iter().map(|b| format!("{b:02x}")).collect();
    assert_eq!(hex, k, "the key is the sha256 of the canonical text");
}

#[test]
fn rerun_does_no_integration_and_force_recomputes() {
    let d = Dir::new();
    d.write("m.json", &small_manifest(4, 3, 30.0));
    assert!(d.run(&["run", "m.json"]).status.success());
    let file = format!("results/{}.mcap", d.key("m.json"));
    let before = d.read(&file);
    let o = d.run(&["run", "m.json"]);
    assert!(o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("no integration") && !e.contains("integrated"),
        "{e}"
    );
    assert_eq!(d.read(&file), before);
    let o = d.run(&["run", "m.json", "--force"]);
    assert!(
        stderr(&o).contains("integrated 12 points"),
        "{}",
        stderr(&o)
    );
    assert_eq!(
        d.read(&file),
        before,
        "a forced rerun writes the same bytes"
    );
}

#[test]
fn outputs_are_byte_identical_across_thread_counts() {
    let mut outputs = Vec::new();
    for threads in ["1", "2", "3"] {
        let d = Dir::new();
        d.write("m.json", &small_manifest(7, 5, 45.0));
        let o = d.run_env(&["run", "m.json"], "RAYON_NUM_THREADS", threads);
        assert!(o.status.success(), "{}", stderr(&o));
        let o = d.run(&["report", "m.json"]);
        assert!(o.status.success(), "{}", stderr(&o));
        let key = d.key("m.json");
        let files: Vec<Vec<u8>> = [
            format!("results/{key}.mcap"),
            "reports/small/map.csv".into(),
            "reports/small/grid.csv".into(),
            "reports/small/small.svg".into(),
            "reports/small/report.md".into(),
        ]
        .iter()
        .map(|f| d.read(f))
        .collect();
        outputs.push(files);
    }
    assert!(outputs.windows(2).all(|w| w[0] == w[1]));
}

fn damage_and_rerun(damage: impl Fn(&mut Vec<u8>)) {
    let d = Dir::new();
    d.write("m.json", &small_manifest(4, 3, 30.0));
    assert!(d.run(&["run", "m.json"]).status.success());
    let file = format!("results/{}.mcap", d.key("m.json"));
    let good = d.read(&file);
    let mut bad = good.clone();
    damage(&mut bad);
    std::fs::write(d.path().join(&file), &bad).unwrap();
    // A report refuses the damaged file.
    let o = d.run(&["report", "m.json"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("cannot be used"), "{}", stderr(&o));
    let o = d.run(&["run", "m.json"]);
    assert!(o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("cannot be used") && e.contains(".damaged") && e.contains("integrated 12"),
        "{e}"
    );
    assert_eq!(d.read(&file), good, "recomputed");
    assert_eq!(
        d.read(&format!("{file}.damaged")),
        bad,
        "the damaged file is kept, not deleted"
    );
}

#[test]
fn a_truncated_cached_file_is_reported_and_recomputed() {
    damage_and_rerun(|b| b.truncate(b.len() * 2 / 3));
}

#[test]
fn a_corrupted_cached_file_is_reported_and_recomputed() {
    damage_and_rerun(|b| {
        let at = b.len() / 2;
        b[at] ^= 0x40;
    });
}

#[test]
fn a_corrupted_summary_is_reported_and_recomputed() {
    damage_and_rerun(|b| {
        let at = b.len() - 60;
        b[at] ^= 0x01;
    });
}

#[test]
fn a_file_of_another_config_under_this_key_is_not_used() {
    let d = Dir::new();
    d.write("m.json", &small_manifest(4, 3, 30.0));
    d.write("n.json", &small_manifest(4, 3, 36.0));
    assert!(d.run(&["run", "n.json"]).status.success());
    let other = d.read(&format!("results/{}.mcap", d.key("n.json")));
    std::fs::create_dir_all(d.path().join("results")).unwrap();
    std::fs::write(
        d.path().join(format!("results/{}.mcap", d.key("m.json"))),
        other,
    )
    .unwrap();
    let o = d.run(&["run", "m.json"]);
    let e = stderr(&o);
    assert!(
        e.contains("does not belong to this manifest") && e.contains("integrated 12"),
        "{e}"
    );
}

#[test]
fn a_killed_run_resumes_from_checkpoints_to_the_same_bytes() {
    let manifest = sparse(&small_manifest(40, 40, 60.0), 8);
    let reference = Dir::new();
    reference.write("m.json", &manifest);
    assert!(reference.run(&["run", "m.json"]).status.success());
    let key = reference.key("m.json");
    let want = reference.read(&format!("results/{key}.mcap"));

    let d = Dir::new();
    d.write("m.json", &manifest);
    let partial = d.path().join(format!("results/{key}.partial"));
    let mut child = d
        .cmd(&["run", "m.json"])
        .env("RAYON_NUM_THREADS", "1")
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    kill_after_checkpoints(&mut child, &partial, 2);
    assert!(
        !d.path().join(format!("results/{key}.mcap")).exists(),
        "no final file after a kill"
    );

    let o = d.run_env(&["run", "m.json"], "RAYON_NUM_THREADS", "2");
    assert!(o.status.success(), "{}", stderr(&o));
    let e = stderr(&o);
    let resumed: usize = e
        .split("resumed ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no resume line in {e}"));
    assert!((64..1600).contains(&resumed), "resumed {resumed}");
    assert_eq!(
        d.read(&format!("results/{key}.mcap")),
        want,
        "resumed run differs from an uninterrupted one"
    );
    assert!(
        !partial.exists(),
        "checkpoints are removed once the file is complete"
    );
}

/// A checkpoint that reads but holds a verdict no run could give (a divergence after the
/// end of the run) is not taken: it is named, recomputed, and the record is an
/// uninterrupted run's.
#[test]
fn a_checkpoint_with_a_verdict_no_run_gives_is_recomputed() {
    use stickslip::experiment::Kind;
    use stickslip::kinds::map::Map;
    let d = Dir::new();
    d.write("m.json", &small_manifest(20, 20, 30.0));
    assert!(d.run(&["run", "m.json"]).status.success());
    let key = d.key("m.json");
    let want = d.read(&format!("results/{key}.mcap"));
    std::fs::remove_file(d.path().join(format!("results/{key}.mcap"))).unwrap();
    let config = stickslip::manifest::Manifest::load(&d.path().join("m.json"))
        .unwrap()
        .config;
    let block = stickslip::kinds::map::block_size(config.grid().len());
    let ids: Vec<usize> = (0..block).collect();
    let mut data = serde_json::to_value(Map::compute_batch(&config, &ids, &|_| {})).unwrap();
    data[3]["k_star"] = 1_000_000_000u64.into();
    let checkpoint = serde_json::json!({
        "key": key,
        "parts": Map::parts(&config)[..block],
        "data": data,
    });
    let partial = d.path().join(format!("results/{key}.partial"));
    std::fs::create_dir_all(&partial).unwrap();
    std::fs::write(partial.join("block-000000.json"), checkpoint.to_string()).unwrap();
    let o = d.run(&["run", "m.json"]);
    let e = stderr(&o);
    assert!(
        e.contains(
            "block-000000.json is not usable (k_star 1000000000 is outside the observed window"
        ),
        "{e}"
    );
    assert_eq!(d.read(&format!("results/{key}.mcap")), want);
}

#[test]
fn a_damaged_checkpoint_is_reported_and_recomputed() {
    let manifest = small_manifest(20, 20, 30.0);
    let d = Dir::new();
    d.write("m.json", &manifest);
    assert!(d.run(&["run", "m.json"]).status.success());
    let key = d.key("m.json");
    let want = d.read(&format!("results/{key}.mcap"));
    std::fs::remove_file(d.path().join(format!("results/{key}.mcap"))).unwrap();
    let partial = d.path().join(format!("results/{key}.partial"));
    std::fs::create_dir_all(&partial).unwrap();
    std::fs::write(partial.join("block-000000.json"), b"{\"key\": \"trunc").unwrap();
    let o = d.run(&["run", "m.json"]);
    let e = stderr(&o);
    assert!(e.contains("block-000000.json is not usable"), "{e}");
    assert_eq!(d.read(&format!("results/{key}.mcap")), want);
}

#[test]
fn a_second_run_of_the_same_manifest_is_refused_while_the_first_holds_the_lock() {
    let d = Dir::new();
    d.write("m.json", &small_manifest(3, 3, 30.0));
    let key = d.key("m.json");
    std::fs::create_dir_all(d.path().join("results")).unwrap();
    let lock = std::fs::File::create(d.path().join(format!("results/{key}.lock"))).unwrap();
    lock.lock().unwrap();
    let o = d.run(&["run", "m.json"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("another `stickslip run`"),
        "{}",
        stderr(&o)
    );
    assert!(!d.path().join(format!("results/{key}.mcap")).exists());
    drop(lock);
    assert!(d.run(&["run", "m.json"]).status.success());
}

#[test]
fn a_second_damaged_file_does_not_overwrite_the_first() {
    let d = Dir::new();
    d.write("m.json", &small_manifest(3, 3, 30.0));
    assert!(d.run(&["run", "m.json"]).status.success());
    let file = format!("results/{}.mcap", d.key("m.json"));
    for n in 0..2u8 {
        std::fs::write(d.path().join(&file), [b'x', n]).unwrap();
        assert!(d.run(&["run", "m.json"]).status.success());
    }
    assert_eq!(d.read(&format!("{file}.damaged")), [b'x', 0]);
    assert_eq!(d.read(&format!("{file}.damaged.1")), [b'x', 1]);
}

/// The paths the CPU can run, as `SimdPath::supported` finds them, against a second source:
/// the flags Linux reports in /proc/cpuinfo (elsewhere there is none to compare with). A
/// path wrongly refused is one `STICKSLIP_SIMD` cannot force and `best` never picks, which
/// the test above cannot see: it asks `supported` itself which paths to expect.
#[test]
fn the_simd_paths_supported_are_the_ones_the_cpu_reports() {
    use stickslip::integrate::simd::SimdPath;
    let Ok(info) = std::fs::read_to_string("/proc/cpuinfo") else {
        return;
    };
    let flags: Vec<&str> = info
        .lines()
        .find(|l| l.starts_with("flags"))
        .map(|l| l.split_whitespace().collect())
        .unwrap_or_default();
    let has = |f: &str| cfg!(target_arch = "x86_64") && flags.contains(&f);
    assert_eq!(SimdPath::Avx2.supported(), has("avx2"), "avx2");
    assert_eq!(
        SimdPath::Avx512.supported(),
        has("avx512f") && has("avx512dq"),
        "avx512"
    );
    assert!(SimdPath::Baseline.supported());
}

/// Nor may a record or a report depend on the platform's maths library. glibc picks its
/// `sin`, `cos`, `log` and `hypot` by CPU (a build with fused multiply-adds where the CPU
/// has them), and the builds give other bits for a few per cent of arguments; told the CPU
/// has neither FMA nor AVX2 (`GLIBC_TUNABLES`), glibc runs the plain ones. The kernels'
/// own path comes from CPUID and does not change. The 0-1 test, the Lyapunov exponent, the
/// uncertainty exponent, the entropy and the report's scales take their functions from the
/// `libm` crate, so both runs write the same bytes. Off glibc the variable does nothing.
#[test]
fn the_platform_maths_library_reaches_no_record_and_no_report() {
    let d = Dir::new();
    let map = small_manifest(6, 5, 60.0)
        .replace("\"method\": \"rk4\"", "\"method\": \"rk4-event\"")
        .replace(
            "\"decimate\": 20 }",
            "\"decimate\": 20 },\n  \"indicators\": { \"lyapunov\": { \"every\": 1.0, \"threshold\": 0.02 }, \"zero_one\": { \"periods\": 200, \"c_values\": 20, \"seed\": 1, \"threshold\": 0.5 } }",
        );
    assert!(map.contains("zero_one"), "{map}");
    d.write("m.json", &map);
    d.write(
        "b.json",
        &crate::basin::kind::basin(
            r#", "at": { "v_star": 0.11, "gamma": 0.5 }, "uncertainty": { "epsilon_max": 0.03, "budget": 300, "min_uncertain": 5 }"#,
        ),
    );
    let plain = "glibc.cpu.hwcaps=-AVX2_Usable,-FMA_Usable,-AVX2,-FMA";
    let mut outputs: Vec<Vec<(String, Vec<u8>)>> = Vec::new();
    for (i, tunables) in [None, Some(plain)].into_iter().enumerate() {
        let mut out = Vec::new();
        let cmd = |args: &[&str]| {
            let mut c = d.cmd(args);
            if let Some(t) = tunables {
                c.env("GLIBC_TUNABLES", t);
            }
            c
        };
        for m in ["m.json", "b.json"] {
            let results = format!("r{i}");
            for args in [
                vec!["run", m, "--results", &results],
                vec!["report", m, "--results", &results],
            ] {
                let o = cmd(&args).output().unwrap();
                assert!(o.status.success(), "{args:?}: {}", stderr(&o));
            }
            let key = d.key(m);
            out.push((
                format!("{m} record"),
                d.read(&format!("{results}/{key}.mcap")),
            ));
        }
        // Every file of both reports (CSV, SVG, Markdown), then out of the way of the next run.
        for f in d
            .files()
            .into_iter()
            .filter(|f| f.starts_with("reports/") && d.path().join(f).is_file())
        {
            out.push((f.clone(), d.read(&f)));
        }
        std::fs::remove_dir_all(d.path().join("reports")).unwrap();
        out.push((
            "melnikov".into(),
            cmd(&["melnikov", "m.json"]).output().unwrap().stdout,
        ));
        outputs.push(out);
    }
    let svgs = outputs[0]
        .iter()
        .filter(|(f, _)| f.ends_with(".svg"))
        .count();
    assert!(
        svgs >= 2,
        "both reports drew their figures: {svgs} SVG files"
    );
    assert_eq!(outputs[0].len(), outputs[1].len());
    for ((what, a), (_, b)) in outputs[0].iter().zip(&outputs[1]) {
        assert!(a == b, "{what} differs when glibc runs its plain maths");
    }
}

#[test]
fn every_simd_path_gives_the_same_bytes() {
    // Shards may run on nodes with different CPUs: the record must not depend on the
    // instruction set. Paths this CPU lacks are refused (exit 2), never run. The provenance
    // names the path that ran: the forced one, or else the first of NAMES the CPU has.
    use stickslip::integrate::simd::SimdPath;
    let simd_of = |d: &Dir, dir: &str, key: &str| -> String {
        let doc: serde_json::Value =
            serde_json::from_slice(&d.read(&format!("{dir}/{key}.provenance.json"))).unwrap();
        provenance_prop(&doc, "simd")
            .unwrap()
            .as_str()
            .unwrap()
            .to_string()
    };
    let d = Dir::new();
    d.write("m.json", &small_manifest(8, 8, 60.0));
    d.write(
        "e.json",
        &small_manifest(8, 8, 60.0).replace("\"method\": \"rk4\"", "\"method\": \"rk4-event\""),
    );
    for m in ["m.json", "e.json"] {
        let key = d.key(m);
        let mut files = Vec::new();
        for path in ["avx512", "avx2", "baseline"] {
            let dir = format!("r-{path}");
            let o = d
                .cmd(&["run", m, "--results", &dir])
                .env("STICKSLIP_SIMD", path)
                .output()
                .unwrap();
            if o.status.code() == Some(2) {
                assert!(stderr(&o).contains("this CPU cannot run"), "{}", stderr(&o));
                continue;
            }
            assert!(o.status.success(), "{path}: {}", stderr(&o));
            assert_eq!(simd_of(&d, &dir, &key), path);
            files.push((path, d.read(&format!("{dir}/{key}.mcap"))));
        }
        let o = d
            .cmd(&["run", m, "--results", "r-best"])
            .env_remove("STICKSLIP_SIMD")
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        let best = SimdPath::NAMES
            .into_iter()
            .find(|n| SimdPath::parse(n).unwrap().supported())
            .unwrap();
        assert_eq!(simd_of(&d, "r-best", &key), best);
        assert!(files.iter().any(|(p, _)| *p == "baseline"));
        for (p, f) in &files[1..] {
            assert!(f == &files[0].1, "{m}: {p} differs from {}", files[0].0);
        }
    }
    let o = d.run_env(&["key", "m.json"], "STICKSLIP_SIMD", "sse9");
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("avx512, avx2, baseline"),
        "{}",
        stderr(&o)
    );
}

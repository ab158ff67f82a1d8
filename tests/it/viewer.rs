//! The record as viewers see it: every message valid against its channel's schema, every
//! schema within Lichtblick's strict rules, time never running backwards, the map as a
//! proper foxglove.Grid, and a layout file whose message paths exist. Checked on the full
//! Fig. 3 record, the file people open.

use crate::common::*;
use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use stickslip::record::jsonschema::channels;
use stickslip::record::schema::*;

/// Lichtblick's parser: every object has `"type": "object"` and `"properties"`; every
/// property has exactly one type, never `null`; no unions; no arrays of arrays.
fn lichtblick_rules(schema: &Value, at: &str) -> Result<(), String> {
    let obj = schema.as_object().ok_or(format!("{at}: not an object"))?;
    for union in ["oneOf", "anyOf", "allOf", "not"] {
        if obj.contains_key(union) {
            return Err(format!("{at}: has {union}"));
        }
    }
    let ty = obj
        .get("type")
        .and_then(Value::as_str)
        .ok_or(format!("{at}: needs exactly one type"))?;
    match ty {
        "object" => {
            let props = obj
                .get("properties")
                .and_then(Value::as_object)
                .ok_or(format!("{at}: object without properties"))?;
            for (k, p) in props {
                lichtblick_rules(p, &format!("{at}.{k}"))?;
            }
        }
        "array" => {
            let items = obj
                .get("items")
                .ok_or(format!("{at}: array without items"))?;
            if items.get("type").and_then(Value::as_str) == Some("array") {
                return Err(format!("{at}: array of arrays"));
            }
            lichtblick_rules(items, &format!("{at}[]"))?;
        }
        "number" | "integer" | "string" | "boolean" => {}
        other => return Err(format!("{at}: type {other}")),
    }
    Ok(())
}

fn integers_below_2_53(v: &Value, at: &str) -> Result<(), String> {
    match v {
        Value::Number(n) => {
            if let Some(u) = n.as_u64() {
                if u >= 1 << 53 {
                    return Err(format!("{at}: {u} >= 2^53"));
                }
            }
            if n.as_f64().is_some_and(|x| !x.is_finite()) {
                return Err(format!("{at}: not finite"));
            }
            Ok(())
        }
        Value::Null => Err(format!("{at}: null")),
        Value::Array(a) => a.iter().try_for_each(|x| integers_below_2_53(x, at)),
        Value::Object(m) => m
            .iter()
            .try_for_each(|(k, x)| integers_below_2_53(x, &format!("{at}.{k}"))),
        _ => Ok(()),
    }
}

#[test]
fn schema_rules_reject_what_lichtblick_rejects() {
    assert!(lichtblick_rules(
        &serde_json::json!({"type": "object", "properties": {"a": {"type": ["number", "null"]}}}),
        "x"
    )
    .is_err());
    assert!(lichtblick_rules(&serde_json::json!({"type": "object"}), "x").is_err());
    assert!(lichtblick_rules(&serde_json::json!({"type": "object", "properties": {"a": {"type": "array", "items": {"type": "array", "items": {"type": "number"}}}}}), "x").is_err());
    for (_, _, s) in channels() {
        lichtblick_rules(&s, "schema").unwrap();
    }
}

#[test]
#[ignore = "slow tier: the real Fig. 3 record, a full run"]
fn the_fig3_record_is_valid_for_viewers() {
    let root = crate::common::root();
    let d = Dir::new();
    d.write(
        "experiments/fig3.json",
        &std::fs::read_to_string(root.join("experiments/fig3.json")).unwrap(),
    );
    let o = d.run(&["run", "experiments/fig3.json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let path = d.path().join(stdout(&o).trim());
    let bytes = std::fs::read(&path).unwrap();
    assert!(bytes.len() < 64 << 20, "{} bytes", bytes.len());

    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let mut validators = BTreeMap::new();
    for c in summary.channels.values() {
        let s = c.schema.as_ref().unwrap();
        assert_eq!(s.encoding, "jsonschema");
        assert_eq!(c.message_encoding, "json");
        let schema: Value = serde_json::from_slice(&s.data).unwrap();
        lichtblick_rules(&schema, &c.topic).unwrap();
        validators.insert(c.topic.clone(), jsonschema::validator_for(&schema).unwrap());
    }
    let topics: BTreeSet<&str> = validators.keys().map(String::as_str).collect();
    assert_eq!(
        topics,
        BTreeSet::from([
            TOPIC_POINT,
            TOPIC_MAP,
            TOPIC_MELNIKOV,
            TOPIC_TRAJECTORY,
            TOPIC_POINCARE,
            TOPIC_SECTION,
            TOPIC_SAMPLES,
            TOPIC_SAMPLES_X,
            TOPIC_SECTION_X,
            TOPIC_MELNIKOV_X,
        ])
    );

    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    let mut last: BTreeMap<String, u64> = BTreeMap::new();
    let mut recorded = BTreeSet::new();
    let mut traced = BTreeSet::new();
    let mut sections = BTreeSet::new();
    let mut grid: Option<MapMsg> = None;
    let mut points = Vec::new();
    // Each XY plot's x axis beside its y values, message for message, per topic.
    let mut trajectories: BTreeMap<u64, Vec<TrajectoryMsg>> = BTreeMap::new();
    let mut samples_y: Vec<(u64, SamplesMsg)> = Vec::new();
    let mut samples_x: Vec<(u64, SamplesXMsg)> = Vec::new();
    let mut section_x = Vec::new();
    let mut section_y = Vec::new();
    let mut melnikov = (Vec::new(), Vec::new());
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let t = m.channel.topic.clone();
        let v: Value = serde_json::from_slice(&m.data).unwrap();
        let errors: Vec<String> = validators[&t]
            .iter_errors(&v)
            .map(|e| e.to_string())
            .collect();
        assert!(errors.is_empty(), "{t}: {errors:?} in {v}");
        integers_below_2_53(&v, &t).unwrap();
        assert!(
            m.log_time >= *last.get(&t).unwrap_or(&0),
            "log time goes back on {t}"
        );
        last.insert(t.clone(), m.log_time);
        *counts.entry(t.clone()).or_default() += 1;
        match t.as_str() {
            TOPIC_POINT => {
                let p: PointMsg = serde_json::from_value(v).unwrap();
                assert_eq!(p.diverged, p.t_star > 0.0);
                if p.recorded {
                    recorded.insert(p.point);
                }
                points.push(p);
            }
            TOPIC_TRAJECTORY => {
                let s: TrajectoryMsg = serde_json::from_value(v).unwrap();
                assert_eq!(
                    m.log_time,
                    (s.t * 1e9).round() as u64,
                    "log time is simulation time"
                );
                traced.insert(s.point);
                trajectories.entry(s.point).or_default().push(s);
            }
            TOPIC_SAMPLES => samples_y.push((m.log_time, serde_json::from_value(v).unwrap())),
            TOPIC_SAMPLES_X => samples_x.push((m.log_time, serde_json::from_value(v).unwrap())),
            TOPIC_SECTION_X => {
                let s: SectionXMsg = serde_json::from_value(v).unwrap();
                section_x.push((s.point, s.x, s.x_neighbour));
            }
            TOPIC_MELNIKOV => {
                let s: MelnikovMsg = serde_json::from_value(v).unwrap();
                melnikov.0 = s.v_star;
            }
            TOPIC_MELNIKOV_X => {
                let s: MelnikovXMsg = serde_json::from_value(v).unwrap();
                melnikov.1 = s.v_star;
            }
            TOPIC_SECTION => {
                let s: SectionMsg = serde_json::from_value(v).unwrap();
                let n = s.m.len();
                assert!(n > 1, "point {}: a section of {n} strobes", s.point);
                for len in [
                    s.t.len(),
                    s.x.len(),
                    s.v.len(),
                    s.x_neighbour.len(),
                    s.v_neighbour.len(),
                ] {
                    assert_eq!(len, n, "point {}: section arrays of one length", s.point);
                }
                assert_eq!(m.log_time, 0);
                sections.insert(s.point);
                section_y.push((s.point, s.x, s.x_neighbour));
            }
            TOPIC_MAP => grid = Some(serde_json::from_value(v).unwrap()),
            _ => {}
        }
    }
    assert_eq!(counts[TOPIC_POINT], 10_000);
    assert_eq!(counts[TOPIC_MAP], 1);
    assert_eq!(counts[TOPIC_MELNIKOV], 1);
    assert_eq!(recorded, traced);
    assert_eq!(recorded, sections, "one section message per recorded point");
    // The plots' messages: at each sample time, every recorded point's trajectory message
    // of that time, in point order, and the x axis beside them message for message.
    let mut at: BTreeMap<u64, Vec<&TrajectoryMsg>> = BTreeMap::new();
    for s in trajectories.values().flatten() {
        at.entry((s.t * 1e9).round() as u64).or_default().push(s);
    }
    assert_eq!(
        samples_y.len(),
        at.len(),
        "one samples message per sample time"
    );
    assert_eq!(samples_x.len(), at.len());
    for (((t, y), (tx, x)), (t_at, group)) in samples_y.iter().zip(&samples_x).zip(&at) {
        assert_eq!((t, tx), (t_at, t_at));
        assert_eq!(
            (y.k, y.t, y.observed),
            (group[0].k, group[0].t, group[0].observed)
        );
        assert_eq!((x.k, x.observed), (y.k, y.observed));
        let want: Vec<_> = group
            .iter()
            .map(|s| (s.point, s.separation, s.threshold, s.x, s.v, s.v_neighbour))
            .collect();
        let got: Vec<_> = y
            .points
            .iter()
            .map(|p| (p.point, p.separation, p.threshold, p.x, p.v, p.v_neighbour))
            .collect();
        assert_eq!(got, want, "t = {}", y.t);
        let want_x: Vec<_> = group
            .iter()
            .map(|s| (s.point, s.x, s.x_neighbour))
            .collect();
        let got_x: Vec<_> = x
            .points
            .iter()
            .map(|p| (p.point, p.x, p.x_neighbour))
            .collect();
        assert_eq!(got_x, want_x, "t = {}", y.t);
    }
    assert!(section_x == section_y, "section_x pairs with section");
    assert!(!melnikov.0.is_empty() && melnikov.0 == melnikov.1);
    // 10 x 10 sub-grid, 3 listed points (2 of them on it? (10,60) and (80,20) are), up to 50 edge points.
    assert!(
        recorded.len() >= 101 && recorded.len() <= 153,
        "{} recorded",
        recorded.len()
    );
    assert!(
        recorded.contains(&5909),
        "(10, 60), the layout's default point, is recorded"
    );
    // The grid: 100 x 100 cells of 4 float32 fields, class and period matching the point
    // messages.
    let map = grid.unwrap();
    // Beside the cells, the verdicts of the recorded points, as their point messages.
    let listed: Vec<&PointMsg> = points.iter().filter(|p| p.recorded).collect();
    assert_eq!(map.recorded.iter().collect::<Vec<_>>(), listed);
    let g = map.grid;
    assert_eq!(
        (g.column_count, g.cell_stride, g.row_stride),
        (100, 16, 1600)
    );
    let names: Vec<&str> = g.fields.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(names, ["class", "t_star", "amplitude", "period"]);
    use base64::Engine as _;
    let data = base64::engine::general_purpose::STANDARD
        .decode(&g.data)
        .unwrap();
    assert_eq!(data.len(), 100 * 1600);
    for p in &points {
        let at = p.point as usize * 16;
        let class = f32::from_le_bytes(data[at..at + 4].try_into().unwrap());
        assert_eq!(class as u64, p.class_id);
        let period = f32::from_le_bytes(data[at + 12..at + 16].try_into().unwrap());
        assert_eq!(period as u64, p.period);
    }
    let attachments: Vec<&str> = summary
        .attachment_indexes
        .iter()
        .map(|a| a.name.as_str())
        .collect();
    assert_eq!(attachments, [ATTACHMENT_NAME]);
    let meta = stickslip::record::read::metadata(&bytes).unwrap();
    for k in ["key", "engine", "config"] {
        assert!(meta.contains_key(k), "metadata has {k}");
    }
}

/// The topic of a message path like `/a/b{point==$point}.c[:]{k==1}`, and the schema of
/// what it reaches, walking its fields, slices and filters through the topic's schema.
fn walk_path<'a>(
    p: &str,
    schemas: &'a BTreeMap<&str, Value>,
) -> Result<(String, &'a Value), String> {
    let topic_end = p[1..]
        .find(['{', '.', '['])
        .map(|i| i + 1)
        .unwrap_or(p.len());
    let topic = &p[..topic_end];
    let mut at = schemas.get(topic).ok_or(format!("{p}: no topic {topic}"))?;
    let mut rest = &p[topic_end..];
    while !rest.is_empty() {
        if let Some(r) = rest.strip_prefix("[:]") {
            at = at
                .get("items")
                .ok_or(format!("{p}: [:] on a value that is not an array"))?;
            rest = r;
        } else if rest.starts_with('{') {
            let close = rest.find('}').unwrap();
            let field = rest[1..close].split("==").next().unwrap();
            if at["properties"].get(field).is_none() {
                return Err(format!("{p}: a filter on {field}, which is not there"));
            }
            rest = &rest[close + 1..];
        } else if let Some(r) = rest.strip_prefix('.') {
            let end = r.find(['{', '.', '[']).unwrap_or(r.len());
            let field = &r[..end];
            at = at["properties"]
                .get(field)
                .ok_or(format!("{p}: {topic} has no field {field}"))?;
            rest = &r[end..];
        } else {
            return Err(format!("{p}: cannot read {rest}"));
        }
    }
    Ok((topic.to_string(), at))
}

#[test]
fn message_paths_walk_fields_slices_and_filters() {
    let schemas: BTreeMap<&str, Value> = channels().into_iter().map(|(t, _, s)| (t, s)).collect();
    let (t, s) = walk_path("/stickslip/map.recorded[:]{point==$point}", &schemas).unwrap();
    assert_eq!(
        (t.as_str(), s["title"].as_str()),
        (TOPIC_MAP, Some("stickslip.Point"))
    );
    let (_, s) = walk_path("/stickslip/section{point==$point}.x[:]", &schemas).unwrap();
    assert_eq!(s["type"], "number");
    for bad in [
        "/stickslip/map.recorded{point==$point}.nothing",
        "/stickslip/nowhere.x",
        "/stickslip/section{nope==1}.x[:]",
        "/stickslip/point.class[:]",
    ] {
        assert!(walk_path(bad, &schemas).is_err(), "{bad} is refused");
    }
}

/// Each layout of `viewer/` with the channels of the record it is for.
fn layouts() -> Vec<(&'static str, Value, BTreeMap<&'static str, Value>)> {
    let root = crate::common::root();
    let read = |name: &str| -> Value {
        serde_json::from_slice(&std::fs::read(root.join("viewer").join(name)).unwrap()).unwrap()
    };
    let kind = |manifest: &str| {
        let path = root.join("experiments").join(manifest);
        let stickslip::loaded::Loaded::Figure(f) = stickslip::loaded::Loaded::load(&path).unwrap()
        else {
            panic!("{manifest} is a study, not a manifest")
        };
        f.channels().into_iter().map(|(t, _, s)| (t, s)).collect()
    };
    vec![
        (
            "stickslip-layout.json",
            read("stickslip-layout.json"),
            kind("fig3.json"),
        ),
        (
            "portrait-layout.json",
            read("portrait-layout.json"),
            kind("fig3-points.json"),
        ),
        (
            "friction-layout.json",
            read("friction-layout.json"),
            kind("fig2.json"),
        ),
        (
            "orbit-layout.json",
            read("orbit-layout.json"),
            kind("orbit-gamma.json"),
        ),
        (
            "basin-layout.json",
            read("basin-layout.json"),
            kind("golden-basin.json"),
        ),
    ]
}

#[test]
fn every_layout_refers_only_to_topics_and_fields_that_exist() {
    for (name, layout, schemas) in layouts() {
        check_layout(name, &layout, &schemas);
    }
}

fn check_layout(name: &str, layout: &Value, schemas: &BTreeMap<&str, Value>) {
    let mut paths = Vec::new();
    fn collect(v: &Value, out: &mut Vec<String>) {
        match v {
            Value::String(s) if s.starts_with("/stickslip/") => out.push(s.clone()),
            Value::Array(a) => a.iter().for_each(|x| collect(x, out)),
            Value::Object(m) => m.values().for_each(|x| collect(x, out)),
            _ => {}
        }
    }
    collect(&layout["configById"], &mut paths);
    assert!(paths.len() >= 3, "{name}: {paths:?}");
    for p in &paths {
        let (_, last) = walk_path(p, schemas).unwrap_or_else(|e| panic!("{name}: {e}"));
        // An array plotted without the slice `[:]` draws nothing in Foxglove 1.48.
        assert!(last["type"] != "array", "{p}: an array needs the slice [:]");
    }
    // An XY plot reads its x axis from another topic than its series: Lichtblick 1.28 feeds
    // a preloaded topic to the x axis or to the series, not both, and then draws nothing.
    let mut xy = 0;
    for (id, panel) in layout["configById"].as_object().unwrap() {
        let Some(x) = panel["xAxisPath"]["value"].as_str() else {
            continue;
        };
        xy += 1;
        let (x_topic, _) = walk_path(x, schemas).unwrap();
        for p in panel["paths"].as_array().unwrap() {
            let (y_topic, _) = walk_path(p["value"].as_str().unwrap(), schemas).unwrap();
            assert_ne!(x_topic, y_topic, "{name} {id}: x and y on one topic");
        }
    }
    assert!(
        xy >= 1 || name == "orbit-layout.json",
        "{name}: {xy} XY plots"
    );
    // Every plotted series has its colour in the layout: viewers agree on it, and the viewer
    // check (viewer/check) finds a series by it.
    for (id, panel) in layout["configById"].as_object().unwrap() {
        for p in panel["paths"].as_array().into_iter().flatten() {
            assert!(p["color"].is_string(), "{id}: {} has no colour", p["value"]);
        }
    }
    // Foxglove 1.48 joins one-sample-per-message series by lines whatever `showLine` says;
    // a scatter (every series without lines) must plot arrays (one message, many marks).
    for (id, panel) in layout["configById"].as_object().unwrap() {
        let paths = panel["paths"].as_array().into_iter().flatten();
        let paths: Vec<&Value> = paths.collect();
        if !paths.is_empty() && paths.iter().all(|p| p["showLine"] == false) {
            for p in paths {
                let v = p["value"].as_str().unwrap();
                assert!(
                    v.ends_with("[:]"),
                    "{name} {id}: {v}: a scatter plots arrays"
                );
            }
        }
        // Both viewers show the title, each under its own key.
        if id.starts_with("Plot!") || id.starts_with("3D!") {
            let t = &panel["foxglovePanelTitle"];
            assert!(t.is_string(), "{name} {id}: no title");
            assert_eq!(t, &panel["lichtblickPanelTitle"], "{name} {id}");
        }
    }
    // Every panel in the tree is configured, and a `$point` has its variable.
    let mut ids = Vec::new();
    fn panels(v: &Value, out: &mut Vec<String>) {
        match v {
            Value::String(s) => out.push(s.clone()),
            Value::Object(m) => {
                panels(&m["first"], out);
                panels(&m["second"], out);
            }
            _ => panic!("bad layout node {v}"),
        }
    }
    panels(&layout["layout"], &mut ids);
    for id in &ids {
        assert!(layout["configById"].get(id).is_some(), "{id} has no config");
    }
    if paths.iter().any(|p| p.contains("$point")) {
        assert!(
            layout["globalVariables"]["point"].is_u64(),
            "{name}: $point"
        );
    }
}

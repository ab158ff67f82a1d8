"""Read a stickslip MCAP with the Python `mcap` package, an implementation we did not
write, and check topics, message counts, encodings and that log times never decrease
within a channel; for a record of another kind (friction, orbit, portrait), that its messages
are the ones its config calls for. Usage: python3 check_mcap.py FILE..."""
import json
import sys

from mcap.reader import make_reader

EXPECTED = {"/stickslip/point", "/stickslip/map", "/stickslip/melnikov",
            "/stickslip/trajectory", "/stickslip/poincare", "/stickslip/section",
            "/stickslip/samples", "/stickslip/samples_x", "/stickslip/section_x", "/stickslip/melnikov_x"}
PLOTS = {"/stickslip/samples", "/stickslip/samples_x"}
KIND_TOPICS = {
    "friction": {"/stickslip/friction", "/stickslip/friction_x"},
    "orbit": {"/stickslip/orbit", "/stickslip/orbit_melnikov", "/stickslip/melnikov_line"},
    "portrait": {"/stickslip/portrait", "/stickslip/section", "/stickslip/trajectory",
                 "/stickslip/section_x", "/stickslip/portraits"} | PLOTS,
}


def check_plots(by_topic):
    """At each sample time, the plots' two messages hold every recorded point's trajectory
    message of that time, in point order."""
    at = {}
    for t in by_topic["/stickslip/trajectory"]:
        at.setdefault(t["k"], []).append(t)
    ys, xs = by_topic["/stickslip/samples"], by_topic["/stickslip/samples_x"]
    assert [y["k"] for y in ys] == [x["k"] for x in xs] == sorted(at), "one message per sample time"
    for y, x in zip(ys, xs):
        group = sorted(at[y["k"]], key=lambda t: t["point"])
        assert y["observed"] == x["observed"] == group[0]["observed"]
        fields = ("point", "separation", "threshold", "x", "v", "v_neighbour")
        assert y["points"] == [{f: t[f] for f in fields} for t in group], f"k = {y['k']}"
        assert x["points"] == [{f: t[f] for f in ("point", "x", "x_neighbour")} for t in group]


def check_kind(path, kind, config, key, messages, summary):
    """The messages of a friction, orbit or portrait record against its config."""
    topics = {c.topic for c in summary.channels.values()}
    assert topics == KIND_TOPICS[kind], f"{kind}: topics {sorted(topics)}"
    by_topic = {}
    for topic, body in messages:
        by_topic.setdefault(topic, []).append(body)
    if kind == "friction":
        (f,) = by_topic["/stickslip/friction"]
        assert len(f["y"]) == len(f["t"]) == config["y"]["n"], "one T per y sample"
        assert f["jump_min"] == -config["friction"]["t0"] and f["jump_max"] == config["friction"]["t0"]
        assert by_topic["/stickslip/friction_x"] == [{"y": f["y"]}], "the plot's x axis is y"
    elif kind == "orbit":
        n = config["sweep"]["n"]
        sweeps = {}
        for m in by_topic["/stickslip/orbit"]:
            sweeps.setdefault(m["sweep"], []).append(m["k"])
            assert len(m["x"]) == len(m["v"]) == len(m["m"]), "one x and v per section time"
        assert {s: sorted(ks) for s, ks in sweeps.items()} == {
            s: list(range(1, n + 1)) for s in ("initial", "up", "down")}, "every value of every sweep"
        assert all(m["class"] for m in by_topic["/stickslip/orbit"] if m["sweep"] == "initial")
        (head,) = by_topic["/stickslip/orbit_melnikov"]
        assert head["parameter"] == config["sweep"]["parameter"]
        assert len(by_topic.get("/stickslip/melnikov_line", [])) == (1 if head["marked"] else 0)
    else:
        points = by_topic["/stickslip/portrait"]
        assert [p["label"] for p in points] == [p["label"] for p in config["points"]]
        assert sorted(s["point"] for s in by_topic["/stickslip/section"]) == list(range(len(points)))
        assert {t["point"] for t in by_topic["/stickslip/trajectory"]} == set(range(len(points)))
        assert by_topic["/stickslip/portraits"] == [{"points": points}], "one table of the summaries"
        check_plots(by_topic)
    counts = {t: len(v) for t, v in by_topic.items()}
    print(f"python mcap: {path}: {kind} record, key {key[:12]}..., {sum(counts.values())} messages:",
          ", ".join(f"{t} {n}" for t, n in sorted(counts.items())))


def main(path):
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary is not None, "no summary section"
        for c in summary.channels.values():
            assert c.message_encoding == "json", c
            assert summary.schemas[c.schema_id].encoding == "jsonschema", c
        meta = [m for m in reader.iter_metadata() if m.name == "stickslip"]
        assert len(meta) == 1, "one stickslip metadata record"
        config = json.loads(meta[0].metadata["config"])
        key = meta[0].metadata["key"]
        kind = meta[0].metadata.get("kind")
        if kind is not None:
            assert [a.name for a in reader.iter_attachments()] == ["manifest.json"]
            last, messages = {}, []
            for schema, channel, message in reader.iter_messages(log_time_order=False):
                t = channel.topic
                assert message.log_time >= last.get(t, 0), f"log time goes back on {t}"
                last[t] = message.log_time
                messages.append((t, json.loads(message.data)))
            check_kind(path, kind, config, key, messages, summary)
            return
        topics = {c.topic for c in summary.channels.values()}
        assert topics == EXPECTED, f"topics {sorted(topics)}"
        n_points = config["grid"]["v_star"]["n"] * config["grid"]["gamma"]["n"]
        attachments = [a.name for a in reader.iter_attachments()]
        assert attachments == ["manifest.json"], attachments

        counts, last, recorded, traced, by_topic = {}, {}, set(), set(), {}
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            t = channel.topic
            counts[t] = counts.get(t, 0) + 1
            assert message.log_time >= last.get(t, 0), f"log time goes back on {t}"
            last[t] = message.log_time
            body = json.loads(message.data)
            if t == "/stickslip/point" and body["recorded"]:
                recorded.add(body["point"])
            if t == "/stickslip/trajectory" or t in PLOTS:
                by_topic.setdefault(t, []).append(body)
            if t == "/stickslip/trajectory":
                traced.add(body["point"])
                assert abs(message.log_time - body["t"] * 1e9) <= 1, "log time is simulation time"
        stats = summary.statistics
        for cid, n in stats.channel_message_counts.items():
            assert counts[summary.channels[cid].topic] == n, "statistics agree with the messages"
        assert counts["/stickslip/point"] == n_points, counts
        assert counts["/stickslip/map"] == 1 and counts["/stickslip/melnikov"] == 1, counts
        assert traced == recorded and recorded, "trajectories exactly for the recorded points"
        check_plots(by_topic)
        print(f"python mcap: {path}: key {key[:12]}..., {sum(counts.values())} messages:",
              ", ".join(f"{t} {n}" for t, n in sorted(counts.items())))


if __name__ == "__main__":
    for arg in sys.argv[1:]:
        main(arg)

"""Read a stickslip MCAP with the Python `mcap` package, an implementation we did not
write, and check topics, message counts, encodings and that log times never decrease
within a channel. Usage: python3 check_mcap.py FILE"""
import json
import sys

from mcap.reader import make_reader

EXPECTED = {"/stickslip/point", "/stickslip/map", "/stickslip/melnikov",
            "/stickslip/trajectory", "/stickslip/poincare", "/stickslip/section"}


def main(path):
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary is not None, "no summary section"
        topics = {c.topic for c in summary.channels.values()}
        assert topics == EXPECTED, f"topics {sorted(topics)}"
        for c in summary.channels.values():
            assert c.message_encoding == "json", c
            assert summary.schemas[c.schema_id].encoding == "jsonschema", c
        meta = [m for m in reader.iter_metadata() if m.name == "stickslip"]
        assert len(meta) == 1, "one stickslip metadata record"
        config = json.loads(meta[0].metadata["config"])
        key = meta[0].metadata["key"]
        n_points = config["grid"]["v_star"]["n"] * config["grid"]["gamma"]["n"]
        attachments = [a.name for a in reader.iter_attachments()]
        assert attachments == ["manifest.json"], attachments

        counts, last, recorded, traced = {}, {}, set(), set()
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            t = channel.topic
            counts[t] = counts.get(t, 0) + 1
            assert message.log_time >= last.get(t, 0), f"log time goes back on {t}"
            last[t] = message.log_time
            body = json.loads(message.data)
            if t == "/stickslip/point" and body["recorded"]:
                recorded.add(body["point"])
            if t == "/stickslip/trajectory":
                traced.add(body["point"])
                assert abs(message.log_time - body["t"] * 1e9) <= 1, "log time is simulation time"
        stats = summary.statistics
        for cid, n in stats.channel_message_counts.items():
            assert counts[summary.channels[cid].topic] == n, "statistics agree with the messages"
        assert counts["/stickslip/point"] == n_points, counts
        assert counts["/stickslip/map"] == 1 and counts["/stickslip/melnikov"] == 1, counts
        assert traced == recorded and recorded, "trajectories exactly for the recorded points"
        print(f"python mcap: {path}: key {key[:12]}..., {sum(counts.values())} messages:",
              ", ".join(f"{t} {n}" for t, n in sorted(counts.items())))


if __name__ == "__main__":
    main(sys.argv[1])

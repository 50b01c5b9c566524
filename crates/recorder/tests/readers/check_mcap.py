"""Independent check of a hyperbeam MCAP file with the Python `mcap` package.

usage: check_mcap.py FILE EXPECTED_JSON

EXPECTED_JSON: {"counts": {topic: n}, "event_times_ns": [...], "scenario_toml": "..."}.
Checks: every channel has a JSON Schema; every message decodes as JSON and validates against
its channel's schema; message counts equal the expected ones and the summary statistics; per
channel, log times are monotonic, publish time equals log time, and log time equals the
simulation time the message carries (t_s, or the Foxglove timestamp). Prints a JSON report.
"""

import json
import sys

import jsonschema
from mcap.reader import make_reader


def main() -> None:
    path, expected_json = sys.argv[1], sys.argv[2]
    expected = json.loads(expected_json)
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary is not None, "no summary section"
        assert summary.statistics is not None, "no statistics"
        validators = {}
        for channel_id, channel in summary.channels.items():
            assert channel.schema_id != 0, f"{channel.topic}: no schema"
            schema = summary.schemas[channel.schema_id]
            assert schema.encoding == "jsonschema", f"{channel.topic}: {schema.encoding}"
            assert channel.message_encoding == "json", channel.message_encoding
            document = json.loads(schema.data)
            assert document.get("title") == schema.name, (document.get("title"), schema.name)
            cls = jsonschema.validators.validator_for(document, default=jsonschema.Draft7Validator)
            cls.check_schema(document)
            validators[channel_id] = cls(document)

        counts = {}
        last = {}
        file_order_times = []
        for schema, channel, message in reader.iter_messages():
            topic = channel.topic
            assert schema is not None and schema.id == channel.schema_id
            counts[topic] = counts.get(topic, 0) + 1
            value = json.loads(message.data)
            validators[channel.id].validate(value)
            assert message.publish_time == message.log_time, topic
            assert message.log_time >= last.get(topic, 0), f"{topic}: log time went back"
            last[topic] = message.log_time
            file_order_times.append(message.log_time)
            if "t_s" in value:
                assert abs(message.log_time - round(value["t_s"] * 1e9)) <= 1, (
                    topic, message.log_time, value["t_s"])
            if topic == "/beam":
                for entity in value["entities"]:
                    stamp = entity["timestamp"]
                    assert stamp["sec"] * 10**9 + stamp["nsec"] == message.log_time
            if topic == "/events":
                stamp = value["timestamp"]
                assert stamp["sec"] * 10**9 + stamp["nsec"] == message.log_time
                assert message.log_time in expected["event_times_ns"], message.log_time

        assert counts == expected["counts"], (counts, expected["counts"])
        stats = summary.statistics
        by_topic = {summary.channels[c].topic: n for c, n in stats.channel_message_counts.items()}
        assert by_topic == counts, (by_topic, counts)
        assert stats.message_count == sum(counts.values())
        assert stats.message_start_time == min(file_order_times)
        assert stats.message_end_time == max(file_order_times)

        # Time-ordered iteration (through the chunk and message indexes) sees every message.
        ordered = [m.log_time for _, _, m in reader.iter_messages(log_time_order=True)]
        assert ordered == sorted(ordered) and len(ordered) == len(file_order_times)

        attachments = {a.name: a for a in reader.iter_attachments()}
        assert attachments["scenario.toml"].data.decode() == expected["scenario_toml"]
        assert attachments["scenario.toml"].media_type == "application/toml"
        json.loads(attachments["summary.json"].data)
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
        assert "hyperbeam.run" in metadata and "hyperbeam.summary" in metadata, metadata.keys()

    print(json.dumps({
        "ok": True,
        "counts": counts,
        "chunks": len(summary.chunk_indexes),
        "compression": sorted({c.compression for c in summary.chunk_indexes}),
    }))


if __name__ == "__main__":
    main()

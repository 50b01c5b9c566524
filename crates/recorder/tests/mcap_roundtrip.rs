//! Rust round trip: record the synthetic flight to MCAP, read it back with the mcap crate
//! (summary, indexes, linear message stream) and compare with the numbers that went in.

mod common;

use anyhow::{Context, Result, bail};
use common::{MODES, RESPONSE_RATE_HZ, Synthetic, TRACKING_RATE_HZ};
use recorder::{McapRecorder, RecordingOptions, TOPICS};
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::Path;
use structure::observer::FlightObserver;

fn record(path: &Path, flight: &Synthetic) -> Result<()> {
    let mut mcap = McapRecorder::create(path, RecordingOptions::default())?;
    common::drive(&mut mcap, flight).map_err(|e| anyhow::anyhow!("{e}"))?;
    Ok(())
}

/// JSON text of f64 written by serde_json (shortest round-trip form) and read back by
/// serde_json's default parser agree to an ulp or two; 1e-15 relative is that.
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-15 * a.abs().max(b.abs()).max(1e-300)
}

fn messages(bytes: &[u8]) -> Result<Vec<(String, u64, u64, Value)>> {
    let mut out = Vec::new();
    for message in mcap::MessageStream::new(bytes)? {
        let message = message?;
        let value: Value = serde_json::from_slice(&message.data)
            .with_context(|| format!("message on {} is not JSON", message.channel.topic))?;
        out.push((
            message.channel.topic.clone(),
            message.log_time,
            message.publish_time,
            value,
        ));
    }
    Ok(out)
}

#[test]
fn round_trip_numbers_counts_schemas_attachments() -> Result<()> {
    let dir = tempfile::tempdir()?;
    let path = dir.path().join("flight.mcap");
    let flight = Synthetic::new(2.0);
    record(&path, &flight)?;
    let bytes = std::fs::read(&path)?;

    // Summary section with statistics, schemas and chunk indexes.
    let summary = mcap::Summary::read(&bytes)?.context("no summary section")?;
    let stats = summary.stats.as_ref().context("no statistics")?;
    assert!(!summary.chunk_indexes.is_empty());
    for index in &summary.chunk_indexes {
        assert_eq!(index.compression, "zstd");
    }
    // Flushed every simulated second, plus the chunk closed on start: at least 3 chunks.
    assert!(
        summary.chunk_indexes.len() >= 3,
        "{}",
        summary.chunk_indexes.len()
    );
    let mut by_topic: BTreeMap<&str, u16> = BTreeMap::new();
    for channel in summary.channels.values() {
        assert_eq!(channel.message_encoding, "json");
        let schema = channel.schema.as_ref().context("channel without schema")?;
        assert_eq!(schema.encoding, "jsonschema");
        let schema_json: Value = serde_json::from_slice(&schema.data)?;
        assert_eq!(schema_json["title"], schema.name.as_str());
        by_topic.insert(channel.topic.as_str(), channel.id);
    }
    assert_eq!(by_topic.keys().copied().collect::<Vec<_>>(), {
        let mut topics = TOPICS.to_vec();
        topics.sort();
        topics
    });
    let count = |topic: &str| stats.channel_message_counts[&by_topic[topic]];
    // Response at 2 kHz, recorded at 1 kHz: indices 0, 2, ..., 4000.
    let response_msgs = flight.response_samples().div_ceil(2);
    assert_eq!(count("/response"), response_msgs);
    assert_eq!(count("/flight/state"), response_msgs);
    assert_eq!(
        count("/flight/temperature"),
        flight.response_samples().div_ceil(20)
    );
    assert_eq!(count("/modes"), flight.tracking_samples());
    // Axis once, deflection at 1 kHz, mode shapes at every tracking instant.
    assert_eq!(
        count("/beam"),
        1 + response_msgs + flight.tracking_samples()
    );
    assert_eq!(count("/events"), 3);

    // Every message, in file order.
    let all = messages(&bytes)?;
    assert_eq!(all.len() as u64, stats.message_count);
    let mut last_per_topic: BTreeMap<String, u64> = BTreeMap::new();
    for (topic, log_time, publish_time, value) in &all {
        assert_eq!(log_time, publish_time);
        let last = last_per_topic.entry(topic.clone()).or_insert(0);
        assert!(*log_time >= *last, "{topic}: log time went back");
        *last = *log_time;
        match topic.as_str() {
            "/response" => {
                let index = value["index"].as_u64().context("index")?;
                assert_eq!(*log_time, index * 500_000, "t = index / 2 kHz in ns");
                let t_s = value["t_s"].as_f64().context("t_s")?;
                assert_eq!(t_s, index as f64 / RESPONSE_RATE_HZ);
                assert!(close(
                    value["log_growth"].as_f64().context("g")?,
                    common::log_growth(t_s)
                ));
                let q = value["q"].as_array().context("q")?;
                assert_eq!(q.len(), MODES);
                for (got, want) in q.iter().zip(common::q(t_s)) {
                    assert!(close(got.as_f64().context("q_j")?, want));
                }
            }
            "/flight/state" => {
                let t_s = value["t_s"].as_f64().context("t_s")?;
                let want = common::flight_state(t_s, flight.fuel_regions.len());
                assert!(close(value["mach"].as_f64().context("mach")?, want.mach));
                let loads = common::loads(t_s);
                assert!(close(
                    value["thrust_n"].as_f64().context("thrust_n")?,
                    loads.thrust_n
                ));
                assert_eq!(
                    value["dynamic_pressure_pa"].as_f64(),
                    loads.dynamic_pressure_pa,
                    "q at t = {t_s}"
                );
                for (region, fuel) in flight.fuel_regions.iter().zip(&want.fuel_kg_m) {
                    assert!(close(
                        value["fuel_kg_m"][region].as_f64().context("fuel")?,
                        *fuel
                    ));
                }
                let temperature = common::temperature_k(&flight.temperature_x_m, want.mach);
                let max = temperature.iter().copied().fold(f64::MIN, f64::max);
                assert!(close(
                    value["temperature_max_k"].as_f64().context("T")?,
                    max
                ));
            }
            "/modes" => {
                let index = value["index"].as_u64().context("index")?;
                assert_eq!(*log_time, index * 10_000_000, "t = index / 100 Hz in ns");
                let t_s = index as f64 / TRACKING_RATE_HZ;
                let modes = value["modes"].as_array().context("modes")?;
                assert_eq!(modes.len(), MODES);
                assert_eq!(modes[0]["mode"], 1);
                assert_eq!(modes[0]["kind"], "elastic");
                let f1 = modes[0]["frequency_hz"].as_f64().context("f1")?;
                assert!(close(f1, common::frequency_hz(1, t_s)));
                assert!(
                    value["modes"][0].get("shape").is_none(),
                    "shape is not serialised"
                );
                assert_eq!(value["k_diagonal"].as_array().context("K")?.len(), MODES);
            }
            "/beam" => {
                for entity in value["entities"].as_array().context("entities")? {
                    assert_eq!(entity["frame_id"], "beam");
                    let sec = entity["timestamp"]["sec"].as_u64().context("sec")?;
                    let nsec = entity["timestamp"]["nsec"].as_u64().context("nsec")?;
                    assert_eq!(sec * 1_000_000_000 + nsec, *log_time);
                    let points = entity["lines"][0]["points"].as_array().context("points")?;
                    let id = entity["id"].as_str().context("id")?;
                    let want = if id == "axis" { 2 } else { 41 };
                    assert_eq!(points.len(), want, "{id}");
                }
            }
            "/events" => {
                let sec = value["timestamp"]["sec"].as_u64().context("sec")?;
                let nsec = value["timestamp"]["nsec"].as_u64().context("nsec")?;
                assert_eq!(sec * 1_000_000_000 + nsec, *log_time);
            }
            "/flight/temperature" => {
                assert_eq!(
                    value["x_m"].as_array().context("x")?.len(),
                    common::STATIONS
                );
            }
            other => bail!("unexpected topic {other}"),
        }
    }
    let names: Vec<&str> = all
        .iter()
        .filter(|(topic, ..)| topic == "/events")
        .map(|(_, _, _, v)| v["name"].as_str().unwrap_or(""))
        .collect();
    assert_eq!(names, ["frozen_prediction", "onset", "mach_milestone"]);
    // Onset is at 1.0 s exactly.
    assert!(
        all.iter()
            .any(|(t, log, ..)| t == "/events" && *log == 1_000_000_000)
    );

    // The scenario and the summary travel with the data.
    let attachments: BTreeMap<String, Vec<u8>> = summary
        .attachment_indexes
        .iter()
        .map(|index| {
            let a = mcap::read::attachment(&bytes, index)?;
            Ok((a.name.clone(), a.data.into_owned()))
        })
        .collect::<Result<_, mcap::McapError>>()?;
    assert_eq!(
        attachments["scenario.toml"],
        common::SCENARIO_TOML.as_bytes()
    );
    let summary_json: Value = serde_json::from_slice(&attachments["summary.json"])?;
    assert_eq!(summary_json["onset"]["time_s"], 1.0);
    let metadata: BTreeMap<String, BTreeMap<String, String>> = summary
        .metadata_indexes
        .iter()
        .map(|index| {
            let m = mcap::read::metadata(&bytes, index)?;
            Ok((m.name, m.metadata))
        })
        .collect::<Result<_, mcap::McapError>>()?;
    assert_eq!(metadata["hyperbeam.run"]["scenario_name"], "synthetic");
    assert_eq!(metadata["hyperbeam.run"]["basis_functions"], "6");
    assert_eq!(metadata["hyperbeam.summary"]["status"], "completed");
    Ok(())
}

#[test]
fn every_field_written_is_declared_by_its_schema() -> Result<()> {
    let dir = tempfile::tempdir()?;
    let path = dir.path().join("flight.mcap");
    record(&path, &Synthetic::new(0.05))?;
    let bytes = std::fs::read(&path)?;
    let summary = mcap::Summary::read(&bytes)?.context("summary")?;
    let schemas: BTreeMap<String, Value> = summary
        .channels
        .values()
        .map(|c| {
            let schema = c
                .schema
                .as_ref()
                .map(|s| s.data.as_ref())
                .unwrap_or(b"null");
            Ok((c.topic.clone(), serde_json::from_slice(schema)?))
        })
        .collect::<Result<_>>()?;
    /// Walks a value against a schema: every key declared, every required key present, no nulls
    /// (non-finite numbers would be written as null).
    fn check(value: &Value, schema: &Value, at: &str) -> Result<()> {
        match value {
            Value::Object(map) => {
                let props = schema["properties"]
                    .as_object()
                    .with_context(|| format!("{at}: no properties"))?;
                for (key, v) in map {
                    let sub = props
                        .get(key)
                        .with_context(|| format!("{at}.{key} not in schema"))?;
                    check(v, sub, &format!("{at}.{key}"))?;
                }
                for key in schema["required"].as_array().into_iter().flatten() {
                    let key = key.as_str().context("required key")?;
                    if !map.contains_key(key) {
                        bail!("{at}.{key} required but missing");
                    }
                }
            }
            Value::Array(items) => {
                for (i, item) in items.iter().enumerate() {
                    check(item, &schema["items"], &format!("{at}[{i}]"))?;
                }
            }
            Value::Null => bail!("{at} is null"),
            _ => {}
        }
        Ok(())
    }
    for message in mcap::MessageStream::new(&bytes)? {
        let message = message?;
        let value: Value = serde_json::from_slice(&message.data)?;
        check(
            &value,
            &schemas[&message.channel.topic],
            &message.channel.topic,
        )?;
    }
    Ok(())
}

#[test]
fn same_samples_give_identical_bytes() -> Result<()> {
    let dir = tempfile::tempdir()?;
    let flight = Synthetic::new(1.2);
    let (a, b) = (dir.path().join("a.mcap"), dir.path().join("b.mcap"));
    record(&a, &flight)?;
    record(&b, &flight)?;
    assert!(
        std::fs::read(&a)? == std::fs::read(&b)?,
        "MCAP bytes differ"
    );
    Ok(())
}

/// A run killed mid-flight (no finish, no Drop: as after SIGKILL) leaves every message up to
/// the last periodic flush readable.
#[test]
fn killed_run_is_readable_up_to_the_last_flush() -> Result<()> {
    let dir = tempfile::tempdir()?;
    let path = dir.path().join("killed.mcap");
    let flight = Synthetic::new(1.6);
    let mut mcap = McapRecorder::create(&path, RecordingOptions::default())?;
    // Drive the first 1.6 s without finish; then leak the recorder so nothing more is written.
    struct NoFinish<'a>(&'a mut McapRecorder);
    impl FlightObserver for NoFinish<'_> {
        fn start(
            &mut self,
            c: &structure::observer::RunContext<'_>,
        ) -> Result<(), structure::observer::ObserverError> {
            self.0.start(c)
        }
        fn response(
            &mut self,
            s: &structure::observer::ResponseSample<'_>,
        ) -> Result<(), structure::observer::ObserverError> {
            self.0.response(s)
        }
        fn modes(
            &mut self,
            s: &structure::observer::ModesSample<'_>,
        ) -> Result<(), structure::observer::ObserverError> {
            self.0.modes(s)
        }
        fn event(
            &mut self,
            e: &structure::observer::RunEvent,
        ) -> Result<(), structure::observer::ObserverError> {
            self.0.event(e)
        }
    }
    common::drive(&mut NoFinish(&mut mcap), &flight).map_err(|e| anyhow::anyhow!("{e}"))?;
    std::mem::forget(mcap);

    assert!(
        !path.exists(),
        "an unfinished file never has its final name"
    );
    let bytes = std::fs::read(recorder::partial_path(&path))?;
    assert!(
        mcap::Summary::read(&bytes).ok().flatten().is_none(),
        "no summary was written"
    );
    let mut last_response_ns = 0;
    let mut responses = 0;
    for message in mcap::MessageStream::new(&bytes)? {
        let Ok(message) = message else { break }; // the truncated tail
        if message.channel.topic == "/response" {
            responses += 1;
            last_response_ns = message.log_time;
        }
    }
    // The periodic flush comes after the first message at t ≥ 1 s, which is the onset event at
    // 1.0 s: the drive sends events before the response of the same instant, so the flushed
    // data ends with the response at 0.999 s (samples 0…999). Whatever the writer thread still
    // writes after the leak (a chunk full by size) may or may not be on disk when we read: the
    // old bound (the response at 1.000 s, 1001 samples) held only when it was, and failed under
    // load.
    assert!(last_response_ns >= 999_000_000, "{last_response_ns}");
    assert!(responses >= 1000, "{responses}");
    Ok(())
}

#[test]
fn samples_outside_start_finish_are_errors_and_finish_alone_is_a_valid_file() -> Result<()> {
    let dir = tempfile::tempdir()?;
    let path = dir.path().join("empty.mcap");
    let mut mcap = McapRecorder::create(&path, RecordingOptions::default())?;
    let flight = Synthetic::new(0.01);
    let state = common::flight_state(0.0, 2);
    let q = common::q(0.0);
    let sample = structure::observer::ResponseSample {
        t_s: 0.0,
        index: 0,
        flight: &state,
        q: &q,
        q_dot: &q,
        log_growth: 0.0,
        growth_rate_1_s: 0.0,
        worst_case_log_growth: None,
        temperature_k: &[],
        loads: Default::default(),
    };
    let err = mcap
        .response(&sample)
        .err()
        .context("response before start must fail")?;
    assert!(err.to_string().contains("empty.mcap"), "{err}");
    mcap.finish(&common::summary(0.0))
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    mcap.finish(&common::summary(0.0))
        .map_err(|e| anyhow::anyhow!("{e}"))?; // twice is fine
    let bytes = std::fs::read(&path)?;
    let summary = mcap::Summary::read(&bytes)?.context("summary")?;
    assert_eq!(summary.stats.context("stats")?.message_count, 0);
    drop(flight);

    let bad = McapRecorder::create(
        &dir.path().join("no/such/dir/x.mcap"),
        RecordingOptions::default(),
    );
    let err = bad.err().context("missing directory must fail")?;
    assert!(err.to_string().contains("no/such/dir/x.mcap"), "{err}");
    Ok(())
}

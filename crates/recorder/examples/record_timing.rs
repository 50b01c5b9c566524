//! Quick measurement (not a benchmark): time to record a synthetic flight with each recorder.
//!
//! `cargo run --release -p recorder --example record_timing -- [SECONDS] [OUT_DIR] [BEAM_RATE_HZ]`
//! (default 10 s of flight at the loop's 2 kHz output and 100 Hz tracking, default options:
//! 1 kHz response and beam). Prints wall time, samples per second and file sizes.

#[path = "../tests/common/mod.rs"]
mod common;

use recorder::{McapRecorder, RecordingOptions, RerunRecorder};
use std::time::Instant;
use structure::observer::FlightObserver;

/// Counts nothing: the cost of generating the synthetic samples alone.
struct Nothing;
impl FlightObserver for Nothing {}

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let seconds: f64 = args.next().map_or(Ok(10.0), |s| s.parse())?;
    let out = args
        .next()
        .map_or_else(std::env::temp_dir, std::path::PathBuf::from);
    std::fs::create_dir_all(&out)?;
    let options = RecordingOptions {
        beam_rate_hz: args.next().map_or(Ok(1000.0), |s| s.parse())?,
        ..RecordingOptions::default()
    };
    let flight = common::Synthetic::new(seconds);
    let samples = flight.response_samples();
    println!(
        "synthetic flight: {seconds} s, {samples} response samples at {} Hz, {} tracking instants",
        common::RESPONSE_RATE_HZ,
        flight.tracking_samples()
    );
    println!("beam at {} Hz", options.beam_rate_hz);
    let run = |name: &str, observer: &mut dyn FlightObserver| -> anyhow::Result<f64> {
        let start = Instant::now();
        common::drive(observer, &flight).map_err(|e| anyhow::anyhow!("{name}: {e}"))?;
        let s = start.elapsed().as_secs_f64();
        println!(
            "{name:>8}: {:8.3} s  ({:.0} samples/s)",
            s,
            samples as f64 / s
        );
        Ok(s)
    };
    let baseline = run("no-op", &mut Nothing)?;
    let mcap_path = out.join("synthetic.mcap");
    let mut mcap = McapRecorder::create(&mcap_path, options.clone())?;
    let t_mcap = run("mcap", &mut mcap)?;
    drop(mcap);
    let rrd_path = out.join("synthetic.rrd");
    let start = Instant::now();
    let mut rrd = RerunRecorder::save(&rrd_path, options)?;
    let t_rrd = run("rerun", &mut rrd)?;
    drop(rrd);
    let t_rrd_total = start.elapsed().as_secs_f64();
    for path in [&mcap_path, &rrd_path] {
        println!(
            "{}: {:.2} MB",
            path.display(),
            std::fs::metadata(path)?.len() as f64 / 1e6
        );
    }
    println!(
        "per recorded second of flight: mcap {:.1} ms, rerun {:.1} ms (incl. stream setup {:.1} ms), sample generation {:.1} ms",
        1e3 * (t_mcap - baseline) / seconds,
        1e3 * (t_rrd - baseline) / seconds,
        1e3 * (t_rrd_total - baseline) / seconds,
        1e3 * baseline / seconds
    );
    Ok(())
}

//! `cut_experiment`: the paper's experiment (§7) on simulated steel — three plates (0.250,
//! 0.375, 0.500 in) × three modes (constant 0.2 cm/s `slow`, constant 3.2 cm/s `fast`, vision
//! `controlled` with the paper's gains and limits, one parameter set for every plate).
//!
//! ```text
//! cargo run --release --example cut_experiment [-- --out DIR] [--quick]
//! ```
//!
//! Every run goes through the same `CuttingSession::run` that drives a real rig: calibration on
//! the flame alone, automatic conditioning at the path's start, control with the supervisor
//! active. The constant modes replace only the controller's output during control
//! (`CuttingSession::with_constant_speed`). Writes `DIR/summary.csv` (header
//! `thickness_in,mode,success_ratio,mean_speed,cut_time,preheat_detected,ignition_reached`; SI
//! units, times on the session clock) and `DIR/<mode>_<thickness_in>.csv`, the telemetry of each
//! run (the `replay` header). Default DIR: `target/cut_experiment`.

use std::path::PathBuf;
use std::time::Instant;

use clap::Parser;
use oxycut::sim::experiment::{
    run_cut, ExperimentParams, Mode, RunResult, SUMMARY_HEADER, THICKNESSES_IN,
};
use oxycut::telemetry::{CsvTelemetry, TelemetrySink};
use rayon::prelude::*;

/// Reruns the paper's cutting experiment on the simulator.
#[derive(Parser, Debug)]
#[command(name = "cut_experiment")]
struct Args {
    /// Output directory.
    #[arg(long, value_name = "DIR", default_value = "target/cut_experiment")]
    out: PathBuf,
    /// The shorter, smaller-image set-up the tests use.
    #[arg(long)]
    quick: bool,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    std::fs::create_dir_all(&args.out)?;
    let params = if args.quick {
        ExperimentParams::quick()
    } else {
        ExperimentParams::default()
    };
    let start = Instant::now();
    let jobs: Vec<(f64, Mode)> = THICKNESSES_IN
        .iter()
        .flat_map(|&d| Mode::ALL.iter().map(move |&m| (d, m)))
        .collect();
    let results: Vec<Result<RunResult, String>> = jobs
        .par_iter()
        .map(|&(d, mode)| {
            let t0 = Instant::now();
            let r = run_cut(d, mode, &params).map_err(|e| e.to_string());
            if let Ok(r) = &r {
                eprintln!(
                    "run {:<10} {:5.3} in: success {:.2}, {:.1} s simulated, {:.1} s wall",
                    mode.name(),
                    d,
                    r.summary.success_ratio,
                    r.samples.last().map_or(0.0, |s| s.t),
                    t0.elapsed().as_secs_f64()
                );
            }
            r
        })
        .collect();
    let mut summary = String::from(SUMMARY_HEADER);
    summary.push('\n');
    println!(
        "{:>6} {:<10} {:>7} {:>10} {:>8} {:>9} {:>9} {:>8} {:>7}  stop",
        "d [in]",
        "mode",
        "success",
        "v [cm/s]",
        "cut [s]",
        "ready [s]",
        "ignit [s]",
        "kerf[mm]",
        "sealed"
    );
    for r in results {
        let r = r?;
        let s = &r.summary;
        summary.push_str(&s.csv_row());
        summary.push('\n');
        let mut sink = CsvTelemetry::create(args.out.join(format!(
            "{}_{}.csv",
            s.mode.name(),
            s.thickness_in
        )))?;
        for sample in &r.samples {
            sink.record(sample)?;
        }
        sink.flush()?;
        let opt = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.2}"));
        println!(
            "{:>6.3} {:<10} {:>7.2} {:>10.3} {:>8.2} {:>9} {:>9} {:>8.2} {:>7.2}  {}",
            s.thickness_in,
            s.mode.name(),
            s.success_ratio,
            100.0 * s.mean_speed,
            s.cut_time,
            opt(s.preheat_detected),
            opt(s.ignition_reached),
            1e3 * s.kerf_width,
            s.sealed_ratio,
            s.stop
        );
    }
    std::fs::write(args.out.join("summary.csv"), summary)?;
    println!(
        "wrote {} in {:.1} s",
        args.out.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

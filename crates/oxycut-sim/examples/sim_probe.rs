//! Development probe: one run, printed every half second.
use oxycut_sim::experiment::{run_cut, ExperimentParams, Mode};
#[path = "common/probe.rs"]
mod probe;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let d: f64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(0.25);
    let mode = match args.get(2).map(String::as_str) {
        Some("slow") => Mode::Slow,
        Some("fast") => Mode::Fast,
        _ => Mode::Controlled,
    };
    let t0 = std::time::Instant::now();
    let r = run_cut(d, mode, &ExperimentParams::default())?;
    for s in r.samples.iter().step_by(15) {
        println!(
            "t {:6.2} {:<12} x {:6.2} cm v {:5.2} cm/s c {:?} i {:?} s {:?}",
            s.t,
            s.phase.name(),
            s.position * 100.0,
            s.velocity * 100.0,
            s.convexity.map(|v| (v * 100.0).round() / 100.0),
            s.intensity.map(|v| (v * 100.0).round() / 100.0),
            s.state.map(|v| (v * 100.0).round() / 100.0)
        );
    }
    println!("{:?}", r.summary);
    println!("{}", probe::station_line(&r.outcome));
    println!("elapsed {:?}", t0.elapsed());
    Ok(())
}

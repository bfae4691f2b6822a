//! Development probe: convexity, intensity and state along one constant-speed cut, every 0.1 s.
//!
//! ```text
//! cargo run --release -p oxycut-sim --example state_trace -- THICKNESS_IN SPEED_M_S [full]
//! ```
use oxycut::session::OpenLoop;
use oxycut_sim::experiment::{run_cut_open_loop, ExperimentParams};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let d: f64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(0.25);
    let v: f64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(0.01);
    let p = if args.get(3).is_some_and(|a| a == "full") {
        ExperimentParams::default()
    } else {
        ExperimentParams::quick()
    };
    let r = run_cut_open_loop(d, OpenLoop::step(v), &p)?;
    for s in r.samples.iter().filter(|s| s.velocity > 0.0).step_by(3) {
        println!(
            "t {:6.2} x {:5.1} mm c {:.3} i {:.3} s {:.3}",
            s.t,
            s.position * 1e3,
            s.convexity.unwrap_or(f64::NAN),
            s.intensity.unwrap_or(f64::NAN),
            s.state.unwrap_or(f64::NAN)
        );
    }
    Ok(())
}

//! Measures the plant the speed controller closes its loop on (paper §6 B, issue 15): the
//! combustion state `s` after a step of the torch speed from rest to `v` at control start, through
//! the real session (open loop, `CuttingSession::with_open_loop`).
//!
//! `cargo run --release -p oxycut-sim --example plant_step [-- FPS]` prints, per plate and
//! speed, the steady state `s̄` (mean over the last 40 % of the control phase), its std, the
//! dead time (first |s − s₀| ≥ 10 % of the change) and the 63 % rise time of the step.
use oxycut::session::{OpenLoop, Phase};
use oxycut_sim::experiment::{run_cut_open_loop, ExperimentParams, THICKNESSES_IN};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let fps: f64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(30.0);
    let speeds_cm = [0.4, 0.7, 1.0, 1.3, 1.6];
    let mut params = ExperimentParams::quick();
    params.rig.fps = fps;
    println!("fps {fps}");
    println!("d_in v_cm s_bar s_std dead_s rise63_s s0");
    for &d in &THICKNESSES_IN {
        let mut last: Option<(f64, f64)> = None;
        for &v in &speeds_cm {
            let r = run_cut_open_loop(d, OpenLoop::step(v / 100.0), &params)?;
            let ctl: Vec<(f64, f64)> = r
                .samples
                .iter()
                .filter(|s| s.phase == Phase::Control)
                .filter_map(|s| s.state.map(|x| (s.t, x)))
                .collect();
            let (Some(&(t0, s0)), n) = (ctl.first(), ctl.len()) else {
                continue;
            };
            let tail = &ctl[n * 6 / 10..];
            let mean = tail.iter().map(|x| x.1).sum::<f64>() / tail.len() as f64;
            let std =
                (tail.iter().map(|x| (x.1 - mean).powi(2)).sum::<f64>() / tail.len() as f64).sqrt();
            let change = mean - s0;
            // Smooth over 5 frames before the threshold crossings.
            let smooth: Vec<(f64, f64)> = ctl
                .windows(5)
                .map(|w| (w[2].0, w.iter().map(|x| x.1).sum::<f64>() / 5.0))
                .collect();
            let cross = |f: f64| {
                smooth
                    .iter()
                    .find(|x| (x.1 - s0) / change >= f)
                    .map_or(f64::NAN, |x| x.0 - t0)
            };
            println!(
                "{d} {v} {mean:.4} {std:.4} {:.3} {:.3} {s0:.4} success {:.2}",
                cross(0.1),
                cross(0.63),
                r.summary.success_ratio
            );
            if let Some((v0, m0)) = last {
                println!(
                    "   slope {:.1} per m/s between {v0} and {v} cm/s",
                    (mean - m0) / ((v - v0) / 100.0)
                );
            }
            last = Some((v, mean));
        }
    }
    Ok(())
}

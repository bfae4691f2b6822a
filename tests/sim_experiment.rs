//! The simulated experiment (paper §7) through the real session.
#![cfg(feature = "sim")]

use oxycut::sim::experiment::{run_cut, ExperimentParams, Mode, THICKNESSES_IN};

#[test]
fn a_simulated_cut_is_deterministic_and_conditioning_sees_ignition() {
    let params = ExperimentParams {
        path_length: 0.02,
        ..ExperimentParams::quick()
    };
    let run = || run_cut(0.25, Mode::Controlled, &params).unwrap_or_else(|e| panic!("{e}"));
    let (a, b) = (run(), run());
    assert_eq!(a.summary, b.summary, "same seed, same cut");
    assert_eq!(a.samples, b.samples);
    let s = &a.summary;
    let (ready, ignition) = (
        s.preheat_detected.unwrap_or(f64::NAN),
        s.ignition_reached.unwrap_or(f64::NAN),
    );
    assert!(
        (ready - ignition).abs() <= 2.0,
        "readiness {ready} s vs ignition {ignition} s"
    );
    assert!(s.success_ratio >= 0.9, "{s:?}");
    assert!(s.mean_speed > 0.0 && s.mean_speed <= 0.02);
}

/// The paper's qualitative findings (§7), from the physics. NOT YET MET by the model (see
/// SIM_STATUS.md); run with `cargo test --release -- --ignored` while calibrating.
#[test]
#[ignore = "the model is not yet calibrated to the full pattern (SIM_STATUS.md)"]
fn the_papers_pattern_emerges() {
    let params = ExperimentParams::quick();
    let ratio = |d, m| {
        run_cut(d, m, &params)
            .unwrap_or_else(|e| panic!("{e}"))
            .summary
    };
    let controlled: Vec<_> = THICKNESSES_IN
        .iter()
        .map(|&d| ratio(d, Mode::Controlled))
        .collect();
    for c in &controlled {
        assert!(c.success_ratio >= 0.98, "{c:?}");
        let lag = c.preheat_detected.unwrap_or(f64::NAN) - c.ignition_reached.unwrap_or(f64::NAN);
        assert!(lag.abs() <= 2.0, "{c:?}");
    }
    assert!(controlled
        .windows(2)
        .all(|w| w[1].mean_speed < w[0].mean_speed));
    let slow: Vec<f64> = THICKNESSES_IN
        .iter()
        .map(|&d| ratio(d, Mode::Slow).success_ratio)
        .collect();
    assert!(slow[0] >= 0.98 && slow[2] < 0.9 && slow.windows(2).all(|w| w[1] <= w[0]));
    let fast: Vec<f64> = THICKNESSES_IN
        .iter()
        .map(|&d| ratio(d, Mode::Fast).success_ratio)
        .collect();
    assert!(fast[1] < 0.98 && fast[2] < 0.98 && fast.windows(2).all(|w| w[1] <= w[0]));
}

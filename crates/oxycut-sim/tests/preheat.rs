//! One shared preheat per plate (issue 14, item 7): the modes continued from one
//! [`preheat`] are, bit for bit, the separate runs of `run_cut`.

use oxycut::session::{Fault, OpenLoop, StopReason};
use oxycut_sim::experiment::{
    preheat, run_cut, run_cut_open_loop, run_plate_modes, ExperimentParams, Mode, RunResult,
};

/// The quick variant on a 20 mm path (the slow run is 10 s of cutting).
fn params() -> ExperimentParams {
    ExperimentParams {
        path_length: 0.02,
        ..ExperimentParams::quick()
    }
}

/// Every field, exactly (`f64` by `==`: no tolerance).
fn assert_same(forked: &RunResult, alone: &RunResult, what: &str) {
    assert_eq!(forked.summary, alone.summary, "{what}: summary");
    assert!(forked.samples == alone.samples, "{what}: telemetry");
    assert_eq!(forked.outcome, alone.outcome, "{what}: cut");
    assert!(forked.through == alone.through, "{what}: backlit map");
    assert_eq!(
        (forked.grid, forked.path_columns),
        (alone.grid, alone.path_columns),
        "{what}"
    );
    assert_eq!(
        (
            forked.runoff_volume.to_bits(),
            forked.frozen_volume.to_bits(),
            forked.burnt_mass.to_bits()
        ),
        (
            alone.runoff_volume.to_bits(),
            alone.frozen_volume.to_bits(),
            alone.burnt_mass.to_bits()
        ),
        "{what}: runoff, frozen, burnt"
    );
}

fn alone(thickness_in: f64, mode: Mode, params: &ExperimentParams) -> RunResult {
    run_cut(thickness_in, mode, params).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn every_mode_from_one_preheat_is_its_separate_run() {
    let params = params();
    let modes = [Mode::Slow, Mode::Fast, Mode::Controlled, Mode::Settled];
    let forked = run_plate_modes(0.25, &modes, &params).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(forked.len(), modes.len());
    for (run, &mode) in forked.iter().zip(&modes) {
        assert_eq!(run.summary.mode, mode);
        assert_same(run, &alone(0.25, mode, &params), mode.name());
        assert_eq!(run.summary.stop, "path complete", "{}", mode.name());
    }
    // Every mode's record begins with the preheat's own, sample for sample (a separate run
    // would too: the fork is observable only in the time it saves), and the modes then differ.
    let plate = preheat(0.25, &params).unwrap_or_else(|e| panic!("{e}"));
    let shared = plate.samples();
    assert!(shared.len() > 30, "{} preheat ticks", shared.len());
    for run in &forked {
        assert_eq!(
            run.samples.get(..shared.len()),
            Some(shared),
            "{:?}",
            run.summary.mode
        );
    }
    // Slow, fast and controlled differ; the settled law differs from both constant speeds but
    // may match the paper's law here: on a 20 mm path it is still in its approach (it holds
    // only after ≈2.4 s), which on the thin plate is the paper's ramp towards `v_max`. (The
    // unseen-plates test of `tests/experiment.rs` tells the two laws apart, on 5/8 and 3/4 in.)
    for (i, a) in forked.iter().enumerate() {
        for b in forked.iter().skip(i + 1) {
            if (a.summary.mode, b.summary.mode) != (Mode::Controlled, Mode::Settled) {
                assert!(
                    a.samples != b.samples,
                    "{:?} = {:?}",
                    a.summary.mode,
                    b.summary.mode
                );
            }
        }
    }
}

#[test]
fn forks_on_other_threads_and_open_loop_forks_are_the_separate_runs() {
    let params = params();
    let plate = preheat(0.375, &params).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(plate.stop_reason(), None);
    assert!(plate.time() > 0.0 && !plate.samples().is_empty());
    let ramp = OpenLoop {
        ramp: Some(0.01),
        ..OpenLoop::step(0.015)
    };
    // One preheat, read by two threads at once.
    let (fast, open_loop) = std::thread::scope(|scope| {
        let fast = scope.spawn(|| plate.run(Mode::Fast, &mut |_| {}));
        let open_loop = scope.spawn(|| plate.run_open_loop(ramp));
        (fast.join(), open_loop.join())
    });
    let fast = fast
        .unwrap_or_else(|_| panic!("panicked"))
        .unwrap_or_else(|e| panic!("{e}"));
    let open_loop = open_loop
        .unwrap_or_else(|_| panic!("panicked"))
        .unwrap_or_else(|e| panic!("{e}"));
    assert_same(&fast, &alone(0.375, Mode::Fast, &params), "fast");
    let separate = run_cut_open_loop(0.375, ramp, &params).unwrap_or_else(|e| panic!("{e}"));
    assert_same(&open_loop, &separate, "ramp");
    // The preheat is left as it was: a second run from it is the first.
    let again = plate
        .run(Mode::Fast, &mut |_| {})
        .unwrap_or_else(|e| panic!("{e}"));
    assert_same(&again, &fast, "fast again");
    // A bad open loop is refused as run_cut_open_loop refuses it.
    assert!(plate.run_open_loop(OpenLoop::step(0.5)).is_err());
    assert!(run_cut_open_loop(0.375, OpenLoop::step(0.5), &params).is_err());
}

#[test]
fn a_preheat_that_ends_before_control_ends_every_mode_so() {
    // The camera's stream ends 2 s in, during conditioning.
    let mut params = params();
    params.rig.max_time = 2.0;
    let plate = preheat(0.5, &params).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        plate.stop_reason(),
        Some(&StopReason::Fault(Fault::EndOfStream))
    );
    for mode in [Mode::Slow, Mode::Settled] {
        let run = plate
            .run(mode, &mut |_| {})
            .unwrap_or_else(|e| panic!("{e}"));
        assert_same(&run, &alone(0.5, mode, &params), mode.name());
        assert_eq!(run.summary.stop, "aborted: camera stream ended");
    }
}

#[test]
fn a_preheated_plate_can_be_shared_between_threads() {
    fn send_sync<T: Send + Sync>() {}
    send_sync::<oxycut_sim::experiment::Preheated>();
    send_sync::<oxycut_sim::rig::SimRig>();
}

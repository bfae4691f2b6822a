//! The simulated experiment (paper §7) through the real session.

use oxycut::session::OpenLoop;
use oxycut_sim::experiment::{
    run_cut, run_cut_open_loop, ExperimentParams, Mode, RunSummary, THICKNESSES_IN,
};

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

/// Vision control's part of the paper's pattern (§7), the controlled cuts of the paper's three
/// plates in order: each succeeds (≥ 0.98), at a speed that falls with thickness.
fn assert_controlled_pattern(controlled: &[RunSummary], what: &str) {
    assert!(
        controlled.iter().all(|c| c.success_ratio >= 0.98),
        "{what}: {controlled:?}"
    );
    assert!(
        controlled
            .windows(2)
            .all(|w| w[1].mean_speed < w[0].mean_speed),
        "{what}: {controlled:?}"
    );
}

fn summaries(mode: Mode) -> Vec<RunSummary> {
    let params = ExperimentParams::quick();
    THICKNESSES_IN
        .iter()
        .map(|&d| {
            run_cut(d, mode, &params)
                .unwrap_or_else(|e| panic!("{e}"))
                .summary
        })
        .collect()
}

/// The paper's findings (§7) for vision control and the fast cuts, from the physics, on the
/// quick variant (0.04 m path): controlled cuts succeed on every plate at a
/// speed that falls with thickness, readiness within 2 s of the true ignition; at 3.2 cm/s the
/// cut is lost before the end on the two thicker plates and the ratio does not rise with
/// thickness.
#[test]
fn controlled_and_fast_cuts_show_the_papers_pattern() {
    let controlled = summaries(Mode::Controlled);
    assert_controlled_pattern(&controlled, "seed 1");
    for c in &controlled {
        let lag = c.preheat_detected.unwrap_or(f64::NAN) - c.ignition_reached.unwrap_or(f64::NAN);
        assert!(lag.abs() <= 2.0, "{c:?}");
    }
    let fast = summaries(Mode::Fast);
    let ratios: Vec<f64> = fast.iter().map(|s| s.success_ratio).collect();
    assert!(
        ratios[1] < 0.98 && ratios[2] < 0.98 && ratios.windows(2).all(|w| w[1] <= w[0]),
        "{fast:?}"
    );
    // Lost part-way, not refused from the start: the preheated start still cuts.
    assert!(ratios[1] > 0.1, "{fast:?}");
}

/// The slow cuts (0.2 cm/s), quick variant: the thin plate cuts through with a wide kerf, the
/// thickest re-seals (the paper: 1.0 / 0.9 / 0.4), the ratio does not rise with thickness.
#[test]
fn slow_cuts_reseal_the_thick_plate_and_widen_the_thin_kerf() {
    let slow = summaries(Mode::Slow);
    let ratios: Vec<f64> = slow.iter().map(|s| s.success_ratio).collect();
    assert!(ratios[0] >= 0.98, "{slow:?}");
    // "The thin plate just burns a wide kerf": wider than the same plate's at 3.2 cm/s.
    let fast_thin = run_cut(0.25, Mode::Fast, &ExperimentParams::quick())
        .unwrap_or_else(|e| panic!("{e}"))
        .summary;
    assert!(
        slow[0].kerf_width > 1.25 * fast_thin.kerf_width,
        "{slow:?} {fast_thin:?}"
    );
    assert!(ratios[2] < 0.9, "{slow:?}");
    assert!(ratios.windows(2).all(|w| w[1] <= w[0]), "{slow:?}");
}

/// Seeds 2–5 (issue 14), quick variant, the fast check of the test below. A seed draws only the
/// camera's noise, so it reaches the cut through the vision: every seed's controlled cuts must
/// succeed at a speed that falls with thickness, and the fixed-speed cuts of seed 2 (whose
/// readiness the camera decides) must keep seed 1's success ratios.
#[test]
fn controlled_cuts_hold_and_fixed_speed_cuts_keep_their_ratios_on_other_seeds() {
    // The cuts, shared out over two threads (the machine's two cores).
    let mut jobs: Vec<(u64, f64, Mode)> = (2..=5)
        .flat_map(|seed| {
            THICKNESSES_IN
                .iter()
                .map(move |&d| (seed, d, Mode::Controlled))
        })
        .collect();
    for seed in [1, 2] {
        for mode in [Mode::Slow, Mode::Fast] {
            jobs.extend(THICKNESSES_IN.iter().map(|&d| (seed, d, mode)));
        }
    }
    let run = |&(seed, d, mode): &(u64, f64, Mode)| {
        let mut params = ExperimentParams::quick();
        params.rig.seed = seed;
        let summary = run_cut(d, mode, &params)
            .unwrap_or_else(|e| panic!("{e}"))
            .summary;
        ((seed, d.to_bits(), mode), summary)
    };
    let (left, right) = jobs.split_at(jobs.len() / 2);
    let done: Vec<_> = std::thread::scope(|s| {
        let other = s.spawn(|| right.iter().map(run).collect::<Vec<_>>());
        let mut done: Vec<_> = left.iter().map(run).collect();
        done.extend(other.join().unwrap_or_else(|_| panic!("a cut panicked")));
        done
    });
    let get = |seed: u64, d: f64, mode: Mode| {
        done.iter()
            .find(|(k, _)| *k == (seed, d.to_bits(), mode))
            .map(|(_, s)| s.clone())
            .unwrap_or_else(|| panic!("no run {seed} {d} {mode:?}"))
    };
    for seed in 2..=5 {
        let controlled: Vec<RunSummary> = THICKNESSES_IN
            .iter()
            .map(|&d| get(seed, d, Mode::Controlled))
            .collect();
        assert_controlled_pattern(&controlled, &format!("seed {seed}"));
    }
    for mode in [Mode::Slow, Mode::Fast] {
        for &d in &THICKNESSES_IN {
            let (a, b) = (get(1, d, mode), get(2, d, mode));
            assert!(
                (a.success_ratio - b.success_ratio).abs() <= 0.05,
                "{d} in {mode:?}: seed 1 {a:?}, seed 2 {b:?}"
            );
        }
    }
}

/// The pattern on seeds 1–5 (issue 14), quick variant: nine runs per seed. Heavy (≈45 quick
/// runs): `cargo test --release -p oxycut-sim --test experiment -- --ignored`; the seed-1 tests
/// above are its fast variant.
#[test]
#[ignore = "heavy: 45 simulated cuts"]
fn the_pattern_holds_on_seeds_1_to_5() {
    for seed in 1..=5 {
        let mut params = ExperimentParams::quick();
        params.rig.seed = seed;
        let run = |d: f64, mode: Mode| {
            run_cut(d, mode, &params)
                .unwrap_or_else(|e| panic!("{e}"))
                .summary
        };
        let of = |mode: Mode| -> Vec<RunSummary> {
            THICKNESSES_IN.iter().map(|&d| run(d, mode)).collect()
        };
        let (slow, fast, controlled) = (of(Mode::Slow), of(Mode::Fast), of(Mode::Controlled));
        let ratios = |v: &[RunSummary]| v.iter().map(|s| s.success_ratio).collect::<Vec<_>>();
        let (s, f) = (ratios(&slow), ratios(&fast));
        assert_controlled_pattern(&controlled, &format!("seed {seed}"));
        assert!(
            f[1] < 0.98 && f[2] < 0.98 && f.windows(2).all(|w| w[1] <= w[0]),
            "seed {seed}: fast {f:?}"
        );
        assert!(
            s[0] >= 0.98 && s[2] < 0.9 && s.windows(2).all(|w| w[1] <= w[0]),
            "seed {seed}: slow {s:?}"
        );
    }
}

/// The window of good speeds (issue 14), quick variant, at constant speed (m/s): on the 0.5 in
/// plate too slow re-seals, a band between cuts through, too fast loses the pool; the 0.375 in
/// plate loses the pool too fast. (Too slow never re-seals the 0.25 and 0.375 in plates in this
/// model: SIM_STATUS.md, "The window of good speeds" — the test holds what the model has.)
#[test]
fn the_thick_plate_has_a_window_of_good_speeds() {
    let params = ExperimentParams::quick();
    let at = |d: f64, v: f64| {
        run_cut_open_loop(d, OpenLoop::step(v), &params)
            .unwrap_or_else(|e| panic!("{e}"))
            .summary
            .success_ratio
    };
    let (slow, band, fast) = std::thread::scope(|s| {
        let slow = s.spawn(|| at(0.5, 0.0023));
        let (band, fast) = (at(0.5, 0.008), at(0.5, 0.04));
        (
            slow.join().unwrap_or_else(|_| panic!("a cut panicked")),
            band,
            fast,
        )
    });
    assert!(band >= 0.98, "0.5 in at 0.8 cm/s: {band}");
    assert!(slow < 0.9, "0.5 in at 0.23 cm/s re-seals: {slow}");
    assert!(fast < 0.5, "0.5 in at 4 cm/s loses the pool: {fast}");
    let mid_fast = at(0.375, 0.04);
    assert!(
        mid_fast < 0.9,
        "0.375 in at 4 cm/s loses the pool: {mid_fast}"
    );
}

/// Issue 14 (session 5): on the grid-consistent configuration (1/16 in layers, the half-cell
/// face, physical runoff) it is the oxygen supply that loses the fast cut on the thick plate
/// (`v_max ∝ 1/d`): without a supply limit the 0.5 in plate cuts at 3.2 cm/s, with 3.5 m³/h it
/// does not, while the 0.25 in plate still does.
#[test]
fn the_oxygen_supply_loses_the_fast_cut_on_the_thick_plate_only() {
    let mut consistent = ExperimentParams::quick();
    consistent.rig.plate.layers = 0;
    consistent.rig.plate.surface = oxycut_sim::thermal::SurfaceModel::HalfCell;
    consistent.rig.kerf.physical_runoff = true;
    let mut supplied = consistent;
    supplied.rig.kerf.oxygen_flow = 3.5;
    let fast = |d: f64, p: &ExperimentParams| {
        run_cut(d, Mode::Fast, p)
            .unwrap_or_else(|e| panic!("{e}"))
            .summary
            .success_ratio
    };
    let (unlimited, thin, thick) = std::thread::scope(|s| {
        let unlimited = s.spawn(|| fast(0.5, &consistent));
        let (thin, thick) = (fast(0.25, &supplied), fast(0.5, &supplied));
        (
            unlimited
                .join()
                .unwrap_or_else(|_| panic!("a cut panicked")),
            thin,
            thick,
        )
    });
    assert!(unlimited >= 0.85, "0.5 in, no supply limit: {unlimited}");
    assert!(thin >= 0.98, "0.25 in, 3.5 m³/h: {thin}");
    assert!(thick < 0.5, "0.5 in, 3.5 m³/h: {thick}");
}

/// Item 1's convergence test, on what converges today (SIM_STATUS.md, session 6): the burn.
/// A 0.5 in cut at 1 cm/s over 20 mm on the grid-consistent configuration (1/16 in layers, the
/// half-cell surface, physical runoff, no supply limit), at 0.5 mm cells and at half the cell
/// and the layer: both cut through, the camera declares readiness within 0.25 s of each other,
/// the jet burns the same steel to 3 % (measured: 6.30 g on both), and the camera sees the same
/// cut: the mean combustion state over the second half of the cut within 0.05 (measured 0.658 /
/// 0.639). The kerf's width and its runoff do not converge yet (3.41 against 2.71 mm, 209
/// against 120 mm³; SIM_STATUS.md, session 7) and are not held.
#[test]
fn the_burn_converges_with_the_grid() {
    let mut coarse = ExperimentParams::quick();
    coarse.path_length = 0.02;
    coarse.rig.plate.layers = 0;
    coarse.rig.plate.surface = oxycut_sim::thermal::SurfaceModel::HalfCell;
    coarse.rig.kerf.physical_runoff = true;
    let mut fine = coarse;
    fine.rig.plate.cell = 0.25e-3;
    fine.rig.plate.layer_thickness = coarse.rig.plate.layer_thickness / 2.0;
    let cut = |p: &ExperimentParams| {
        run_cut_open_loop(0.5, OpenLoop::step(0.01), p).unwrap_or_else(|e| panic!("{e}"))
    };
    let (a, b) = std::thread::scope(|s| {
        let b = s.spawn(|| cut(&fine));
        let a = cut(&coarse);
        (a, b.join().unwrap_or_else(|_| panic!("a cut panicked")))
    });
    for (grid, r) in [("0.5 mm", &a), ("0.25 mm", &b)] {
        assert!(
            r.summary.success_ratio >= 0.98,
            "{grid}: {}",
            r.summary.success_ratio
        );
    }
    let ready = |r: &oxycut_sim::experiment::RunResult| r.summary.preheat_detected.unwrap_or(0.0);
    assert!(
        (ready(&a) - ready(&b)).abs() <= 0.25,
        "ready {} / {} s",
        ready(&a),
        ready(&b)
    );
    assert!(
        (a.burnt_mass - b.burnt_mass).abs() <= 0.03 * a.burnt_mass,
        "burnt {} / {} kg",
        a.burnt_mass,
        b.burnt_mass
    );
    // The camera's state while cutting, over the second half of the cut.
    let state = |r: &oxycut_sim::experiment::RunResult| {
        let cut: Vec<f64> = r
            .samples
            .iter()
            .filter(|s| s.velocity > 0.0)
            .filter_map(|s| s.state)
            .collect();
        let half = cut.get(cut.len() / 2..).unwrap_or_default();
        half.iter().sum::<f64>() / half.len().max(1) as f64
    };
    let (sa, sb) = (state(&a), state(&b));
    assert!(sa > 0.3 && (sa - sb).abs() <= 0.05, "state {sa} / {sb}");
}

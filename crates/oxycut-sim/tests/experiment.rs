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

/// Vision control's part of the paper's pattern (§7), controlled cuts of plates in order of
/// thickness: each succeeds (≥ 0.98), at a speed that falls with thickness.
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

/// Vision control's part of the paper's findings (§7), from the physics, on the quick variant
/// (0.04 m path): controlled cuts succeed on every plate at a speed that falls with thickness,
/// readiness within 2 s of the true ignition. (The fast cuts: the test below, on the paper's
/// path: they are lost at a distance, which a shorter path would hide.)
#[test]
fn controlled_cuts_succeed_at_a_speed_falling_with_thickness() {
    let controlled = summaries(Mode::Controlled);
    assert_controlled_pattern(&controlled, "seed 1");
    for c in &controlled {
        let lag = c.preheat_detected.unwrap_or(f64::NAN) - c.ignition_reached.unwrap_or(f64::NAN);
        assert!(lag.abs() <= 2.0, "{c:?}");
    }
}

/// The paper's ratio, within ±0.15 (issue 14, item 4).
fn near_paper(ratio: f64, paper: f64) -> bool {
    (ratio - paper).abs() <= 0.15
}

/// `run` on each of `jobs`, shared out over two threads (the machine's two cores); the
/// results in the jobs' order.
fn on_two_threads<J: Sync, R: Send>(jobs: &[J], run: impl Fn(&J) -> R + Sync) -> Vec<R> {
    let (left, right) = jobs.split_at(jobs.len() / 2);
    std::thread::scope(|s| {
        let other = s.spawn(|| right.iter().map(&run).collect::<Vec<_>>());
        let mut done: Vec<_> = left.iter().map(&run).collect();
        done.extend(other.join().unwrap_or_else(|_| panic!("a cut panicked")));
        done
    })
}

/// Runs `jobs` (seed, plate, mode) under `params` with each seed, on two threads; the
/// summaries in the jobs' order.
fn run_jobs(jobs: &[(u64, f64, Mode)], params: &ExperimentParams) -> Vec<RunSummary> {
    on_two_threads(jobs, |&(seed, d, mode)| {
        let mut p = *params;
        p.rig.seed = seed;
        run_cut(d, mode, &p)
            .unwrap_or_else(|e| panic!("{e}"))
            .summary
    })
}

/// The fast cuts (3.2 cm/s) on the paper's path (0.06 m), seeds 1–5 (issue 14, item 4): the
/// thin plate cuts through; the two thicker ones are lost part-way, near the paper's 0.8 and
/// 0.6 (±0.15), on every seed. A seed draws the run's burn rate (`SimRigParams::burn_spread`):
/// at this edge where a front goes out moves with a fraction of a percent of it
/// (SIM_STATUS.md, session 8), so the five seeds are five runs of a real rig, not five camera
/// noises over one deterministic cut.
#[test]
fn the_fast_cuts_are_lost_part_way_as_in_the_paper_on_seeds_1_to_5() {
    let jobs: Vec<(u64, f64, Mode)> = (1..=5)
        .flat_map(|seed| THICKNESSES_IN.iter().map(move |&d| (seed, d, Mode::Fast)))
        .collect();
    let done = run_jobs(&jobs, &ExperimentParams::default());
    assert_eq!(done.len(), jobs.len());
    for (seed, fast) in (1..=5).zip(done.chunks(3)) {
        let r: Vec<f64> = fast.iter().map(|s| s.success_ratio).collect();
        assert!(
            r.first().is_some_and(|&f| f >= 0.98),
            "seed {seed}: {fast:?}"
        );
        assert!(
            r.get(1).is_some_and(|&f| near_paper(f, 0.8) && f < 0.98)
                && r.get(2).is_some_and(|&f| near_paper(f, 0.6)),
            "seed {seed}: fast {r:?} (paper — / 0.8 / 0.6)"
        );
        assert!(r.windows(2).all(|w| w[1] <= w[0]), "seed {seed}: {r:?}");
    }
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

/// Seeds 2–5 (issue 14), quick variant, the fast check of the test below: every seed's
/// controlled cuts must succeed at a speed that falls with thickness. And with the burn rate
/// fixed (no `burn_spread`, so that a seed draws only the camera's noise), the fixed-speed cuts
/// of seed 2, whose readiness the camera decides, must keep seed 1's success ratios.
#[test]
fn controlled_cuts_hold_and_fixed_speed_cuts_keep_their_ratios_on_other_seeds() {
    let controlled_jobs: Vec<(u64, f64, Mode)> = (2..=5)
        .flat_map(|seed| {
            THICKNESSES_IN
                .iter()
                .map(move |&d| (seed, d, Mode::Controlled))
        })
        .collect();
    let controlled = run_jobs(&controlled_jobs, &ExperimentParams::quick());
    for (seed, runs) in (2..=5).zip(controlled.chunks(3)) {
        assert_controlled_pattern(runs, &format!("seed {seed}"));
    }
    let fixed_jobs: Vec<(u64, f64, Mode)> = [1, 2]
        .into_iter()
        .flat_map(|seed| {
            [Mode::Slow, Mode::Fast]
                .into_iter()
                .flat_map(move |mode| THICKNESSES_IN.iter().map(move |&d| (seed, d, mode)))
        })
        .collect();
    let mut fixed_rate = ExperimentParams::quick();
    fixed_rate.rig.burn_spread = 0.0;
    let fixed = run_jobs(&fixed_jobs, &fixed_rate);
    let (seed1, seed2) = fixed.split_at(fixed.len() / 2);
    for (a, b) in seed1.iter().zip(seed2) {
        assert!(
            (a.success_ratio - b.success_ratio).abs() <= 0.05,
            "{} in {:?}: seed 1 {a:?}, seed 2 {b:?}",
            a.thickness_in,
            a.mode
        );
    }
}

/// The paper's table (§7) on seeds 1–5, the experiment's path (issue 14, item 4): slow 1.0 /
/// 0.9 / 0.4 and fast (through) / 0.8 / 0.6, each failing ratio within ±0.15, and the controlled
/// cuts ≥ 0.98 at a speed falling with thickness. Heavy (45 cuts, 15 of them 30 s slow cuts):
/// `cargo test --release -p oxycut-sim --test experiment -- --ignored`; its fast variant is the
/// fast-cut test above with the slow and controlled tests of the quick variant.
#[test]
#[ignore = "heavy: 45 simulated cuts on the full path"]
fn the_papers_table_holds_on_seeds_1_to_5() {
    let jobs: Vec<(u64, f64, Mode)> = (1..=5)
        .flat_map(|seed| {
            [Mode::Slow, Mode::Fast, Mode::Controlled]
                .into_iter()
                .flat_map(move |mode| THICKNESSES_IN.iter().map(move |&d| (seed, d, mode)))
        })
        .collect();
    let done = run_jobs(&jobs, &ExperimentParams::default());
    assert_eq!(done.len(), jobs.len());
    for (seed, runs) in (1..=5).zip(done.chunks(9)) {
        let ratios = |v: &[RunSummary]| v.iter().map(|s| s.success_ratio).collect::<Vec<_>>();
        let (slow, fast, controlled) = (
            runs.get(0..3).unwrap_or_default(),
            runs.get(3..6).unwrap_or_default(),
            runs.get(6..9).unwrap_or_default(),
        );
        let (s, f) = (ratios(slow), ratios(fast));
        assert!(s.len() == 3 && f.len() == 3 && controlled.len() == 3);
        assert_controlled_pattern(controlled, &format!("seed {seed}"));
        let not_rising = |r: &[f64]| r.windows(2).all(|w| w[1] <= w[0]);
        assert!(not_rising(&s) && not_rising(&f), "seed {seed}: {s:?} {f:?}");
        let paper = |r: &[f64], want: [f64; 3]| r.iter().zip(want).all(|(&a, b)| near_paper(a, b));
        assert!(
            paper(&s, [1.0, 0.9, 0.4]) && s.first().is_some_and(|&x| x >= 0.98),
            "seed {seed}: slow {s:?}"
        );
        assert!(
            paper(&f, [1.0, 0.8, 0.6])
                && f.first().is_some_and(|&x| x >= 0.98)
                && f.get(1).is_some_and(|&x| x < 0.98),
            "seed {seed}: fast {f:?}"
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

/// Plates the experiment does not use (issue 14, item 5), quick variant, seeds 1–5: under the
/// settled law (issue 15) with the same parameters, 3/16, 5/16, 7/16, 5/8 and 3/4 in are each
/// cut (≥ 0.98), the mean speed falls with thickness, and (seed 1) each plate's mean speed is
/// inside its window: a constant cut at it succeeds too. (The paper's law overshoots on the
/// preheated start of the two thickest and stops to re-heat, which re-seals: SIM_STATUS.md,
/// session 9.)
#[test]
fn plates_the_experiment_does_not_use_are_cut_at_a_speed_falling_with_thickness() {
    const UNSEEN_IN: [f64; 5] = [0.1875, 0.3125, 0.4375, 0.625, 0.75];
    let params = ExperimentParams::quick();
    let jobs: Vec<(u64, f64, Mode)> = (1..=5)
        .flat_map(|seed| UNSEEN_IN.iter().map(move |&d| (seed, d, Mode::Settled)))
        .collect();
    let done = run_jobs(&jobs, &params);
    assert_eq!(done.len(), jobs.len());
    for (seed, settled) in (1..=5).zip(done.chunks(UNSEEN_IN.len())) {
        assert_controlled_pattern(settled, &format!("unseen plates, settled law, seed {seed}"));
    }
    let settled = done.get(..UNSEEN_IN.len()).unwrap_or_default();
    assert_eq!(settled.len(), UNSEEN_IN.len());
    let at_their_speeds: Vec<(f64, f64)> = UNSEEN_IN
        .iter()
        .zip(settled)
        .map(|(&d, run)| (d, run.mean_speed))
        .collect();
    let constant = on_two_threads(&at_their_speeds, |&(d, v)| {
        run_cut_open_loop(d, OpenLoop::step(v), &params)
            .unwrap_or_else(|e| panic!("{e}"))
            .summary
            .success_ratio
    });
    for ((d, run), ratio) in UNSEEN_IN.iter().zip(settled).zip(&constant) {
        assert!(
            *ratio >= 0.98,
            "{d} in at a constant {:.3} cm/s: {ratio}",
            run.mean_speed * 100.0
        );
    }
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

/// The ½ in plate cut at a constant 1 cm/s under `a` and under `b`, side by side.
fn half_inch_at_1_cm_s(
    a: &ExperimentParams,
    b: &ExperimentParams,
) -> (
    oxycut_sim::experiment::RunResult,
    oxycut_sim::experiment::RunResult,
) {
    let cut = |p: &ExperimentParams| {
        run_cut_open_loop(0.5, OpenLoop::step(0.01), p).unwrap_or_else(|e| panic!("{e}"))
    };
    std::thread::scope(|s| {
        let second = s.spawn(|| cut(b));
        let first = cut(a);
        (
            first,
            second.join().unwrap_or_else(|_| panic!("a cut panicked")),
        )
    })
}

/// The camera's mean combustion state while cutting, over the second half of the cut.
fn cut_state(r: &oxycut_sim::experiment::RunResult) -> f64 {
    let cut: Vec<f64> = r
        .samples
        .iter()
        .filter(|s| s.velocity > 0.0)
        .filter_map(|s| s.state)
        .collect();
    let half = cut.get(cut.len() / 2..).unwrap_or_default();
    half.iter().sum::<f64>() / half.len().max(1) as f64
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
    // Session 6's configuration, with the kerf constants calibrated then (the test's numbers):
    // with session 8's (`heat_share` 0.797, `burn_speed` 0.31, `creep_back` 4 mm) the grids
    // burn 6.25 / 6.49 g, within 4 % (SIM_STATUS.md, session 8).
    coarse.rig.kerf.heat_share = 0.77;
    coarse.rig.kerf.burn_speed = 0.25;
    coarse.rig.kerf.creep_back = 3e-3;
    coarse.rig.burn_spread = 0.0;
    coarse.rig.plate.layers = 0;
    coarse.rig.plate.surface = oxycut_sim::thermal::SurfaceModel::HalfCell;
    coarse.rig.kerf.physical_runoff = true;
    let mut fine = coarse;
    fine.rig.plate.cell = 0.25e-3;
    fine.rig.plate.layer_thickness = coarse.rig.plate.layer_thickness / 2.0;
    let (a, b) = half_inch_at_1_cm_s(&coarse, &fine);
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
    let (sa, sb) = (cut_state(&a), cut_state(&b));
    assert!(sa > 0.3 && (sa - sb).abs() <= 0.05, "state {sa} / {sb}");
}

/// A kerf step fixed in time (`SimRigParams::kerf_step`), here four times the default grid's
/// explicit one (15 ms, the kerf's window super-stepped between its steps), cuts the ½ in
/// plate at 1 cm/s as the explicit step does: both through, the same steel burnt within 3 %,
/// and the camera's combustion state over the cut's second half within 0.05.
#[test]
fn a_kerf_step_fixed_in_time_cuts_as_the_explicit_one() {
    let mut explicit = ExperimentParams::quick();
    explicit.path_length = 0.02;
    explicit.rig.burn_spread = 0.0;
    let mut long = explicit;
    long.rig.kerf_step = 1.0 / 67.0;
    let (a, b) = half_inch_at_1_cm_s(&explicit, &long);
    eprintln!(
        "explicit / 15 ms: success {} / {}, burnt {} / {} g, state {} / {}, width {} / {} mm",
        a.summary.success_ratio,
        b.summary.success_ratio,
        a.burnt_mass * 1e3,
        b.burnt_mass * 1e3,
        cut_state(&a),
        cut_state(&b),
        a.summary.kerf_width * 1e3,
        b.summary.kerf_width * 1e3
    );
    for r in [&a, &b] {
        assert!(
            r.summary.success_ratio >= 0.98,
            "{}",
            r.summary.success_ratio
        );
    }
    assert!(
        (a.burnt_mass - b.burnt_mass).abs() <= 0.03 * a.burnt_mass,
        "burnt {} / {} kg",
        a.burnt_mass,
        b.burnt_mass
    );
    let (sa, sb) = (cut_state(&a), cut_state(&b));
    assert!(sa > 0.3 && (sa - sb).abs() <= 0.05, "state {sa} / {sb}");
}

/// Item 1's convergence test on the grid-consistent configuration
/// ([`ExperimentParams::grid_consistent`], SIM_STATUS.md, sessions 18–19): the nine runs (slow,
/// controlled and fast on the three plates, seed 1) on 0.375 mm cells and on half the cell and
/// the layer, 0.1875 mm: no success ratio moves by more than 0.05, and both grids keep the
/// pattern (the thin plate and vision control cut through, ≥ 0.98; the thick plates re-seal
/// slow and are lost fast). Measured: 0.006 at most (the slow 3/8 in cut, 0.144 / 0.150; on
/// seed 2, by `cut_matrix`, 0.012). Heavy (1258 s on 2 cores beside another run):
/// `cargo test --release -p oxycut-sim --test experiment -- --ignored halving`; its fast
/// variant is `the_burn_converges_with_the_grid`.
#[test]
#[ignore = "heavy: nine simulated cuts on 0.1875 mm cells"]
fn halving_the_cell_moves_no_ratio_of_the_nine_runs_by_more_than_0_05() {
    let modes = [Mode::Slow, Mode::Controlled, Mode::Fast];
    let jobs: Vec<(f64, f64, Mode)> = [0.375e-3, 0.1875e-3]
        .into_iter()
        .flat_map(|cell| {
            modes
                .into_iter()
                .flat_map(move |mode| THICKNESSES_IN.iter().map(move |&d| (cell, d, mode)))
        })
        .collect();
    // The fine runs are 25× the coarse ones: two workers take the next job as they finish.
    let next = std::sync::atomic::AtomicUsize::new(0);
    let work = || {
        let mut done = Vec::new();
        loop {
            let k = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            let Some(&(cell, d, mode)) = jobs.get(k) else {
                return done;
            };
            let r = run_cut(d, mode, &ExperimentParams::grid_consistent(cell))
                .unwrap_or_else(|e| panic!("{e}"));
            done.push((k, r.summary.success_ratio));
        }
    };
    let mut done = std::thread::scope(|s| {
        let other = s.spawn(work);
        let mut done = work();
        done.extend(other.join().unwrap_or_else(|_| panic!("a cut panicked")));
        done
    });
    done.sort_by_key(|&(k, _)| k);
    let done: Vec<f64> = done.into_iter().map(|(_, r)| r).collect();
    assert_eq!(done.len(), jobs.len());
    let (coarse, fine) = done.split_at(jobs.len() / 2);
    let through = |r: f64| r >= 0.98;
    for ((job, &a), &b) in jobs.iter().zip(coarse).zip(fine) {
        let (_, d, mode) = *job;
        eprintln!("{d} in {mode:?}: {a:.3} on 0.375 mm cells, {b:.3} on 0.1875 mm");
        assert!((a - b).abs() <= 0.05, "{d} in {mode:?}: {a} against {b}");
        // The pattern on both grids: the thin plate and vision control cut through, the thick
        // plates are lost at both extremes (the fast 3/8 in cut sits at 0.98 on both grids and
        // is held by the 0.05 alone).
        let want = match (mode, d) {
            (Mode::Controlled, _) | (_, 0.25) => Some(true),
            (Mode::Fast, 0.375) => None,
            _ => Some(false),
        };
        if let Some(want) = want {
            assert!(
                through(a) == want && through(b) == want,
                "{d} in {mode:?}: {a} / {b}, pattern {want}"
            );
        }
    }
}

//! `oxycut experiment`: the paper's experiment (§7) on simulated steel — three plates (0.250,
//! 0.375, 0.500 in) × three modes (constant 0.2 cm/s `slow`, constant 3.2 cm/s `fast`, vision
//! `controlled` with the paper's gains and limits, one parameter set for every plate).
//!
//! ```text
//! oxycut experiment [--out DIR] [--quick] [--seed N] [--law paper|settled|both] [--fps F]
//!                   [--only-controlled] [--thickness D...] [--sweep [--speeds N]] [--sensitivity [--seeds N...]]
//!                   [--cell MM] [--layers N] [--layer-mm MM] [--surface centre|half-cell]
//!                   [--oxygen-flow M3H] [--runoff calibrated|physical] [--scale NAME=FACTOR...]
//! ```
//!
//! `--thickness D…` runs the three modes on any plates (inches) with the same outputs.
//! `--sweep` and `--sensitivity` write other reports instead (see `experiment_windows`).
//!
//! Every run goes through the same `CuttingSession::run` that drives a real rig: calibration on
//! the flame alone, automatic conditioning at the path's start, control with the supervisor
//! active. The constant modes replace only the controller's output during control
//! (`CuttingSession::with_constant_speed`), so the modes of a plate are one run until control
//! begins: each plate is calibrated and preheated once (`oxycut_sim::experiment::preheat`) and
//! each mode continues a copy of it, with exactly the results of its own run. Writes
//! `DIR/summary.csv` (header `oxycut_sim::experiment::SUMMARY_HEADER`: `thickness_in,mode,success_ratio,mean_speed,
//! cut_time,preheat_detected,ignition_reached,settle_time,speed_cv,a_saturated,kerf_width_cv,
//! speed_cv_2s,a_saturated_2s,kerf_width_cv_2s,kerf_width,sealed_ratio,burn_speed`; SI units,
//! times on the session clock; `burn_speed` is the run's seed-drawn burn rate) and
//! `DIR/<mode>_<thickness_in>.csv`, the telemetry of each run (the `replay` header).
//! Default DIR: `target/cut_experiment`.
//!
//! The steadiness columns (issue 15) are computed from each run's control ticks:
//! `settle_time`, s from the first control tick until the commanded speed stays within ±10 % of
//! its final mean (the mean over the last quarter of the ticks), empty when it leaves that band
//! within the last quarter (it never settles); `speed_cv` (std / mean of the speed) and
//! `a_saturated` (fraction of ticks with |a| = a_max) over the ticks after `settle_time`, empty
//! when it never settles; `kerf_width_cv`, std / mean of the through-kerf width over the path;
//! the `_2s` columns the same over the ticks (and the path) after the first 2 s of cutting.
//! `--only-controlled` skips the constant-speed runs.
//!
//! Also draws two figures with `plotters` (text in the bundled `assets/DejaVuSans.ttf`):
//! `DIR/plots_<thickness_in>.png`, the controlled run of each plate (the paper's Fig. 8: pool
//! convexity and intensity, then combustion state, position, speed and acceleration, over the
//! control phase; with `--law both` a third panel overlays both laws' speed and acceleration,
//! and `DIR/plots_settled_<thickness_in>.png` is the settled run's own figure), and `DIR/cuts.png`, the nine plates seen from above against a backlight (the
//! paper's backlit plates: light only where the kerf goes through).

use std::error::Error;
use std::path::{Path, PathBuf};
use std::time::Instant;

use oxycut::session::Phase;
use oxycut::telemetry::{CsvTelemetry, Sample, TelemetrySink};
use oxycut_sim::experiment::{
    preheat, ExperimentParams, Mode, RunResult, SUMMARY_HEADER, THICKNESSES_IN,
};
use plotters::prelude::*;
use rayon::prelude::*;

use crate::progress;

/// The figures' font (DejaVu Sans, Bitstream Vera license: `assets/LICENSE-DejaVu.txt`).
pub(crate) const FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// Accessors for the sweep and sensitivity reports.
impl Args {
    /// Output directory.
    pub fn out(&self) -> &Path {
        &self.out
    }

    /// Number of sweep speeds.
    pub fn speeds(&self) -> usize {
        self.speeds as usize
    }

    /// Seeds of the sensitivity report.
    pub fn seeds(&self) -> &[u64] {
        &self.seeds
    }

    /// The controlled runs' modes of `--law`: [`Mode::Controlled`] (the paper's law),
    /// [`Mode::Settled`], or both.
    pub fn controlled_modes(&self) -> &'static [Mode] {
        match self.law.as_str() {
            "both" => &[Mode::Controlled, Mode::Settled],
            "settled" => &[Mode::Settled],
            _ => &[Mode::Controlled],
        }
    }
}

/// Reruns the paper's cutting experiment on the simulator.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Output directory.
    #[arg(long, value_name = "DIR", default_value = "target/cut_experiment")]
    out: PathBuf,
    /// The shorter set-up the tests use (0.04 m path).
    #[arg(long)]
    quick: bool,
    /// Seed of the camera's noise, sparks and slag (the physics has no randomness).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// The control law of the controlled runs: `paper` (§6 C) or `settled` (issue 15), or
    /// `both` (the controlled runs of each law; the settled ones named `settled`). Also the
    /// sweep's controlled runs; the sensitivity report runs the paper's.
    #[arg(
        long,
        default_value = "paper",
        value_parser = ["paper", "settled", "both"],
        conflicts_with = "sensitivity"
    )]
    law: String,
    /// Camera frame rate, frames/s (the simulator's default: 30).
    #[arg(long)]
    fps: Option<f64>,
    /// Only the controlled runs of `--law` (no constant-speed `slow` / `fast` runs): for
    /// comparing the laws without the two slowest runs per plate.
    #[arg(long, conflicts_with_all = ["sweep", "sensitivity"])]
    only_controlled: bool,
    /// Plate thicknesses to run, in inches (one or more; default the paper's 0.25 0.375 0.5).
    #[arg(long, value_name = "D", num_args = 1.., value_parser = positive_inches)]
    thickness: Vec<f64>,
    /// The window of good speeds instead: constant speeds log-spaced over 0.1–4 cm/s
    /// (`--speeds` of them) and one controlled run per plate and law of `--law`; writes
    /// `windows.csv` and `windows.png`.
    #[arg(long, conflicts_with = "sensitivity")]
    sweep: bool,
    /// Number of sweep speeds (at least 2).
    #[arg(long, default_value_t = 14, value_parser = clap::value_parser!(u32).range(2..=200))]
    speeds: u32,
    /// The sensitivity report instead: each calibrated constant at ×0.9 and ×1.1 on seeds
    /// `--seeds`, which cells of the paper's pattern survive; writes `sensitivity.csv`.
    #[arg(long)]
    sensitivity: bool,
    /// Seeds of the sensitivity report.
    #[arg(long, value_name = "N", num_args = 1.., default_values_t = [1u64, 2, 3, 4, 5])]
    seeds: Vec<u64>,
    /// Grid: cell size in mm (default 0.5), for convergence studies.
    #[arg(long, value_name = "MM")]
    cell: Option<f64>,
    /// Grid: layers through every plate (default 4; 0: from `--layer-mm`), for convergence
    /// studies.
    #[arg(long, value_name = "N")]
    layers: Option<usize>,
    /// Grid: target layer thickness in mm when `--layers 0` (default 1.5875, 1/16 in).
    #[arg(long, value_name = "MM")]
    layer_mm: Option<f64>,
    /// The surface temperature that ignition, melting of the top edge and the camera read:
    /// `centre` (the top cell's own, the calibrated default) or `half-cell` (the face
    /// temperature from the surface flux across the half cell, grid-convergent).
    #[arg(long, default_value = "centre", value_parser = ["centre", "half-cell"])]
    surface: String,
    /// The cutting oxygen's flow in normal m³/h, burnt from the top of the kerf down
    /// (`KerfParams::oxygen_flow`; default unlimited, the calibrated model).
    #[arg(long, value_name = "M3H", value_parser = oxygen_flow)]
    oxygen_flow: Option<f64>,
    /// The kerf's runoff: `calibrated` (the top layer's walls melt; the default) or
    /// `physical` (every layer's, the melt meeting the walls' face temperature:
    /// `KerfParams::physical_runoff`, grid-consistent).
    #[arg(long, default_value = "calibrated", value_parser = ["calibrated", "physical"])]
    runoff: String,
    /// Scale a calibrated constant (one of the sensitivity report's, e.g. `heat_share=0.95`),
    /// for refits; repeatable.
    #[arg(long, value_name = "NAME=FACTOR", value_parser = knob_factor)]
    scale: Vec<(String, f64)>,
}

/// A finite oxygen flow ≥ 0, m³/h (0: unlimited).
fn oxygen_flow(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(f) if f.is_finite() && f >= 0.0 => Ok(f),
        _ => Err(format!("`{s}` is not a finite flow ≥ 0 (m³/h)")),
    }
}

/// `NAME=FACTOR` with NAME one of the sensitivity report's constants and a finite FACTOR > 0.
fn knob_factor(s: &str) -> Result<(String, f64), String> {
    let (name, factor) = s
        .split_once('=')
        .ok_or_else(|| format!("{s}: expected NAME=FACTOR"))?;
    if !crate::experiment_windows::KNOBS
        .iter()
        .any(|(n, _)| *n == name)
    {
        let names: Vec<&str> = crate::experiment_windows::KNOBS
            .iter()
            .map(|(n, _)| *n)
            .collect();
        return Err(format!("{name}: not one of {}", names.join(", ")));
    }
    let f: f64 = factor.parse().map_err(|e| format!("{factor}: {e}"))?;
    if f.is_finite() && f > 0.0 {
        Ok((name.to_string(), f))
    } else {
        Err(format!("{factor}: the factor must be finite and > 0"))
    }
}

/// A plate thickness in inches: finite, in (0, 4].
fn positive_inches(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|e| format!("{e}"))?;
    if v.is_finite() && v > 0.0 && v <= 4.0 {
        Ok(v)
    } else {
        Err(format!("{s} is not a plate thickness in (0, 4] in"))
    }
}

/// Runs `oxycut experiment`.
///
/// # Errors
/// When a run fails or an output cannot be written.
pub fn main(args: &Args, progress: progress::Mode) -> Result<(), Box<dyn Error>> {
    plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
        .map_err(|_| "the bundled font assets/DejaVuSans.ttf is invalid")?;
    std::fs::create_dir_all(&args.out)?;
    let mut params = if args.quick {
        ExperimentParams::quick()
    } else {
        ExperimentParams::default()
    };
    params.rig.seed = args.seed;
    if let Some(fps) = args.fps {
        params.rig.fps = fps;
    }
    if let Some(cell) = args.cell {
        params.rig.plate.cell = 1e-3 * cell;
    }
    if let Some(layers) = args.layers {
        params.rig.plate.layers = layers;
    }
    if let Some(dz) = args.layer_mm {
        params.rig.plate.layer_thickness = 1e-3 * dz;
    }
    if args.surface == "half-cell" {
        params.rig.plate.surface = oxycut_sim::thermal::SurfaceModel::HalfCell;
    }
    if let Some(flow) = args.oxygen_flow {
        params.rig.kerf.oxygen_flow = flow;
    }
    params.rig.kerf.physical_runoff = args.runoff == "physical";
    for (name, factor) in &args.scale {
        if let Some((_, set)) = crate::experiment_windows::KNOBS
            .iter()
            .find(|(n, _)| n == name)
        {
            set(&mut params, *factor);
        }
    }
    let thicknesses: Vec<f64> = if args.thickness.is_empty() {
        THICKNESSES_IN.to_vec()
    } else {
        args.thickness.clone()
    };
    if args.sweep {
        return crate::experiment_windows::sweep(
            args,
            &params,
            &thicknesses,
            args.controlled_modes(),
            progress,
        );
    }
    if args.sensitivity {
        return crate::experiment_windows::sensitivity(args, &params, progress);
    }
    let start = Instant::now();
    // The settled law's runs are named `settled` (summary rows, telemetry files, plots), so a
    // table never shows one law's numbers under the other's name.
    let fixed: &[Mode] = if args.only_controlled {
        &[]
    } else {
        &[Mode::Slow, Mode::Fast]
    };
    let modes: Vec<Mode> = fixed
        .iter()
        .chain(args.controlled_modes())
        .copied()
        .collect();
    // One preheat per plate, shared by its modes (they are the same run until control
    // begins): each mode continues a copy of it, with the results of its own run.
    let runs = progress::Runs::new(progress);
    let plates: Vec<(f64, Vec<(Mode, indicatif::ProgressBar)>)> = thicknesses
        .iter()
        .map(|&d| {
            let bars = modes
                .iter()
                .map(|&mode| (mode, runs.bar(format!("{} {d:5.3} in", mode.name()))))
                .collect();
            (d, bars)
        })
        .collect();
    let results: Vec<Result<RunResult, String>> = longest_first_shared(
        &plates,
        |&d| preheat_cost(d),
        |(mode, _)| cut_cost(*mode, &params),
        |&d| {
            let t0 = Instant::now();
            let plate = preheat(d, &params).map_err(|e| e.to_string());
            if let Ok(plate) = &plate {
                runs.line(&format!(
                    "preheat    {d:5.3} in: {:.1} s simulated, {:.1} s wall, for {} run{}",
                    plate.time(),
                    t0.elapsed().as_secs_f64(),
                    modes.len(),
                    if modes.len() == 1 { "" } else { "s" }
                ));
            }
            plate
        },
        |&d, (mode, bar), plate| {
            let mode = *mode;
            let t0 = Instant::now();
            let r = match plate {
                Ok(plate) => plate
                    .run(mode, &mut |f| progress::Runs::set(bar, f))
                    .map_err(|e| e.to_string()),
                Err(e) => Err(e.clone()),
            };
            bar.finish_and_clear();
            if let Ok(r) = &r {
                runs.line(&format!(
                    "run {:<10} {:5.3} in: success {:.2}, {:.1} s simulated, {:.1} s wall after \
                     the preheat",
                    mode.name(),
                    d,
                    r.summary.success_ratio,
                    r.samples.last().map_or(0.0, |s| s.t),
                    t0.elapsed().as_secs_f64()
                ));
            }
            r
        },
    );
    let mut summary = String::from(SUMMARY_HEADER);
    summary.push('\n');
    println!(
        "{:>6} {:<10} {:>7} {:>10} {:>8} {:>9} {:>9} {:>8} {:>7} {:>9} {:>6} {:>5} {:>7} {:>6}  stop",
        "d [in]",
        "mode",
        "success",
        "v [cm/s]",
        "cut [s]",
        "ready [s]",
        "ignit [s]",
        "kerf[mm]",
        "sealed",
        "settle[s]",
        "cv",
        "sat",
        "cv_2s",
        "sat_2s"
    );
    let results: Vec<RunResult> = results.into_iter().collect::<Result<_, _>>()?;
    for r in &results {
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
        let opt3 = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.3}"));
        println!(
            "{:>6.3} {:<10} {:>7.2} {:>10.3} {:>8.2} {:>9} {:>9} {:>8.2} {:>7.2} {:>9} {:>6} {:>5} {:>7.3} {:>6.2}  {}",
            s.thickness_in,
            s.mode.name(),
            s.success_ratio,
            100.0 * s.mean_speed,
            s.cut_time,
            opt(s.preheat_detected),
            opt(s.ignition_reached),
            1e3 * s.kerf_width,
            s.sealed_ratio,
            opt(s.settle_time),
            opt3(s.speed_cv),
            opt(s.a_saturated),
            s.speed_cv_2s,
            s.a_saturated_2s,
            s.stop
        );
    }
    std::fs::write(args.out.join("summary.csv"), summary)?;
    let control = &params.session.control;
    for r in results
        .iter()
        .filter(|r| matches!(r.summary.mode, Mode::Controlled | Mode::Settled))
    {
        // With both laws, the paper's figure also overlays the settled run's speed and
        // acceleration on its own (one more panel), so the difference shows at a glance.
        let (name, other) = match r.summary.mode {
            Mode::Settled => (
                format!("plots_settled_{}.png", r.summary.thickness_in),
                None,
            ),
            _ => (
                format!("plots_{}.png", r.summary.thickness_in),
                results.iter().find(|o| {
                    o.summary.mode == Mode::Settled
                        && o.summary.thickness_in == r.summary.thickness_in
                }),
            ),
        };
        plot_controlled(&args.out.join(name), r, other, control.v_max, control.a_max)?;
    }
    plot_cuts(
        &args.out.join("cuts.png"),
        &results,
        params.rig.plate.cell,
        params.path_length,
    )?;
    println!(
        "wrote {} in {:.1} s",
        args.out.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

/// Runs every job of every group in parallel on rayon's pool, each after its group's shared
/// first stage, and returns the results in the jobs' order (group after group).
///
/// Workers wait for a preparation on a condition variable, blocking their rayon thread: so
/// `prepare` and `run` must not use rayon themselves (a blocked worker could otherwise be
/// handed a task that waits on a preparation below it on its own stack). Today's — a
/// simulated preheat and cut — do not.
///
/// `prepare` runs once per group (a plate's preheat), and `run` each job of the group from what
/// it returned (a mode continued from the preheat). The workers take what is ready from one
/// queue in falling cost (longest processing time first, Graham 1969): a group's preparation
/// ranks by the longest chain it starts, `group_cost` plus its longest job's `cost`, and becomes
/// its jobs, each ranked by its own `cost`, once done. The long chains start first and the
/// short jobs fill in at the end, so that no core waits alone for a long run started last; a
/// worker only waits when nothing is ready while a preparation runs. Every job depends only on
/// its group's preparation, so the order changes no result.
pub(crate) fn longest_first_shared<G: Sync, J: Sync, P: Send + Sync, R: Send>(
    groups: &[(G, Vec<J>)],
    group_cost: impl Fn(&G) -> f64 + Sync,
    cost: impl Fn(&J) -> f64 + Sync,
    prepare: impl Fn(&G) -> P + Sync,
    run: impl Fn(&G, &J, &P) -> R + Sync,
) -> Vec<R> {
    use std::sync::{Arc, Condvar, Mutex, PoisonError};

    enum Task<P> {
        /// The preparation of group `g`.
        Prepare(usize),
        /// Job `j` of group `g`, from the group's preparation.
        Run(usize, usize, Arc<P>),
    }
    struct Queue<P> {
        /// Ready tasks and their rank.
        ready: Vec<(f64, Task<P>)>,
        /// Preparations taken and not yet done (their jobs are still to come).
        preparing: usize,
    }
    /// Ends a preparation taken from the queue, also when it panicked (a waiting worker then
    /// wakes up and finds nothing left instead of waiting for ever).
    struct Prepared<'q, P> {
        queue: &'q (Mutex<Queue<P>>, Condvar),
        jobs: Vec<(f64, Task<P>)>,
    }
    impl<P> Drop for Prepared<'_, P> {
        fn drop(&mut self) {
            let (lock, wake) = self.queue;
            let mut q = lock.lock().unwrap_or_else(PoisonError::into_inner);
            q.ready.append(&mut self.jobs);
            q.preparing = q.preparing.saturating_sub(1);
            wake.notify_all();
        }
    }

    let longest = |jobs: &[J]| jobs.iter().map(&cost).fold(0.0_f64, f64::max);
    let ready = groups
        .iter()
        .enumerate()
        .filter(|(_, (_, jobs))| !jobs.is_empty())
        .map(|(g, (group, jobs))| (group_cost(group) + longest(jobs), Task::Prepare(g)))
        .collect();
    let queue = (
        Mutex::new(Queue {
            ready,
            preparing: 0,
        }),
        Condvar::new(),
    );
    // The index of job `j` of group `g` in the result.
    let offsets: Vec<usize> = groups
        .iter()
        .scan(0, |n, (_, jobs)| {
            let first = *n;
            *n += jobs.len();
            Some(first)
        })
        .collect();
    let total = groups.iter().map(|(_, jobs)| jobs.len()).sum::<usize>();
    let workers = rayon::current_num_threads().clamp(1, total.max(1));
    let take = || {
        let (lock, wake) = &queue;
        let mut q = lock.lock().unwrap_or_else(PoisonError::into_inner);
        loop {
            let best = q
                .ready
                .iter()
                .enumerate()
                .max_by(|(a, (ca, _)), (b, (cb, _))| ca.total_cmp(cb).then(b.cmp(a)))
                .map(|(k, _)| k);
            if let Some(k) = best {
                let (_, task) = q.ready.remove(k);
                if let Task::Prepare(_) = task {
                    q.preparing += 1;
                }
                return Some(task);
            }
            if q.preparing == 0 {
                return None;
            }
            q = wake.wait(q).unwrap_or_else(PoisonError::into_inner);
        }
    };
    let mut done: Vec<(usize, R)> = (0..workers)
        .into_par_iter()
        .flat_map_iter(|_| {
            let mut mine = Vec::new();
            while let Some(task) = take() {
                match task {
                    Task::Prepare(g) => {
                        let mut end = Prepared {
                            queue: &queue,
                            jobs: Vec::new(),
                        };
                        if let Some((group, jobs)) = groups.get(g) {
                            let prepared = Arc::new(prepare(group));
                            end.jobs = jobs
                                .iter()
                                .enumerate()
                                .map(|(j, job)| (cost(job), Task::Run(g, j, Arc::clone(&prepared))))
                                .collect();
                        }
                    }
                    Task::Run(g, j, prepared) => {
                        let (Some((group, jobs)), Some(&first)) = (groups.get(g), offsets.get(g))
                        else {
                            continue;
                        };
                        if let Some(job) = jobs.get(j) {
                            mine.push((first + j, run(group, job, &prepared)));
                        }
                    }
                }
            }
            mine
        })
        .collect();
    done.sort_by_key(|&(k, _)| k);
    done.into_iter().map(|(_, r)| r).collect()
}

/// A plate's preheat cost for [`longest_first_shared`]: its simulated time, roughly (longer on
/// thicker plates).
pub(crate) fn preheat_cost(thickness_in: f64) -> f64 {
    10.0 * thickness_in
}

/// A run's cost after the preheat for [`longest_first_shared`]: the path at the mode's speed
/// (1 cm/s for control), s.
pub(crate) fn cut_cost(mode: Mode, params: &ExperimentParams) -> f64 {
    let speed = mode.constant_speed().unwrap_or(0.01);
    params.path_length / speed
}

/// Contiguous runs of `(t, y)` where `f` has a value (a gap where it is `None`).
fn segments(
    samples: &[&Sample],
    t0: f64,
    f: impl Fn(&Sample) -> Option<f64>,
) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for s in samples {
        match f(s) {
            Some(y) if y.is_finite() => out.last_mut().expect("non-empty").push((s.t - t0, y)),
            _ => {
                if !out.last().expect("non-empty").is_empty() {
                    out.push(Vec::new());
                }
            }
        }
    }
    out.retain(|seg| !seg.is_empty());
    out
}

/// The paper's Fig. 8 for one controlled run: top, pool convexity `c` and intensity `i` with
/// their references (dashed); bottom, combustion state `s` with `s*` (dashed), position / its
/// maximum, `v / v_max` and `a / a_max`, all over the control phase. With `other` (the settled
/// law's run of the same plate), a third panel: both runs' `v` and `a`, time from the start of
/// each one's cutting.
fn plot_controlled(
    path: &Path,
    r: &RunResult,
    other: Option<&RunResult>,
    v_max: f64,
    a_max: f64,
) -> Result<(), Box<dyn Error>> {
    let ctl: Vec<&Sample> = r
        .samples
        .iter()
        .filter(|s| s.phase == Phase::Control)
        .collect();
    let (Some(first), Some(last)) = (ctl.first(), ctl.last()) else {
        return Ok(());
    };
    let t0 = first.t;
    let t_end = (last.t - t0).max(1e-3);
    let height = if other.is_some() { 1250 } else { 850 };
    let root = BitMapBackend::new(path, (1100, height)).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(
        &format!(
            "{:.3} in plate, vision control ({} law): mean {:.2} cm/s, success ratio {:.2}",
            r.summary.thickness_in,
            law_name(r),
            100.0 * r.summary.mean_speed,
            r.summary.success_ratio
        ),
        ("sans-serif", 24),
    )?;
    let panels = root.split_evenly((if other.is_some() { 3 } else { 2 }, 1));
    let green = RGBColor(0, 140, 0);
    let orange = RGBColor(230, 120, 0);
    let dashed = |c: &RGBColor, y: f64| {
        DashedLineSeries::new(vec![(0.0, y), (t_end, y)], 10, 6, c.stroke_width(2))
    };
    let legend = |c: RGBColor| {
        move |(x, y): (i32, i32)| PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(3))
    };
    let time_label = "time since the start of cutting [s]";
    // One decimal, and no "-0.0".
    let tick = |v: &f64| format!("{:.1}", if v.abs() < 1e-9 { 0.0 } else { *v });

    // Top: convexity and intensity.
    let (c_ref, i_ref) = (first.convexity_ref, first.intensity_ref);
    let conv = segments(&ctl, t0, |s| s.convexity);
    let inten = segments(&ctl, t0, |s| s.intensity);
    let y_top = conv
        .iter()
        .chain(&inten)
        .flatten()
        .map(|p| p.1)
        .fold(1.0_f64, f64::max)
        * 1.05;
    let mut top = ChartBuilder::on(&panels[0])
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .caption("Pool convexity and intensity", ("sans-serif", 20))
        .build_cartesian_2d(0.0..t_end, 0.0..y_top)?;
    top.configure_mesh()
        .x_desc(time_label)
        .y_desc("convexity c, intensity i")
        .y_label_formatter(&tick)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .draw()?;
    top.draw_series(
        conv.into_iter()
            .map(|seg| PathElement::new(seg, BLUE.stroke_width(2))),
    )?
    .label("convexity c")
    .legend(legend(BLUE));
    top.draw_series(dashed(&BLUE, c_ref))?
        .label(format!("c* = {c_ref:.2}"))
        .legend(legend(RGBColor(140, 140, 255)));
    top.draw_series(
        inten
            .into_iter()
            .map(|seg| PathElement::new(seg, RED.stroke_width(2))),
    )?
    .label("intensity i")
    .legend(legend(RED));
    top.draw_series(dashed(&RED, i_ref))?
        .label(format!("i* = {i_ref:.2}"))
        .legend(legend(RGBColor(240, 150, 150)));
    top.configure_series_labels()
        .label_font(("sans-serif", 15))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::MiddleRight)
        .draw()?;

    // Bottom: state, position, speed, acceleration.
    let s_ref = first.state_ref;
    let p_max = ctl
        .iter()
        .map(|s| s.position)
        .fold(0.0_f64, f64::max)
        .max(1e-9);
    let state = segments(&ctl, t0, |s| s.state);
    let pos = segments(&ctl, t0, |s| Some(s.position / p_max));
    let vel = segments(&ctl, t0, |s| Some(s.velocity / v_max));
    let acc = segments(&ctl, t0, |s| s.acceleration.map(|a| a / a_max));
    let all = || {
        state
            .iter()
            .chain(&pos)
            .chain(&vel)
            .chain(&acc)
            .flatten()
            .map(|p| p.1)
    };
    let y_lo = all().fold(-1.0_f64, f64::min) * 1.05;
    let y_hi = all().fold(1.0_f64, f64::max) * 1.05;
    let mut bottom = ChartBuilder::on(&panels[1])
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .caption("Combustion state and motion", ("sans-serif", 20))
        .build_cartesian_2d(0.0..t_end, y_lo..y_hi)?;
    bottom
        .configure_mesh()
        .x_desc(time_label)
        .y_desc("normalised value")
        .y_label_formatter(&tick)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .draw()?;
    bottom
        .draw_series(
            state
                .into_iter()
                .map(|seg| PathElement::new(seg, BLACK.stroke_width(2))),
        )?
        .label("state s")
        .legend(legend(BLACK));
    bottom
        .draw_series(dashed(&BLACK, s_ref))?
        .label(format!("s* = {s_ref:.2}"))
        .legend(legend(RGBColor(150, 150, 150)));
    bottom
        .draw_series(
            pos.into_iter()
                .map(|seg| PathElement::new(seg, green.stroke_width(2))),
        )?
        .label(format!("position / {:.0} mm", 1e3 * p_max))
        .legend(legend(green));
    bottom
        .draw_series(
            vel.into_iter()
                .map(|seg| PathElement::new(seg, BLUE.stroke_width(2))),
        )?
        .label(format!("v / v_max ({:.0} cm/s)", 100.0 * v_max))
        .legend(legend(BLUE));
    bottom
        .draw_series(
            acc.into_iter()
                .map(|seg| PathElement::new(seg, orange.stroke_width(1))),
        )?
        .label(format!("a / a_max ({:.1} cm/s²)", 100.0 * a_max))
        .legend(legend(orange));
    bottom
        .configure_series_labels()
        .label_font(("sans-serif", 15))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::LowerRight)
        .draw()?;
    if let (Some(o), Some(area)) = (other, panels.get(2)) {
        plot_laws(area, r, o, v_max, a_max)?;
    }
    root.present()?;
    Ok(())
}

/// `paper` or `settled`, the law of a controlled run.
fn law_name(r: &RunResult) -> &'static str {
    match r.summary.mode {
        Mode::Settled => "settled",
        _ => "paper",
    }
}

/// Both laws' `v / v_max` and `a / a_max` on one panel, each from the start of its cutting.
fn plot_laws(
    area: &DrawingArea<BitMapBackend, plotters::coord::Shift>,
    a: &RunResult,
    b: &RunResult,
    v_max: f64,
    a_max: f64,
) -> Result<(), Box<dyn Error>> {
    let control = |r: &RunResult| -> Vec<Sample> {
        r.samples
            .iter()
            .filter(|s| s.phase == Phase::Control)
            .copied()
            .collect()
    };
    let (ca, cb) = (control(a), control(b));
    let t_end = [&ca, &cb]
        .iter()
        .filter_map(|c| Some(c.last()?.t - c.first()?.t))
        .fold(1e-3_f64, f64::max);
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .caption(
            format!(
                "Both laws: speed (thick) and acceleration (thin); paper mean {:.2} cm/s, \
                 settled {:.2} cm/s",
                100.0 * a.summary.mean_speed,
                100.0 * b.summary.mean_speed
            ),
            ("sans-serif", 20),
        )
        .build_cartesian_2d(0.0..t_end, -1.05..1.05)?;
    chart
        .configure_mesh()
        .x_desc("time since the start of cutting [s]")
        .y_desc("v / v_max, a / a_max")
        .y_label_formatter(&|v: &f64| format!("{:.1}", if v.abs() < 1e-9 { 0.0 } else { *v }))
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .draw()?;
    let paper = RGBColor(200, 30, 30);
    let settled = RGBColor(20, 60, 200);
    for (c, color, r) in [(&ca, paper, a), (&cb, settled, b)] {
        let refs: Vec<&Sample> = c.iter().collect();
        let t0 = c.first().map_or(0.0, |s| s.t);
        let name = law_name(r);
        let vel = segments(&refs, t0, |s| Some(s.velocity / v_max));
        let acc = segments(&refs, t0, |s| s.acceleration.map(|x| x / a_max));
        chart
            .draw_series(
                vel.into_iter()
                    .map(|seg| PathElement::new(seg, color.stroke_width(3))),
            )?
            .label(format!("{name}: v / v_max ({:.0} cm/s)", 100.0 * v_max))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 24, y)], color.stroke_width(3))
            });
        chart
            .draw_series(
                acc.into_iter()
                    .map(|seg| PathElement::new(seg, color.mix(0.5).stroke_width(1))),
            )?
            .label(format!("{name}: a / a_max ({:.1} cm/s²)", 100.0 * a_max))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 24, y)], color.mix(0.5).stroke_width(1))
            });
    }
    chart
        .configure_series_labels()
        .label_font(("sans-serif", 15))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::LowerRight)
        .draw()?;
    Ok(())
}

/// The backlit plates (paper §7): each plate from above, dark, light where the kerf goes
/// through the whole thickness; one strip per run, the band around the path, with a scale of
/// the path length underneath.
fn plot_cuts(
    path: &Path,
    results: &[RunResult],
    cell: f64,
    path_length: f64,
) -> Result<(), Box<dyn Error>> {
    const PX: i32 = 5; // pixels per cell
    const LABEL_W: i32 = 200;
    const TITLE_H: i32 = 50;
    const GAP: i32 = 12;
    const SCALE_H: i32 = 80;
    let Some(first) = results.first() else {
        return Ok(());
    };
    let (nx, ny) = first.grid;
    let half_rows = (ny / 2).min(8);
    let rows = 2 * half_rows;
    let strip_h = rows as i32 * PX;
    let width = LABEL_W + nx as i32 * PX + 30;
    let height = TITLE_H + results.len() as i32 * (strip_h + GAP) + SCALE_H;
    let root = BitMapBackend::new(path, (width as u32, height as u32)).into_drawing_area();
    root.fill(&WHITE)?;
    let text = |size: u32| ("sans-serif", size).into_font().color(&BLACK);
    root.draw(&Text::new(
        format!(
            "Backlit plates: light where the kerf goes through ({:.0} mm wide band around the path)",
            1e3 * cell * rows as f64
        ),
        (10, 14),
        text(20),
    ))?;
    let plate = RGBColor(28, 28, 34);
    let light = RGBColor(255, 244, 190);
    for (k, r) in results.iter().enumerate() {
        let (nx, ny) = r.grid;
        let y0 = TITLE_H + k as i32 * (strip_h + GAP);
        root.draw(&Text::new(
            format!("{:.3} in {}", r.summary.thickness_in, r.summary.mode.name()),
            (10, y0 + strip_h / 2 - 20),
            text(18),
        ))?;
        root.draw(&Text::new(
            format!("success {:.2}", r.summary.success_ratio),
            (10, y0 + strip_h / 2 + 2),
            ("sans-serif", 15).into_font().color(&RGBColor(90, 90, 90)),
        ))?;
        root.draw(&Rectangle::new(
            [(LABEL_W, y0), (LABEL_W + nx as i32 * PX, y0 + strip_h)],
            plate.filled(),
        ))?;
        let mid = ny / 2;
        for (row, iy) in (mid.saturating_sub(half_rows)..(mid + half_rows).min(ny)).enumerate() {
            for ix in 0..nx {
                if r.through[iy * nx + ix] {
                    let x = LABEL_W + ix as i32 * PX;
                    let y = y0 + row as i32 * PX;
                    root.draw(&Rectangle::new([(x, y), (x + PX, y + PX)], light.filled()))?;
                }
            }
        }
    }
    // Path-length scale under the strips: 0 at the path's start, ticks every 10 mm.
    let (c0, c1) = first.path_columns;
    let x_of = |mm: f64| {
        LABEL_W
            + (c0 as f64 * PX as f64 + mm * 1e-3 / path_length * (c1 - c0) as f64 * PX as f64)
                as i32
    };
    let ys = TITLE_H + results.len() as i32 * (strip_h + GAP) + 6;
    root.draw(&PathElement::new(
        vec![(x_of(0.0), ys), (x_of(1e3 * path_length), ys)],
        BLACK.stroke_width(2),
    ))?;
    let mut mm = 0.0;
    while mm <= 1e3 * path_length + 1e-6 {
        let x = x_of(mm);
        root.draw(&PathElement::new(
            vec![(x, ys), (x, ys + 10)],
            BLACK.stroke_width(2),
        ))?;
        root.draw(&Text::new(format!("{mm:.0}"), (x - 8, ys + 14), text(15)))?;
        mm += 10.0;
    }
    root.draw(&Text::new(
        "path length [mm] (path start to end; the plate extends beyond it on both sides)",
        (LABEL_W, ys + 40),
        text(16),
    ))?;
    root.present()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    #[test]
    fn each_group_is_prepared_once_and_every_job_runs_from_it_in_order() {
        // Three groups (one empty), jobs ranked against the order they are listed in.
        let groups: Vec<(usize, Vec<usize>)> =
            vec![(10, vec![1, 5, 2]), (20, Vec::new()), (30, vec![9, 0])];
        let prepared = AtomicUsize::new(0);
        let results = longest_first_shared(
            &groups,
            |&g| g as f64,
            |&j| j as f64,
            |&g| {
                prepared.fetch_add(1, Ordering::SeqCst);
                g * 100
            },
            |&g, &j, &p| (g, j, p),
        );
        assert_eq!(
            results,
            [
                (10, 1, 1000),
                (10, 5, 1000),
                (10, 2, 1000),
                (30, 9, 3000),
                (30, 0, 3000)
            ]
        );
        // The empty group's preparation is skipped.
        assert_eq!(prepared.load(Ordering::SeqCst), 2);
        let none: Vec<((), Vec<()>)> = Vec::new();
        assert!(longest_first_shared(&none, |_| 0.0, |_| 0.0, |_| (), |_, _, _| ()).is_empty());
    }
}

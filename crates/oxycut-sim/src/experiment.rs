//! The paper's experiment (§7): three plates (0.250, 0.375, 0.500 in) × three modes — constant
//! 0.2 cm/s (`slow`), constant 3.2 cm/s (`fast`) and vision control (`controlled`, the paper's
//! gains and limits, one parameter set for every plate, no thickness given to the controller).
//!
//! Every run uses the same session: calibration on the flame alone, automatic conditioning
//! ([`Conditioning::Automatic`]) at the path's start, control, the supervisor active throughout.
//! The constant modes only replace the controller's output during control
//! ([`CuttingSession::with_constant_speed`]).
//!
//! So the modes of one plate are the same run until control begins: [`preheat`] calibrates and
//! preheats a plate once and [`Preheated::run`] continues a copy of it in each mode, with the
//! results [`run_cut`] gives ([`run_plate_modes`] does both, one mode after the other).

use nalgebra::Point3;

use crate::{
    kerf::CutOutcome,
    rig::{SimRig, SimRigParams},
    thermal::PlateParams,
    SimError,
};
use oxycut::{
    control::{ControlLaw, ControlParams},
    path::CutPath,
    session::{Conditioning, CuttingSession, OpenLoop, Phase, SessionParams, StopReason},
    telemetry::{Sample, TelemetryError, TelemetrySink},
};

/// The paper's plate thicknesses, in (§7).
pub const THICKNESSES_IN: [f64; 3] = [0.25, 0.375, 0.5];

/// The header of `summary.csv`.
pub const SUMMARY_HEADER: &str =
    "thickness_in,mode,success_ratio,mean_speed,cut_time,preheat_detected,ignition_reached,\
settle_time,speed_cv,a_saturated,kerf_width_cv,speed_cv_2s,a_saturated_2s,kerf_width_cv_2s,\
kerf_width,sealed_ratio,burn_speed";

/// The part of the cut the `_2s` steadiness measures skip (issue 15), s: the first 2 s of
/// cutting.
pub const STEADY_AFTER: f64 = 2.0;

/// The band around the final mean speed that counts as settled (issue 15): ±10 %.
pub const SETTLE_BAND: f64 = 0.1;

/// How the torch speed is set during control (paper §7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Mode {
    /// Constant 0.2 cm/s.
    Slow,
    /// Constant 3.2 cm/s.
    Fast,
    /// The vision controller (§6) with the experiment's `session.control` (the paper's law
    /// by default).
    Controlled,
    /// The vision controller with [`ControlLaw::Settled`] (issue 15), the rest of
    /// `session.control` as given.
    Settled,
}

impl Mode {
    /// All three, in the paper's order.
    pub const ALL: [Mode; 3] = [Mode::Slow, Mode::Fast, Mode::Controlled];

    /// `slow`, `fast`, `controlled`.
    pub fn name(self) -> &'static str {
        match self {
            Mode::Slow => "slow",
            Mode::Fast => "fast",
            Mode::Controlled => "controlled",
            Mode::Settled => "settled",
        }
    }

    /// The constant speed, m/s (§7: 0.2 and 3.2 cm/s), or `None` for control.
    pub fn constant_speed(self) -> Option<f64> {
        match self {
            Mode::Slow => Some(0.002),
            Mode::Fast => Some(0.032),
            Mode::Controlled | Mode::Settled => None,
        }
    }
}

/// The experiment's set-up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExperimentParams {
    /// Straight path length, m (default 60 mm: long enough for the fast cuts to lose their
    /// pool part-way, short enough for a quick experiment).
    pub path_length: f64,
    /// Plate margin before the path's start and after its end, m (default 15 mm).
    pub margin: f64,
    /// Plate width, m (default 30 mm).
    pub width: f64,
    /// Rig parameters (the plate's thickness and length are set per run).
    pub rig: SimRigParams,
    /// The session (default: the paper's vision and control parameters, automatic conditioning).
    pub session: SessionParams,
}

impl Default for ExperimentParams {
    fn default() -> Self {
        Self {
            path_length: 0.06,
            margin: 0.015,
            width: 0.03,
            rig: SimRigParams::default(),
            session: SessionParams {
                conditioning: Conditioning::Automatic(Default::default()),
                ..SessionParams::default()
            },
        }
    }
}

impl ExperimentParams {
    /// A faster set-up for tests: a shorter path (0.04 m), everything else as the experiment.
    ///
    /// The camera stays at 640 × 480: the pool's pixel geometry is what the controller sees,
    /// and at 320 × 240 the 0.5 in controlled cut re-seals 1 mm near its start (0.97).
    pub fn quick() -> Self {
        Self {
            path_length: 0.04,
            ..Self::default()
        }
    }

    /// The grid-consistent configuration on cells `cell` m wide (issue 14, item 1;
    /// SIM_STATUS.md, sessions 10–19): layers `3.175·cell` thick (not d/4), the half-cell
    /// surface, physical runoff, a 4.5 m³/h oxygen supply, the slag's temperature and runoff,
    /// the seal read at inspection over an exact 2.38 mm window, the burn depth's edge, the melt
    /// held where it froze, the reaction heat's 0.75 / 2.3 mm reach, the melt leaving at the
    /// melting point and the top face melting, with the corner it shares with the side face.
    /// Not the default: the calibrated model is.
    pub fn grid_consistent(cell: f64) -> Self {
        let mut p = Self::default();
        let plate = &mut p.rig.plate;
        plate.cell = cell;
        plate.layers = 0;
        plate.layer_thickness = 3.175 * cell;
        plate.surface = crate::thermal::SurfaceModel::HalfCell;
        let k = &mut p.rig.kerf;
        k.physical_runoff = true;
        k.oxygen_flow = 4.5;
        k.chill_length = 12e-3;
        k.creep_back = 4e-3;
        k.freeze_spread = 3e-3;
        k.slag_temperature = 1700.0;
        k.slag_runoff = true;
        k.seal_at_inspection = true;
        k.bridge_skin = 1.5e-3;
        k.bridge_depth = 2.38125e-3;
        k.slag_ahead_blown_out = true;
        k.exact_bridge_depth = true;
        k.front_at_slag_temperature = true;
        k.reach_at_face = true;
        k.edge_from_burn_depth = true;
        k.deposit_at_freezing_depth = true;
        k.reaction_reach = 0.75e-3;
        k.reaction_depth = 2.3e-3;
        k.melt_at_melting_point = true;
        k.top_face_melts = true;
        k.top_face_union = true;
        p
    }
}

/// One row of `summary.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSummary {
    /// Plate thickness, in.
    pub thickness_in: f64,
    /// The mode.
    pub mode: Mode,
    /// The paper's cut success ratio (fraction of the path cut through after cooling).
    pub success_ratio: f64,
    /// Mean speed over the cutting phase, m/s.
    pub mean_speed: f64,
    /// Duration of the cutting phase, s.
    pub cut_time: f64,
    /// When automatic conditioning declared the surface ready, s (session clock).
    pub preheat_detected: Option<f64>,
    /// Ground truth: when the surface under the torch first reached ignition, s.
    pub ignition_reached: Option<f64>,
    /// Mean width of the through kerf, m.
    pub kerf_width: f64,
    /// Fraction of the path re-sealed by frozen melt.
    pub sealed_ratio: f64,
    /// Why the session stopped.
    pub stop: String,
    /// Time from the start of cutting (the first control tick) until the commanded speed stays
    /// within ±[`SETTLE_BAND`] of its final mean (the mean over the last quarter of the
    /// control ticks), s; `None` when it leaves that band within the last quarter itself (it
    /// never settles, e.g. a relay).
    pub settle_time: Option<f64>,
    /// Std / mean of the commanded speed over the control ticks after `settle_time` (`None`
    /// when it never settles).
    pub speed_cv: Option<f64>,
    /// Fraction of the control ticks after `settle_time` whose commanded acceleration is at
    /// the limit, |a| ≥ a_max·(1 − 10⁻⁹) (`None` when it never settles).
    pub a_saturated: Option<f64>,
    /// Std / mean of the through-kerf width over the path's cut stations.
    pub kerf_width_cv: f64,
    /// As `speed_cv`, over the control ticks after the first [`STEADY_AFTER`] s of cutting
    /// (the issue's goal window; 0 when there are none).
    pub speed_cv_2s: f64,
    /// As `a_saturated`, over the control ticks after the first [`STEADY_AFTER`] s of cutting.
    pub a_saturated_2s: f64,
    /// As `kerf_width_cv`, over the cut stations past the position the torch had reached
    /// [`STEADY_AFTER`] s into cutting.
    pub kerf_width_cv_2s: f64,
    /// The run's burn rate `u_ox`, m/s: the kerf's nominal one drawn from the seed
    /// ([`SimRigParams::burn_spread`](crate::rig::SimRigParams::burn_spread)), so that a run
    /// at the fast edge can be told from its neighbours by the rate it drew.
    pub burn_speed: f64,
}

impl RunSummary {
    /// The row in the order of [`SUMMARY_HEADER`] (empty fields for absent values: a time that
    /// did not happen, a run that never settles).
    pub fn csv_row(&self) -> String {
        let opt = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v:.3}"));
        format!(
            "{},{},{:.3},{:.5},{:.3},{},{},{},{},{},{:.4},{:.4},{:.3},{:.4},{:.6},{:.3},{:.5}",
            self.thickness_in,
            self.mode.name(),
            self.success_ratio,
            self.mean_speed,
            self.cut_time,
            opt(self.preheat_detected),
            opt(self.ignition_reached),
            opt(self.settle_time),
            self.speed_cv.map_or(String::new(), |v| format!("{v:.4}")),
            opt(self.a_saturated),
            self.kerf_width_cv,
            self.speed_cv_2s,
            self.a_saturated_2s,
            self.kerf_width_cv_2s,
            self.kerf_width,
            self.sealed_ratio,
            self.burn_speed
        )
    }
}

/// A finished run: its summary, telemetry, cut and the backlit map of the plate.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// The summary row.
    pub summary: RunSummary,
    /// Every session tick.
    pub samples: Vec<Sample>,
    /// The cut along the path.
    pub outcome: CutOutcome,
    /// Columns cut through, row-major `ny × nx`.
    pub through: Vec<bool>,
    /// `(nx, ny)` of the plate grid.
    pub grid: (usize, usize),
    /// Path start and end on the plate, in grid columns.
    pub path_columns: (usize, usize),
    /// Melt that ran off the kerf walls, m³ (issue 14: the same on every grid when the
    /// runoff is physical).
    pub runoff_volume: f64,
    /// The same by the face it left through.
    pub runoff_faces: crate::kerf::RunoffFaces,
    /// The front's runoff by the depth it left from ([`crate::kerf::Kerf::front_runoff_by_depth`]).
    pub front_runoff: crate::kerf::FrontRunoff,
    /// Of it, melt that froze in the kerf and was not yet used by a seal, m³.
    pub frozen_volume: f64,
    /// The same by layer, from the top, m³ (where the runoff froze).
    pub frozen_by_layer: Vec<f64>,
    /// Steel the jet burnt, kg (with an oxygen supply, at most the supply allows).
    pub burnt_mass: f64,
    /// Of it, burnt outside the stream's clearing reach, kg
    /// ([`crate::kerf::Kerf::burnt_outside_reach`]).
    pub burnt_outside_reach: f64,
    /// Per station of the path, the frozen melt held against the skin that bridges the
    /// final kerf ([`crate::kerf::Kerf::bridges`]; a margin ≥ 1 seals at inspection).
    pub bridges: Vec<crate::kerf::Bridge>,
    /// Mean specific enthalpy of the cells when they burnt through, J/kg
    /// ([`crate::kerf::Kerf::burnt_through_enthalpy`]).
    pub burnt_through_enthalpy: f64,
    /// Heat the burning cells held above the slag's enthalpy and washed out, J
    /// ([`crate::kerf::Kerf::front_excess_heat`]).
    pub front_excess_heat: f64,
}

/// Runs one cut of the experiment (paper §7) on a fresh plate of `thickness_in` inches.
///
/// ```no_run
/// use oxycut_sim::experiment::{run_cut, ExperimentParams, Mode};
/// let run = run_cut(0.25, Mode::Controlled, &ExperimentParams::default())?;
/// println!("{}", run.summary.csv_row());
/// # Ok::<(), oxycut_sim::SimError>(())
/// ```
///
/// # Errors
/// [`SimError`] for invalid parameters.
pub fn run_cut(
    thickness_in: f64,
    mode: Mode,
    params: &ExperimentParams,
) -> Result<RunResult, SimError> {
    run_cut_with_progress(thickness_in, mode, params, &mut |_| {})
}

/// [`run_cut`], calling `on_progress` after every session tick with the fraction of the path
/// cut so far, in [0, 1] (0 during calibration and conditioning), for a progress bar. The
/// callback only watches: the run and its results are those of [`run_cut`].
///
/// # Errors
/// As [`run_cut`].
pub fn run_cut_with_progress(
    thickness_in: f64,
    mode: Mode,
    params: &ExperimentParams,
    on_progress: &mut dyn FnMut(f64),
) -> Result<RunResult, SimError> {
    run_with(
        thickness_in,
        mode,
        mode.constant_speed().map(OpenLoop::step),
        params,
        on_progress,
    )
}

/// A cut like [`run_cut`] whose control phase moves open loop (paper §7's constant-speed cuts,
/// at any speed or ramp): for measuring the plant, the pool's response to the speed (§6 B).
/// The summary's mode is [`Mode::Controlled`] only in name; the speed is `open_loop`'s.
///
/// # Errors
/// As [`run_cut`], and [`SimError::Session`] for an invalid `open_loop`.
pub fn run_cut_open_loop(
    thickness_in: f64,
    open_loop: OpenLoop,
    params: &ExperimentParams,
) -> Result<RunResult, SimError> {
    run_with(
        thickness_in,
        Mode::Controlled,
        Some(open_loop),
        params,
        &mut |_| {},
    )
}

fn run_with(
    thickness_in: f64,
    mode: Mode,
    open_loop: Option<OpenLoop>,
    params: &ExperimentParams,
    on_progress: &mut dyn FnMut(f64),
) -> Result<RunResult, SimError> {
    let (mut rig, session) = setup(thickness_in, params)?;
    let mut session = with_mode(session, mode, open_loop, params)?;
    let mut torch = rig.torch();
    let mut samples: Vec<Sample> = Vec::new();
    let reason = session.run(
        &mut rig,
        &mut torch,
        &mut ProgressSink {
            samples: &mut samples,
            path_length: params.path_length,
            on_progress,
        },
    );
    finish(thickness_in, mode, params, rig, &session, samples, &reason)
}

/// A plate of `thickness_in` inches calibrated and preheated by [`preheat`]: the shared part of
/// its runs, which [`Preheated::run`] continues in any mode.
///
/// Until the first control tick the modes do not differ (the constant speeds and the settled
/// law only act on control; before it the torch stands still, oxygen off), so a run continued
/// from here is bit for bit the run [`run_cut`] makes: the same telemetry, cut and summary.
/// `Send + Sync`: the modes can continue from one preheat on several threads.
#[derive(Debug, Clone)]
pub struct Preheated {
    thickness_in: f64,
    params: ExperimentParams,
    rig: SimRig,
    session: CuttingSession,
    samples: Vec<Sample>,
    stopped: Option<StopReason>,
}

/// Calibrates and preheats a fresh plate of `thickness_in` inches as every run of the experiment
/// does (the session of `params.session`, run until conditioning ends:
/// [`CuttingSession::run_until`]`(`[`Phase::Control`]`)`), for [`Preheated::run`] to continue
/// in each mode: one preheat for the plate's runs instead of one per run.
///
/// ```no_run
/// use oxycut_sim::experiment::{preheat, ExperimentParams, Mode};
/// let plate = preheat(0.5, &ExperimentParams::default())?;
/// let slow = plate.run(Mode::Slow, &mut |_| {})?;
/// let controlled = plate.run(Mode::Controlled, &mut |_| {})?;
/// println!("{}\n{}", slow.summary.csv_row(), controlled.summary.csv_row());
/// # Ok::<(), oxycut_sim::SimError>(())
/// ```
///
/// # Errors
/// As [`run_cut`]. A session that stops before control (a preheat timeout, the simulated
/// time's end) is no error: every run continued from it reports that stop.
pub fn preheat(thickness_in: f64, params: &ExperimentParams) -> Result<Preheated, SimError> {
    let (mut rig, mut session) = setup(thickness_in, params)?;
    let mut torch = rig.torch();
    let mut samples: Vec<Sample> = Vec::new();
    let stopped = session.run_until(Phase::Control, &mut rig, &mut torch, &mut samples);
    Ok(Preheated {
        thickness_in,
        params: *params,
        rig,
        session,
        samples,
        stopped,
    })
}

impl Preheated {
    /// The plate's thickness, in.
    pub fn thickness_in(&self) -> f64 {
        self.thickness_in
    }

    /// The telemetry so far (calibration and conditioning; the first samples of every run
    /// continued from here).
    pub fn samples(&self) -> &[Sample] {
        &self.samples
    }

    /// Simulated time reached, s: the last conditioning frame's timestamp.
    pub fn time(&self) -> f64 {
        self.rig.time()
    }

    /// Why the session stopped before control, if it did (then every run reports it).
    pub fn stop_reason(&self) -> Option<&StopReason> {
        self.stopped.as_ref()
    }

    /// Continues a copy of the preheated plate in `mode`: the run [`run_cut_with_progress`]
    /// makes with the same thickness and parameters, bit for bit. `on_progress` sees only the
    /// ticks from here on (the preheat's were at 0).
    ///
    /// # Errors
    /// As [`run_cut`].
    pub fn run(&self, mode: Mode, on_progress: &mut dyn FnMut(f64)) -> Result<RunResult, SimError> {
        self.continue_with(mode, mode.constant_speed().map(OpenLoop::step), on_progress)
    }

    /// As [`run`](Self::run), with the control phase open loop: the run [`run_cut_open_loop`]
    /// makes.
    ///
    /// # Errors
    /// As [`run_cut_open_loop`].
    pub fn run_open_loop(&self, open_loop: OpenLoop) -> Result<RunResult, SimError> {
        self.continue_with(Mode::Controlled, Some(open_loop), &mut |_| {})
    }

    fn continue_with(
        &self,
        mode: Mode,
        open_loop: Option<OpenLoop>,
        on_progress: &mut dyn FnMut(f64),
    ) -> Result<RunResult, SimError> {
        let params = &self.params;
        let mut rig = self.rig.clone();
        let mut samples = self.samples.clone();
        let (session, reason) = match &self.stopped {
            // The mode never came into play; its open loop is still checked, as run_cut does.
            Some(reason) => {
                if let Some(o) = open_loop {
                    o.validate().map_err(|e| SimError::Session(e.to_string()))?;
                }
                (self.session.clone(), reason.clone())
            }
            None => {
                let mut session = with_mode(self.session.clone(), mode, open_loop, params)?;
                let mut torch = rig.torch();
                let reason = session.run(
                    &mut rig,
                    &mut torch,
                    &mut ProgressSink {
                        samples: &mut samples,
                        path_length: params.path_length,
                        on_progress,
                    },
                );
                (session, reason)
            }
        };
        finish(
            self.thickness_in,
            mode,
            params,
            rig,
            &session,
            samples,
            &reason,
        )
    }
}

/// Runs `modes` on one plate of `thickness_in` inches from one shared [`preheat`], one after
/// the other: the results of [`run_cut`] for each mode, in `modes`' order, for the cost of one
/// calibration and conditioning instead of one per mode.
///
/// ```no_run
/// use oxycut_sim::experiment::{run_plate_modes, ExperimentParams, Mode};
/// for run in run_plate_modes(0.375, &Mode::ALL, &ExperimentParams::default())? {
///     println!("{}", run.summary.csv_row());
/// }
/// # Ok::<(), oxycut_sim::SimError>(())
/// ```
///
/// # Errors
/// As [`run_cut`].
pub fn run_plate_modes(
    thickness_in: f64,
    modes: &[Mode],
    params: &ExperimentParams,
) -> Result<Vec<RunResult>, SimError> {
    let plate = preheat(thickness_in, params)?;
    modes
        .iter()
        .map(|&mode| plate.run(mode, &mut |_| {}))
        .collect()
}

/// A fresh rig with the plate of `thickness_in` inches and the session of `params.session` on
/// the path, before any frame.
fn setup(
    thickness_in: f64,
    params: &ExperimentParams,
) -> Result<(SimRig, CuttingSession), SimError> {
    let rig_params = SimRigParams {
        plate: PlateParams {
            thickness: crate::positive("thickness_in", thickness_in)? * 0.0254,
            length: params.path_length + 2.0 * params.margin,
            width: params.width,
            ..params.rig.plate
        },
        path_start: params.margin,
        path_length: params.path_length,
        approach_frames: params.session.calibration.frames as u64,
        ..params.rig
    };
    let rig = SimRig::new(rig_params)?;
    let path = CutPath::straight(Point3::origin(), Point3::new(params.path_length, 0.0, 0.0))
        .map_err(|e| SimError::Session(e.to_string()))?;
    let session =
        CuttingSession::new(params.session, path).map_err(|e| SimError::Session(e.to_string()))?;
    Ok((rig, session))
}

/// `session` (not yet cutting) in `mode`: the settled law for [`Mode::Settled`], then
/// `open_loop` replacing the controller's output.
fn with_mode(
    session: CuttingSession,
    mode: Mode,
    open_loop: Option<OpenLoop>,
    params: &ExperimentParams,
) -> Result<CuttingSession, SimError> {
    let session_error = |e: oxycut::session::SessionError| SimError::Session(e.to_string());
    let mut session = session;
    if mode == Mode::Settled {
        session = session
            .with_control(ControlParams {
                law: ControlLaw::Settled,
                ..params.session.control
            })
            .map_err(session_error)?;
    }
    if let Some(o) = open_loop {
        session = session.with_open_loop(o).map_err(session_error)?;
    }
    Ok(session)
}

/// The run's result from its telemetry, after the plate has cooled ([`SimRig::finish`]).
fn finish(
    thickness_in: f64,
    mode: Mode,
    params: &ExperimentParams,
    mut rig: SimRig,
    session: &CuttingSession,
    samples: Vec<Sample>,
    reason: &StopReason,
) -> Result<RunResult, SimError> {
    let control: Vec<&Sample> = samples
        .iter()
        .filter(|s| s.phase == Phase::Control)
        .collect();
    let preheat_detected = samples
        .iter()
        .rev()
        .find(|s| s.phase == Phase::Conditioning)
        .filter(|_| !control.is_empty())
        .map(|s| s.t);
    let end = samples.last().map_or(0.0, |s| s.t);
    let cut_time = preheat_detected.map_or(0.0, |t0| end - t0);
    let mean_speed = if cut_time > 0.0 {
        session.position() / cut_time
    } else {
        0.0
    };
    let a_max = params.session.control.a_max;
    let steady = steadiness(&control, a_max);
    let outcome = rig.finish()?;
    let bridges = rig.bridges();
    // The path runs along +x from `margin`; stations past the arc length reached 2 s in.
    let kerf_width_cv_2s = CutOutcome {
        stations: outcome
            .stations
            .iter()
            .filter(|st| st.x - params.margin >= steady.position_2s)
            .copied()
            .collect(),
    }
    .width_cv();
    let (nx, ny, _) = rig.plate().dims();
    let h = rig.plate().params().cell;
    let path_columns = (
        (params.margin / h) as usize,
        ((params.margin + params.path_length) / h) as usize,
    );
    let stop = match reason {
        StopReason::PathComplete => "path complete".to_string(),
        StopReason::Requested => "requested".to_string(),
        StopReason::Fault(f) => format!("aborted: {f}"),
    };
    Ok(RunResult {
        summary: RunSummary {
            thickness_in,
            mode,
            success_ratio: outcome.success_ratio(),
            mean_speed,
            cut_time,
            preheat_detected,
            ignition_reached: rig.ignition_time(),
            kerf_width: outcome.mean_width(),
            sealed_ratio: outcome.sealed_ratio(),
            stop,
            settle_time: steady.settle_time,
            speed_cv: steady.after_settling.map(|w| w.speed_cv),
            a_saturated: steady.after_settling.map(|w| w.a_saturated),
            kerf_width_cv: outcome.width_cv(),
            speed_cv_2s: steady.after_2s.speed_cv,
            a_saturated_2s: steady.after_2s.a_saturated,
            kerf_width_cv_2s,
            burn_speed: rig.kerf().params().burn_speed,
        },
        samples,
        through: rig.through_map(),
        outcome,
        grid: (nx, ny),
        path_columns,
        runoff_volume: rig.kerf().runoff_volume(),
        runoff_faces: rig.kerf().runoff_faces(),
        front_runoff: rig.kerf().front_runoff_by_depth().clone(),
        frozen_volume: rig.kerf().frozen_volume(),
        frozen_by_layer: rig.kerf().frozen_by_layer(),
        burnt_mass: rig.kerf().burnt_mass(),
        burnt_outside_reach: rig.kerf().burnt_outside_reach(),
        bridges,
        burnt_through_enthalpy: rig.kerf().burnt_through_enthalpy(),
        front_excess_heat: rig.kerf().front_excess_heat(),
    })
}

/// Speed steadiness over a window of control ticks (issue 15).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Window {
    /// Std / mean of the commanded speed (0 for no ticks or a zero mean).
    speed_cv: f64,
    /// Fraction of the ticks with |a| at the limit (0 for no ticks).
    a_saturated: f64,
}

/// The steadiness measures of [`RunSummary`], from the control phase's telemetry.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Steadiness {
    settle_time: Option<f64>,
    after_settling: Option<Window>,
    after_2s: Window,
    /// Arc length reached [`STEADY_AFTER`] s into cutting, m.
    position_2s: f64,
}

fn window(ticks: &[&Sample], a_max: f64) -> Window {
    let n = ticks.len().max(1) as f64;
    let mean = ticks.iter().map(|s| s.velocity).sum::<f64>() / n;
    let var = ticks
        .iter()
        .map(|s| (s.velocity - mean).powi(2))
        .sum::<f64>()
        / n;
    let saturated = ticks
        .iter()
        .filter(|s| {
            s.acceleration
                .is_some_and(|a| a.abs() >= a_max * (1.0 - 1e-9))
        })
        .count() as f64
        / n;
    Window {
        speed_cv: if mean > 0.0 { var.sqrt() / mean } else { 0.0 },
        a_saturated: saturated,
    }
}

/// Settling time and the windows after it and after [`STEADY_AFTER`] (see [`RunSummary`]).
fn steadiness(control: &[&Sample], a_max: f64) -> Steadiness {
    let Some(t0) = control.first().map(|s| s.t) else {
        return Steadiness {
            settle_time: None,
            after_settling: None,
            after_2s: window(&[], a_max),
            position_2s: 0.0,
        };
    };
    // The last quarter: on a 60 mm path at 1 cm/s (6 s) the approach can take half the cut.
    let tail_start = control.len() - control.len() / 4;
    let tail = control.get(tail_start..).unwrap_or_default();
    let final_mean = tail.iter().map(|s| s.velocity).sum::<f64>() / tail.len().max(1) as f64;
    let outside = |s: &Sample| (s.velocity - final_mean).abs() > SETTLE_BAND * final_mean;
    // Index of the first tick after the last one outside the band.
    let settled_from = control
        .iter()
        .rposition(|s| outside(s))
        .map_or(0, |j| j + 1);
    let (settle_time, after_settling) = if settled_from > tail_start {
        (None, None)
    } else {
        let t = control.get(settled_from).map_or(0.0, |s| s.t - t0);
        let rest = control.get(settled_from..).unwrap_or_default();
        (Some(t), Some(window(rest, a_max)))
    };
    let late: Vec<&Sample> = control
        .iter()
        .copied()
        .filter(|s| s.t - t0 >= STEADY_AFTER)
        .collect();
    let position_2s = late.first().or(control.last()).map_or(0.0, |s| s.position);
    Steadiness {
        settle_time,
        after_settling,
        after_2s: window(&late, a_max),
        position_2s,
    }
}

/// Records the samples and reports the position along the path.
struct ProgressSink<'a, 'f> {
    samples: &'a mut Vec<Sample>,
    path_length: f64,
    on_progress: &'f mut dyn FnMut(f64),
}

impl TelemetrySink for ProgressSink<'_, '_> {
    fn record(&mut self, sample: &Sample) -> Result<(), TelemetryError> {
        self.samples.record(sample)?;
        let fraction = sample.position / self.path_length;
        (self.on_progress)(if fraction.is_finite() {
            fraction.clamp(0.0, 1.0)
        } else {
            0.0
        });
        Ok(())
    }

    fn flush(&mut self) -> Result<(), TelemetryError> {
        self.samples.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tick(t: f64, velocity: f64, acceleration: f64) -> Sample {
        Sample {
            t,
            phase: Phase::Control,
            position: 0.01 * t,
            velocity,
            acceleration: Some(acceleration),
            convexity: None,
            intensity: None,
            state: None,
            raw_intensity: None,
            pool: None,
            convexity_ref: 0.95,
            intensity_ref: 0.25,
            state_ref: 0.6,
            measured_position: None,
        }
    }

    #[test]
    fn a_ramp_then_a_hold_settles_where_the_ramp_enters_the_band() {
        // 0.1 s ticks: ramp at 0.008 m/s² to 0.01 m/s (1.25 s), then hold with ±1 % wobble.
        let samples: Vec<Sample> = (0..100)
            .map(|j| {
                let t = 0.1 * j as f64;
                if t < 1.25 {
                    tick(t, 0.008 * t, 0.008)
                } else {
                    let w = if j % 2 == 0 { 1e-4 } else { -1e-4 };
                    tick(t, 0.01 + w, 0.0)
                }
            })
            .collect();
        let control: Vec<&Sample> = samples.iter().collect();
        let s = steadiness(&control, 0.008);
        // The first tick within ±10 % of 0.01 m/s (the last quarter's mean) is the ramp's at
        // 0.008·t ≥ 0.009: t = 1.2 s.
        assert_eq!(s.settle_time.map(|t| (t * 10.0).round()), Some(12.0));
        let after = s.after_settling.unwrap_or(Window {
            speed_cv: f64::NAN,
            a_saturated: f64::NAN,
        });
        // One saturated tick (t = 1.2 s) among the 88 after settling.
        assert!((after.a_saturated - 1.0 / 88.0).abs() < 1e-12, "{after:?}");
        assert!(after.speed_cv < 0.02, "{after:?}");
        // After 2 s: the hold only, std 1e-4 on a mean of 0.01.
        assert_eq!(s.after_2s.a_saturated, 0.0);
        assert!(
            (s.after_2s.speed_cv - 0.01).abs() < 1e-3,
            "{:?}",
            s.after_2s
        );
        assert!((s.position_2s - 0.02).abs() < 1e-12);
    }

    #[test]
    fn a_relay_never_settles() {
        // ±a_max between 0.004 and 0.016 m/s to the end: always outside ±10 % of 0.01.
        let samples: Vec<Sample> = (0..200)
            .map(|j| {
                let t = 0.05 * j as f64;
                let phase = (t % 3.0) / 1.5;
                let (v, a) = if phase < 1.0 {
                    (0.004 + 0.012 * phase, 0.008)
                } else {
                    (0.016 - 0.012 * (phase - 1.0), -0.008)
                };
                tick(t, v, a)
            })
            .collect();
        let control: Vec<&Sample> = samples.iter().collect();
        let s = steadiness(&control, 0.008);
        assert_eq!((s.settle_time, s.after_settling), (None, None));
        assert_eq!(s.after_2s.a_saturated, 1.0);
        assert!(s.after_2s.speed_cv > 0.3, "{:?}", s.after_2s);
        // And no ticks at all: nothing settles, empty windows are zeros.
        let none = steadiness(&[], 0.008);
        assert_eq!(none.settle_time, None);
        assert_eq!(none.after_2s.speed_cv, 0.0);
    }
}

//! The cutting session (paper §4 task sequence, §7 workflow): **Calibration** → **Conditioning**
//! → **Control** → **Finished** or **Aborted**, with a safety supervisor in every tick.
//!
//! Two ways in:
//! - [`CuttingSession::tick`]: the pure core. Give it each frame; it returns the [`Output`] to
//!   apply (oxygen on/off, motion command) and the telemetry [`Sample`]. No I/O, no clock: a
//!   robot framework calls it from its own loop and applies the output to its hardware, and
//!   reports what it could not apply with [`CuttingSession::actuator_fault`].
//! - [`CuttingSession::run`]: a blocking loop that drives a [`Camera`] and a [`Torch`] and
//!   streams telemetry, until the path's end, a stop, or a fault. [`CuttingSession::run_until`]
//!   pauses it when a phase begins (a simulator forks one preheat into several cuts there).
//!
//! # Supervisor
//! On any of these faults the same tick's output disengages the oxygen and commands speed 0,
//! and the session stays [`Phase::Aborted`] with the [`Fault`] as its reason: camera error or end
//! of stream, no frame within the timeout ([`CuttingSession::watchdog`]), a timestamp that is
//! not finite or does not increase, a frame interval above the maximum, a frame size change,
//! an actuator or telemetry error, calibration failure, the pool lost during control (no pool
//! or `s` below a floor) for longer than a grace time, preheat or conditioning timeout, a
//! following error (the measured progress more than a bound away from the commanded one), any
//! non-finite value.
//!
//! # Measured position
//! A torch that measures its tip ([`Torch::measured_position`]), or a host loop through
//! [`CuttingSession::report_position`], gives the session the **measured** progress: the
//! reported point projected on the path. The session then ends the path when the measured arc
//! length reaches its end, commands [`MotionCommand::point`] from it, and records it
//! ([`Sample::measured_position`]); the commanded progress (the integral of the commanded speed,
//! [`Sample::position`]) is still what the following-error check compares it with.
//! A deficient but present pool is not a fault: the controller slows down.

pub use crate::phase::Phase;

use nalgebra::Point3;

use crate::{
    conditioning::{PreheatError, PreheatMonitor, PreheatParams, PreheatStatus},
    control::{ControlError, ControlParams, SpeedController},
    hardware::{Camera, Error as _, ErrorKind, Frame, Torch},
    path::{CutPath, MotionCommand},
    telemetry::{Sample, TelemetrySink},
    validate::{non_negative, positive, unit_interval, InvalidParameter},
    vision::{
        CalibrationError, CalibrationParams, Calibrator, FrameAnalyzer, PoolFeatures, VisionError,
        VisionParams,
    },
};

/// How conditioning ends (paper §4, task 2).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Conditioning {
    /// When the operator triggers control (the paper's experiments): with
    /// [`CuttingSession::trigger_control`] between ticks, or from another thread while
    /// [`CuttingSession::run`] holds the session, through a [`ControlTrigger`]. The session
    /// aborts with [`Fault::ConditioningTimeout`] when no trigger came within `timeout`.
    External {
        /// Longest conditioning before the session aborts, s (finite and > 0; 60 in
        /// [`Conditioning::external`]).
        timeout: f64,
    },
    /// After this many conditioning frames; control starts on the next frame.
    Frames(usize),
    /// When the [`PreheatMonitor`] declares the surface ready; control starts on the next frame.
    Automatic(PreheatParams),
}

impl Conditioning {
    /// [`Conditioning::External`] with the default 60 s timeout (the preheat timeout of
    /// [`PreheatParams::default`]).
    pub fn external() -> Self {
        Conditioning::External {
            timeout: PreheatParams::default().timeout,
        }
    }
}

/// The operator's "start cutting" button for a session that [`CuttingSession::run`] holds
/// (paper §7: conditioning ends "by manual inspection"). Cheap to clone; `Send + Sync`, so a UI
/// or teleoperation thread can [`fire`](Self::fire) it.
///
/// A trigger counts only while the session is conditioning: one fired before conditioning
/// began is forgotten when it begins, so a press during calibration never skips the preheat.
/// It works in every conditioning mode (an operator may end an automatic preheat early).
#[derive(Debug, Clone, Default)]
pub struct ControlTrigger(std::sync::Arc<std::sync::atomic::AtomicBool>);

impl ControlTrigger {
    /// Asks the session to start control on its next frame.
    pub fn fire(&self) {
        self.0.store(true, std::sync::atomic::Ordering::SeqCst);
    }

    /// Whether a trigger is pending, clearing it.
    fn take(&self) -> bool {
        self.0.swap(false, std::sync::atomic::Ordering::SeqCst)
    }
}

/// The operator's stop button for a session that [`CuttingSession::run`] holds (Ctrl-C in
/// `oxycut run`): cheap to clone, `Send + Sync`. `run` checks it before each frame and stops
/// as [`CuttingSession::request_stop`] does — oxygen off, [`Torch::stop`], telemetry flushed,
/// [`StopReason::Requested`].
#[derive(Debug, Clone, Default)]
pub struct StopHandle(std::sync::Arc<std::sync::atomic::AtomicBool>);

impl StopHandle {
    /// Asks the session to stop before its next frame.
    pub fn request(&self) {
        self.0.store(true, std::sync::atomic::Ordering::SeqCst);
    }

    /// Whether a stop was requested.
    pub fn is_requested(&self) -> bool {
        self.0.load(std::sync::atomic::Ordering::SeqCst)
    }
}

/// Limits the supervisor enforces.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct SupervisorParams {
    /// Longest wait for a frame, s (default 0.5): [`CuttingSession::watchdog`] aborts after it.
    /// Finite and > 0.
    pub frame_timeout: f64,
    /// Longest wait for the **first** frame, s, counted from the first
    /// [`CuttingSession::watchdog`] call (default 5: cameras take a few seconds to start
    /// streaming). The watchdog aborts with [`Fault::FirstFrameTimeout`] after it: a camera that
    /// never delivers is a fault too. Finite and > 0.
    pub first_frame_timeout: f64,
    /// Largest interval between consecutive frames, s (default 0.25). Finite and > 0.
    pub max_dt: f64,
    /// How long the pool may be lost during control before aborting, s (default 1). Finite and
    /// > 0.
    pub pool_lost_grace: f64,
    /// During control a state below this counts as a lost pool (default 0.2, far below the
    /// paper's operating range around `s* = 0.6`). In [0, 1].
    pub min_state: f64,
    /// Largest following error during control, m (default 0.005): when the measured arc
    /// length differs from the commanded one by more, the session aborts with
    /// [`Fault::FollowingError`] (CNC practice: a stalled, blocked or lagging axis). Only
    /// checked when a measured position is reported. Finite and > 0; the default leaves room for
    /// a streamed axis' lag of a few ticks at the paper's 2 cm/s.
    pub max_following_error: f64,
}

impl SupervisorParams {
    /// Checks the ranges documented on each field.
    ///
    /// # Errors
    /// [`SessionError::Supervisor`] naming the field.
    pub fn validate(&self) -> Result<(), SessionError> {
        let supervisor = |e: InvalidParameter| SessionError::Supervisor {
            field: e.field,
            value: e.value,
            reason: e.reason,
        };
        positive("frame_timeout", self.frame_timeout).map_err(supervisor)?;
        positive("first_frame_timeout", self.first_frame_timeout).map_err(supervisor)?;
        positive("max_dt", self.max_dt).map_err(supervisor)?;
        positive("pool_lost_grace", self.pool_lost_grace).map_err(supervisor)?;
        unit_interval("min_state", self.min_state).map_err(supervisor)?;
        positive("max_following_error", self.max_following_error).map_err(supervisor)?;
        Ok(())
    }
}

impl Default for SupervisorParams {
    fn default() -> Self {
        Self {
            frame_timeout: 0.5,
            first_frame_timeout: 5.0,
            max_dt: 0.25,
            pool_lost_grace: 1.0,
            min_state: 0.2,
            max_following_error: 0.005,
        }
    }
}

/// Everything a session needs besides the path.
///
/// `Default` is the paper's vision, calibration and controller values (§7), the supervisor's
/// default limits ([`SupervisorParams::default`]) and **automatic** conditioning
/// ([`Conditioning::Automatic`] with [`PreheatParams::default`]). The paper ended conditioning
/// by hand (§7, "by manual inspection"); the default is automatic so that a session run
/// unattended (the simulator, a replay) starts cutting on its own once the surface is ready, and
/// still aborts if it never is. For the paper's manual trigger use [`Conditioning::external`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SessionParams {
    /// Vision feedback (§5).
    pub vision: VisionParams,
    /// Calibration frames and tolerance (§4).
    pub calibration: CalibrationParams,
    /// Speed controller (§6).
    pub control: ControlParams,
    /// How conditioning ends (§4).
    pub conditioning: Conditioning,
    /// Safety limits.
    pub supervisor: SupervisorParams,
}

impl Default for SessionParams {
    fn default() -> Self {
        Self {
            vision: VisionParams::default(),
            calibration: CalibrationParams::default(),
            control: ControlParams::default(),
            conditioning: Conditioning::Automatic(PreheatParams::default()),
            supervisor: SupervisorParams::default(),
        }
    }
}

/// The open-loop test mode (paper §7's constant-speed comparison cuts): during control the torch
/// moves at a fixed `speed` instead of the controller's output, within **this mode's own
/// limits**, not the controller's `v_max` and `a_max` (the paper's "fast" cut, 3.2 cm/s, is above
/// its controller's `v_max` of 2 cm/s). Set with [`CuttingSession::with_open_loop`] or
/// [`CuttingSession::with_constant_speed`].
///
/// The commanded speed is 0 before control; at control start it either **steps** to `speed`
/// (`ramp: None`, the paper's cuts and [`OpenLoop::step`]) or **ramps** up to it at `ramp` m/s²;
/// it stays in [0, `speed`] ⊂ [0, `max_speed`], and drops to 0 (a step) when the session stops.
/// Telemetry records what was commanded: no acceleration (`None`) for a step; for a ramp, the
/// ramp's acceleration on every tick whose speed it raised (also the tick that reaches `speed`,
/// as the controller reports its law's value when the speed clamps) and 0 once at speed.
///
/// ```
/// use oxycut::session::OpenLoop;
/// let fast = OpenLoop::step(0.032); // the paper's "fast" cut, 3.2 cm/s
/// assert_eq!(fast.max_speed, 0.05);
/// assert!(fast.validate().is_ok());
/// let gentle = OpenLoop { ramp: Some(0.01), ..fast };
/// assert!(gentle.validate().is_ok());
/// assert!(OpenLoop::step(0.06).validate().is_err()); // above 5 cm/s
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct OpenLoop {
    /// The control-phase speed, m/s. Finite, in [0, `max_speed`].
    pub speed: f64,
    /// This mode's speed limit, m/s: a check against a mistyped `speed` (a unit slip turns
    /// 3.2 cm/s into 3.2 m/s). Finite and > 0; [`OpenLoop::DEFAULT_MAX_SPEED`] (5 cm/s, above
    /// the paper's fastest cut) in [`OpenLoop::step`].
    pub max_speed: f64,
    /// The acceleration from 0 to `speed` at control start, m/s² (finite and > 0), or `None`
    /// for a step (the paper's cuts).
    pub ramp: Option<f64>,
}

impl OpenLoop {
    /// The default [`max_speed`](Self::max_speed), m/s: 5 cm/s, comfortably above the paper's
    /// fastest constant cut (3.2 cm/s).
    pub const DEFAULT_MAX_SPEED: f64 = 0.05;

    /// A step to `speed` (m/s) at control start, limited to
    /// [`DEFAULT_MAX_SPEED`](Self::DEFAULT_MAX_SPEED) (not validated here: see
    /// [`validate`](Self::validate)).
    pub fn step(speed: f64) -> Self {
        Self {
            speed,
            max_speed: Self::DEFAULT_MAX_SPEED,
            ramp: None,
        }
    }

    /// Checks the ranges documented on each field.
    ///
    /// # Errors
    /// [`SessionError::OpenLoop`] naming the field: `open_loop.max_speed`, `open_loop.speed`
    /// (also when above `max_speed`) or `open_loop.ramp`.
    pub fn validate(&self) -> Result<(), SessionError> {
        let open_loop = |e: InvalidParameter| SessionError::OpenLoop {
            field: e.field,
            value: e.value,
            reason: e.reason,
        };
        positive("open_loop.max_speed", self.max_speed).map_err(open_loop)?;
        non_negative("open_loop.speed", self.speed).map_err(open_loop)?;
        if self.speed > self.max_speed {
            return Err(SessionError::OpenLoop {
                field: "open_loop.speed",
                value: self.speed,
                reason: "must be <= open_loop.max_speed",
            });
        }
        if let Some(ramp) = self.ramp {
            positive("open_loop.ramp", ramp).map_err(open_loop)?;
        }
        Ok(())
    }
}

/// Invalid session parameters, or parameters given too late ([`SessionError::CuttingStarted`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SessionError {
    /// Vision parameters.
    #[error(transparent)]
    Vision(#[from] VisionError),
    /// Calibration parameters.
    #[error(transparent)]
    Calibration(#[from] CalibrationError),
    /// Controller parameters.
    #[error(transparent)]
    Control(#[from] ControlError),
    /// Preheat parameters.
    #[error(transparent)]
    Preheat(#[from] PreheatError),
    /// Open-loop test mode parameters ([`OpenLoop`]).
    #[error("invalid open-loop parameter `{field}` = {value}: {reason}")]
    OpenLoop {
        /// `open_loop.speed`, `open_loop.max_speed` or `open_loop.ramp`.
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// The rule it breaks.
        reason: &'static str,
    },
    /// Supervisor parameters.
    #[error("invalid supervisor parameter `{field}` = {value}: {reason}")]
    Supervisor {
        /// The field of [`SupervisorParams`].
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// The rule it breaks.
        reason: &'static str,
    },
    /// [`CuttingSession::with_control`], [`CuttingSession::set_control`] or
    /// [`CuttingSession::with_open_loop`] on a session that has processed a control tick (the
    /// speed source in use is not replaced mid-cut) or has stopped (in any phase: there is
    /// nothing left to control).
    #[error("the speed source cannot be replaced once cutting has begun or the session stopped")]
    CuttingStarted,
}

/// Why the supervisor stopped the cut.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Fault {
    /// The camera returned an error.
    #[error("camera error ({kind:?}): {message}")]
    Camera {
        /// Its kind.
        kind: ErrorKind,
        /// Its description.
        message: String,
    },
    /// No frame at all within [`SupervisorParams::first_frame_timeout`] of the first
    /// [`CuttingSession::watchdog`] call: the camera never delivered.
    #[error("no first frame {waited:.3} s after the watchdog started (timeout {timeout} s)")]
    FirstFrameTimeout {
        /// Time since the first watchdog call, s.
        waited: f64,
        /// The timeout, s.
        timeout: f64,
    },
    /// The camera stream ended before the path did.
    #[error("camera stream ended")]
    EndOfStream,
    /// No frame arrived within [`SupervisorParams::frame_timeout`].
    #[error("no frame for {waited:.3} s (timeout {timeout} s)")]
    FrameTimeout {
        /// Time since the last frame, s.
        waited: f64,
        /// The timeout, s.
        timeout: f64,
    },
    /// A frame's timestamp did not increase.
    #[error("frame timestamp {t} does not follow {previous}")]
    TimestampNotIncreasing {
        /// The previous frame's timestamp, s.
        previous: f64,
        /// This frame's timestamp, s.
        t: f64,
    },
    /// The interval between frames exceeded [`SupervisorParams::max_dt`].
    #[error("frame interval {dt:.4} s exceeds {max} s")]
    FrameIntervalTooLong {
        /// The interval, s.
        dt: f64,
        /// The limit, s.
        max: f64,
    },
    /// The frame size changed.
    #[error("frame size changed from {expected:?} to {got:?}")]
    FrameSizeChanged {
        /// The first frame's size.
        expected: (u32, u32),
        /// This frame's size.
        got: (u32, u32),
    },
    /// The pixel format changed (a camera that renegotiated its format mid-cut).
    #[error("pixel format changed from {expected} to {got}")]
    PixelFormatChanged {
        /// The first frame's format.
        expected: crate::frame::PixelFormat,
        /// This frame's format.
        got: crate::frame::PixelFormat,
    },
    /// The torch reported an error.
    #[error("actuator error ({kind:?}): {message}")]
    Actuator {
        /// Its kind.
        kind: ErrorKind,
        /// Its description.
        message: String,
    },
    /// Telemetry could not be recorded or flushed while the session was running: it aborted.
    #[error("telemetry: {0}")]
    Telemetry(String),
    /// Telemetry could not be recorded or flushed **after** the session had stopped, for the
    /// reason `after` (e.g. the path completed, and then the final flush failed). The torch had
    /// already been stopped; only the record of the cut is incomplete. See
    /// [`CuttingSession::run`].
    #[error("telemetry lost after the session stopped ({after:?}): {message}")]
    TelemetryLost {
        /// Why the session had stopped.
        after: Box<StopReason>,
        /// The telemetry error.
        message: String,
    },
    /// Calibration failed.
    #[error("calibration failed: {0}")]
    Calibration(CalibrationError),
    /// The pool was lost during control for longer than the grace time.
    #[error("pool lost for {duration:.3} s during control (grace {grace} s)")]
    PoolLost {
        /// How long it was lost, s.
        duration: f64,
        /// The grace time, s.
        grace: f64,
    },
    /// Automatic conditioning timed out.
    #[error("surface not ready after the preheat timeout of {timeout} s")]
    PreheatTimeout {
        /// The timeout, s.
        timeout: f64,
    },
    /// External conditioning: no trigger within the timeout.
    #[error("no control trigger within the conditioning timeout of {timeout} s")]
    ConditioningTimeout {
        /// The timeout, s.
        timeout: f64,
    },
    /// The measured progress along the path differed from the commanded progress by more than
    /// [`SupervisorParams::max_following_error`].
    #[error(
        "following error: measured {measured:.6} m, commanded {commanded:.6} m along the path \
         (bound {bound} m)"
    )]
    FollowingError {
        /// Commanded arc length, m.
        commanded: f64,
        /// Measured arc length, m.
        measured: f64,
        /// The bound, m.
        bound: f64,
    },
    /// A value that must be finite was not.
    #[error("non-finite {what}")]
    NonFinite {
        /// Which value.
        what: &'static str,
    },
}

/// Why a session ended.
#[derive(Debug, Clone, PartialEq)]
pub enum StopReason {
    /// The torch reached the end of the path.
    PathComplete,
    /// [`CuttingSession::request_stop`] was called.
    Requested,
    /// The supervisor aborted ([`Phase::Aborted`]), or telemetry was lost after the session
    /// had stopped ([`Fault::TelemetryLost`], which keeps the original reason; the phase is
    /// unchanged).
    Fault(Fault),
}

/// What to do after one tick.
#[derive(Debug, Clone, PartialEq)]
pub struct Output {
    /// The phase after this tick.
    pub phase: Phase,
    /// Whether the cutting oxygen must be engaged.
    pub oxygen: bool,
    /// The motion to command (speed 0 outside control).
    pub command: MotionCommand,
    /// What this tick measured and commanded.
    pub sample: Sample,
}

/// One cut along one path (paper §4, §7).
#[derive(Debug, Clone)]
pub struct CuttingSession {
    params: SessionParams,
    path: CutPath,
    phase: Phase,
    stop_reason: Option<StopReason>,
    calibrator: Calibrator,
    analyzer: Option<FrameAnalyzer>,
    features: PoolFeatures,
    preheat: Option<PreheatMonitor>,
    controller: SpeedController,
    conditioning_frames: usize,
    frame_size: Option<(u32, u32)>,
    frame_format: Option<crate::frame::PixelFormat>,
    last_t: Option<f64>,
    position: f64,
    /// Measured arc length, m, once a position has been reported.
    measured: Option<f64>,
    /// A reported position not yet taken into account (by the next tick).
    reported: Option<Point3<f64>>,
    pool_lost_since: Option<f64>,
    /// The controller's latest commanded acceleration, m/s² (`None` before the first control tick).
    acceleration: Option<f64>,
    /// Whether `features` holds a frame's analysis (false during calibration).
    analyzed: bool,
    /// The open-loop test mode replacing the controller's output (paper §7 "slow" and "fast"
    /// cuts), if set.
    open_loop: Option<OpenLoop>,
    /// Speed of the latest control command, m/s (0 before the first control tick).
    commanded_speed: f64,
    /// Whether a control tick has been processed (the controller's output may have moved the
    /// torch).
    cutting: bool,
    /// The operator's trigger, shared with every [`ControlTrigger`] handed out.
    trigger: ControlTrigger,
    /// The operator's stop button, shared with every [`StopHandle`] handed out.
    stop_handle: StopHandle,
    /// Timestamp of the first conditioning frame.
    conditioning_since: Option<f64>,
    /// `now` of the first [`watchdog`](Self::watchdog) call before any frame: the start of the
    /// first-frame timeout.
    watchdog_since: Option<f64>,
}

impl CuttingSession {
    /// A session that will cut along `path`, starting in [`Phase::Calibration`].
    ///
    /// # Errors
    /// [`SessionError`] naming the invalid parameter.
    pub fn new(params: SessionParams, path: CutPath) -> Result<Self, SessionError> {
        params.supervisor.validate()?;
        let preheat = match params.conditioning {
            Conditioning::Automatic(p) => Some(PreheatMonitor::new(p)?),
            Conditioning::External { timeout } => {
                positive("conditioning.timeout", timeout).map_err(|e| {
                    SessionError::Preheat(PreheatError::InvalidParameter {
                        field: e.field,
                        value: e.value,
                        reason: e.reason,
                    })
                })?;
                None
            }
            Conditioning::Frames(_) => None,
        };
        Ok(Self {
            calibrator: Calibrator::new(&params.vision, params.calibration)?,
            controller: SpeedController::new(params.control)?,
            params,
            path,
            phase: Phase::Calibration,
            stop_reason: None,
            analyzer: None,
            features: PoolFeatures::default(),
            preheat,
            conditioning_frames: 0,
            frame_size: None,
            frame_format: None,
            last_t: None,
            position: 0.0,
            measured: None,
            reported: None,
            pool_lost_since: None,
            acceleration: None,
            analyzed: false,
            open_loop: None,
            commanded_speed: 0.0,
            cutting: false,
            trigger: ControlTrigger::default(),
            stop_handle: StopHandle::default(),
            conditioning_since: None,
            watchdog_since: None,
        })
    }

    /// The same session in the open-loop test mode ([`OpenLoop`]): during control the torch
    /// moves at `open_loop.speed` (stepping or ramping to it) instead of the controller's
    /// output, within the mode's own limits. Calibration, conditioning and the supervisor are
    /// unchanged; the controller still sees every frame, but its output is not applied.
    ///
    /// ```
    /// use nalgebra::Point3;
    /// use oxycut::{path::CutPath, session::{CuttingSession, OpenLoop, SessionParams}};
    /// let path = CutPath::straight(Point3::origin(), Point3::new(0.05, 0.0, 0.0))?;
    /// let ramp = OpenLoop { speed: 0.032, max_speed: 0.04, ramp: Some(0.01) };
    /// let fast = CuttingSession::new(SessionParams::default(), path)?.with_open_loop(ramp)?;
    /// assert_eq!(fast.open_loop(), Some(&ramp));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    ///
    /// # Errors
    /// [`SessionError::OpenLoop`] from [`OpenLoop::validate`]; [`SessionError::CuttingStarted`]
    /// once a control tick has been processed or the session has stopped (the speed source is
    /// not swapped mid-cut, as the controller is not: [`with_control`](Self::with_control)).
    pub fn with_open_loop(mut self, open_loop: OpenLoop) -> Result<Self, SessionError> {
        if self.cutting || self.phase.is_stopped() {
            return Err(SessionError::CuttingStarted);
        }
        open_loop.validate()?;
        self.open_loop = Some(open_loop);
        Ok(self)
    }

    /// The paper's constant-speed comparison cuts (§7: 0.2 cm/s "slow", 3.2 cm/s "fast"): the
    /// open-loop test mode with a step to `speed` (m/s) at control start and the default limit
    /// of 5 cm/s, [`OpenLoop::step`]`(speed)` (see [`with_open_loop`](Self::with_open_loop)).
    /// Telemetry records the constant speed with no acceleration.
    ///
    /// ```
    /// use nalgebra::Point3;
    /// use oxycut::{path::CutPath, session::{CuttingSession, SessionParams}};
    /// let path = CutPath::straight(Point3::origin(), Point3::new(0.05, 0.0, 0.0))?;
    /// let slow = CuttingSession::new(SessionParams::default(), path)?.with_constant_speed(0.002)?;
    /// assert_eq!(slow.constant_speed(), Some(0.002));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    ///
    /// # Errors
    /// [`SessionError::OpenLoop`] unless `speed` is finite and in [0, 5 cm/s].
    pub fn with_constant_speed(self, speed: f64) -> Result<Self, SessionError> {
        self.with_open_loop(OpenLoop::step(speed))
    }

    /// The open-loop test mode, if set.
    pub fn open_loop(&self) -> Option<&OpenLoop> {
        self.open_loop.as_ref()
    }

    /// The open-loop mode's control-phase speed, if set (m/s).
    pub fn constant_speed(&self) -> Option<f64> {
        self.open_loop.map(|o| o.speed)
    }

    /// The same session with other controller parameters (paper §6 C), e.g. another
    /// [`ControlLaw`](crate::control::ControlLaw): a new controller at rest, as if the session
    /// had been created with `control` in [`SessionParams::control`] (the telemetry's references
    /// follow them too). Only before cutting: in calibration, in conditioning, or in control
    /// before its first tick — a session [`run_until`](Self::run_until) paused at
    /// [`Phase::Control`], so that one preheat can be continued with several controllers (a
    /// simulator's comparison runs).
    ///
    /// ```
    /// use nalgebra::Point3;
    /// use oxycut::{control::{ControlLaw, ControlParams}, path::CutPath};
    /// use oxycut::session::{CuttingSession, SessionParams};
    /// let path = CutPath::straight(Point3::origin(), Point3::new(0.05, 0.0, 0.0))?;
    /// let settled = ControlParams { law: ControlLaw::Settled, ..ControlParams::default() };
    /// let session = CuttingSession::new(SessionParams::default(), path)?.with_control(settled)?;
    /// assert_eq!(session.control_params().law, ControlLaw::Settled);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    ///
    /// # Errors
    /// [`SessionError::Control`] for invalid parameters ([`SpeedController::new`]),
    /// [`SessionError::CuttingStarted`] once a control tick has been processed or the session
    /// has stopped. The session is consumed then, like any builder's: a session that may be
    /// cutting takes [`set_control`](Self::set_control), which leaves it as it was.
    pub fn with_control(mut self, control: ControlParams) -> Result<Self, SessionError> {
        self.set_control(control)?;
        Ok(self)
    }

    /// [`with_control`](Self::with_control) in place: on an error the session is unchanged
    /// (and keeps supervising whatever it drives).
    ///
    /// # Errors
    /// As [`with_control`](Self::with_control).
    pub fn set_control(&mut self, control: ControlParams) -> Result<(), SessionError> {
        if self.cutting || self.phase.is_stopped() {
            return Err(SessionError::CuttingStarted);
        }
        let mut controller = SpeedController::new(control)?;
        if self.phase == Phase::Control {
            // As `enter_control` left the old one: integrating from the last frame.
            if let Some(t) = self.last_t {
                // last_t is finite (checked on every frame), which is all start_at requires.
                let _ = controller.start_at(t);
            }
        }
        self.controller = controller;
        self.params.control = control;
        Ok(())
    }

    /// The controller's parameters (paper §6 C): [`SessionParams::control`], or those of
    /// [`with_control`](Self::with_control).
    pub fn control_params(&self) -> &ControlParams {
        &self.params.control
    }

    /// The current phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// Why the session ended, once it has.
    pub fn stop_reason(&self) -> Option<&StopReason> {
        self.stop_reason.as_ref()
    }

    /// The path being cut.
    pub fn path(&self) -> &CutPath {
        &self.path
    }

    /// Commanded arc length reached along the path, m (the integral of the commanded speed).
    pub fn position(&self) -> f64 {
        self.position
    }

    /// Measured arc length along the path, m, once a position has been reported
    /// ([`report_position`](Self::report_position)).
    pub fn measured_position(&self) -> Option<f64> {
        self.measured
    }

    /// Reports the torch tip's measured position (m, in the path's frame, e.g. from the
    /// robot's forward kinematics or the motion controller's status) for the next
    /// [`tick`](Self::tick): it is projected on the path (the nearest point) and from then on
    /// ends the path, places [`MotionCommand::point`] and is checked against the commanded
    /// progress ([`SupervisorParams::max_following_error`]). A point that is not finite aborts
    /// at the next tick ([`Fault::NonFinite`]). [`run`](Self::run) calls it with
    /// [`Torch::measured_position`] after each apply.
    pub fn report_position(&mut self, point: Point3<f64>) {
        self.reported = Some(point);
    }

    /// The progress commands and the path end follow: measured when known, else commanded.
    fn progress(&self) -> f64 {
        self.measured.unwrap_or(self.position)
    }

    /// The latest frame's vision features (empty before calibration completes).
    pub fn features(&self) -> &PoolFeatures {
        &self.features
    }

    /// The calibration, once complete.
    pub fn calibration(&self) -> Option<&crate::vision::Calibration> {
        self.analyzer.as_ref().map(FrameAnalyzer::calibration)
    }

    /// A handle that ends conditioning from another thread while [`run`](Self::run) holds the
    /// session (see [`ControlTrigger`]). Every handle of a session (and of its clones) is the
    /// same button.
    ///
    /// ```
    /// use nalgebra::Point3;
    /// use oxycut::{path::CutPath, session::{Conditioning, CuttingSession, SessionParams}};
    /// let params = SessionParams { conditioning: Conditioning::external(), ..SessionParams::default() };
    /// let path = CutPath::straight(Point3::origin(), Point3::new(0.05, 0.0, 0.0))?;
    /// let session = CuttingSession::new(params, path)?;
    /// let button = session.control_trigger();
    /// std::thread::spawn(move || button.fire()).join().ok();
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn control_trigger(&self) -> ControlTrigger {
        self.trigger.clone()
    }

    /// A handle that stops the session from another thread (or a signal handler) while
    /// [`run`](Self::run) holds it (see [`StopHandle`]).
    ///
    /// ```
    /// use nalgebra::Point3;
    /// use oxycut::{path::CutPath, session::{CuttingSession, SessionParams}};
    /// let path = CutPath::straight(Point3::origin(), Point3::new(0.05, 0.0, 0.0))?;
    /// let session = CuttingSession::new(SessionParams::default(), path)?;
    /// let stop = session.stop_handle();
    /// std::thread::spawn(move || stop.request()).join().ok();
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn stop_handle(&self) -> StopHandle {
        self.stop_handle.clone()
    }

    /// Ends conditioning now (the operator's trigger, paper §7): the next frame is the first
    /// control tick. Returns whether the session was conditioning.
    pub fn trigger_control(&mut self) -> bool {
        if self.phase != Phase::Conditioning {
            return false;
        }
        self.enter_control();
        true
    }

    /// A clean, requested stop: oxygen off, speed 0, [`Phase::Finished`].
    pub fn request_stop(&mut self) -> Output {
        if !self.phase.is_stopped() {
            self.stop(Phase::Finished, StopReason::Requested);
        }
        self.stopped_output(self.last_t.unwrap_or(0.0))
    }

    /// Reports that the last output could not be applied: aborts (oxygen off, speed 0).
    pub fn actuator_fault(&mut self, kind: ErrorKind, message: impl Into<String>) -> Output {
        self.abort(Fault::Actuator {
            kind,
            message: message.into(),
        })
    }

    /// Call when no frame has arrived by time `now` (s, the camera's clock), e.g. from a
    /// framework's timer: aborts with [`Fault::FrameTimeout`] once the last frame is older than
    /// [`SupervisorParams::frame_timeout`].
    ///
    /// Before the first frame, the **first call** starts the count: the session aborts with
    /// [`Fault::FirstFrameTimeout`] once [`SupervisorParams::first_frame_timeout`] has passed
    /// since it. So call it from when you start the camera (its clock's origin does not matter),
    /// and a camera that never delivers stops the session too. A `now` that is not finite aborts
    /// ([`Fault::NonFinite`]). Returns the abort's output, or `None` (also once stopped).
    pub fn watchdog(&mut self, now: f64) -> Option<Output> {
        if self.phase.is_stopped() {
            return None;
        }
        if !now.is_finite() {
            return Some(self.abort(Fault::NonFinite {
                what: "watchdog time",
            }));
        }
        let sup = self.params.supervisor;
        let fault = match self.last_t {
            Some(last) => {
                let waited = now - last;
                (waited > sup.frame_timeout).then_some(Fault::FrameTimeout {
                    waited,
                    timeout: sup.frame_timeout,
                })
            }
            None => {
                let waited = now - *self.watchdog_since.get_or_insert(now);
                (waited > sup.first_frame_timeout).then_some(Fault::FirstFrameTimeout {
                    waited,
                    timeout: sup.first_frame_timeout,
                })
            }
        };
        fault.map(|fault| self.abort(fault))
    }

    /// Processes one frame (paper §4–§6) and returns what to apply. After the session has
    /// stopped, every tick returns the same safe output (oxygen off, speed 0).
    pub fn tick(&mut self, frame: Frame<'_>) -> Output {
        if self.phase.is_stopped() {
            return self.stopped_output(self.last_t.unwrap_or(0.0));
        }
        let t = frame.timestamp;
        let dt = match self.check_frame(&frame) {
            Ok(dt) => dt,
            Err(fault) => return self.abort(fault),
        };
        self.last_t = Some(t);
        if let Some(point) = self.reported.take() {
            if !(point.x.is_finite() && point.y.is_finite() && point.z.is_finite()) {
                return self.abort(Fault::NonFinite {
                    what: "measured position",
                });
            }
            self.measured = Some(project(&self.path, &point, self.progress()));
        }
        let processed_in = self.phase;
        let result = match self.phase {
            Phase::Calibration => self.calibrate(frame),
            Phase::Conditioning => self.condition(frame),
            Phase::Control => self.control(frame, dt),
            Phase::Finished | Phase::Aborted => Ok(()),
        };
        if let Err(fault) = result {
            return self.abort(fault);
        }
        if self.phase.is_stopped() {
            return self.stopped_output(t);
        }
        self.output(t, processed_in)
    }

    /// [`run`](Self::run), pausing once the session has entered phase `until`: after the tick
    /// that changed its phase to `until` (or a later phase of the sequence calibration →
    /// conditioning → control), before the next frame is read. Returns `None` when paused,
    /// and `Some` of why the session stopped when it stopped first (as [`run`](Self::run) returns
    /// it; with `until` [`Phase::Finished`] or [`Phase::Aborted`] it never pauses).
    ///
    /// A session already in `until` or later, still running and not yet cutting, returns
    /// `None` at once without touching the camera, the torch or the telemetry. A session that
    /// is cutting (a control tick processed: the oxygen may be on) never pauses: `run_until`
    /// drives it to its stop as [`run`](Self::run) does, since a pause there would leave the
    /// flame burning with nobody supervising it.
    ///
    /// [`run`](Self::run) (or `run_until` again) resumes: the telemetry, the torch's commands and
    /// the stop are then exactly those of one uninterrupted `run`, except that the resuming call
    /// stops the torch once more before its first frame (as `run` always does). A pause only
    /// ever falls on a phase change into conditioning or control, where the torch stands still
    /// with the oxygen off, so that stop changes nothing; the telemetry has been flushed then
    /// (as on every phase change). Paused at [`Phase::Control`], the session has not cut yet:
    /// a clone of it (with a clone of a simulated camera) can be continued in another speed mode
    /// ([`with_open_loop`](Self::with_open_loop), [`with_control`](Self::with_control)), one
    /// preheat for several cuts. Clones share their [`StopHandle`] and [`ControlTrigger`]: a
    /// stop pressed for one stops every clone (the safe side), and one trigger is taken by
    /// whichever clone reads it first.
    ///
    /// During a pause nothing supervises the rig — no frame is read, no stop handle checked —
    /// which is safe only because the torch stands still with the oxygen off. On a live rig,
    /// frames keep arriving meanwhile, and a resumed session whose next frame comes more than
    /// [`SupervisorParams::max_dt`] after the last one aborts ([`Fault::FrameIntervalTooLong`]).
    ///
    /// ```
    /// use nalgebra::Point3;
    /// use oxycut::{path::CutPath, session::{CuttingSession, Phase, SessionParams}};
    /// use oxycut::hardware::{Camera, ErrorType, Frame, Torch};
    /// # struct NoCamera;
    /// # impl ErrorType for NoCamera { type Error = core::convert::Infallible; }
    /// # impl Camera for NoCamera {
    /// #     fn next_frame(&mut self) -> Result<Option<Frame<'_>>, Self::Error> { Ok(None) }
    /// # }
    /// # struct Still;
    /// # impl ErrorType for Still { type Error = core::convert::Infallible; }
    /// # impl Torch for Still {
    /// #     fn apply(&mut self, _: &oxycut::path::MotionCommand) -> Result<(), Self::Error> { Ok(()) }
    /// #     fn set_oxygen(&mut self, _: bool) -> Result<(), Self::Error> { Ok(()) }
    /// #     fn stop(&mut self) -> Result<(), Self::Error> { Ok(()) }
    /// # }
    /// let path = CutPath::straight(Point3::origin(), Point3::new(0.05, 0.0, 0.0))?;
    /// let mut session = CuttingSession::new(SessionParams::default(), path)?;
    /// let (mut camera, mut torch) = (NoCamera, Still); // a camera whose stream has ended
    /// let mut samples = Vec::new();
    /// match session.run_until(Phase::Control, &mut camera, &mut torch, &mut samples) {
    ///     None => { /* preheated: clone the session, or resume with `run` */ }
    ///     Some(reason) => println!("stopped before cutting: {reason:?}"),
    /// }
    /// # assert_eq!(session.phase(), Phase::Aborted);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn run_until<C, T, S>(
        &mut self,
        until: Phase,
        camera: &mut C,
        torch: &mut T,
        telemetry: &mut S,
    ) -> Option<StopReason>
    where
        C: Camera + ?Sized,
        T: Torch + ?Sized,
        S: TelemetrySink + ?Sized,
    {
        self.drive(camera, torch, telemetry, Some(until))
    }

    /// Runs the session on a rig until the path's end, a fault, or the camera's end of stream:
    /// reads frames, applies each output to the torch, records every sample to `telemetry` and
    /// flushes it on each phase change and at the end. Returns why it stopped (also
    /// [`stop_reason`](Self::stop_reason) from then on).
    ///
    /// The torch is stopped ([`Torch::stop`]) before the first frame and whenever the session
    /// stops; an actuator or telemetry error aborts the session in the same tick.
    /// A [`StopHandle`] pressed from another thread stops it before the next frame
    /// ([`StopReason::Requested`]). After each successful apply the torch's
    /// [`measured_position`](Torch::measured_position), if any, is reported for the next tick.
    ///
    /// A telemetry error **after** the session has stopped (the stopping sample not recorded,
    /// the final flush failing) cannot abort anything: the torch has already been stopped.
    /// It is still reported, in the returned reason, as
    /// [`Fault::TelemetryLost`]`{ after, .. }` with the reason the session stopped for in
    /// `after` (e.g. [`StopReason::PathComplete`]), so that a caller who checks for
    /// `PathComplete` cannot take an incomplete record for a complete one. The phase stays
    /// what it was ([`Phase::Finished`] after a completed path). A session already stopped for
    /// a [`Fault::Telemetry`] keeps that reason.
    pub fn run<C, T, S>(&mut self, camera: &mut C, torch: &mut T, telemetry: &mut S) -> StopReason
    where
        C: Camera + ?Sized,
        T: Torch + ?Sized,
        S: TelemetrySink + ?Sized,
    {
        match self.drive(camera, torch, telemetry, None) {
            Some(reason) => reason,
            // Without a phase to pause at, `drive` only returns once stopped.
            None => self.stop_reason.clone().unwrap_or(StopReason::Requested),
        }
    }

    /// The loop of [`run`](Self::run) and [`run_until`](Self::run_until): `None` when it paused
    /// at `until`.
    fn drive<C, T, S>(
        &mut self,
        camera: &mut C,
        torch: &mut T,
        telemetry: &mut S,
        until: Option<Phase>,
    ) -> Option<StopReason>
    where
        C: Camera + ?Sized,
        T: Torch + ?Sized,
        S: TelemetrySink + ?Sized,
    {
        // Never while cutting: the oxygen may be on.
        let paused = |phase: Phase, cutting: bool| {
            !phase.is_stopped()
                && !cutting
                && until.is_some_and(|until| stage(phase) >= stage(until))
        };
        if paused(self.phase, self.cutting) {
            return None;
        }
        let mut oxygen = false;
        // The first telemetry error after the session stopped.
        let mut lost: Option<String> = None;
        if let Err(e) = torch.stop() {
            let out = self.actuator_fault(e.kind(), format!("{e:?}"));
            if let Err(e) = telemetry.record(&out.sample) {
                lost.get_or_insert(e.to_string());
            }
        }
        while !self.phase.is_stopped() {
            let before = self.phase;
            let mut frame = None;
            let mut out = if self.stop_handle.is_requested() {
                self.request_stop()
            } else {
                let next = camera.next_frame();
                // Kept for the sink (`record_frame`): it borrows the camera until the next read.
                if let Ok(Some(f)) = &next {
                    frame = Some(*f);
                }
                match next {
                    Ok(Some(frame)) => self.tick(frame),
                    Ok(None) => self.abort(Fault::EndOfStream),
                    Err(e) => self.abort(Fault::Camera {
                        kind: e.kind(),
                        message: format!("{e:?}"),
                    }),
                }
            };
            if let Err((kind, message)) = apply(torch, &out, &mut oxygen) {
                out = self.actuator_fault(kind, message);
                let _ = torch.stop(); // the protective stop, retried once if it was what failed
            } else if !self.phase.is_stopped() {
                if let Some(point) = torch.measured_position() {
                    self.report_position(point);
                }
            }
            if let Err(e) = telemetry.record_frame(&out.sample, frame.as_ref(), &self.features) {
                self.telemetry_failed(torch, telemetry, e.to_string(), &mut lost);
            }
            if out.phase != before || self.phase.is_stopped() {
                if let Err(e) = telemetry.flush() {
                    self.telemetry_failed(torch, telemetry, e.to_string(), &mut lost);
                }
            }
            // Only a running session pauses, so nothing was lost: `lost` is only set once
            // stopped.
            if paused(self.phase, self.cutting) {
                return None;
            }
        }
        if let Err(e) = telemetry.flush() {
            lost.get_or_insert(e.to_string());
        }
        if let Some(message) = lost {
            let after = self.stop_reason.take().unwrap_or(StopReason::Requested);
            self.stop_reason = Some(match after {
                StopReason::Fault(Fault::Telemetry(_) | Fault::TelemetryLost { .. }) => after,
                after => StopReason::Fault(Fault::TelemetryLost {
                    after: Box::new(after),
                    message,
                }),
            });
        }
        Some(self.stop_reason.clone().unwrap_or(StopReason::Requested))
    }

    /// A telemetry error in [`run`](Self::run): stops the torch, then aborts a running session
    /// (recording the abort sample if it can), or notes the loss for a stopped one.
    fn telemetry_failed<T, S>(
        &mut self,
        torch: &mut T,
        telemetry: &mut S,
        message: String,
        lost: &mut Option<String>,
    ) where
        T: Torch + ?Sized,
        S: TelemetrySink + ?Sized,
    {
        let _ = torch.stop();
        if self.phase.is_stopped() {
            lost.get_or_insert(message);
        } else {
            let stop = self.abort(Fault::Telemetry(message));
            if let Err(e) = telemetry.record(&stop.sample) {
                lost.get_or_insert(e.to_string());
            }
        }
    }

    /// Supervisor checks every frame must pass; returns the interval since the last frame.
    fn check_frame(&mut self, frame: &Frame<'_>) -> Result<f64, Fault> {
        let t = frame.timestamp;
        if !t.is_finite() {
            return Err(Fault::NonFinite {
                what: "frame timestamp",
            });
        }
        let size = frame.image.dimensions();
        if let Some(expected) = self.frame_size {
            if expected != size {
                return Err(Fault::FrameSizeChanged {
                    expected,
                    got: size,
                });
            }
        }
        let format = frame.image.format();
        if let Some(expected) = self.frame_format.filter(|&f| f != format) {
            return Err(Fault::PixelFormatChanged {
                expected,
                got: format,
            });
        }
        let dt = match self.last_t {
            None => 0.0,
            Some(previous) if t <= previous => {
                return Err(Fault::TimestampNotIncreasing { previous, t })
            }
            Some(previous) => t - previous,
        };
        let max = self.params.supervisor.max_dt;
        if dt > max {
            return Err(Fault::FrameIntervalTooLong { dt, max });
        }
        self.frame_size = Some(size);
        self.frame_format = Some(format);
        Ok(dt)
    }

    fn calibrate(&mut self, frame: Frame<'_>) -> Result<(), Fault> {
        self.calibrator
            .push(frame.image)
            .map_err(Fault::Calibration)?;
        if self.calibrator.is_complete() {
            let calibration = self.calibrator.finish().map_err(Fault::Calibration)?;
            let analyzer = FrameAnalyzer::new(self.params.vision, calibration)
                .map_err(|e| Fault::Calibration(e.into()))?;
            self.analyzer = Some(analyzer);
            self.phase = Phase::Conditioning;
            // Only a press during conditioning counts.
            self.trigger.take();
            if let Conditioning::Frames(0) = self.params.conditioning {
                self.enter_control();
            }
        }
        Ok(())
    }

    fn analyze(&mut self, frame: Frame<'_>) -> Result<(), Fault> {
        if let Some(analyzer) = self.analyzer.as_mut() {
            analyzer.analyze_into(frame.image, &mut self.features);
            self.analyzed = true;
        }
        if !self.features.state.is_finite() {
            return Err(Fault::NonFinite {
                what: "combustion state",
            });
        }
        Ok(())
    }

    fn condition(&mut self, frame: Frame<'_>) -> Result<(), Fault> {
        let t = frame.timestamp;
        self.analyze(frame)?;
        self.conditioning_frames += 1;
        let since = *self.conditioning_since.get_or_insert(t);
        if self.trigger.take() {
            self.enter_control();
            return Ok(());
        }
        let ready = match (self.params.conditioning, self.preheat.as_mut()) {
            (Conditioning::Frames(n), _) => self.conditioning_frames >= n,
            (Conditioning::External { timeout }, _) => {
                if t - since > timeout {
                    return Err(Fault::ConditioningTimeout { timeout });
                }
                false
            }
            (Conditioning::Automatic(p), Some(monitor)) => {
                match monitor.update(t, &self.features) {
                    PreheatStatus::Ready => true,
                    PreheatStatus::Heating => false,
                    PreheatStatus::TimedOut => {
                        return Err(Fault::PreheatTimeout { timeout: p.timeout })
                    }
                }
            }
            _ => false,
        };
        if ready {
            self.enter_control();
        }
        Ok(())
    }

    /// Oxygen on; the next frame is the first control tick, integrating from the last frame.
    fn enter_control(&mut self) {
        self.phase = Phase::Control;
        self.controller.reset();
        self.acceleration = None;
        self.commanded_speed = 0.0;
        if let Some(t) = self.last_t {
            // last_t is finite (checked on every frame), which is all start_at requires.
            let _ = self.controller.start_at(t);
        }
        self.pool_lost_since = None;
    }

    fn control(&mut self, frame: Frame<'_>, dt: f64) -> Result<(), Fault> {
        self.cutting = true;
        let t = frame.timestamp;
        // The torch moved at the previous command's speed since the last frame.
        self.position += self.commanded_speed * dt;
        self.analyze(frame)?;
        let s = self.features.state;
        let sup = self.params.supervisor;
        if !self.features.pool_found() || s < sup.min_state {
            let since = *self.pool_lost_since.get_or_insert(t);
            if t - since > sup.pool_lost_grace {
                return Err(Fault::PoolLost {
                    duration: t - since,
                    grace: sup.pool_lost_grace,
                });
            }
        } else {
            self.pool_lost_since = None;
        }
        let command = self.controller.update(s, t).map_err(|_| Fault::NonFinite {
            what: "controller input",
        })?;
        (self.commanded_speed, self.acceleration) = match self.open_loop {
            None => (command.velocity, Some(command.acceleration)),
            Some(OpenLoop {
                speed, ramp: None, ..
            }) => (speed, None),
            Some(OpenLoop {
                speed,
                ramp: Some(ramp),
                ..
            }) => {
                let ramping = self.commanded_speed < speed;
                let v = (self.commanded_speed + ramp * dt).min(speed);
                (v, Some(if ramping { ramp } else { 0.0 }))
            }
        };
        if !self.position.is_finite() {
            return Err(Fault::NonFinite { what: "position" });
        }
        if let Some(measured) = self.measured {
            // Past the path's end the commanded progress is the end: an axis that lags
            // behind reaches it a little later.
            let commanded = self.position.min(self.path.length());
            let bound = sup.max_following_error;
            if (measured - commanded).abs() > bound {
                return Err(Fault::FollowingError {
                    commanded,
                    measured,
                    bound,
                });
            }
        }
        if self.path.is_finished(self.progress()) {
            self.position = self.position.min(self.path.length());
            if self.measured.is_none() {
                self.position = self.path.length();
            }
            self.stop(Phase::Finished, StopReason::PathComplete);
        }
        Ok(())
    }

    fn stop(&mut self, phase: Phase, reason: StopReason) {
        self.phase = phase;
        self.stop_reason = Some(reason);
    }

    fn abort(&mut self, fault: Fault) -> Output {
        if !self.phase.is_stopped() {
            self.stop(Phase::Aborted, StopReason::Fault(fault));
        }
        self.stopped_output(self.last_t.unwrap_or(0.0))
    }

    fn sample(&self, t: f64, velocity: f64, acceleration: Option<f64>) -> Sample {
        let reference = self.params.control.reference;
        let calibrated = self.analyzed;
        let f = &self.features;
        let some = |v: f64| calibrated.then_some(v);
        Sample {
            t,
            phase: self.phase,
            position: self.position,
            velocity,
            acceleration,
            convexity: f.convexity(),
            intensity: some(f.intensity),
            state: some(f.state),
            raw_intensity: some(f.raw_intensity),
            pool: calibrated.then(|| f.pool_found()),
            convexity_ref: reference.convexity,
            intensity_ref: reference.intensity,
            state_ref: reference.state(),
            measured_position: self.measured,
        }
    }

    /// The output of a tick processed in phase `processed_in`: its oxygen and motion follow that
    /// phase (a transition takes effect from the next frame); `phase` is the phase after it.
    fn output(&self, t: f64, processed_in: Phase) -> Output {
        let (oxygen, speed, acceleration) = match processed_in {
            Phase::Control => (true, self.commanded_speed, self.acceleration),
            _ => (false, 0.0, None),
        };
        let mut sample = self.sample(t, speed, acceleration);
        sample.phase = processed_in;
        Output {
            phase: self.phase,
            oxygen,
            command: self.path.command(self.progress(), speed),
            sample,
        }
    }

    fn stopped_output(&self, t: f64) -> Output {
        Output {
            phase: self.phase,
            oxygen: false,
            command: self.path.command(self.progress(), 0.0),
            sample: self.sample(t, 0.0, None),
        }
    }
}

/// The position of `phase` in the sequence calibration → conditioning → control → stopped.
fn stage(phase: Phase) -> u8 {
    match phase {
        Phase::Calibration => 0,
        Phase::Conditioning => 1,
        Phase::Control => 2,
        Phase::Finished | Phase::Aborted => 3,
    }
}

/// The arc length of the point of `path` nearest to `point` (paper §4's path, projected
/// segment by segment); between equally near points, the one nearest to arc length `near`.
fn project(path: &CutPath, point: &Point3<f64>, near: f64) -> f64 {
    let mut best: Option<(f64, f64)> = None; // (distance, arc length)
    let mut start = 0.0;
    for pair in path.points().windows(2) {
        let [a, b] = pair else { continue };
        let d = b - a;
        let len = d.norm();
        let u = if len > 0.0 {
            ((point - a).dot(&d) / (len * len)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let distance = (a + d * u - point).norm();
        let sigma = start + u * len;
        let better = match best {
            None => true,
            Some((bd, bs)) => {
                distance < bd - 1e-12
                    || (distance <= bd + 1e-12 && (sigma - near).abs() < (bs - near).abs())
            }
        };
        if better {
            best = Some((distance, sigma));
        }
        start += len;
    }
    best.map_or(0.0, |(_, sigma)| sigma)
}

/// Applies one output to the torch; on failure returns the error's kind and text.
fn apply<T: Torch + ?Sized>(
    torch: &mut T,
    out: &Output,
    oxygen: &mut bool,
) -> Result<(), (ErrorKind, String)> {
    let fail = |e: T::Error| (e.kind(), format!("{e:?}"));
    if out.phase.is_stopped() {
        torch.stop().map_err(fail)?;
        *oxygen = false;
        return Ok(());
    }
    if out.oxygen != *oxygen {
        torch.set_oxygen(out.oxygen).map_err(fail)?;
        *oxygen = out.oxygen;
    }
    torch.apply(&out.command).map_err(fail)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{
        control::ControlLaw,
        hardware::ErrorType,
        synthetic::{flame_frame, SyntheticPool},
        vision::FrameView,
    };
    use image::RgbImage;

    /// A camera replaying `(timestamp, image)` frames, then the end of its stream; cloned with
    /// its position, like a simulated camera.
    #[derive(Clone)]
    struct Script {
        frames: Vec<(f64, RgbImage)>,
        next: usize,
    }

    impl ErrorType for Script {
        type Error = ErrorKind;
    }

    impl Camera for Script {
        fn next_frame(&mut self) -> Result<Option<Frame<'_>>, ErrorKind> {
            let k = self.next;
            self.next += 1;
            Ok(self.frames.get(k).map(|(t, image)| Frame {
                timestamp: *t,
                image: FrameView::from(image),
            }))
        }
    }

    /// 3 flame frames, then `pool` frames of a pool whose size swings (the state crosses
    /// `s*`, so the controller accelerates and brakes), at 30 fps.
    fn script(pool: usize) -> Script {
        let (w, h) = (160, 120);
        let flame = flame_frame(w, h, (80.0, 60.0), 4.0, 7);
        let mut frames: Vec<(usize, RgbImage)> = (0..3).map(|k| (k, flame.clone())).collect();
        frames.extend((3..3 + pool).map(|k| {
            let image = SyntheticPool {
                center: (80.0, 60.0),
                radius: 18.0 + 10.0 * (0.3 * k as f64).sin(),
                aspect: 0.9,
                lobes: Vec::new(),
                ..SyntheticPool::default()
            }
            .render(w, h);
            (k, image)
        }));
        Script {
            frames: frames
                .into_iter()
                .map(|(k, image)| (k as f64 / 30.0, image))
                .collect(),
            next: 0,
        }
    }

    /// Every torch call: `Some(speed)` an apply, `None` a stop, oxygen as `Ok`.
    #[derive(Debug, Clone, Default, PartialEq)]
    struct Calls(Vec<Result<Option<f64>, bool>>);

    impl ErrorType for Calls {
        type Error = ErrorKind;
    }

    impl Torch for Calls {
        fn apply(&mut self, command: &MotionCommand) -> Result<(), ErrorKind> {
            self.0.push(Ok(Some(command.speed)));
            Ok(())
        }
        fn set_oxygen(&mut self, engaged: bool) -> Result<(), ErrorKind> {
            self.0.push(Err(engaged));
            Ok(())
        }
        fn stop(&mut self) -> Result<(), ErrorKind> {
            self.0.push(Ok(None));
            Ok(())
        }
    }

    fn session(conditioning: Conditioning) -> CuttingSession {
        let params = SessionParams {
            calibration: crate::vision::CalibrationParams {
                frames: 3,
                max_spread: 2.0,
            },
            conditioning,
            ..SessionParams::default()
        };
        let path = CutPath::straight(Point3::origin(), Point3::new(0.004, 0.0, 0.0));
        match path.map(|path| CuttingSession::new(params, path)) {
            Ok(Ok(session)) => session,
            e => panic!("{e:?}"),
        }
    }

    /// What a session did: its stop, telemetry and torch calls.
    #[derive(Debug, PartialEq)]
    struct Cut {
        reason: StopReason,
        samples: Vec<Sample>,
        calls: Calls,
    }

    fn run(mut session: CuttingSession, mut camera: Script) -> Cut {
        let (mut calls, mut samples) = (Calls::default(), Vec::new());
        let reason = session.run(&mut camera, &mut calls, &mut samples);
        Cut {
            reason,
            samples,
            calls,
        }
    }

    /// `one` with a stop inserted after `at` torch calls: what a resumed run adds.
    fn with_resume_stop(mut one: Cut, at: usize) -> Cut {
        one.calls.0.insert(at, Ok(None));
        one
    }

    #[test]
    fn running_until_control_then_resuming_is_one_run() {
        for conditioning in [Conditioning::Frames(2), Conditioning::Frames(0)] {
            let one = run(session(conditioning), script(60));
            assert!(
                matches!(one.reason, StopReason::PathComplete),
                "{:?}",
                one.reason
            );
            let (mut paused, mut camera) = (session(conditioning), script(60));
            let (mut calls, mut samples) = (Calls::default(), Vec::new());
            let none = paused.run_until(Phase::Control, &mut camera, &mut calls, &mut samples);
            assert_eq!(none, None);
            assert_eq!(paused.phase(), Phase::Control);
            // Paused on the tick that entered control: the torch still, oxygen never on.
            let at = calls.0.len();
            assert_eq!(calls.0.last(), Some(&Ok(Some(0.0))));
            assert!(!calls.0.contains(&Err(true)));
            let entered_from = if conditioning == Conditioning::Frames(0) {
                Phase::Calibration
            } else {
                Phase::Conditioning
            };
            assert_eq!(samples.last().map(|s| s.phase), Some(entered_from));
            // Already there: nothing happens.
            assert_eq!(
                paused.run_until(Phase::Conditioning, &mut camera, &mut calls, &mut samples),
                None
            );
            assert_eq!(calls.0.len(), at);
            let reason = paused.run(&mut camera, &mut calls, &mut samples);
            let resumed = Cut {
                reason,
                samples,
                calls,
            };
            assert_eq!(resumed, with_resume_stop(one, at), "{conditioning:?}");
        }
    }

    #[test]
    fn pausing_at_every_phase_and_never_is_one_run() {
        let one = run(session(Conditioning::Frames(2)), script(60));
        let (mut session, mut camera) = (session(Conditioning::Frames(2)), script(60));
        let (mut calls, mut samples) = (Calls::default(), Vec::new());
        let mut stops = Vec::new();
        for phase in [Phase::Conditioning, Phase::Control] {
            assert_eq!(
                session.run_until(phase, &mut camera, &mut calls, &mut samples),
                None
            );
            assert_eq!(session.phase(), phase);
            stops.push(calls.0.len());
        }
        // Until a stopped phase: to the end, as `run`.
        let reason = session.run_until(Phase::Finished, &mut camera, &mut calls, &mut samples);
        let mut expected = one;
        // Each pause's index counts the stops of the resumes before it.
        for at in stops {
            expected = with_resume_stop(expected, at);
        }
        assert_eq!(reason.as_ref(), Some(&expected.reason));
        let resumed = Cut {
            reason: expected.reason.clone(),
            samples,
            calls,
        };
        assert_eq!(resumed, expected);
    }

    #[test]
    fn a_session_that_stops_before_the_pause_returns_why() {
        // The stream ends during calibration.
        let one = run(session(Conditioning::Frames(2)), script(0));
        let (mut session, mut camera) = (session(Conditioning::Frames(2)), script(0));
        let (mut calls, mut samples) = (Calls::default(), Vec::new());
        let reason = session.run_until(Phase::Control, &mut camera, &mut calls, &mut samples);
        assert_eq!(reason, Some(StopReason::Fault(Fault::EndOfStream)));
        assert_eq!((samples, calls), (one.samples, one.calls));
        assert_eq!(session.phase(), Phase::Aborted);
    }

    #[test]
    fn a_clone_paused_at_control_continues_in_any_mode_as_a_session_made_so() {
        let (mut shared, mut camera) = (session(Conditioning::Frames(2)), script(60));
        let (mut calls, mut samples) = (Calls::default(), Vec::new());
        assert_eq!(
            shared.run_until(Phase::Control, &mut camera, &mut calls, &mut samples),
            None
        );
        let at = calls.0.len();
        type Mode = fn(CuttingSession) -> Result<CuttingSession, SessionError>;
        let modes: [(&str, Mode); 3] = [
            ("controlled", Ok),
            ("open loop", |s| s.with_open_loop(OpenLoop::step(0.012))),
            ("settled", |s| {
                s.with_control(ControlParams {
                    law: ControlLaw::Settled,
                    ..ControlParams::default()
                })
            }),
        ];
        let mut ends = Vec::new();
        for (name, mode) in modes {
            let alone = mode(session(Conditioning::Frames(2))).map(|s| run(s, script(60)));
            let (fork, mut camera, mut calls, mut samples) = (
                mode(shared.clone()),
                camera.clone(),
                calls.clone(),
                samples.clone(),
            );
            let forked = fork.map(|mut fork| {
                let reason = fork.run(&mut camera, &mut calls, &mut samples);
                Cut {
                    reason,
                    samples,
                    calls,
                }
            });
            assert_eq!(forked, alone.map(|one| with_resume_stop(one, at)), "{name}");
            ends.push(forked.map(|c| c.samples.last().map(|s| (s.t, s.position))));
        }
        // Three different cuts from one preheat.
        assert!(ends.windows(2).all(|w| w[0] != w[1]), "{ends:?}");
    }

    #[test]
    fn the_controller_is_only_replaced_before_cutting() {
        let settled = ControlParams {
            law: ControlLaw::Settled,
            ..ControlParams::default()
        };
        let (mut cutting, mut camera) = (session(Conditioning::Frames(2)), script(60));
        let (mut calls, mut samples) = (Calls::default(), Vec::new());
        let _ = cutting.run_until(Phase::Control, &mut camera, &mut calls, &mut samples);
        // One control tick: now cutting.
        let frame = camera.next_frame().ok().flatten();
        if let Some(frame) = frame {
            let _ = cutting.tick(frame);
        }
        assert_eq!(cutting.phase(), Phase::Control);
        assert_eq!(
            cutting.clone().with_control(settled).err(),
            Some(SessionError::CuttingStarted)
        );
        assert_eq!(
            cutting.clone().with_open_loop(OpenLoop::step(0.01)).err(),
            Some(SessionError::CuttingStarted)
        );
        // In place, the refused session is the same session, still cutting with its law.
        let before = cutting.clone();
        assert_eq!(
            cutting.set_control(settled).err(),
            Some(SessionError::CuttingStarted)
        );
        assert_eq!(cutting.control_params(), before.control_params());
        assert_eq!(cutting.phase(), Phase::Control);
        // A cutting session does not pause at control (the oxygen may be on): `run_until`
        // drives it to its stop, here the camera's end of stream.
        let (mut calls, mut samples) = (Calls::default(), Vec::new());
        let reason = cutting.run_until(Phase::Control, &mut camera, &mut calls, &mut samples);
        assert!(reason.is_some(), "paused while cutting");
        assert!(cutting.phase().is_stopped());
        assert!(!samples.is_empty());
        let mut stopped = session(Conditioning::Frames(2));
        let _ = stopped.request_stop();
        assert_eq!(
            stopped.with_control(settled).err(),
            Some(SessionError::CuttingStarted)
        );
        let bad = ControlParams {
            gain: -1.0,
            ..ControlParams::default()
        };
        assert!(matches!(
            session(Conditioning::Frames(2)).with_control(bad),
            Err(SessionError::Control(_))
        ));
        let fresh = session(Conditioning::Frames(2)).with_control(settled);
        assert_eq!(
            fresh.map(|s| s.control_params().law).ok(),
            Some(ControlLaw::Settled)
        );
    }

    #[test]
    fn projection_on_a_polyline_is_the_nearest_arc_length() -> Result<(), crate::path::PathError> {
        // An L: 0.1 m along x, then 0.1 m along y.
        let path = CutPath::new(vec![
            Point3::origin(),
            Point3::new(0.1, 0.0, 0.0),
            Point3::new(0.1, 0.1, 0.0),
        ])?;
        let at = |x, y, near| project(&path, &Point3::new(x, y, 0.0), near);
        assert!((at(0.05, 0.001, 0.0) - 0.05).abs() < 1e-12);
        assert!((at(0.099, 0.03, 0.0) - 0.13).abs() < 1e-12);
        // Before the start and past the end: clamped.
        assert_eq!(at(-0.02, 0.0, 0.0), 0.0);
        assert!((at(0.1, 0.3, 0.0) - 0.2).abs() < 1e-12);
        // Equidistant from both legs (on the corner's bisector): the one nearer `near`.
        let early = at(0.09, 0.01, 0.0);
        let late = at(0.09, 0.01, 0.2);
        assert!(
            (early - 0.09).abs() < 1e-12 && (late - 0.11).abs() < 1e-12,
            "{early} {late}"
        );
        Ok(())
    }
}

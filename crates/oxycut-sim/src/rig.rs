//! [`SimRig`]: the simulated plate, torch and camera behind the crate's hardware traits (paper
//! §7's rig: a camera, a 1-DOF motion axis along a straight path and the oxygen bypass), so that
//! [`CuttingSession::run`](oxycut::session::CuttingSession::run) cuts simulated steel with the
//! code that cuts real steel.
//!
//! Each [`Camera::next_frame`] advances the physics by one frame interval at the last commanded
//! speed and oxygen state (sub-stepped within the stability limit, the torch moving
//! continuously), then renders the frame. For the first `approach_frames` frames the lit torch is
//! still in the air, off the plate (the paper's §7 workflow calibrates on the flame alone, then
//! moves the torch onto the plate to preheat). The torch's commands arrive through
//! [`SimRig::torch`], a handle sharing the rig's actuator state, like a separate device.
//!
//! A rig is `Send` and `Clone`: a clone is an independent copy of the plate, the kerf, the
//! camera (its noise continues as the original's would) and the torch state, with a torch handle
//! of its own ([`SimRig::torch`]), so that one simulated preheat can be continued in several
//! ways ([`experiment::preheat`](crate::experiment::preheat)).

use std::sync::{Arc, Mutex, PoisonError};

use image::RgbImage;

use crate::{
    camera::{CameraParams, Renderer},
    kerf::{CutOutcome, Jet, Kerf, KerfParams},
    positive,
    thermal::{Flame, Plate, PlateParams, SuperStep},
    SimError,
};
use oxycut::{
    hardware::{Camera, ErrorKind, ErrorType, Frame, Torch},
    path::MotionCommand,
    vision::FrameView,
};

/// How far the explicit window of [`SimRig::advance`] reaches beyond the kerf's reach on each
/// side, m: 3 mm, six cells of the default grid and ≈4 diffusion lengths `√(α·Δt)` of one
/// frame (α ≤ 1.6e-5 m²/s), so that what the kerf does within a frame has not reached the
/// window's edge, where the super-step takes over.
const WINDOW_MARGIN: f64 = 3e-3;

/// Everything the simulated rig needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimRigParams {
    /// The plate (its length must hold the path plus margins).
    pub plate: PlateParams,
    /// Oxidation and kerf.
    pub kerf: KerfParams,
    /// Camera, visor and sensor.
    pub camera: CameraParams,
    /// Net preheat-flame power into the plate, W (default 1500, *calibrated* within the notes'
    /// 0.3–2 kW so that the thickest plate preheats within tens of seconds).
    pub flame_power: f64,
    /// Preheat-flame Gaussian σ, m (default 4 mm, notes: 4–5 mm).
    pub flame_sigma: f64,
    /// Frame rate, frames per second (default 30).
    pub fps: f64,
    /// Where the path starts on the plate, m from its left edge (default 15 mm).
    pub path_start: f64,
    /// Length of the straight path, m (default 60 mm).
    pub path_length: f64,
    /// Frames with the torch still in the air before it reaches the start (default 30: the
    /// session's calibration frames).
    pub approach_frames: u64,
    /// Longest simulated time before the camera reports the end of its stream, s (default 300).
    pub max_time: f64,
    /// Longest cool-down after the run while melt is still liquid, s (default 30).
    pub cool_down: f64,
    /// Seed of the sensor noise and sparks, of the run's burn rate when `burn_spread` is
    /// positive, and of the drops its re-sealing plugs hold with `KerfParams::melt_drop`.
    pub seed: u64,
    /// Run-to-run spread of the burn rate (`KerfParams::burn_speed`), a relative standard
    /// deviation in [0, 0.1] (default 0.015, *calibrated* in its scale below; 0: every run
    /// burns at the nominal rate, and a seed draws only the camera's noise). When positive,
    /// each rig draws its burn rate once from `seed`: the nominal rate × (1 + `burn_spread` ·
    /// z), z ≈ N(0, 1) bounded at ±2√3 — the run-to-run variation of a real cut (the
    /// oxygen's purity, standoff, the plate's surface). Its scale:
    /// 1 % less oxygen purity cuts ≈15 % slower (AWS Welding Handbook's figure, as quoted by
    /// gas suppliers), and cylinder oxygen is sold at ≥ 99.5 %, so ±0.1 % purity is ±1.5 %.
    /// Near the edge where a fast cut can just sustain itself, where it is lost depends on
    /// the burn rate to within a fraction of a percent (SIM_STATUS.md, session 8), so that
    /// edge is a distribution over runs, and seeds sample it only with a spread. The rig's
    /// `params()` keep the nominal rate; the drawn one is `kerf().params().burn_speed`.
    pub burn_spread: f64,
    /// The kerf's time step, s (default 0: the thermal step's explicit limit, 5 % below it, as
    /// many per frame as that takes). A longer step super-steps the kerf's window between the
    /// kerf's steps (Runge–Kutta–Legendre), so that a fine grid can keep a coarse grid's step
    /// in time instead of one that shrinks with its cells (the default grid's is ≈3.7 ms on
    /// every plate: nine per 30 fps frame). At least 1 µs when set. Up to about 1 ms the step
    /// is converged; longer ones move a slow cut's bridge margin (SIM_STATUS.md, session 23).
    pub kerf_step: f64,
}

impl Default for SimRigParams {
    fn default() -> Self {
        Self {
            plate: PlateParams::default(),
            kerf: KerfParams::default(),
            camera: CameraParams::default(),
            flame_power: 1500.0,
            flame_sigma: 4.0e-3,
            fps: 30.0,
            path_start: 0.015,
            path_length: 0.06,
            approach_frames: 30,
            max_time: 300.0,
            cool_down: 30.0,
            seed: 1,
            burn_spread: 0.015,
            kerf_step: 0.0,
        }
    }
}

/// Shortest [`SimRigParams::kerf_step`] but 0: 1 µs, 33 000 kerf steps per 30 fps frame (the
/// explicit limit of 0.125 mm cells is 210 µs), so that a frame's step count stays finite.
const MIN_KERF_STEP: f64 = 1e-6;

/// Largest [`SimRigParams::burn_spread`]: 10 %, already ±35 % at the draw's bounds.
const MAX_BURN_SPREAD: f64 = 0.1;

/// The factor on the nominal burn rate of the run seeded by `seed` (exactly 1 without a spread).
fn burn_factor(seed: u64, spread: f64) -> f64 {
    if spread == 0.0 {
        return 1.0;
    }
    // A stream of its own (the camera's draws are hashes of the seed with the frame, pixel and
    // channel): drawing the burn rate leaves every camera draw as it was.
    1.0 + spread * crate::camera::standard_normal(seed ^ 0xB0B5_EED5_0F1E_CAFE, 0, 0)
}

/// What the torch was last told.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Controls {
    speed: f64,
    oxygen: bool,
}

/// The actuator state a rig shares with its torch handles.
#[derive(Debug, Default)]
struct SharedControls(Arc<Mutex<Controls>>);

impl SharedControls {
    fn get(&self) -> Controls {
        // Only plain values are ever written under the lock: a poisoned one still holds them.
        *self.0.lock().unwrap_or_else(PoisonError::into_inner)
    }

    fn set(&self, controls: Controls) {
        *self.0.lock().unwrap_or_else(PoisonError::into_inner) = controls;
    }

    /// Another handle to the same state.
    fn share(&self) -> Self {
        Self(Arc::clone(&self.0))
    }
}

/// The torch side of a [`SimRig`]: a handle that shares the rig's actuator state (a clone of
/// the handle shares it too; a clone of the rig does not).
#[derive(Debug)]
pub struct SimTorch {
    controls: SharedControls,
}

impl Clone for SimTorch {
    fn clone(&self) -> Self {
        Self {
            controls: self.controls.share(),
        }
    }
}

impl ErrorType for SimTorch {
    type Error = core::convert::Infallible;
}

impl Torch for SimTorch {
    /// Holds `command.speed` until the next command; a negative or non-finite speed stops.
    fn apply(&mut self, command: &MotionCommand) -> Result<(), Self::Error> {
        let mut c = self.controls.get();
        c.speed = if command.speed.is_finite() {
            command.speed.max(0.0)
        } else {
            0.0
        };
        self.controls.set(c);
        Ok(())
    }

    fn set_oxygen(&mut self, engaged: bool) -> Result<(), Self::Error> {
        let mut c = self.controls.get();
        c.oxygen = engaged;
        self.controls.set(c);
        Ok(())
    }

    fn stop(&mut self) -> Result<(), Self::Error> {
        self.controls.set(Controls::default());
        Ok(())
    }
}

/// The simulated rig: plate physics, kerf, camera and torch state.
#[derive(Debug)]
pub struct SimRig {
    params: SimRigParams,
    plate: Plate,
    kerf: Kerf,
    renderer: Renderer,
    image: RgbImage,
    frame: u64,
    t: f64,
    position: f64,
    controls: SharedControls,
    ignition: Option<f64>,
    on_plate_since: Option<f64>,
}

/// An independent copy: the same plate, kerf, camera state (the noise of its next frames is the
/// original's) and torch commands, but actuator state of its own: the original's torch handles
/// do not command the clone; take the clone's from its [`SimRig::torch`].
impl Clone for SimRig {
    fn clone(&self) -> Self {
        Self {
            params: self.params,
            plate: self.plate.clone(),
            kerf: self.kerf.clone(),
            renderer: self.renderer.clone(),
            image: self.image.clone(),
            frame: self.frame,
            t: self.t,
            position: self.position,
            controls: SharedControls(Arc::new(Mutex::new(self.controls.get()))),
            ignition: self.ignition,
            on_plate_since: self.on_plate_since,
        }
    }
}

impl SimRig {
    /// A rig with a cold, uncut plate and the torch in the air.
    ///
    /// ```
    /// use oxycut_sim::{rig::{SimRig, SimRigParams}, thermal::PlateParams, camera::CameraParams};
    /// let params = SimRigParams {
    ///     plate: PlateParams { length: 0.03, ..PlateParams::default() },
    ///     camera: CameraParams { width: 64, height: 48, ..CameraParams::default() },
    ///     path_start: 0.01,
    ///     path_length: 0.01,
    ///     ..SimRigParams::default()
    /// };
    /// let rig = SimRig::new(params)?;
    /// assert_eq!(rig.time(), 0.0);
    /// # Ok::<(), oxycut_sim::SimError>(())
    /// ```
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] for parameters out of range, or a path that does not fit
    /// on the plate.
    pub fn new(params: SimRigParams) -> Result<Self, SimError> {
        positive("flame_sigma", params.flame_sigma)?;
        crate::non_negative("flame_power", params.flame_power)?;
        positive("fps", params.fps)?;
        positive("path_length", params.path_length)?;
        positive("max_time", params.max_time)?;
        crate::non_negative("cool_down", params.cool_down)?;
        crate::non_negative("path_start", params.path_start)?;
        crate::non_negative("kerf_step", params.kerf_step)?;
        if params.kerf_step > 0.0 && params.kerf_step < MIN_KERF_STEP {
            return Err(SimError::InvalidParameter {
                field: "kerf_step",
                value: params.kerf_step,
                reason: "must be 0 (the explicit limit) or at least 1 µs",
            });
        }
        if !(0.0..=MAX_BURN_SPREAD).contains(&params.burn_spread) {
            return Err(SimError::InvalidParameter {
                field: "burn_spread",
                value: params.burn_spread,
                reason: "must be in [0, 0.1]",
            });
        }
        if params.path_start + params.path_length > params.plate.length {
            return Err(SimError::InvalidParameter {
                field: "path_length",
                value: params.path_length,
                reason: "the path must end on the plate",
            });
        }
        let plate = Plate::new(params.plate)?;
        let kerf_params = KerfParams {
            burn_speed: params.kerf.burn_speed * burn_factor(params.seed, params.burn_spread),
            ..params.kerf
        };
        let kerf = Kerf::new(kerf_params, &plate)?.with_drop_seed(params.seed);
        let renderer = Renderer::new(params.camera, params.seed)?;
        Ok(Self {
            params,
            plate,
            kerf,
            renderer,
            image: RgbImage::new(params.camera.width, params.camera.height),
            frame: 0,
            t: 0.0,
            position: 0.0,
            controls: SharedControls::default(),
            ignition: None,
            on_plate_since: None,
        })
    }

    /// The torch handle to give [`CuttingSession::run`](oxycut::session::CuttingSession::run).
    pub fn torch(&self) -> SimTorch {
        SimTorch {
            controls: self.controls.share(),
        }
    }

    /// The parameters.
    pub fn params(&self) -> &SimRigParams {
        &self.params
    }

    /// The plate.
    pub fn plate(&self) -> &Plate {
        &self.plate
    }

    /// The kerf.
    pub fn kerf(&self) -> &Kerf {
        &self.kerf
    }

    /// Simulated time, s (the camera's clock).
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Arc length the torch has travelled along the path, m.
    pub fn position(&self) -> f64 {
        self.position
    }

    /// Ground truth: when the surface under the torch first reached the ignition temperature, s.
    pub fn ignition_time(&self) -> Option<f64> {
        self.ignition
    }

    /// When the torch arrived over the path's start, s.
    pub fn preheat_start(&self) -> Option<f64> {
        self.on_plate_since
    }

    /// The torch axis on the plate, m.
    pub fn torch_point(&self) -> (f64, f64) {
        (self.params.path_start + self.position, 0.0)
    }

    /// Advances the physics by `duration` s at the current commands: the kerf in sub-steps
    /// within the thermal stability limit (the torch moving continuously), the plate's heat
    /// balance on two time scales ([`Plate::advance_windowed`]): explicitly with the kerf in a
    /// window around the jet's reach over the interval while it cuts (or has cut), in one
    /// Runge–Kutta–Legendre super-step elsewhere and while the torch only preheats
    /// (BENCHMARKS.md, "Issue 14 item 7 (session 5)").
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] for a negative or non-finite duration.
    pub fn advance(&mut self, duration: f64) -> Result<(), SimError> {
        crate::non_negative("duration", duration)?;
        let n = self.kerf_steps(duration);
        let dt = duration / n as f64;
        let on_plate = self.frame >= self.params.approach_frames;
        if on_plate && self.on_plate_since.is_none() {
            self.on_plate_since = Some(self.t);
        }
        let c = self.controls.get();
        let ignition = self.params.kerf.ignition;
        let x0 = self.params.path_start + self.position;
        let t0 = self.t;
        // The surface under the torch at each sub-step's end, before the interval: outside the
        // window the plate is only known at both ends, so the ignition time is interpolated.
        let watch = on_plate && self.ignition.is_none();
        let surface_at = |plate: &Plate, k: usize| {
            plate
                .column_at(x0 + c.speed * dt * k as f64, 0.0)
                .and_then(|(ix, iy)| plate.surface_temperature(ix, iy))
        };
        let before: Vec<Option<f64>> = if watch {
            (1..=n).map(|k| surface_at(&self.plate, k)).collect()
        } else {
            Vec::new()
        };
        // The window: every column the kerf burns in over the interval (from `8·L_drag` behind
        // the jet to `r_j` ahead), and `WINDOW_MARGIN` on both sides, where the field the kerf
        // drives is not yet smooth. Until the first cut there is no kerf to resolve.
        // Across the cut, the kerf reaches as far as the jet's exposure (`5·r_j`, φ < 4e-6) or
        // the swept half-width, whichever is wider.
        let kp = self.params.kerf;
        let h = self.plate.params().cell;
        let (nx, ny, _) = self.plate.dims();
        let window = if on_plate && (c.oxygen || self.plate.any_open()) {
            let lo = x0 - 8.0 * kp.drag_length - WINDOW_MARGIN;
            let hi = x0 + c.speed * duration + kp.jet_radius + WINDOW_MARGIN;
            let b = ((hi / h).ceil().max(0.0) as usize).min(nx);
            let half = ((kp.swept_half_width.max(5.0 * kp.jet_radius) + WINDOW_MARGIN) / h)
                .ceil()
                .max(0.0) as usize;
            let c = self.plate.center_row();
            (
                ((lo / h).floor().max(0.0) as usize).min(b)..b,
                c.saturating_sub(half)..(c + half + 1).min(ny),
            )
        } else {
            (0..0, 0..0)
        };
        let (speed, power, sigma) = (c.speed, self.params.flame_power, self.params.flame_sigma);
        let flame_at = |t: f64| {
            on_plate.then_some(Flame {
                x: x0 + speed * t,
                y: 0.0,
                power,
                sigma,
            })
        };
        let (kerf, position, clock) = (&mut self.kerf, &mut self.position, &mut self.t);
        let (path_start, oxygen) = (self.params.path_start, c.oxygen && on_plate);
        let mut kerf_step = |plate: &mut Plate, _k: usize| -> Result<(), SimError> {
            let jet = Jet {
                x: path_start + *position + 0.5 * speed * dt,
                y: 0.0,
                oxygen,
            };
            *clock += dt;
            kerf.step(plate, dt, &jet)?;
            *position += speed * dt;
            Ok(())
        };
        self.plate.advance_windowed(
            SuperStep::Rkl1,
            duration,
            n,
            window,
            &flame_at,
            &mut kerf_step,
        )?;
        if watch {
            for (k, t_before) in (1..=n).zip(before) {
                let f = k as f64 / n as f64;
                let t = match (t_before, surface_at(&self.plate, k)) {
                    (Some(a), Some(b)) => Some(a + (b - a) * f),
                    (a, b) => b.or(a),
                };
                if t.is_some_and(|t| t >= ignition) {
                    self.ignition = Some(t0 + dt * k as f64);
                    break;
                }
            }
        }
        Ok(())
    }

    /// How many kerf steps `duration` s takes ([`SimRigParams::kerf_step`]).
    fn kerf_steps(&self, duration: f64) -> usize {
        let step = if self.params.kerf_step > 0.0 {
            self.params.kerf_step
        } else {
            0.95 * self.plate.stable_dt()
        };
        (duration / step).ceil().max(1.0) as usize
    }

    /// Lifts the torch away (flame, oxygen and motion off), lets the plate cool until no melt
    /// is liquid (at most `cool_down` s), freezes what is left and inspects the cut along the
    /// path (paper §7: cooled, backlit plates).
    ///
    /// # Errors
    /// Only for an internal step error (none with valid parameters).
    pub fn finish(&mut self) -> Result<CutOutcome, SimError> {
        self.controls.set(Controls::default());
        let jet = Jet {
            x: -1.0,
            y: 0.0,
            oxygen: false,
        };
        let chunk = 0.05;
        let mut waited = 0.0;
        while self.kerf.any_molten(&self.plate) && waited < self.params.cool_down {
            let n = self.kerf_steps(chunk);
            let dt = chunk / n as f64;
            for _ in 0..n {
                if self.params.kerf_step > 0.0 {
                    self.plate.super_step(dt, None)?;
                } else {
                    self.plate.step(dt, None)?;
                }
                self.t += dt;
                self.kerf.step(&mut self.plate, dt, &jet)?;
            }
            waited += chunk;
        }
        Ok(self.outcome())
    }

    /// The cut along the path as it stands now.
    pub fn outcome(&self) -> CutOutcome {
        let start = self.params.path_start;
        self.kerf
            .outcome(&self.plate, start, start + self.params.path_length)
    }

    /// How near each station of the path is to being sealed at inspection
    /// ([`Kerf::bridges`]).
    pub fn bridges(&self) -> Vec<crate::kerf::Bridge> {
        let start = self.params.path_start;
        self.kerf
            .bridges(&self.plate, start, start + self.params.path_length)
    }

    /// Which columns are cut through (row-major `ny × nx`), for a backlit view.
    pub fn through_map(&self) -> Vec<bool> {
        let (nx, ny, nz) = self.plate.dims();
        (0..ny)
            .flat_map(|iy| (0..nx).map(move |ix| (ix, iy)))
            .map(|(ix, iy)| {
                (0..nz)
                    .filter_map(|iz| self.plate.index(ix, iy, iz))
                    .all(|i| self.plate.is_open(i))
            })
            .collect()
    }
}

/// A simulator error seen through the rig's camera is a device failure of kind
/// [`ErrorKind::Other`]: the session aborts with `Fault::Camera`.
impl oxycut::hardware::Error for SimError {
    fn kind(&self) -> ErrorKind {
        ErrorKind::Other
    }
}

impl ErrorType for SimRig {
    type Error = SimError;
}

impl Camera for SimRig {
    /// The next frame after one frame interval of physics; `Ok(None)` (end of stream) once
    /// `max_time` is reached. A physics error (an invalid step) is returned as the error, not as
    /// an end of stream: the session reports it as `Fault::Camera`.
    fn next_frame(&mut self) -> Result<Option<Frame<'_>>, Self::Error> {
        if self.t >= self.params.max_time {
            return Ok(None);
        }
        if self.frame > 0 {
            self.advance(1.0 / self.params.fps)?;
        }
        let on_plate = self.frame >= self.params.approach_frames;
        let torch = if on_plate {
            self.torch_point()
        } else {
            (-1.0, 0.0) // in the air: nothing but the flame in view
        };
        let cutting = on_plate && self.controls.get().oxygen;
        self.renderer
            .render_into(&self.plate, torch, self.frame, cutting, &mut self.image);
        self.frame += 1;
        Ok(Some(Frame {
            timestamp: self.t,
            image: FrameView::from(&self.image),
        }))
    }
}

/// Never fails (the error type is the camera's, shared through [`ErrorType`]).
impl Torch for SimRig {
    fn apply(&mut self, command: &MotionCommand) -> Result<(), Self::Error> {
        self.torch().apply(command).map_err(|e| match e {})
    }
    fn set_oxygen(&mut self, engaged: bool) -> Result<(), Self::Error> {
        self.torch().set_oxygen(engaged).map_err(|e| match e {})
    }
    fn stop(&mut self) -> Result<(), Self::Error> {
        self.torch().stop().map_err(|e| match e {})
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use oxycut::hardware::Error as _;

    /// A small rig on a short plate.
    fn small(fps: f64) -> Result<SimRig, SimError> {
        SimRig::new(SimRigParams {
            plate: PlateParams {
                length: 0.03,
                ..PlateParams::default()
            },
            camera: CameraParams {
                width: 64,
                height: 48,
                ..CameraParams::default()
            },
            path_start: 0.01,
            path_length: 0.01,
            approach_frames: 0,
            fps,
            ..SimRigParams::default()
        })
    }

    #[test]
    fn a_kerf_step_must_be_a_duration() {
        for bad in [-1e-3, f64::NAN, f64::INFINITY, 1e-300, 0.5e-6] {
            let params = SimRigParams {
                kerf_step: bad,
                ..SimRigParams::default()
            };
            assert!(SimRig::new(params).is_err(), "{bad}");
        }
    }

    #[test]
    fn frames_advance_the_clock_by_one_interval() -> Result<(), SimError> {
        let mut rig = small(30.0)?;
        for k in 0..3 {
            let frame = rig.next_frame()?.map(|f| f.timestamp);
            let t = frame.unwrap_or(f64::NAN);
            assert!((t - f64::from(k) / 30.0).abs() < 1e-12, "frame {k} at {t}");
        }
        Ok(())
    }

    #[test]
    fn a_clone_renders_what_the_original_would_and_has_its_own_torch() -> Result<(), SimError> {
        let mut rig = small(30.0)?;
        let mut torch = rig.torch();
        for _ in 0..3 {
            rig.next_frame()?;
        }
        let Ok(()) = torch.set_oxygen(true);
        let mut copy = rig.clone();
        let mut copy_torch = copy.torch();
        for _ in 0..3 {
            let a = rig
                .next_frame()?
                .map(|f| (f.timestamp, f.image.to_rgb_image()));
            let b = copy
                .next_frame()?
                .map(|f| (f.timestamp, f.image.to_rgb_image()));
            assert!(a.is_some() && a == b);
        }
        assert_eq!(copy.plate().temperatures(), rig.plate().temperatures());
        // Commands to one reach only that one.
        let Ok(()) = copy_torch.stop();
        assert!(rig.controls.get().oxygen && !copy.controls.get().oxygen);
        let path = oxycut::path::CutPath::straight(
            nalgebra::Point3::origin(),
            nalgebra::Point3::new(0.01, 0.0, 0.0),
        )
        .map_err(|e| SimError::Session(e.to_string()))?;
        let Ok(()) = torch.apply(&path.command(0.0, 0.01));
        assert_eq!(
            (rig.controls.get().speed, copy.controls.get().speed),
            (0.01, 0.0)
        );
        Ok(())
    }

    #[test]
    fn a_physics_error_is_a_camera_error_not_the_end_of_the_stream() -> Result<(), SimError> {
        // A positive but subnormal frame rate passes `new`; its frame interval is infinite,
        // which the physics rejects at the second frame.
        let mut rig = small(1e-310)?;
        assert!(rig.next_frame()?.is_some());
        match rig.next_frame() {
            Err(e) => assert_eq!(e.kind(), ErrorKind::Other),
            Ok(frame) => panic!("a physics error became {:?}", frame.map(|f| f.timestamp)),
        }
        Ok(())
    }

    #[test]
    fn a_physics_error_aborts_the_session_with_a_camera_fault() -> Result<(), SimError> {
        use nalgebra::Point3;
        use oxycut::{
            path::CutPath,
            session::{CuttingSession, Fault, SessionParams, StopReason},
            telemetry::Sample,
        };
        let mut rig = small(1e-310)?;
        let mut torch = rig.torch();
        let path = CutPath::straight(Point3::origin(), Point3::new(0.01, 0.0, 0.0))
            .map_err(|e| SimError::Session(e.to_string()))?;
        let mut session = CuttingSession::new(SessionParams::default(), path)
            .map_err(|e| SimError::Session(e.to_string()))?;
        let mut samples: Vec<Sample> = Vec::new();
        let reason = session.run(&mut rig, &mut torch, &mut samples);
        assert!(
            matches!(
                reason,
                StopReason::Fault(Fault::Camera {
                    kind: ErrorKind::Other,
                    ..
                })
            ),
            "{reason:?}"
        );
        assert_eq!(samples.last().map(|s| s.velocity), Some(0.0));
        Ok(())
    }

    /// The seed draws a run's burn rate only with a spread, from a stream of its own: without
    /// one the kerf burns at the nominal rate on every seed; with one the rate is fixed by the
    /// seed, differs between seeds, stays within the draw's bounds, and the camera's frames are
    /// the same as without it.
    #[test]
    fn a_burn_spread_draws_each_runs_burn_rate_from_its_seed() -> Result<(), SimError> {
        let nominal = KerfParams::default().burn_speed;
        let rig = |seed: u64, burn_spread: f64| {
            let mut r = small(30.0)?;
            r = SimRig::new(SimRigParams {
                seed,
                burn_spread,
                ..*r.params()
            })?;
            Ok::<_, SimError>(r)
        };
        for seed in 1..=5 {
            assert_eq!(rig(seed, 0.0)?.kerf().params().burn_speed, nominal);
        }
        let rates: Vec<f64> = (1..=20)
            .map(|seed| rig(seed, 0.015).map(|r| r.kerf().params().burn_speed))
            .collect::<Result<_, _>>()?;
        assert_eq!(rig(3, 0.015)?.kerf().params().burn_speed, rates[2]);
        let bound = 0.015 * 2.0 * 3f64.sqrt();
        assert!(
            rates.iter().all(|r| (r / nominal - 1.0).abs() <= bound),
            "{rates:?}"
        );
        let distinct = rates
            .iter()
            .filter(|r| rates.iter().filter(|q| q == r).count() == 1)
            .count();
        assert_eq!(distinct, rates.len(), "{rates:?}");
        // Centred and of the stated spread: the mean within 3σ/√20 of the nominal rate, the
        // draws' standard deviation within a factor 1.5 of 1.5 % (measured −0.44 %, 1.18 %).
        let dev: Vec<f64> = rates.iter().map(|r| r / nominal - 1.0).collect();
        let mean = dev.iter().sum::<f64>() / 20.0;
        let sd = (dev.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / 20.0).sqrt();
        assert!(
            mean.abs() < 3.0 * 0.015 / 20f64.sqrt(),
            "mean deviation {mean}"
        );
        assert!(sd > 0.015 / 1.5 && sd < 0.015 * 1.5, "spread {sd}");
        let (mut a, mut b) = (rig(7, 0.0)?, rig(7, 0.05)?);
        for _ in 0..3 {
            let fa = a.next_frame()?.map(|f| f.image.to_rgb_image());
            let fb = b.next_frame()?.map(|f| f.image.to_rgb_image());
            assert!(fa.is_some() && fa == fb);
        }
        for bad in [-0.01, 0.11, f64::NAN] {
            assert!(rig(1, bad).is_err(), "{bad}");
        }
        Ok(())
    }
}

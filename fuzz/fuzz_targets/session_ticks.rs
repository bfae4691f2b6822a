//! Any sequence of frames, timestamps, actuator results and operator calls fed to the session:
//! with any controller and supervisor parameters, in the closed loop or the open-loop test mode:
//! invalid parameters are typed errors, every output is finite and within that mode's limits, and
//! every stop leaves oxygen off and speed 0.
#![no_main]

mod input;
#[path = "../../tests/common/invariants.rs"]
mod invariants;

use std::sync::OnceLock;

use image::{Rgb, RgbImage};
use input::Input;
use libfuzzer_sys::fuzz_target;
use nalgebra::Point3;
use oxycut::conditioning::PreheatParams;
use oxycut::control::{ControlLaw, ControlParams, SettledParams};
use oxycut::hardware::{ErrorKind, Frame};
use oxycut::path::CutPath;
use oxycut::session::{Conditioning, CuttingSession, OpenLoop, SessionParams, SupervisorParams};
use oxycut::state::StateReference;
use oxycut::synthetic::{flame_frame, SyntheticPool};
use oxycut::vision::{CalibrationParams, FrameView};

fn images() -> &'static [RgbImage] {
    static IMAGES: OnceLock<Vec<RgbImage>> = OnceLock::new();
    IMAGES.get_or_init(|| {
        let pool = |radius| {
            SyntheticPool {
                center: (80.0, 60.0),
                radius,
                ..SyntheticPool::default()
            }
            .render(160, 120)
        };
        vec![
            flame_frame(160, 120, (80.0, 60.0), 4.0, 1),
            pool(25.0),
            pool(6.0),
            pool(45.0),
            RgbImage::new(160, 120),
            RgbImage::from_pixel(160, 120, Rgb([255, 255, 255])),
            RgbImage::new(80, 60),
        ]
    })
}

/// Controller, supervisor and open-loop parameters from the bytes: mostly the paper's, sometimes
/// scaled, sometimes anything (then construction must be a typed error, never a panic).
fn control(u: &mut Input) -> ControlParams {
    ControlParams {
        gain: u.f64_near(2.0),
        reference: StateReference {
            convexity: u.f64_near(0.95),
            intensity: u.f64_near(0.25),
            lambda: u.f64_near(0.5),
        },
        v_max: u.f64_near(0.02),
        a_max: u.f64_near(0.008),
        filter: (u.u8() % 4 == 0).then(|| u.f64_near(0.5)),
        law: if u.u8() % 2 == 0 {
            ControlLaw::Paper
        } else {
            ControlLaw::Settled
        },
        settled: SettledParams {
            integral_gain: u.f64_near(0.01),
            proportional_gain: u.f64_near(0.003),
            filter_time: u.f64_near(0.1),
            dead_time: u.f64_near(1.0),
            lead_time: u.f64_near(0.5),
            slope_time: u.f64_near(0.3),
            excess_integral_gain: u.f64_near(0.025),
        },
    }
}

fn supervisor(u: &mut Input) -> SupervisorParams {
    SupervisorParams {
        frame_timeout: u.f64_near(0.5),
        first_frame_timeout: u.f64_near(5.0),
        max_dt: u.f64_near(0.25),
        pool_lost_grace: u.f64_near(1.0),
        min_state: u.f64_near(0.2),
        max_following_error: u.f64_near(0.005),
    }
}

fn open_loop(u: &mut Input) -> Option<OpenLoop> {
    match u.u8() % 4 {
        0 | 1 => None,
        2 => Some(OpenLoop::step(u.f64_near(0.032))),
        _ => Some(OpenLoop {
            speed: u.f64_near(0.032),
            max_speed: u.f64_near(0.05),
            ramp: Some(u.f64_near(0.01)),
        }),
    }
}

fuzz_target!(|data: &[u8]| {
    let mut u = Input(data);
    let conditioning = match u.u8() % 3 {
        0 => Conditioning::Frames(usize::from(u.u8() % 8)),
        1 => Conditioning::Automatic(PreheatParams {
            readiness: 0.5,
            hold: 0.1,
            timeout: 2.0,
        }),
        _ => Conditioning::External { timeout: 1.5 },
    };
    let params = SessionParams {
        calibration: CalibrationParams {
            frames: 1 + usize::from(u.u8() % 3),
            max_spread: 2.0,
        },
        conditioning,
        control: control(&mut u),
        supervisor: supervisor(&mut u),
        ..SessionParams::default()
    };
    let open_loop = open_loop(&mut u);
    let length = 0.0005 + f64::from(u.u8()) * 1e-4;
    let path =
        CutPath::straight(Point3::origin(), Point3::new(length, 0.0, 0.0)).expect("valid path");
    let session = CuttingSession::new(params, path).and_then(|s| match open_loop {
        Some(o) => s.with_open_loop(o),
        None => Ok(s),
    });
    let valid = params.control.validate().is_ok()
        && params.supervisor.validate().is_ok()
        && open_loop.is_none_or(|o| o.validate().is_ok());
    let mut session = match session {
        Ok(session) => session,
        Err(e) => {
            assert!(!valid, "valid parameters rejected: {e}");
            return;
        }
    };
    assert!(
        valid,
        "invalid parameters accepted: {params:?} {open_loop:?}"
    );
    let mut checker = invariants::Checker::new(invariants::Limits::of(&params, open_loop));
    let images = images();
    let mut t = f64::from(u.u8());
    while !u.rest().is_empty() {
        let was_stopped = session.phase().is_stopped();
        let op = u.u8();
        let out = match op {
            0..=219 => {
                t += match u.u8() % 16 {
                    0..=9 => 1.0 / 30.0,
                    10 => 0.0,
                    11 => -0.01,
                    12 => f64::NAN,
                    13 => 0.3,
                    14 => 1e-9,
                    _ => u.f64_near(0.01),
                };
                let image = &images[usize::from(op) % images.len()];
                Some(session.tick(Frame {
                    timestamp: t,
                    image: FrameView::from(image),
                }))
            }
            220..=229 => Some(session.actuator_fault(ErrorKind::Other, "injected")),
            230..=239 => session.watchdog(t + f64::from(u.u8()) / 20.0),
            240..=249 => {
                session.trigger_control();
                None
            }
            _ => Some(session.request_stop()),
        };
        if let Some(out) = out {
            if let Err(e) = checker.check(&out, was_stopped) {
                panic!("{e}");
            }
        }
        if session.phase().is_stopped() {
            assert!(session.stop_reason().is_some());
        }
    }
});

//! Any sequence of frames, timestamps, actuator results and operator calls fed to the session:
//! every output is finite and within the limits, and every stop leaves oxygen off and speed 0.
#![no_main]

#[path = "../../tests/common/invariants.rs"]
mod invariants;
mod input;

use std::sync::OnceLock;

use image::{Rgb, RgbImage};
use input::Input;
use libfuzzer_sys::fuzz_target;
use nalgebra::Point3;
use oxycut::conditioning::PreheatParams;
use oxycut::hardware::{ErrorKind, Frame};
use oxycut::path::CutPath;
use oxycut::session::{Conditioning, CuttingSession, SessionParams};
use oxycut::synthetic::{flame_frame, SyntheticPool};
use oxycut::vision::{CalibrationParams, RgbView};

fn images() -> &'static [RgbImage] {
    static IMAGES: OnceLock<Vec<RgbImage>> = OnceLock::new();
    IMAGES.get_or_init(|| {
        let pool = |radius| SyntheticPool { center: (80.0, 60.0), radius, ..SyntheticPool::default() }.render(160, 120);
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

fuzz_target!(|data: &[u8]| {
    let mut u = Input(data);
    let conditioning = match u.u8() % 3 {
        0 => Conditioning::Frames(usize::from(u.u8() % 8)),
        1 => Conditioning::Automatic(PreheatParams { readiness: 0.5, hold: 0.1, timeout: 2.0 }),
        _ => Conditioning::External,
    };
    let params = SessionParams {
        calibration: CalibrationParams { frames: 1 + usize::from(u.u8() % 3), max_spread: 2.0 },
        conditioning,
        ..SessionParams::default()
    };
    let length = 0.0005 + f64::from(u.u8()) * 1e-4;
    let path = CutPath::straight(Point3::origin(), Point3::new(length, 0.0, 0.0)).expect("valid path");
    let mut session = CuttingSession::new(params, path).expect("valid parameters");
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
                Some(session.tick(Frame { timestamp: t, image: RgbView::from(image) }))
            }
            220..=229 => Some(session.actuator_fault(ErrorKind::Other, "injected")),
            230..=239 => session.watchdog(t + f64::from(u.u8()) / 200.0),
            240..=249 => {
                session.trigger_control();
                None
            }
            _ => Some(session.request_stop()),
        };
        if let Some(out) = out {
            if let Err(e) = invariants::check_output(&out, &params, was_stopped) {
                panic!("{e}");
            }
        }
    }
});

//! Bounded property versions of the fuzz targets (`fuzz/`): arbitrary frames and parameters
//! through the public constructors, and arbitrary tick sequences through the session.

mod common;

use common::invariants::{check_features, check_output};
use image::{Rgb, RgbImage};
use nalgebra::Point3;
use oxycut::conditioning::PreheatParams;
use oxycut::hardware::{ErrorKind, Frame};
use oxycut::path::CutPath;
use oxycut::session::{Conditioning, CuttingSession, SessionParams};
use oxycut::synthetic::{flame_frame, SyntheticPool};
use oxycut::vision::{
    analyze_frame, Calibration, CalibrationParams, Centroid, ColorWeights, FrameAnalyzer, RgbView,
    Thresholds, VisionParams,
};
use proptest::prelude::*;

/// Any f64, with the special values well represented.
fn any_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(0.0),
        Just(-0.0),
        Just(f64::MIN_POSITIVE),
        Just(f64::MAX),
        Just(1e-300),
        -1e3..1e3f64,
        any::<f64>(),
    ]
}

/// Mostly `typical`, sometimes anything: so that valid parameter sets occur often.
fn or_any(typical: f64) -> impl Strategy<Value = f64> {
    prop_oneof![3 => Just(typical), 1 => any_f64()]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    /// The `analyze_frame` fuzz target, bounded: any buffer, any parameters.
    #[test]
    fn any_frame_and_parameters(
        w in 0u32..48, h in 0u32..48, pad in 0usize..5, bytes in prop::collection::vec(any::<u8>(), 0..8000),
        t in any::<[u8; 3]>(), sig in (or_any(30.0), or_any(30.0)), wts in (or_any(0.01), or_any(0.04), or_any(0.16)),
        md in or_any(60.0), sat in or_any(10.0), lambda in or_any(0.5), c in (or_any(20.0), or_any(20.0)), base in or_any(1.0),
    ) {
        let params = VisionParams {
            thresholds: Thresholds { red: t[0], green: t[1], blue: t[2] },
            sigma_x: sig.0, sigma_y: sig.1,
            weights: ColorWeights { red: wts.0, green: wts.1, blue: wts.2 },
            max_distance: md, saturation: sat, lambda,
        };
        let cal = Calibration { centroid: Centroid::new(c.0, c.1), baseline: base };
        let Ok(view) = RgbView::new(w, h, 3 * w as usize + pad, &bytes) else { return Ok(()) };
        match FrameAnalyzer::new(params, cal) {
            Err(_) => prop_assert!(analyze_frame(view, &params, &cal).is_err()),
            Ok(mut analyzer) => {
                let fast = analyzer.analyze(view);
                check_features(&fast, &params).map_err(TestCaseError::fail)?;
                let reference = analyze_frame(view, &params, &cal).map_err(|e| TestCaseError::fail(e.to_string()))?;
                prop_assert_eq!(fast.shape, reference.shape);
            }
        }
    }
}

#[derive(Debug, Clone)]
enum Step {
    Frame { dt: f64, image: usize },
    ActuatorFault,
    Watchdog(f64),
    Trigger,
    Stop,
}

fn step() -> impl Strategy<Value = Step> {
    let dt = prop_oneof![
        40 => Just(1.0 / 30.0), 1 => Just(0.0), 1 => Just(-0.01), 1 => Just(f64::NAN),
        1 => Just(0.3), 1 => Just(1e-9), 1 => Just(f64::INFINITY), 2 => 0.0..0.3f64,
    ];
    prop_oneof![
        30 => (dt, prop_oneof![1 => 0usize..6, 4 => 1usize..3]).prop_map(|(dt, image)| Step::Frame { dt, image }),
        1 => Just(Step::ActuatorFault),
        1 => (0.0..1.0f64).prop_map(Step::Watchdog),
        2 => Just(Step::Trigger),
        1 => Just(Step::Stop),
    ]
}

fn images() -> Vec<RgbImage> {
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
        RgbImage::new(160, 120),
        RgbImage::from_pixel(160, 120, Rgb([255, 255, 255])),
        RgbImage::new(80, 60),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    /// The `session_ticks` fuzz target, bounded: any sequence of frames, timestamps, actuator
    /// results and operator calls keeps every output safe.
    #[test]
    fn any_tick_sequence_is_safe(steps in prop::collection::vec(step(), 0..120), mode in 0u8..3, length in 0.001..0.05f64) {
        let conditioning = match mode {
            0 => Conditioning::Frames(3),
            1 => Conditioning::Automatic(PreheatParams { readiness: 0.5, hold: 0.1, timeout: 2.0 }),
            _ => Conditioning::External { timeout: 1.5 },
        };
        let params = SessionParams {
            calibration: CalibrationParams { frames: 2, max_spread: 2.0 },
            conditioning,
            ..SessionParams::default()
        };
        let path = CutPath::straight(Point3::origin(), Point3::new(length, 0.0, 0.0)).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let mut session = CuttingSession::new(params, path).map_err(|e| TestCaseError::fail(e.to_string()))?;
        let images = images();
        let mut t = 0.0;
        // A good start (calibration on the flame, a hot pool), then anything.
        let prefix = [0, 0, 1, 1, 1, 1].map(|image| Step::Frame { dt: 1.0 / 30.0, image });
        for step in prefix.into_iter().chain(steps) {
            let was_stopped = session.phase().is_stopped();
            let out = match step {
                Step::Frame { dt, image } => {
                    t += dt;
                    let image = &images[image];
                    Some(session.tick(Frame { timestamp: t, image: RgbView::from(image) }))
                }
                Step::ActuatorFault => Some(session.actuator_fault(ErrorKind::Other, "injected")),
                Step::Watchdog(extra) => session.watchdog(t + extra),
                Step::Trigger => { session.trigger_control(); None }
                Step::Stop => Some(session.request_stop()),
            };
            if let Some(out) = out {
                check_output(&out, &params, was_stopped).map_err(TestCaseError::fail)?;
            }
        }
    }
}

//! Any dimensions, stride, bytes, parameters and centroid through the public constructors:
//! either a typed error, or features in range that equal the free functions': the same pool,
//! and a raw intensity within `window_error_bound` of the full-frame sum (rounding aside),
//! bit-identical when the ±6σ window covers the frame.
#![no_main]

mod input;
#[path = "../../tests/common/invariants.rs"]
mod invariants;

use input::Input;
use libfuzzer_sys::fuzz_target;
use oxycut::vision::intensity::{window_error_bound, window_range};
use oxycut::vision::{
    analyze_frame, Calibration, Centroid, ColorWeights, FrameAnalyzer, FrameView, Thresholds,
    VisionParams,
};

fuzz_target!(|data: &[u8]| {
    let mut u = Input(data);
    let (w, h, pad) = (
        u32::from(u.u8() % 64),
        u32::from(u.u8() % 64),
        usize::from(u.u8() % 8),
    );
    let params = VisionParams {
        thresholds: Thresholds {
            red: u.u8(),
            green: u.u8(),
            blue: u.u8(),
        },
        sigma_x: u.f64_near(30.0),
        sigma_y: u.f64_near(30.0),
        weights: ColorWeights {
            red: u.f64_near(0.01),
            green: u.f64_near(0.04),
            blue: u.f64_near(0.16),
        },
        max_distance: u.f64_near(60.0),
        saturation: u.f64_near(10.0),
        lambda: u.f64_near(0.5),
    };
    let cal = Calibration {
        centroid: Centroid::new(u.f64_near(20.0), u.f64_near(20.0)),
        baseline: u.f64_near(1.0),
    };
    let Ok(view) = FrameView::rgb8(w, h, 3 * w as usize + pad, u.rest()) else {
        return;
    };
    match FrameAnalyzer::new(params, cal) {
        Err(_) => assert!(
            analyze_frame(view, &params, &cal).is_err(),
            "free function accepted what the analyzer refused"
        ),
        Ok(mut analyzer) => {
            let fast = analyzer.analyze(view);
            if let Err(e) = invariants::check_features(&fast, &params) {
                panic!("{e}: {params:?} {cal:?}");
            }
            let reference = analyze_frame(view, &params, &cal).expect("valid parameters");
            assert_eq!(fast.shape, reference.shape);
            assert_eq!(fast.contour, reference.contour);
            assert_eq!(fast.hull, reference.hull);
            let (fx, rx) = (fast.raw_intensity, reference.raw_intensity);
            let covers = window_range(cal.centroid.x, params.sigma_x, w) == (0..w)
                && window_range(cal.centroid.y, params.sigma_y, h) == (0..h);
            if covers {
                assert_eq!(
                    fx.to_bits(),
                    rx.to_bits(),
                    "window covers the frame: {fx} vs {rx}"
                );
            } else {
                // Every term is ≥ 0, so the sums' rounding is relative to the reference.
                let bound = window_error_bound(params.sigma_x, params.sigma_y, params.weights.blue)
                    + 1e-12 * rx;
                assert!(
                    (fx - rx).abs() <= bound,
                    "raw intensity {fx} vs {rx}: error above the bound {bound}"
                );
            }
        }
    }
});

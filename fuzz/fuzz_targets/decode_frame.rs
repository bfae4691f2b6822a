//! Every pixel format decoder: any declared format, size, stride (or separate planes) and bytes
//! through the public constructors give a typed error, or a view whose every pixel converts, and
//! whose features are valid and equal those of its exact RGB8 expansion (fast path and reference).
#![no_main]

mod input;
#[path = "../../tests/common/invariants.rs"]
mod invariants;

use input::Input;
use libfuzzer_sys::fuzz_target;
use oxycut::vision::intensity::{window_error_bound, window_range};
use oxycut::vision::{
    analyze_frame, Calibration, Centroid, FrameAnalyzer, FrameView, PixelFormat, Plane, Thresholds,
    VisionParams,
};

fuzz_target!(|data: &[u8]| {
    let mut u = Input(data);
    let format = PixelFormat::ALL[usize::from(u.u8()) % PixelFormat::ALL.len()];
    // Widths past 66 reach the whole-span walks (64 pixels and their neighbours).
    let (w, h) = (u32::from(u.u8() % 160), u32::from(u.u8() % 48));
    let stride = usize::from(u.u8()) + usize::from(u.u8() % 4) * 64;
    let separate = u.u8() % 4 == 0;
    let params = VisionParams {
        thresholds: Thresholds {
            red: u.u8(),
            green: u.u8(),
            blue: u.u8(),
        },
        sigma_x: if u.u8() % 2 == 0 { 30.0 } else { 4.0 },
        ..VisionParams::default()
    };
    let cal = Calibration {
        centroid: Centroid::new(u.f64_near(20.0), u.f64_near(20.0)),
        baseline: 1.0,
    };
    let bytes = u.rest();
    let view = if separate {
        // Three planes cut from the bytes, each with the same stride.
        let third = bytes.len() / 3;
        let planes: Vec<Plane> = (0..format.plane_count())
            .map(|k| Plane {
                data: &bytes[k * third..(k + 1) * third],
                stride,
            })
            .collect();
        FrameView::from_planes(format, w, h, &planes)
    } else {
        FrameView::new(format, w, h, stride, bytes)
    };
    let Ok(view) = view else { return };
    assert_eq!(view.dimensions(), (w, h));
    let rgb = view.to_rgb_image();
    assert_eq!(rgb.dimensions(), (w, h));
    for (x, y, p) in rgb.enumerate_pixels() {
        assert_eq!(view.pixel(x, y), Some(p.0));
    }
    let Ok(mut analyzer) = FrameAnalyzer::new(params, cal) else {
        assert!(analyze_frame(view, &params, &cal).is_err());
        return;
    };
    let fast = analyzer.analyze(view);
    if let Err(e) = invariants::check_features(&fast, &params) {
        panic!("{e}: {format} {w}x{h} {params:?} {cal:?}");
    }
    assert_eq!(
        fast,
        analyzer.analyze(&rgb),
        "{format} {w}x{h}: features differ from the RGB expansion's"
    );
    let reference = analyze_frame(view, &params, &cal).expect("valid parameters");
    assert_eq!(
        reference,
        analyze_frame(&rgb, &params, &cal).expect("valid parameters")
    );
    assert_eq!(fast.shape, reference.shape);
    let covers = window_range(cal.centroid.x, params.sigma_x, w) == (0..w)
        && window_range(cal.centroid.y, params.sigma_y, h) == (0..h);
    let (fx, rx) = (fast.raw_intensity, reference.raw_intensity);
    if covers {
        assert_eq!(fx.to_bits(), rx.to_bits());
    } else {
        let bound =
            window_error_bound(params.sigma_x, params.sigma_y, params.weights.blue) + 1e-12 * rx;
        assert!((fx - rx).abs() <= bound, "{fx} vs {rx}");
    }
});

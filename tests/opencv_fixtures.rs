//! The vision feedback against OpenCV on the fixture frames in `testdata/` (values computed by
//! `testdata/opencv_reference.py`; see `testdata/README.md`). A missing fixture fails the test.

use std::path::Path;

use oxycut::vision::{analyze_frame, Calibration, Centroid, VisionParams};

/// Compares every row of `dir/expected.csv` with the crate's features for that frame.
fn check_against_opencv(dir: &str, centroid: Centroid) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let expected = root.join(dir).join("expected.csv");
    let text = std::fs::read_to_string(&expected)
        .unwrap_or_else(|e| panic!("fixture {}: {e}", expected.display()));
    let params = VisionParams::default(); // thresholds 200, sigma 30, max distance 60
    let cal = Calibration {
        centroid,
        baseline: 50.0,
    };
    let mut rows = 0;
    for line in text.lines().skip(1) {
        let fields: Vec<&str> = line.split(',').collect();
        let [frame, pool, area, hull, convexity, raw, intensity, state] = fields[..] else {
            panic!("malformed row {line:?}");
        };
        let image = image::open(root.join(frame))
            .unwrap_or_else(|e| panic!("{frame}: {e}"))
            .to_rgb8();
        let got = analyze_frame(&image, &params, &cal).unwrap_or_else(|e| panic!("{e}"));
        let num = |s: &str| {
            s.parse::<f64>()
                .unwrap_or_else(|e| panic!("{frame}: {s:?}: {e}"))
        };
        assert_eq!(got.pool_found(), pool == "1", "{frame}: pool found");
        if let Some(shape) = got.shape {
            assert_eq!(shape.contour_area, num(area), "{frame}: contour area");
            assert_eq!(shape.hull_area, num(hull), "{frame}: hull area");
            let c = num(convexity);
            assert!(
                (shape.convexity - c).abs() <= 1e-12 * c.abs().max(1e-300),
                "{frame}: convexity {} vs {c}",
                shape.convexity
            );
        }
        let raw = num(raw);
        assert!(
            (got.raw_intensity - raw).abs() <= 1e-9 * raw.abs() + 1e-12,
            "{frame}: raw intensity {} vs {raw}",
            got.raw_intensity
        );
        assert!(
            (got.intensity - num(intensity)).abs() <= 1e-9,
            "{frame}: intensity"
        );
        assert!((got.state - num(state)).abs() <= 1e-9, "{frame}: state");
        rows += 1;
    }
    assert!(rows > 0, "{}: no rows", expected.display());
}

#[test]
fn fixture_frames_match_opencv() {
    check_against_opencv("testdata/frames", Centroid::new(80.25, 60.5));
}

#[test]
fn blobs_exactly_at_the_max_distance_match_opencv() {
    check_against_opencv("testdata/frames_exact60", Centroid::new(80.0, 60.0));
}

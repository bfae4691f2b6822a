//! The cases that must come out right (issue: vision core), on whole RGB frames, with values
//! worked out by hand. OpenCV's values for the same shapes are in `testdata/frames/expected.csv`
//! (see `tests/opencv_fixtures.rs`).

use image::{Rgb, RgbImage};
use oxycut::vision::{analyze_frame, Calibration, Centroid, PoolFeatures, VisionParams};

const BLUE: Rgb<u8> = Rgb([250, 250, 250]);
const GREEN: Rgb<u8> = Rgb([250, 250, 100]);

fn frame(w: u32, h: u32, blue: impl Fn(u32, u32) -> bool) -> RgbImage {
    RgbImage::from_fn(w, h, |x, y| if blue(x, y) { BLUE } else { Rgb([0, 0, 0]) })
}

fn analyze(frame: &RgbImage, cx: f64, cy: f64) -> PoolFeatures {
    let cal = Calibration {
        centroid: Centroid::new(cx, cy),
        baseline: 50.0,
    };
    analyze_frame(frame, &VisionParams::default(), &cal).unwrap_or_else(|e| panic!("{e}"))
}

fn areas(f: &PoolFeatures) -> Option<(f64, f64)> {
    f.shape.map(|s| (s.contour_area, s.hull_area))
}

#[test]
fn blobs_touching_each_edge_and_corner() {
    // A 5x4 rectangle flush with each edge in turn: |K| = 4·3 = 12, wherever it sits.
    for (x0, y0) in [(0, 10), (15, 0), (35, 10), (15, 26), (0, 0), (35, 26)] {
        let f = frame(40, 30, |x, y| {
            (x0..x0 + 5).contains(&x) && (y0..y0 + 4).contains(&y)
        });
        let f = analyze(&f, 20.0, 15.0);
        assert_eq!(areas(&f), Some((12.0, 12.0)), "rectangle at ({x0}, {y0})");
    }
}

#[test]
fn blob_filling_whole_rows() {
    // Rows 10..20 of a 64-wide frame: a 63 x 9 rectangle between pixel centres.
    let f = analyze(&frame(64, 48, |_, y| (10..20).contains(&y)), 32.0, 30.0);
    assert_eq!(areas(&f), Some((63.0 * 9.0, 63.0 * 9.0)));
    assert_eq!(f.shape.map(|s| s.distance), Some(11.0));
}

#[test]
fn ring_whose_wide_hole_holds_the_centroid() {
    let ring = frame(240, 240, |x, y| {
        let r2 = (f64::from(x) - 120.0).powi(2) + (f64::from(y) - 120.0).powi(2);
        (75.0f64.powi(2)..=100.0f64.powi(2)).contains(&r2)
    });
    let f = analyze(&ring, 120.0, 120.0);
    assert_eq!(f.shape.map(|s| s.distance), Some(0.0));
    assert!(f.convexity().is_some_and(|c| c > 0.98));
}

#[test]
fn two_equal_blobs_tie_to_the_nearer() {
    let f = frame(60, 20, |x, y| {
        (5..10).contains(&y) && ((5..10).contains(&x) || (40..45).contains(&x))
    });
    let near_right = analyze(&f, 35.0, 7.0);
    assert_eq!(near_right.contour.iter().map(|p| p.x).min(), Some(40));
    let near_left = analyze(&f, 15.0, 7.0);
    assert_eq!(near_left.contour.iter().map(|p| p.x).max(), Some(9));
}

#[test]
fn far_large_blob_versus_near_small_one() {
    // Small 3x3 at the centroid; large 20x20 whose nearest edge is 70 px away.
    let f = frame(200, 60, |x, y| {
        (9..12).contains(&x) && (9..12).contains(&y)
            || (80..100).contains(&x) && (0..20).contains(&y)
    });
    assert_eq!(areas(&analyze(&f, 10.0, 10.0)), Some((4.0, 4.0)));
}

#[test]
fn single_pixel_and_straight_lines_are_no_pool() {
    let shapes: [&dyn Fn(u32, u32) -> bool; 4] = [
        &|x, y| x == 10 && y == 10,
        &|x, y| y == 10 && (3..17).contains(&x),
        &|x, y| x == 10 && (3..17).contains(&y),
        &|x, y| x == y && (3..17).contains(&x),
    ];
    for blue in shapes {
        let f = analyze(&frame(20, 20, blue), 10.0, 10.0);
        assert!(!f.pool_found());
        assert_eq!(f.state, 0.5 * f.intensity, "no pool: c = 0 in the state");
    }
}

#[test]
fn l_shaped_line_has_half_a_pixel_of_area() {
    // OpenCV cuts the corner diagonally on the way back: |K| = 0.5, hull = 6·5/2.
    let f = analyze(
        &frame(20, 20, |x, y| {
            x == 3 && (3..9).contains(&y) || y == 8 && (3..10).contains(&x)
        }),
        5.0,
        5.0,
    );
    assert_eq!(areas(&f), Some((0.5, 15.0)));
}

#[test]
fn salt_noise_far_from_pools_is_no_pool_and_near_is_ignored() {
    // Isolated pixels, none within a pixel of the 10x10 pool added below.
    let salt = |x: u32, y: u32| {
        (x * 7 + y * 13).is_multiple_of(31)
            && (x + y).is_multiple_of(2)
            && !((43..57).contains(&x) && (33..47).contains(&y))
    };
    let f = analyze(&frame(100, 80, salt), 50.0, 40.0);
    assert!(!f.pool_found(), "isolated pixels have no hull area");
    let with_pool = frame(100, 80, |x, y| {
        salt(x, y) || (45..55).contains(&x) && (35..45).contains(&y)
    });
    assert_eq!(areas(&analyze(&with_pool, 50.0, 40.0)), Some((81.0, 81.0)));
}

#[test]
fn all_black_and_all_white_frames() {
    let black = analyze(&RgbImage::new(32, 24), 16.0, 12.0);
    assert!(!black.pool_found());
    assert_eq!((black.raw_intensity, black.state), (0.0, 0.0));
    let white = analyze(&RgbImage::from_pixel(32, 24, Rgb([255; 3])), 16.0, 12.0);
    assert_eq!(areas(&white), Some((31.0 * 23.0, 31.0 * 23.0)));
    assert_eq!(white.convexity(), Some(1.0));
}

#[test]
fn pixels_exactly_at_the_cutoff_are_off() {
    // A 5x5 block at blue = 200 (off) next to one at 201 (on).
    let f = RgbImage::from_fn(30, 10, |x, y| match (x, y) {
        (2..7, 2..7) => Rgb([255, 255, 200]),
        (12..17, 2..7) => Rgb([255, 255, 201]),
        _ => Rgb([0, 0, 0]),
    });
    let a = analyze(&f, 9.0, 4.0);
    assert_eq!(a.contour.iter().map(|p| p.x).min(), Some(12));
    // The 200-block is green (R, G > 200): it adds w_G per pixel to the intensity.
    let g = analyze(
        &RgbImage::from_fn(30, 10, |x, y| {
            if (2..7).contains(&x) && (2..7).contains(&y) {
                GREEN
            } else {
                Rgb([0, 0, 0])
            }
        }),
        9.0,
        4.0,
    );
    let only_green = analyze(
        &RgbImage::from_fn(30, 10, |x, y| match (x, y) {
            (2..7, 2..7) => Rgb([255, 255, 200]),
            _ => Rgb([0, 0, 0]),
        }),
        9.0,
        4.0,
    );
    assert_eq!(g.raw_intensity, only_green.raw_intensity);
}

#[test]
fn nested_blob_inside_a_hole_is_not_the_pool() {
    // A square frame (ring) around a small solid square at the centroid: OpenCV's RETR_EXTERNAL
    // only returns the ring, and the ring (centroid inside, larger) is the pool.
    let f = frame(60, 60, |x, y| {
        let ring = (10..50).contains(&x)
            && (10..50).contains(&y)
            && !((14..46).contains(&x) && (14..46).contains(&y));
        ring || (28..32).contains(&x) && (28..32).contains(&y)
    });
    let f = analyze(&f, 30.0, 30.0);
    assert_eq!(areas(&f), Some((39.0 * 39.0, 39.0 * 39.0)));
}

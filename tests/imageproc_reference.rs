//! Pool selection checked against an independent pipeline built on imageproc: Suzuki–Abe
//! `find_contours` on a zero-padded mask, keeping outer borders without a parent (OpenCV's
//! `RETR_EXTERNAL`), imageproc's `contour_area` and `convex_hull`, and a textbook
//! point-to-polygon distance.

use image::{GrayImage, Luma};
use imageproc::{
    contours::{find_contours, BorderType},
    geometry::{contour_area, convex_hull},
    point::Point,
};
use oxycut::vision::{convexity::find_pool, Centroid, ClassMap, PoolClass};
use proptest::prelude::*;

/// The reference: (contour area, hull area, distance) of the pool, or `None`.
fn reference_pool(map: &ClassMap, c: Centroid, max_distance: f64) -> Option<(f64, f64, f64)> {
    let (w, h) = (map.width(), map.height());
    // Pad by one pixel: imageproc (like OpenCV) mishandles blobs touching the edge otherwise.
    let mut mask = GrayImage::new(w + 2, h + 2);
    for y in 0..h {
        for x in 0..w {
            if map.get(i64::from(x), i64::from(y)) == Some(PoolClass::Blue) {
                mask.put_pixel(x + 1, y + 1, Luma([255]));
            }
        }
    }
    let mut best: Option<(f64, f64, f64)> = None;
    for contour in find_contours::<i32>(&mask) {
        if contour.border_type != BorderType::Outer || contour.parent.is_some() {
            continue;
        }
        let points: Vec<Point<i32>> = contour
            .points
            .iter()
            .map(|p| Point::new(p.x - 1, p.y - 1))
            .collect();
        let area = contour_area(&points);
        let hull_area = contour_area(&convex_hull(points.clone()));
        if hull_area == 0.0 {
            continue;
        }
        let d = distance(&points, c);
        if d > max_distance {
            continue;
        }
        let better = match best {
            None => true,
            Some((a, _, bd)) => area > a || (area == a && d < bd),
        };
        if better {
            best = Some((area, hull_area, d));
        }
    }
    best
}

/// 0 inside or on the closed polygon, else the distance to its nearest segment.
fn distance(points: &[Point<i32>], c: Centroid) -> f64 {
    let n = points.len();
    let (mut inside, mut min) = (false, f64::INFINITY);
    for i in 0..n {
        let (a, b) = (points[i], points[(i + 1) % n]);
        let (ax, ay, bx, by) = (
            f64::from(a.x),
            f64::from(a.y),
            f64::from(b.x),
            f64::from(b.y),
        );
        let (dx, dy) = (bx - ax, by - ay);
        let len2 = dx * dx + dy * dy;
        let t = if len2 > 0.0 {
            (((c.x - ax) * dx + (c.y - ay) * dy) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        min = min.min((ax + t * dx - c.x).hypot(ay + t * dy - c.y));
        if (ay > c.y) != (by > c.y) && c.x < ax + (c.y - ay) * dx / dy {
            inside = !inside;
        }
    }
    if inside || min == 0.0 {
        0.0
    } else {
        min
    }
}

/// Random maps: rectangles, discs, rings, lines and salt, often touching the edges.
fn map() -> impl Strategy<Value = ClassMap> {
    let shape = (0u8..5, -5i32..45, -5i32..35, 0i32..14, 0i32..10);
    (
        5u32..40,
        4u32..30,
        prop::collection::vec(shape, 0..6),
        prop::collection::vec((0u32..40, 0u32..30), 0..25),
    )
        .prop_map(|(w, h, shapes, salt)| {
            let mut map = ClassMap::new(w, h);
            for (kind, x0, y0, a, b) in shapes {
                for y in 0..h as i32 {
                    for x in 0..w as i32 {
                        let (dx, dy) = (x - x0, y - y0);
                        let r2 = dx * dx + dy * dy;
                        let on = match kind {
                            0 => (0..=a).contains(&dx) && (0..=b).contains(&dy),
                            1 => r2 <= a * a,
                            2 => r2 <= a * a && r2 >= (a / 2) * (a / 2),
                            3 => {
                                dy == 0 && (0..=a).contains(&dx) || dx == 0 && (0..=b).contains(&dy)
                            }
                            _ => dx == dy && (0..=a).contains(&dx),
                        };
                        if on {
                            map.set(x as u32, y as u32, PoolClass::Blue);
                        }
                    }
                }
            }
            for (x, y) in salt {
                map.set(x, y, PoolClass::Blue);
            }
            map
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn pool_equals_the_imageproc_pipeline(
        map in map(), cx in -10.0..50.0f64, cy in -10.0..40.0f64, max_distance in 0.0..25.0f64,
    ) {
        let c = Centroid::new(cx, cy);
        let ours = find_pool(&map, c, max_distance).map(|p| (p.shape.contour_area, p.shape.hull_area, p.shape.distance));
        let reference = reference_pool(&map, c, max_distance);
        match (ours, reference) {
            (Some(a), Some(b)) => {
                prop_assert_eq!((a.0, a.1), (b.0, b.1));
                prop_assert!((a.2 - b.2).abs() <= 1e-9, "distance {} vs {}", a.2, b.2);
            }
            (a, b) => prop_assert_eq!(a, b),
        }
    }
}

//! What the vision benches share: the bench frame and the benchmark ids.

use criterion::BenchmarkId;
use image::RgbImage;
use oxycut::synthetic::{Spark, SyntheticPool};
use oxycut::vision::{Calibration, Centroid};

/// A layered pool of radius `radius` at the frame centre, with three sparks around it.
pub fn frame(width: u32, height: u32, radius: f64) -> (RgbImage, Calibration) {
    let center = (f64::from(width) / 2.0, f64::from(height) / 2.0);
    let sparks = (0..3)
        .map(|k| Spark {
            x: center.0 + radius + 30.0 + 25.0 * f64::from(k),
            y: center.1 - 40.0 + 30.0 * f64::from(k),
            length: 9.0,
            angle: 0.6 * f64::from(k),
        })
        .collect();
    let pool = SyntheticPool {
        center,
        radius,
        sparks,
        ..SyntheticPool::default()
    };
    let cal = Calibration {
        centroid: Centroid::new(center.0 + 2.5, center.1 - 1.5),
        baseline: 50.0,
    };
    (pool.render(width, height), cal)
}

pub fn id(name: &str, (w, h): (u32, u32)) -> BenchmarkId {
    BenchmarkId::new(name, format!("{w}x{h}"))
}

//! Invariants shared by the property tests and the fuzz targets (`fuzz/`): what must hold for
//! every frame and every tick, whatever the input.

#![allow(dead_code)] // each user takes what it needs

use oxycut::session::{Output, Phase, SessionParams};
use oxycut::vision::{PoolFeatures, VisionParams};

fn unit(name: &str, v: f64) -> Result<(), String> {
    if (0.0..=1.0).contains(&v) {
        Ok(())
    } else {
        Err(format!("{name} = {v} outside [0, 1]"))
    }
}

/// The per-frame features are finite and in their documented ranges.
pub fn check_features(f: &PoolFeatures, params: &VisionParams) -> Result<(), String> {
    if !(f.raw_intensity.is_finite() && f.raw_intensity >= 0.0) {
        return Err(format!("raw intensity {}", f.raw_intensity));
    }
    if !(f.relative_intensity.is_finite() && f.relative_intensity >= 0.0) {
        return Err(format!("relative intensity {}", f.relative_intensity));
    }
    unit("intensity", f.intensity)?;
    unit("state", f.state)?;
    match f.shape {
        Some(s) => {
            unit("convexity", s.convexity)?;
            if !(s.hull_area > 0.0 && s.contour_area >= 0.0 && s.contour_area <= s.hull_area) {
                return Err(format!("areas {} / {}", s.contour_area, s.hull_area));
            }
            if !(s.distance >= 0.0 && s.distance <= params.max_distance) {
                return Err(format!(
                    "distance {} beyond {}",
                    s.distance, params.max_distance
                ));
            }
            if f.contour.is_empty() || f.hull.len() < 3 {
                return Err("a pool without points".into());
            }
        }
        None if !f.contour.is_empty() || !f.hull.is_empty() => {
            return Err("points without a pool".into())
        }
        None => {}
    }
    Ok(())
}

/// One tick's output is safe: finite commands within the limits; oxygen only while cutting;
/// a stopped session commands oxygen off and speed 0 and never restarts.
pub fn check_output(out: &Output, params: &SessionParams, was_stopped: bool) -> Result<(), String> {
    let c = &params.control;
    let v = out.command.speed;
    if !(v.is_finite() && (0.0..=c.v_max).contains(&v)) {
        return Err(format!("commanded speed {v}"));
    }
    let finite = out
        .command
        .point
        .iter()
        .chain(out.command.velocity.iter())
        .all(|x| x.is_finite());
    if !finite || !out.command.arc_length.is_finite() {
        return Err(format!("non-finite motion command {:?}", out.command));
    }
    if out.sample.velocity != v {
        return Err(format!(
            "sample velocity {} != command {v}",
            out.sample.velocity
        ));
    }
    if let Some(a) = out.sample.acceleration {
        if !(a.is_finite() && a.abs() <= c.a_max) {
            return Err(format!("acceleration {a}"));
        }
    }
    for (name, v) in [
        ("convexity", out.sample.convexity),
        ("intensity", out.sample.intensity),
        ("state", out.sample.state),
    ] {
        if let Some(v) = v {
            unit(name, v)?;
        }
    }
    if out.phase.is_stopped() && (out.oxygen || v != 0.0) {
        return Err(format!(
            "stopped ({:?}) with oxygen {} and speed {v}",
            out.phase, out.oxygen
        ));
    }
    if out.oxygen && out.sample.phase != Phase::Control {
        return Err(format!("oxygen on in {:?}", out.sample.phase));
    }
    if was_stopped && !out.phase.is_stopped() {
        return Err("a stopped session restarted".into());
    }
    Ok(())
}

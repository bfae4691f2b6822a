//! Invariants shared by the property tests and the fuzz targets (`fuzz/`): what must hold for
//! every frame and every tick, whatever the input.

#![allow(dead_code)] // each user takes what it needs

use oxycut::session::{OpenLoop, Output, Phase, SessionParams};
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

/// The limits a session's control-phase commands must respect: the closed loop's
/// (`0 ≤ v ≤ v_max`, `|a| ≤ a_max`) or the open-loop test mode's own (SAFETY.md).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Limits {
    /// The speed controller: `0 ≤ v ≤ v_max`, `|a| ≤ a_max`, so `|Δv| ≤ a_max·Δt`.
    Closed {
        /// m/s.
        v_max: f64,
        /// m/s².
        a_max: f64,
    },
    /// The open-loop test mode: `0 ≤ v ≤ speed ≤ max_speed`; a step to `speed` at control start
    /// (acceleration `None`), or a ramp at `ramp` m/s² (`|Δv| ≤ ramp·Δt`, acceleration reported).
    OpenLoop(OpenLoop),
}

impl Limits {
    /// The limits of a session built from `params`, with `open_loop` if set.
    pub fn of(params: &SessionParams, open_loop: Option<OpenLoop>) -> Self {
        match open_loop {
            Some(o) => Limits::OpenLoop(o),
            None => Limits::Closed {
                v_max: params.control.v_max,
                a_max: params.control.a_max,
            },
        }
    }
}

/// Checks a session's outputs, in order: each one on its own ([`check_output`]) and the speed's
/// change between consecutive frames against the mode's acceleration limit.
#[derive(Debug, Clone)]
pub struct Checker {
    limits: Limits,
    /// Timestamp and speed of the previous output.
    last: Option<(f64, f64)>,
}

impl Checker {
    /// A checker for a fresh session with these limits.
    pub fn new(limits: Limits) -> Self {
        Self { limits, last: None }
    }

    /// Checks the next output; `was_stopped` is whether the session had stopped before the call
    /// that returned it.
    pub fn check(&mut self, out: &Output, was_stopped: bool) -> Result<(), String> {
        check_output(out, &self.limits, was_stopped)?;
        let (t, v) = (out.sample.t, out.command.speed);
        if out.sample.phase == Phase::Control {
            let rate = match self.limits {
                Limits::Closed { a_max, .. } => Some(a_max),
                Limits::OpenLoop(o) => o.ramp,
            };
            if let (Some(rate), Some((t0, v0))) = (rate, self.last) {
                let dt = t - t0;
                if (v - v0).abs() > rate * dt * (1.0 + 1e-9) + 1e-15 {
                    return Err(format!(
                        "speed {v0} -> {v} in {dt} s exceeds {rate} m/s² ({:?})",
                        self.limits
                    ));
                }
            }
        }
        self.last = Some((t, v));
        Ok(())
    }
}

/// One tick's output is safe: finite commands within the mode's limits; oxygen only while
/// cutting; a stopped session commands oxygen off and speed 0 and never restarts.
pub fn check_output(out: &Output, limits: &Limits, was_stopped: bool) -> Result<(), String> {
    let v = out.command.speed;
    let v_max = match limits {
        Limits::Closed { v_max, .. } => *v_max,
        Limits::OpenLoop(o) => o.speed.min(o.max_speed),
    };
    if !(v.is_finite() && (0.0..=v_max).contains(&v)) {
        return Err(format!(
            "commanded speed {v} outside [0, {v_max}] ({limits:?})"
        ));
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
    let control = out.sample.phase == Phase::Control;
    match (limits, out.sample.acceleration) {
        (_, Some(a)) if !control => return Err(format!("acceleration {a} outside control")),
        (Limits::Closed { a_max, .. }, Some(a)) if !(a.is_finite() && a.abs() <= *a_max) => {
            return Err(format!("acceleration {a} beyond a_max = {a_max}"))
        }
        (Limits::Closed { .. }, None) if control => {
            return Err("closed loop without an acceleration".into())
        }
        (Limits::OpenLoop(o), a) if control => match (o.ramp, a) {
            (None, None) => {
                if v != o.speed {
                    return Err(format!("open-loop step at {v}, not {}", o.speed));
                }
            }
            (Some(r), Some(a)) if a.is_finite() && (0.0..=r).contains(&a) => {}
            (ramp, a) => {
                return Err(format!(
                    "open loop (ramp {ramp:?}) reports acceleration {a:?}"
                ))
            }
        },
        _ => {}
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

//! Replaying recorded frames through the session: phases in order, the control law of paper
//! §6 C to 1e-9 on every control row, limits, and a safe stop when the frames run out.

use nalgebra::Point3;
use oxycut::path::CutPath;
use oxycut::replay::{DryRunTorch, ImageSequence};
use oxycut::session::{Conditioning, CuttingSession, Fault, Phase, SessionParams, StopReason};
use oxycut::synthetic::{flame_frame, SyntheticPool};
use oxycut::telemetry::Sample;
use oxycut::vision::CalibrationParams;

#[test]
fn replayed_footage_follows_the_control_law() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::temp_dir().join(format!("oxycut-replay-it-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir)?;
    // 8 flame frames, 6 growing-pool frames, then hot and cold pools alternating every 5 frames.
    for k in 0..60u32 {
        let frame = if k < 8 {
            flame_frame(200, 150, (100.0, 75.0), 5.0, u64::from(k))
        } else {
            let growing = f64::from(k.min(14) - 8);
            let hot = (k / 5) % 2 == 0;
            SyntheticPool {
                center: (100.0, 75.0),
                radius: if k < 14 {
                    4.0 + 2.0 * growing
                } else if hot {
                    18.0
                } else {
                    3.0
                },
                green_band: 3.0,
                red_band: 4.0,
                seed: u64::from(k),
                ..SyntheticPool::default()
            }
            .render(200, 150)
        };
        frame.save(dir.join(format!("frame_{k:04}.png")))?;
    }
    let mut camera = ImageSequence::from_dir(&dir, 25.0)?;
    let mut torch = DryRunTorch::new(camera.clock());
    let params = SessionParams {
        calibration: CalibrationParams {
            frames: 8,
            max_spread: 2.0,
        },
        conditioning: Conditioning::Frames(6),
        ..SessionParams::default()
    };
    let path = CutPath::straight(Point3::origin(), Point3::new(1.0, 0.0, 0.0))?;
    let mut session = CuttingSession::new(params, path)?;
    let mut rows: Vec<Sample> = Vec::new();
    let reason = session.run(&mut camera, &mut torch, &mut rows);
    std::fs::remove_dir_all(&dir)?;

    assert_eq!(reason, StopReason::Fault(Fault::EndOfStream));
    assert_eq!(rows.len(), 61);
    assert!(rows[..8]
        .iter()
        .all(|r| r.phase == Phase::Calibration && r.state.is_none()));
    assert!(rows[8..14]
        .iter()
        .all(|r| r.phase == Phase::Conditioning && r.velocity == 0.0));
    assert!(rows[14..60].iter().all(|r| r.phase == Phase::Control));
    let last = rows.last().ok_or("no rows")?;
    assert_eq!((last.phase, last.velocity), (Phase::Aborted, 0.0));

    let (k, s_ref, v_max, a_max) = (2.0, 0.6, 0.02, 0.008);
    let (mut saw_accel, mut saw_decel) = (false, false);
    for w in rows[13..60].windows(2) {
        let (prev, row) = (&w[0], &w[1]);
        let dt = row.t - prev.t;
        let s = row.state.ok_or("control row without a state")?;
        let a = (-k * (s_ref - s)).clamp(-a_max, a_max);
        let v = (prev.velocity + a * dt).clamp(0.0, v_max);
        assert!(
            (row.acceleration.ok_or("no acceleration")? - a).abs() <= 1e-9,
            "t {}",
            row.t
        );
        assert!((row.velocity - v).abs() <= 1e-9, "t {}", row.t);
        assert!((row.position - (prev.position + prev.velocity * dt)).abs() <= 1e-9);
        assert!((0.0..=v_max).contains(&row.velocity) && a.abs() <= a_max);
        saw_accel |= a > 0.0;
        saw_decel |= a < 0.0;
    }
    assert!(
        saw_accel && saw_decel,
        "hot and cold pools should both occur"
    );
    assert!((torch.position() - session.position()).abs() <= 1e-12);
    Ok(())
}

//! `oxycut replay`: runs the whole cutting session (paper §4 tasks, §6 controller) on footage recorded
//! from a rig, against a dry-run torch, and writes the telemetry — what the controller would
//! have done, before risking steel.
//!
//! ```text
//! oxycut replay --frames DIR --fps F --calibration-frames N \
//!     (--preheat-frames M | --auto-preheat) [--path-length L] [--thresholds R,G,B] --telemetry OUT.csv
//! ```
//!
//! Frames are read from DIR sorted by file name, at F frames per second (or with timestamps from
//! `--timestamps CSV`, header `frame,t`). The first N calibrate; with `--preheat-frames M` the
//! next M condition and control starts on frame N+M; with `--auto-preheat` the preheat monitor
//! decides. The telemetry CSV has one row per frame (plus the stop row when the frames run out):
//! `t,phase,position,velocity,acceleration,convexity,intensity,state,state_ref,pool`.
//!
//! Exit code: 0 when the session reached the path's end or the footage ended, 1 when the
//! supervisor aborted for another reason (printed), 2 for unusable arguments or files.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::ArgGroup;
use nalgebra::Point3;
use oxycut::conditioning::PreheatParams;
use oxycut::path::CutPath;
use oxycut::replay::{DryRunTorch, ImageSequence};
use oxycut::session::{Conditioning, CuttingSession, Fault, SessionParams, StopReason};
use oxycut::telemetry::CsvTelemetry;
use oxycut::vision::{CalibrationParams, Thresholds, VisionParams};

/// Replays recorded frames through the cutting session with a dry-run torch.
#[derive(clap::Args, Debug)]
#[command(group(ArgGroup::new("preheat").required(true).args(["preheat_frames", "auto_preheat"])))]
pub struct Args {
    /// Directory of frames, replayed in file-name order.
    #[arg(long, value_name = "DIR")]
    frames: PathBuf,
    /// Frame rate of the footage, frames per second.
    #[arg(
        long,
        value_name = "F",
        required_unless_present = "timestamps",
        allow_hyphen_values = true
    )]
    fps: Option<f64>,
    /// Sidecar CSV `frame,t` with each frame's timestamp in seconds (instead of --fps).
    #[arg(long, value_name = "CSV")]
    timestamps: Option<PathBuf>,
    /// Number of flame-only frames at the start used for calibration (paper §4).
    #[arg(long, value_name = "N")]
    calibration_frames: usize,
    /// Largest spread of the flame centroid during calibration, px.
    #[arg(long, value_name = "PX", default_value_t = CalibrationParams::default().max_spread, allow_hyphen_values = true)]
    calibration_tolerance: f64,
    /// Conditioning lasts this many frames; control starts on frame N+M.
    #[arg(long, value_name = "M")]
    preheat_frames: Option<usize>,
    /// Conditioning ends when the preheat monitor declares the surface ready.
    #[arg(long)]
    auto_preheat: bool,
    /// State the pool must hold for --auto-preheat.
    #[arg(long, value_name = "S", default_value_t = PreheatParams::default().readiness, allow_hyphen_values = true)]
    readiness: f64,
    /// Length of the (straight) cutting path, m.
    #[arg(
        long,
        value_name = "L",
        default_value_t = 1.0,
        allow_hyphen_values = true
    )]
    path_length: f64,
    /// Per-channel cutoffs R,G,B.
    #[arg(long, value_name = "R,G,B", default_value = "200,200,200", value_parser = parse_thresholds)]
    thresholds: Thresholds,
    /// Telemetry CSV to write.
    #[arg(long, value_name = "OUT.csv")]
    telemetry: PathBuf,
}

fn parse_thresholds(s: &str) -> Result<Thresholds, String> {
    let v: Vec<u8> = s
        .split(',')
        .map(|p| {
            p.trim()
                .parse::<u8>()
                .map_err(|_| format!("{p:?} is not a cutoff in 0..=255"))
        })
        .collect::<Result<_, _>>()?;
    match v[..] {
        [red, green, blue] => Ok(Thresholds { red, green, blue }),
        _ => Err(format!("expected R,G,B, got {s:?}")),
    }
}

fn run(args: &Args) -> Result<ExitCode, String> {
    let camera = match (&args.timestamps, args.fps) {
        (Some(csv), _) => ImageSequence::from_dir_with_timestamps(&args.frames, csv),
        (None, Some(fps)) => ImageSequence::from_dir(&args.frames, fps),
        (None, None) => return Err("give --fps F or --timestamps CSV".into()),
    };
    let mut camera = camera.map_err(|e| e.to_string())?;
    let conditioning = match args.preheat_frames {
        Some(m) => Conditioning::Frames(m),
        None => Conditioning::Automatic(PreheatParams {
            readiness: args.readiness,
            ..PreheatParams::default()
        }),
    };
    let params = SessionParams {
        vision: VisionParams {
            thresholds: args.thresholds,
            ..VisionParams::default()
        },
        calibration: CalibrationParams {
            frames: args.calibration_frames,
            max_spread: args.calibration_tolerance,
        },
        conditioning,
        ..SessionParams::default()
    };
    if !(args.path_length.is_finite() && args.path_length > 0.0) {
        return Err(format!(
            "--path-length {} is not a length > 0 m",
            args.path_length
        ));
    }
    let path = CutPath::straight(Point3::origin(), Point3::new(args.path_length, 0.0, 0.0))
        .map_err(|e| e.to_string())?;
    let mut session = CuttingSession::new(params, path).map_err(|e| e.to_string())?;
    let mut telemetry = CsvTelemetry::create(&args.telemetry)
        .map_err(|e| format!("{}: {e}", args.telemetry.display()))?;
    let mut torch = DryRunTorch::new(camera.clock());

    let reason = session.run(&mut camera, &mut torch, &mut telemetry);
    drop(telemetry); // flushed by the session; closes the file
    let how = match &reason {
        StopReason::PathComplete => "path complete".to_string(),
        StopReason::Requested => "stop requested".to_string(),
        StopReason::Fault(f) => format!("aborted: {f}"),
    };
    eprintln!(
        "replay: {} of {} frames; {how}; position {:.6} m (dry-run torch {:.6} m); telemetry {}",
        camera.frames_read(),
        camera.len(),
        session.position(),
        torch.position(),
        args.telemetry.display()
    );
    if let StopReason::Fault(fault) = &reason {
        if *fault != Fault::EndOfStream {
            let frame = camera
                .frames_read()
                .checked_sub(1)
                .and_then(|k| camera.frames().get(k));
            let at = frame.map_or("(before the first frame)".into(), |(p, _)| {
                p.display().to_string()
            });
            eprintln!("error: {at}: {fault}");
        }
    }
    if let Some(c) = session.calibration() {
        eprintln!(
            "replay: calibration centroid ({}, {}), baseline {}",
            c.centroid.x, c.centroid.y, c.baseline
        );
    }
    Ok(match reason {
        StopReason::PathComplete
        | StopReason::Requested
        | StopReason::Fault(Fault::EndOfStream) => ExitCode::SUCCESS,
        StopReason::Fault(_) => ExitCode::from(1),
    })
}

/// Runs `oxycut replay` (exit codes in the module docs).
pub fn main(args: &Args) -> ExitCode {
    run(args).unwrap_or_else(|e| {
        eprintln!("error: {e}");
        ExitCode::from(2)
    })
}

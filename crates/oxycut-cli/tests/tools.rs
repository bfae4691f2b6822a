//! Bad input at the tools (`oxycut analyze`, `oxycut replay`): a one-line error naming the input and the
//! problem, a non-zero exit, never a panic; valid frames in the same call are still processed.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use image::{ImageBuffer, Luma, Rgb, RgbImage, Rgba};
use oxycut::synthetic::{flame_frame, SyntheticPool};

/// `oxycut SUBCOMMAND`, the binary this crate builds.
fn example(name: &str) -> Command {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_oxycut"));
    cmd.arg(name);
    cmd
}

fn run(cmd: &mut Command) -> (Option<i32>, String, String) {
    let Output {
        status,
        stdout,
        stderr,
    } = cmd
        .output()
        .unwrap_or_else(|e| panic!("cannot run {cmd:?}: {e}"));
    let (out, err) = (
        String::from_utf8_lossy(&stdout).into_owned(),
        String::from_utf8_lossy(&stderr).into_owned(),
    );
    assert!(
        !err.contains("panicked") && !err.contains("RUST_BACKTRACE"),
        "panic: {err}"
    );
    (status.code(), out, err)
}

fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("oxycut-tools-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{e}"));
    dir
}

fn pool(w: u32, h: u32) -> RgbImage {
    SyntheticPool {
        center: (f64::from(w) / 2.0, f64::from(h) / 2.0),
        radius: 10.0,
        ..SyntheticPool::default()
    }
    .render(w, h)
}

/// Writes the frames the analyze tests use; returns their paths by name.
fn analyze_inputs(dir: &Path) -> impl Fn(&str) -> String + '_ {
    let good = pool(64, 48);
    good.save(dir.join("good.png"))
        .unwrap_or_else(|e| panic!("{e}"));
    pool(100, 80)
        .save(dir.join("bigger.png"))
        .unwrap_or_else(|e| panic!("{e}"));
    ImageBuffer::<Luma<u8>, _>::from_fn(64, 48, |x, y| Luma([good.get_pixel(x, y)[2]]))
        .save(dir.join("gray.png"))
        .unwrap_or_else(|e| panic!("{e}"));
    ImageBuffer::<Rgba<u8>, _>::from_fn(64, 48, |x, y| {
        let p = good.get_pixel(x, y);
        Rgba([p[0], p[1], p[2], 77])
    })
    .save(dir.join("rgba.png"))
    .unwrap_or_else(|e| panic!("{e}"));
    ImageBuffer::<Rgb<u16>, _>::from_fn(64, 48, |x, y| {
        let p = good.get_pixel(x, y);
        Rgb([p[0], p[1], p[2]].map(|v| u16::from(v) * 257))
    })
    .save(dir.join("deep.png"))
    .unwrap_or_else(|e| panic!("{e}"));
    RgbImage::from_pixel(1, 1, Rgb([255, 255, 255]))
        .save(dir.join("one.png"))
        .unwrap_or_else(|e| panic!("{e}"));
    let bytes = std::fs::read(dir.join("good.png")).unwrap_or_default();
    std::fs::write(dir.join("truncated.png"), &bytes[..bytes.len() / 2])
        .unwrap_or_else(|e| panic!("{e}"));
    std::fs::write(dir.join("garbage.png"), b"not an image at all")
        .unwrap_or_else(|e| panic!("{e}"));
    // A PNG whose header says 0 x 0.
    let mut zero = bytes.clone();
    if zero.len() > 24 {
        zero[16..24].fill(0);
    }
    std::fs::write(dir.join("zero.png"), zero).unwrap_or_else(|e| panic!("{e}"));
    move |name: &str| dir.join(name).display().to_string()
}

/// `analyze` with `--centroid 32,24 --baseline 5` unless `args` give their own.
fn analyze(args: &[&str]) -> (Option<i32>, String, String) {
    let mut cmd = example("analyze");
    for (flag, value) in [("--centroid", "32,24"), ("--baseline", "5")] {
        if !args.contains(&flag) {
            cmd.args([flag, value]);
        }
    }
    run(cmd.args(args))
}

#[test]
fn analyze_reports_unreadable_frames_and_processes_the_others() {
    let dir = scratch("analyze");
    let p = analyze_inputs(&dir);
    let files = [
        "good.png",
        "missing.png",
        "truncated.png",
        "garbage.png",
        "zero.png",
        "gray.png",
        "rgba.png",
        "deep.png",
        "one.png",
        "bigger.png",
    ];
    let paths: Vec<String> = files.iter().map(|f| p(f)).collect();
    let (code, out, err) = analyze(&paths.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(code, Some(1), "{err}");
    let rows: Vec<&str> = out.lines().collect();
    assert_eq!(
        rows.first(),
        Some(&"frame,pool,contour_area,hull_area,convexity,raw_intensity,intensity,state")
    );
    // Every readable frame has a row, in order; every unreadable one a single stderr line naming it.
    let named: Vec<&str> = rows[1..]
        .iter()
        .filter_map(|r| r.split(',').next())
        .collect();
    let readable: Vec<&str> = [
        "good.png",
        "gray.png",
        "rgba.png",
        "deep.png",
        "one.png",
        "bigger.png",
    ]
    .to_vec();
    assert_eq!(named.len(), readable.len(), "{out}");
    for (row, f) in named.iter().zip(readable) {
        assert!(row.ends_with(f), "{row} vs {f}");
    }
    let errors: Vec<&str> = err.lines().collect();
    assert_eq!(errors.len(), 4, "{err}");
    for (line, f) in errors
        .iter()
        .zip(["missing.png", "truncated.png", "garbage.png", "zero.png"])
    {
        assert!(line.starts_with("error: ") && line.contains(f), "{line}");
    }
    // RGBA (alpha dropped) and 16-bit (scaled to 8 bits) give the same features as RGB8.
    let fields = |name: &str| {
        rows.iter()
            .find(|r| r.contains(name))
            .map(|r| r.split_once(',').map(|x| x.1.to_string()))
    };
    assert_eq!(fields("rgba.png"), fields("good.png"));
    assert_eq!(fields("deep.png"), fields("good.png"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn analyze_rejects_bad_parameters_in_one_line() {
    let dir = scratch("analyze-params");
    let p = analyze_inputs(&dir);
    let good = p("good.png");
    for (args, needle) in [
        (vec!["--sigma", "nan"], "sigma"),
        (vec!["--sigma", "-1"], "sigma"),
        (vec!["--sigma", "0"], "sigma"),
        (vec!["--baseline", "0"], "baseline"),
        (vec!["--lambda", "2"], "lambda"),
        (vec!["--weights", "0.1,0.04,0.16"], "weights"),
        (vec!["--saturation", "-3"], "saturation"),
        (vec!["--max-distance", "inf"], "max_distance"),
        (vec!["--thresholds", "300,0,0"], "thresholds"),
        (vec!["--centroid", "nan,3"], "centroid"),
        (vec!["--bogus"], "--bogus"),
    ] {
        let mut all = args.clone();
        all.push(&good);
        let (code, out, err) = analyze(&all);
        assert_eq!(code, Some(2), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(out.is_empty(), "{args:?}: no CSV on a parameter error");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

fn replay(dir: &Path, extra: &[&str]) -> (Option<i32>, String, String) {
    let telemetry = dir.join("out.csv").display().to_string();
    let frames = dir.join("frames").display().to_string();
    let defaults = [
        ("--frames", frames.as_str()),
        ("--fps", "30"),
        ("--calibration-frames", "3"),
        ("--preheat-frames", "2"),
        ("--telemetry", telemetry.as_str()),
    ];
    let mut args: Vec<&str> = Vec::new();
    for (flag, value) in defaults {
        // --auto-preheat replaces --preheat-frames; any other flag in `extra` replaces its default.
        let replaced = extra.contains(&flag)
            || (flag == "--preheat-frames" && extra.contains(&"--auto-preheat"));
        if !replaced {
            args.extend([flag, value]);
        }
    }
    args.extend_from_slice(extra);
    run(example("replay").args(args))
}

fn replay_frames(dir: &Path, n: usize) -> PathBuf {
    let frames = dir.join("frames");
    std::fs::create_dir_all(&frames).unwrap_or_else(|e| panic!("{e}"));
    for k in 0..n {
        let img = if k < 3 {
            flame_frame(64, 48, (32.0, 24.0), 3.0, k as u64)
        } else {
            pool(64, 48)
        };
        img.save(frames.join(format!("f{k:03}.png")))
            .unwrap_or_else(|e| panic!("{e}"));
    }
    frames
}

#[test]
fn replay_runs_and_names_the_bad_frame() {
    let dir = scratch("replay");
    let frames = replay_frames(&dir, 12);
    let (code, _, err) = replay(&dir, &[]);
    assert_eq!(code, Some(0), "{err}");
    let csv = std::fs::read_to_string(dir.join("out.csv")).unwrap_or_default();
    assert_eq!(csv.lines().count(), 1 + 12 + 1);
    let last_velocity = csv
        .lines()
        .last()
        .and_then(|l| l.split(',').nth(3))
        .and_then(|v| v.parse::<f64>().ok());
    assert_eq!(last_velocity, Some(0.0), "last row stops: {csv}");

    // A corrupt frame in the middle: the session aborts there, safely, naming it.
    std::fs::write(frames.join("f007.png"), b"\x89PNG\r\n\x1a\ncut short")
        .unwrap_or_else(|e| panic!("{e}"));
    let (code, _, err) = replay(&dir, &[]);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.lines()
            .any(|l| l.starts_with("error: ") && l.contains("f007.png")),
        "{err}"
    );
    let csv = std::fs::read_to_string(dir.join("out.csv")).unwrap_or_default();
    assert!(
        csv.lines().last().is_some_and(|l| l.contains(",aborted,")),
        "{csv}"
    );

    // A frame of another size.
    pool(32, 24)
        .save(frames.join("f007.png"))
        .unwrap_or_else(|e| panic!("{e}"));
    let (code, _, err) = replay(&dir, &[]);
    assert_eq!(code, Some(1), "{err}");
    assert!(
        err.lines()
            .any(|l| l.contains("f007.png") && l.contains("size")),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn replay_rejects_bad_arguments_in_one_line() {
    let dir = scratch("replay-args");
    replay_frames(&dir, 4);
    let missing = dir.join("nowhere").display().to_string();
    for (extra, needle) in [
        (vec!["--fps", "0"], "frame rate"),
        (vec!["--fps", "nan"], "frame rate"),
        (vec!["--path-length", "-1"], "path-length"),
        (vec!["--thresholds", "1,2"], "thresholds"),
        (vec!["--bogus"], "--bogus"),
        (vec!["--auto-preheat", "--preheat-frames", "2"], "preheat"),
        (vec!["--frames", missing.as_str()], "nowhere"),
    ] {
        let (code, _, err) = replay(&dir, &extra);
        assert_eq!(code, Some(2), "{extra:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{extra:?}: {err}");
        assert!(err.contains(needle), "{extra:?}: {err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

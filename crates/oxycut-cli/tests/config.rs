//! `oxycut config` and `--config FILE`: the printed defaults give exactly the results of no
//! file; a flag overrides the file; a bad file is one line on stderr and exit 2.

use std::path::{Path, PathBuf};
use std::process::Command;

use image::RgbImage;
use oxycut::synthetic::{flame_frame, SyntheticPool};

fn oxycut(args: &[&str]) -> (Option<i32>, Vec<u8>, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_oxycut"))
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("cannot run oxycut {args:?}: {e}"));
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!err.contains("panicked"), "panic: {err}");
    (out.status.code(), out.stdout, err)
}

fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("oxycut-config-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{e}"));
    dir
}

fn pool(w: u32, h: u32, radius: f64) -> RgbImage {
    SyntheticPool {
        center: (f64::from(w) / 2.0, f64::from(h) / 2.0),
        radius,
        ..SyntheticPool::default()
    }
    .render(w, h)
}

/// 3 flame frames, then pools: the replay input.
fn frames(dir: &Path, n: usize) -> String {
    let frames = dir.join("frames");
    std::fs::create_dir_all(&frames).unwrap_or_else(|e| panic!("{e}"));
    for k in 0..n {
        let img = if k < 3 {
            flame_frame(64, 48, (32.0, 24.0), 3.0, k as u64)
        } else {
            pool(64, 48, 8.0 + (k % 6) as f64)
        };
        img.save(frames.join(format!("f{k:03}.png")))
            .unwrap_or_else(|e| panic!("{e}"));
    }
    frames.display().to_string()
}

fn default_config(dir: &Path) -> String {
    let (code, out, err) = oxycut(&["config"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(err.is_empty(), "{err}");
    let path = dir.join("rig.toml");
    std::fs::write(&path, out).unwrap_or_else(|e| panic!("{e}"));
    path.display().to_string()
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap_or_else(|e| panic!("{e}"));
    path.display().to_string()
}

fn analyze(extra: &[&str], frames: &[String]) -> (Option<i32>, Vec<u8>, String) {
    let mut args = vec!["analyze", "--quiet"];
    args.extend_from_slice(extra);
    args.extend(frames.iter().map(String::as_str));
    oxycut(&args)
}

fn analyze_frames(dir: &Path) -> (Vec<String>, Vec<String>) {
    let frames = frames(dir, 8);
    let all: Vec<String> = (0..8).map(|k| format!("{frames}/f{k:03}.png")).collect();
    let (cal, rest) = all.split_at(3);
    (cal.to_vec(), rest.to_vec())
}

#[test]
fn printed_defaults_give_the_results_of_no_config() {
    let dir = scratch("roundtrip");
    let rig = default_config(&dir);
    let (cal, rest) = analyze_frames(&dir);

    // analyze: the same CSV, calibrated or with a given centroid and baseline.
    let mut calibrated = vec!["--calibrate-from"];
    calibrated.extend(cal.iter().map(String::as_str));
    calibrated.push("--");
    for flags in [calibrated, vec!["--centroid", "32,24", "--baseline", "5"]] {
        let plain = analyze(&flags, &rest);
        let with = analyze(&[&["--config", &rig][..], &flags].concat(), &rest);
        assert_eq!(plain.0, Some(0), "{}", plain.2);
        assert!(
            plain.1.len() > 100,
            "a CSV: {:?}",
            String::from_utf8_lossy(&plain.1)
        );
        assert_eq!(with, plain, "analyze {flags:?}");
    }

    // replay: the same telemetry and messages (both conditioning flags, the file's or not).
    let frames = dir.join("frames").display().to_string();
    let replay = |extra: &[&str], out: &str| {
        let out = dir.join(out);
        let out_s = out.display().to_string();
        let mut args = vec![
            "replay",
            "--frames",
            &frames,
            "--fps",
            "30",
            "--telemetry",
            &out_s,
        ];
        args.extend_from_slice(extra);
        let (code, stdout, err) = oxycut(&args);
        let csv = std::fs::read_to_string(&out).unwrap_or_default();
        (code, stdout, err.replace(&out_s, "OUT"), csv)
    };
    for flags in [
        vec!["--calibration-frames", "3", "--preheat-frames", "2"],
        vec!["--calibration-frames", "3", "--auto-preheat"],
    ] {
        let plain = replay(&flags, "plain.csv");
        let with = replay(&[&["--config", &rig][..], &flags].concat(), "with.csv");
        assert_eq!(plain.0, Some(0), "{}", plain.2);
        assert_eq!(plain.3.lines().count(), 1 + 8 + 1, "{}", plain.3);
        assert_eq!(with, plain, "replay {flags:?}");
    }
    // The file alone: its 30 calibration frames and automatic conditioning, as the flags say.
    let plain = replay(
        &["--calibration-frames", "30", "--auto-preheat"],
        "plain.csv",
    );
    let with = replay(&["--config", &rig], "with.csv");
    assert_eq!(with, plain);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_file_sets_the_session_and_flags_override_it() {
    let dir = scratch("override");
    let frames = frames(&dir, 10);
    let rig = write(
        &dir,
        "rig.toml",
        "[calibration]\nframes = 3\n[conditioning]\nmode = \"frames\"\nframes = 2\n\
         [path]\npoints = [[0, 0, 0], [0.5, 0, 0], [0.5, 0.5, 0]]\n",
    );
    let replay = |extra: &[&str]| {
        let out = dir.join("t.csv").display().to_string();
        let mut args = vec![
            "replay",
            "--frames",
            &frames,
            "--fps",
            "30",
            "--telemetry",
            &out,
        ];
        args.extend_from_slice(extra);
        let (code, _, err) = oxycut(&args);
        assert_eq!(code, Some(0), "{extra:?}: {err}");
        std::fs::read_to_string(&out).unwrap_or_default()
    };
    let phases = |csv: &str| -> Vec<String> {
        csv.lines()
            .skip(1)
            .filter_map(|l| l.split(',').nth(1).map(str::to_string))
            .collect()
    };
    // From the file: 3 calibration frames, 2 conditioning frames, then control.
    let file = replay(&["--config", &rig]);
    let flags = replay(&["--calibration-frames", "3", "--preheat-frames", "2"]);
    assert_eq!(file, flags, "the file's values are the flags' values");
    let p = phases(&file);
    assert_eq!(p.get(3).map(String::as_str), Some("conditioning"), "{p:?}");
    assert_eq!(p.get(5).map(String::as_str), Some("control"), "{p:?}");
    // A flag overrides the file.
    let overridden = replay(&["--config", &rig, "--preheat-frames", "4"]);
    let p = phases(&overridden);
    assert_eq!(p.get(6).map(String::as_str), Some("conditioning"), "{p:?}");
    assert_eq!(p.get(7).map(String::as_str), Some("control"), "{p:?}");
    assert_eq!(
        overridden,
        replay(&["--calibration-frames", "3", "--preheat-frames", "4"])
    );

    // analyze: a file's sigma changes the intensity; the flag puts it back.
    let f: Vec<String> = (3..10).map(|k| format!("{frames}/f{k:03}.png")).collect();
    let base = ["--centroid", "32,24", "--baseline", "5"];
    let sigma = write(
        &dir,
        "sigma.toml",
        "[vision]\nsigma_x = 12.0\nsigma_y = 12.0\n",
    );
    let plain = analyze(&base, &f);
    let file = analyze(&[&base[..], &["--config", &sigma]].concat(), &f);
    let flag = analyze(
        &[&base[..], &["--config", &sigma, "--sigma", "30"]].concat(),
        &f,
    );
    assert_eq!(plain.0, Some(0), "{}", plain.2);
    assert_ne!(file.1, plain.1, "the file's sigma is used");
    assert_eq!(flag, plain, "--sigma overrides the file");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_configs_are_one_line_and_exit_2() {
    let dir = scratch("bad");
    let frames = frames(&dir, 4);
    let frame = format!("{frames}/f003.png");
    let telemetry = dir.join("t.csv").display().to_string();
    let missing = dir.join("missing.toml").display().to_string();
    let cases = [
        (
            "[vision]\nsigma_x = 30.0\n\n[vision.thresholds]\nred = 200\nbleu = 200\n",
            vec!["line 6", "bleu", "unknown field"],
        ),
        (
            "[controll]\ngain = 2.0\n",
            vec!["line 1", "controll", "unknown field"],
        ),
        (
            "[vision]\nsigma_x = \"wide\"\n",
            vec!["line 2", "vision.sigma_x", "invalid type"],
        ),
        (
            "[path]\npoints = [0, 1]\n",
            vec!["line 2", "path.points", "invalid type"],
        ),
        (
            "[vision]\nsigma_x = -1.0\n",
            vec!["`vision.sigma_x` = -1", "> 0"],
        ),
        ("[control]\ngain = 0\n", vec!["`control.gain` = 0", "> 0"]),
        (
            "[conditioning]\nmode = \"manual\"\n",
            vec!["line 2", "conditioning.mode", "manual"],
        ),
        (
            "[path]\npoints = [[0, 0, 0]]\n",
            vec!["path.points", "at least 2 points"],
        ),
        ("[vision\nsigma_x = 1\n", vec!["line 1"]),
    ];
    for (text, needles) in cases {
        let rig = write(&dir, "bad.toml", text);
        for args in [
            vec!["analyze", "--config", &rig, "--centroid", "32,24", &frame],
            vec![
                "replay",
                "--config",
                &rig,
                "--frames",
                &frames,
                "--fps",
                "30",
                "--telemetry",
                &telemetry,
            ],
        ] {
            let (code, out, err) = oxycut(&args);
            assert_eq!(code, Some(2), "{text:?} {args:?}: {err}");
            assert!(out.is_empty(), "{text:?}: no output");
            assert_eq!(err.lines().count(), 1, "{text:?}: {err}");
            assert!(
                err.starts_with("error: ") && err.contains("bad.toml"),
                "{err}"
            );
            for needle in &needles {
                assert!(err.contains(needle), "{text:?}: {needle:?} not in {err}");
            }
        }
    }
    for args in [
        vec![
            "analyze",
            "--config",
            &missing,
            "--centroid",
            "32,24",
            &frame,
        ],
        vec![
            "replay",
            "--config",
            &missing,
            "--frames",
            &frames,
            "--fps",
            "30",
            "--telemetry",
            &telemetry,
        ],
    ] {
        let (code, _, err) = oxycut(&args);
        assert_eq!(code, Some(2), "{err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains("missing.toml"), "{err}");
    }
    // Without --config, replay still needs the calibration and preheat flags.
    let (code, _, err) = oxycut(&[
        "replay",
        "--frames",
        &frames,
        "--fps",
        "30",
        "--telemetry",
        &telemetry,
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("--calibration-frames") || err.contains("--preheat-frames"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn quiet_silences_progress_but_not_results() {
    let dir = scratch("quiet");
    // Enough frames for the plain progress lines (stderr is a pipe here).
    let frames = frames(&dir, 120);
    let paths: Vec<String> = (3..120).map(|k| format!("{frames}/f{k:03}.png")).collect();
    let base = ["--centroid", "32,24", "--baseline", "5"];
    let mut args = vec!["analyze"];
    args.extend(base);
    args.extend(paths.iter().map(String::as_str));
    let (code, loud_out2, loud_err2) = oxycut(&args);
    assert_eq!(code, Some(0), "{loud_err2}");
    let lines: Vec<&str> = loud_err2.lines().collect();
    assert_eq!(lines.len(), 10, "a line per 10 %: {loud_err2}");
    assert_eq!(lines.last(), Some(&"analyze: 100% (117/117 frames)"));
    let (code, quiet_out, quiet_err) = analyze(&base, &paths);
    assert_eq!(code, Some(0));
    assert!(quiet_err.is_empty(), "{quiet_err}");
    assert_eq!(quiet_out, loud_out2, "stdout does not change");

    // replay: the progress lines go, the summary stays.
    let out = dir.join("t.csv").display().to_string();
    let replay = [
        "replay",
        "--frames",
        &frames,
        "--fps",
        "30",
        "--telemetry",
        &out,
        "--calibration-frames",
        "3",
        "--preheat-frames",
        "2",
    ];
    let (code, _, loud) = oxycut(&replay);
    assert_eq!(code, Some(0), "{loud}");
    assert!(
        loud.lines().any(|l| l == "replay: 50% (60/120 frames)"),
        "{loud}"
    );
    let (code, _, quiet) = oxycut(&[&replay[..], &["--quiet"]].concat());
    assert_eq!(code, Some(0), "{quiet}");
    let summary: Vec<&str> = loud.lines().filter(|l| !l.contains("% (")).collect();
    assert_eq!(quiet.lines().collect::<Vec<_>>(), summary);
    assert!(quiet.starts_with("replay: 120 of 120 frames"), "{quiet}");
    let _ = std::fs::remove_dir_all(&dir);
}

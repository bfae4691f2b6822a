//! `oxycut experiment`'s issue-14 and issue-15 options: unusable values are one line on stderr
//! and exit code 2, before any run starts; the help lists them; both laws' runs write their
//! columns and figures.

use std::process::Command;

fn experiment(args: &[&str]) -> (Option<i32>, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_oxycut"))
        .arg("experiment")
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("cannot run oxycut: {e}"));
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn bad_thicknesses_and_sweep_sizes_are_refused_before_any_run() {
    for args in [
        &["--thickness", "0"][..],
        &["--thickness", "-0.25"],
        &["--thickness", "nan"],
        &["--thickness", "5"],
        &["--sweep", "--speeds", "1"],
        &["--sweep", "--sensitivity"],
        &["--only-controlled", "--sweep"],
        &["--only-controlled", "--sensitivity"],
        &["--law", "relay"],
        &["--law", "settled", "--sensitivity"],
        &["--surface", "skin"],
        &["--scale", "heat_share"],
        &["--scale", "no_such_constant=1.1"],
        &["--scale", "heat_share=0"],
        &["--scale", "heat_share=inf"],
        &["--oxygen-flow", "-1"],
        &["--oxygen-flow", "nan"],
        &["--runoff", "middle"],
    ] {
        let (code, out, err) = experiment(args);
        assert_eq!(code, Some(2), "{args:?}: {out} {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}

#[test]
fn the_help_lists_the_sweep_thickness_and_sensitivity_options() {
    let (code, out, _) = experiment(&["--help"]);
    assert_eq!(code, Some(0));
    for flag in [
        "--thickness",
        "--sweep",
        "--speeds",
        "--sensitivity",
        "--seeds",
        "--layers",
        "--only-controlled",
        "--law",
        "--surface",
        "--scale",
        "--oxygen-flow",
        "--runoff",
    ] {
        assert!(out.contains(flag), "{flag} missing from {out}");
    }
}

/// Issue 15: `--law both --only-controlled` runs the two controlled laws only, writes the
/// steadiness columns after the existing ones, and one figure per law (the paper's with the
/// both-laws panel). Quick path, one plate.
#[test]
fn both_laws_write_the_steadiness_columns_and_both_figures() {
    let dir = std::env::temp_dir().join(format!("oxycut-both-laws-{}", std::process::id()));
    let out = dir.to_string_lossy().into_owned();
    let (code, stdout, err) = experiment(&[
        "--quick",
        "--law",
        "both",
        "--only-controlled",
        "--thickness",
        "0.25",
        "--out",
        &out,
    ]);
    assert_eq!(code, Some(0), "{stdout} {err}");
    let summary = std::fs::read_to_string(dir.join("summary.csv"))
        .unwrap_or_else(|e| panic!("summary.csv: {e}"));
    let mut lines = summary.lines();
    assert_eq!(
        lines.next(),
        Some(
            "thickness_in,mode,success_ratio,mean_speed,cut_time,preheat_detected,\
             ignition_reached,settle_time,speed_cv,a_saturated,kerf_width_cv,speed_cv_2s,\
             a_saturated_2s,kerf_width_cv_2s,kerf_width,sealed_ratio,burn_speed"
        )
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let modes: Vec<&str> = rows.iter().filter_map(|r| r.get(1).copied()).collect();
    assert_eq!(modes, ["controlled", "settled"]);
    for r in &rows {
        assert_eq!(r.len(), 17, "{r:?}");
        // The burn rate the run drew: the nominal one within the spread's bound, ±2√3 σ.
        let u: f64 = r[16].parse().unwrap_or(f64::NAN);
        let nominal = oxycut_sim::kerf::KerfParams::default().burn_speed;
        let spread = oxycut_sim::rig::SimRigParams::default().burn_spread;
        assert!(
            (u / nominal - 1.0).abs() <= spread * 2.0 * 3f64.sqrt() + 1e-9,
            "{r:?}"
        );
        let (width, sealed): (f64, f64) =
            (r[14].parse().unwrap_or(-1.0), r[15].parse().unwrap_or(-1.0));
        assert!(
            width > 0.0 && width < 0.01 && (0.0..=1.0).contains(&sealed),
            "{r:?}"
        );
        // The _2s measures are always there, finite, and in range.
        for j in 11..13 {
            let v: f64 = r[j].parse().unwrap_or(f64::NAN);
            assert!(v.is_finite() && v >= 0.0, "{r:?}");
        }
        let sat: f64 = r[12].parse().unwrap_or(f64::NAN);
        assert!(sat <= 1.0, "{r:?}");
        // settle_time, speed_cv and a_saturated are all empty (never settled) or all numbers.
        let empty = [7, 8, 9].map(|j| r[j].is_empty());
        assert!(empty == [true; 3] || empty == [false; 3], "{r:?}");
    }
    for png in ["plots_0.25.png", "plots_settled_0.25.png", "cuts.png"] {
        assert!(dir.join(png).is_file(), "{png} missing");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Issue 14, item 5: `--sweep --law both` marks each law's controlled run against the window
/// (one column pair per law), and `windows.csv` holds the constant speeds only. Quick path, one
/// plate, the two end speeds (0.1 and 4 cm/s: both cut the 0.25 in plate, so its window is
/// 0.10–4.00 and each law's speed is inside it).
#[test]
fn the_sweep_marks_each_laws_controlled_speed() {
    let dir = std::env::temp_dir().join(format!("oxycut-sweep-laws-{}", std::process::id()));
    let out = dir.to_string_lossy().into_owned();
    let (code, stdout, err) = experiment(&[
        "--quick",
        "--sweep",
        "--speeds",
        "2",
        "--law",
        "both",
        "--thickness",
        "0.25",
        "--quiet",
        "--out",
        &out,
    ]);
    assert_eq!(code, Some(0), "{stdout} {err}");
    let mut lines = stdout.lines();
    let header: Vec<&str> = lines
        .next()
        .unwrap_or_default()
        .split_whitespace()
        .collect();
    assert_eq!(
        header.get(4..10),
        Some(&["controlled", "in", "window", "settled", "in", "window"][..])
    );
    let row: Vec<&str> = lines
        .next()
        .unwrap_or_default()
        .split_whitespace()
        .collect();
    assert_eq!(row.first(), Some(&"0.250"), "{stdout}");
    assert_eq!(row.get(1), Some(&"0.10–4.00"), "{stdout}");
    for (speed, inside) in [(2, 3), (4, 5)] {
        let v: f64 = row
            .get(speed)
            .and_then(|v| v.parse().ok())
            .unwrap_or(f64::NAN);
        assert!(v > 0.1 && v < 2.0, "{stdout}");
        assert_eq!(row.get(inside), Some(&"yes"), "{stdout}");
    }
    let csv = std::fs::read_to_string(dir.join("windows.csv"))
        .unwrap_or_else(|e| panic!("windows.csv: {e}"));
    assert_eq!(csv.lines().count(), 3, "{csv}");
    assert!(dir.join("windows.png").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

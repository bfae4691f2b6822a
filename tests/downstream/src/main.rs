//! What a user of `oxycut` with its default features gets: recorded frames decoded by
//! `replay::ImageSequence` and fed to a `CuttingSession`. Fails loudly (non-zero exit, the
//! reason on stderr) if a decoder the default features promise is missing.
//!
//! The check exists because the library once built its `image` dependency without decoders and
//! only a dev-dependency switched the PNG decoder on: every test in the repository passed, and
//! every user's `ImageSequence` failed on its first frame. This crate is outside the workspace
//! and has no dev-dependencies, so nothing here can switch a feature on for the library. It does
//! not depend on `image` itself for the same reason: the PPM and BMP copies are written by hand.
//!
//! Run from the repository root: `cargo run --manifest-path tests/downstream/Cargo.toml`.

use std::path::Path;
use std::process::ExitCode;

use nalgebra::Point3;
use oxycut::hardware::Camera;
use oxycut::path::CutPath;
use oxycut::replay::ImageSequence;
use oxycut::session::{CuttingSession, Phase, SessionParams};
use oxycut::vision::{Calibration, Centroid, FrameAnalyzer, VisionParams};

/// A fixture frame with a known answer (testdata/frames/expected.csv): a 20×20 blue square near
/// the centroid (80.25, 60.5), contour area 361, convexity 1.
const FIXTURE: &str = "testdata/frames/square_20x20.png";
const AREA: f64 = 361.0;

fn main() -> ExitCode {
    match check() {
        Ok(()) => {
            println!("downstream check: ok");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("downstream check FAILED: {e}");
            ExitCode::FAILURE
        }
    }
}

fn check() -> Result<(), String> {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let dir = std::env::temp_dir().join(format!("oxycut-downstream-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let result = run(&repo, &dir);
    let _ = std::fs::remove_dir_all(&dir);
    result
}

fn run(repo: &Path, dir: &Path) -> Result<(), String> {
    // 1. The PNG, copied into a directory of its own.
    let png = dir.join("png");
    std::fs::create_dir_all(&png).map_err(|e| e.to_string())?;
    std::fs::copy(repo.join(FIXTURE), png.join("frame_0.png"))
        .map_err(|e| format!("{FIXTURE}: {e}"))?;
    let (w, h, rgb) = first_frame(&png, "PNG")?;

    // 2. The same pixels as PPM (pnm) and BMP, written by hand: two more default decoders.
    for (format, name, bytes) in [
        ("PPM", "frame_0.ppm", ppm(w, h, &rgb)),
        ("BMP", "frame_0.bmp", bmp(w, h, &rgb)),
    ] {
        let sub = dir.join(format.to_lowercase());
        std::fs::create_dir_all(&sub).map_err(|e| e.to_string())?;
        std::fs::write(sub.join(name), bytes).map_err(|e| e.to_string())?;
        let (w2, h2, rgb2) = first_frame(&sub, format)?;
        if (w2, h2) != (w, h) || rgb2 != rgb {
            return Err(format!("{format}: decoded pixels differ from the PNG's"));
        }
    }
    println!("decoded {w}×{h} from PNG, PPM and BMP; pool area {AREA}; one tick in calibration");
    Ok(())
}

/// Opens `dir` as an `ImageSequence`, decodes its first frame, checks its features and runs it
/// through one session tick; returns the frame's size and RGB8 pixels.
fn first_frame(dir: &Path, format: &str) -> Result<(u32, u32, Vec<u8>), String> {
    let mut frames =
        ImageSequence::from_dir(dir, 30.0).map_err(|e| format!("{format}: ImageSequence: {e}"))?;
    let frame = frames
        .next_frame()
        .map_err(|e| format!("{format}: cannot decode the first frame: {e}"))?
        .ok_or_else(|| format!("{format}: no frame in {}", dir.display()))?;
    let (w, h) = frame.image.dimensions();
    let rgb: Vec<u8> = (0..h).flat_map(|y| frame.image.row(y).to_vec()).collect();

    // The decoded pixels are the fixture's: the fast path finds OpenCV's pool.
    let cal = Calibration {
        centroid: Centroid::new(80.25, 60.5),
        baseline: 50.0,
    };
    let mut analyzer =
        FrameAnalyzer::new(VisionParams::default(), cal).map_err(|e| e.to_string())?;
    let features = analyzer.analyze(frame.image);
    match features.shape {
        Some(shape) if shape.contour_area == AREA && shape.convexity == 1.0 => {}
        other => return Err(format!("{format}: pool {other:?}, want area {AREA}")),
    }

    // One session tick: the first calibration frame, oxygen off, speed 0.
    let path = CutPath::straight(Point3::origin(), Point3::new(0.05, 0.0, 0.0))
        .map_err(|e| e.to_string())?;
    let mut session =
        CuttingSession::new(SessionParams::default(), path).map_err(|e| e.to_string())?;
    let out = session.tick(frame);
    if out.phase != Phase::Calibration || out.oxygen || out.command.speed != 0.0 {
        return Err(format!(
            "{format}: first tick gave {:?}, oxygen {}, speed {} (stop reason {:?})",
            out.phase,
            out.oxygen,
            out.command.speed,
            session.stop_reason()
        ));
    }
    Ok((w, h, rgb))
}

/// Binary PPM (P6), 8-bit.
fn ppm(w: u32, h: u32, rgb: &[u8]) -> Vec<u8> {
    let mut out = format!("P6\n{w} {h}\n255\n").into_bytes();
    out.extend_from_slice(rgb);
    out
}

/// Uncompressed 24-bit BMP (BITMAPINFOHEADER, bottom-up rows of BGR padded to 4 bytes).
fn bmp(w: u32, h: u32, rgb: &[u8]) -> Vec<u8> {
    let row = (3 * w as usize).div_ceil(4) * 4;
    let size = 54 + row * h as usize;
    let mut out = Vec::with_capacity(size);
    out.extend_from_slice(b"BM");
    out.extend_from_slice(&(size as u32).to_le_bytes());
    out.extend_from_slice(&[0; 4]);
    out.extend_from_slice(&54u32.to_le_bytes());
    out.extend_from_slice(&40u32.to_le_bytes());
    out.extend_from_slice(&(w as i32).to_le_bytes());
    out.extend_from_slice(&(h as i32).to_le_bytes());
    out.extend_from_slice(&1u16.to_le_bytes()); // planes
    out.extend_from_slice(&24u16.to_le_bytes()); // bits per pixel
    out.extend_from_slice(&[0; 4]); // BI_RGB
    out.extend_from_slice(&((row * h as usize) as u32).to_le_bytes());
    out.extend_from_slice(&2835u32.to_le_bytes()); // 72 dpi
    out.extend_from_slice(&2835u32.to_le_bytes());
    out.extend_from_slice(&[0; 8]); // palette sizes
    for y in (0..h as usize).rev() {
        let start = out.len();
        for px in rgb[3 * w as usize * y..3 * w as usize * (y + 1)].chunks_exact(3) {
            out.extend_from_slice(&[px[2], px[1], px[0]]);
        }
        out.resize(start + row, 0);
    }
    out
}

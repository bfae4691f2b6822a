//! The raw dump reader: any declared `FORMAT:WxH` text and any file contents give a typed error
//! or exactly `len / frame_len` frames of that size, labelled `FILE#k`, at `k / fps`.
#![no_main]

// Shared with the other targets; this one reads no floats, so `f64_near` is unused here.
#[allow(dead_code)]
mod input;

use input::Input;
use libfuzzer_sys::fuzz_target;
use oxycut::replay::{RawFrames, RawSpec};
use oxycut::vision::{Calibration, Centroid, FrameAnalyzer, VisionParams};

fuzz_target!(|data: &[u8]| {
    let mut u = Input(data);
    let spec_len = usize::from(u.u8() % 24);
    let rest = u.rest();
    let (spec_text, contents) = rest.split_at(spec_len.min(rest.len()));
    let Ok(spec) = String::from_utf8_lossy(spec_text).parse::<RawSpec>() else {
        return;
    };
    assert_eq!(spec.to_string().parse::<RawSpec>().ok(), Some(spec));
    let path = std::env::temp_dir().join(format!("oxycut-fuzz-raw-{}", std::process::id()));
    if std::fs::write(&path, contents).is_err() {
        return;
    }
    let Ok(mut frames) = RawFrames::open(std::slice::from_ref(&path), spec, 25.0) else {
        let len = spec.format.frame_len(spec.width, spec.height).unwrap_or(0);
        assert!(
            len == 0 || contents.len() % len != 0,
            "a whole number of frames was refused"
        );
        return;
    };
    let len = spec
        .format
        .frame_len(spec.width, spec.height)
        .expect("a valid spec has a length");
    assert_eq!(frames.len() as usize * len, contents.len());
    let cal = Calibration {
        centroid: Centroid::new(3.0, 2.0),
        baseline: 1.0,
    };
    let mut analyzer = FrameAnalyzer::new(VisionParams::default(), cal).expect("valid");
    let mut k = 0u64;
    while let Some((label, frame)) = frames.next_labeled().expect("the file is still there") {
        assert!(label.ends_with(&format!("#{k}")));
        assert_eq!(frame.image.dimensions(), (spec.width, spec.height));
        assert_eq!(frame.timestamp, k as f64 / 25.0);
        let f = analyzer.analyze(frame.image);
        assert!((0.0..=1.0).contains(&f.state));
        k += 1;
    }
    assert_eq!(k, frames.len());
});

//! `oxycut synth`: writes synthetic layered pool frames (and a flame-only frame) as PNGs, for
//! trying `analyze` and timing it without a camera.
//!
//! ```text
//! oxycut synth --out DIR [--size 640x480] [--count 8] [--seed 1]
//! ```
//!
//! The pools are centred near the frame centre, which is where the flame-only frame
//! `DIR/flame.png` puts the flame: calibrate with `analyze --calibrate-from DIR/flame.png`.

use std::path::PathBuf;
use std::process::ExitCode;

use oxycut::synthetic::{flame_frame, Lobe, Spark, SyntheticPool};

/// Synthetic heat pool frames for `analyze`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Output directory.
    #[arg(long)]
    out: PathBuf,
    /// Frame size WIDTHxHEIGHT.
    #[arg(long, default_value = "640x480", value_parser = parse_size)]
    size: (u32, u32),
    /// Number of pool frames.
    #[arg(long, default_value_t = 8)]
    count: u32,
    /// Seed of the pixel noise and pool shapes.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s.split_once('x').ok_or("expected WIDTHxHEIGHT")?;
    let parse = |v: &str| v.parse::<u32>().map_err(|_| format!("{v:?} is not a size"));
    Ok((parse(w)?, parse(h)?))
}

/// Runs `oxycut synth`: exit 0, 1 when a frame could not be written, 2 when the directory
/// could not be made.
pub fn main(args: &Args) -> ExitCode {
    let (w, h) = args.size;
    let center = (f64::from(w) / 2.0, f64::from(h) / 2.0);
    if let Err(e) = std::fs::create_dir_all(&args.out) {
        eprintln!("error: {}: {e}", args.out.display());
        return ExitCode::from(2);
    }
    let mut frames = vec![(
        "flame".to_string(),
        flame_frame(w, h, center, 6.0, args.seed),
    )];
    for k in 0..args.count {
        let t = f64::from(k) + args.seed as f64;
        let pool = SyntheticPool {
            center: (center.0 + 8.0 * t.sin(), center.1 + 5.0 * t.cos()),
            radius: 15.0 + 10.0 * f64::from(k % 4),
            aspect: 0.6 + 0.1 * f64::from(k % 4),
            angle: 0.4 * t,
            corners: if k % 3 == 2 { 5 + k % 3 } else { 0 },
            lobes: vec![Lobe {
                amplitude: 0.05 + 0.05 * f64::from(k % 3),
                order: 2 + k % 4,
                phase: t,
            }],
            sparks: (0..k % 4)
                .map(|s| Spark {
                    x: center.0 + 90.0 + 20.0 * f64::from(s),
                    y: center.1 - 60.0 + 15.0 * f64::from(s),
                    length: 8.0,
                    angle: 0.7 * f64::from(s),
                })
                .collect(),
            seed: args.seed.wrapping_add(u64::from(k)),
            ..SyntheticPool::default()
        };
        frames.push((format!("pool_{k:03}"), pool.render(w, h)));
    }
    for (name, frame) in frames {
        let path = args.out.join(format!("{name}.png"));
        if let Err(e) = frame.save(&path) {
            eprintln!("error: {}: {e}", path.display());
            return ExitCode::from(1);
        }
    }
    ExitCode::SUCCESS
}

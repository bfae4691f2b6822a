//! `soak`: runs the cutting session for many ticks (default 100 000, about 55 min of video at
//! 30 fps) on synthetic frames with telemetry streamed to a file, and shows that memory stays
//! flat and the time per tick does not drift.
//!
//! ```text
//! cargo run --release --example soak [-- --ticks N --size WxH]
//! ```

#[path = "../tests/common/soak.rs"]
mod soak;

use clap::Parser;

/// Long-run soak of the session.
#[derive(Parser, Debug)]
struct Args {
    /// Ticks to run.
    #[arg(long, default_value_t = 100_000)]
    ticks: usize,
    /// Frame size WIDTHxHEIGHT.
    #[arg(long, default_value = "320x240")]
    size: String,
}

fn main() -> std::process::ExitCode {
    let args = Args::parse();
    let Some((w, h)) = args
        .size
        .split_once('x')
        .and_then(|(w, h)| Some((w.parse().ok()?, h.parse().ok()?)))
    else {
        eprintln!("error: --size {:?} is not WIDTHxHEIGHT", args.size);
        return std::process::ExitCode::from(2);
    };
    let csv = std::env::temp_dir().join(format!("oxycut-soak-{}.csv", std::process::id()));
    let chunk = (args.ticks / 10).max(1);
    println!("{:>8} {:>12} {:>10}", "ticks", "us/tick", "RSS KiB");
    let chunks = soak::soak(args.ticks, chunk, (w, h), &csv, |c| {
        println!(
            "{:>8} {:>12.1} {:>10}",
            c.ticks, c.micros_per_tick, c.rss_kib
        );
    });
    let rows = std::fs::metadata(&csv).map(|m| m.len()).unwrap_or(0);
    let _ = std::fs::remove_file(&csv);
    let (rss, hwm) = soak::memory_kib();
    let peak = rss.max(hwm);
    if let (Some(first), Some(last)) = (chunks.first(), chunks.last()) {
        println!(
            "peak RSS {peak} KiB; RSS {} → {} KiB after the first chunk; time per tick {:.1} → {:.1} us; telemetry {} bytes streamed",
            first.rss_kib, last.rss_kib, first.micros_per_tick, last.micros_per_tick, rows
        );
    }
    std::process::ExitCode::SUCCESS
}

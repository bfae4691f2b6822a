//! `soak`: runs the cutting session for many ticks (default 100 000, about 55 min of video at
//! 30 fps) on synthetic frames with telemetry streamed to a file, and shows that memory stays
//! flat and the time per tick does not drift. `tests/soak.rs` is its fast variant.
//!
//! ```text
//! cargo bench --bench soak [-- --ticks N --size WxH]
//! ```

#[path = "../tests/common/soak.rs"]
mod soak;

/// Long-run soak of the session.
#[derive(Debug)]
struct Args {
    /// Ticks to run.
    ticks: usize,
    /// Frame size WIDTHxHEIGHT.
    size: String,
}

/// `--ticks N` and `--size WxH`; cargo's own `--bench` is ignored.
fn args() -> Result<Args, String> {
    let mut args = Args {
        ticks: 100_000,
        size: "320x240".into(),
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        match flag.as_str() {
            "--ticks" => {
                let v = it.next().unwrap_or_default();
                args.ticks = v
                    .parse()
                    .map_err(|_| format!("--ticks {v:?} is not a count"))?;
            }
            "--size" => args.size = it.next().unwrap_or_default(),
            "--bench" => {}
            other => {
                return Err(format!(
                    "unexpected argument {other:?} (--ticks N, --size WxH)"
                ))
            }
        }
    }
    Ok(args)
}

fn main() -> std::process::ExitCode {
    let args = match args() {
        Ok(args) => args,
        Err(e) => {
            eprintln!("error: {e}");
            return std::process::ExitCode::from(2);
        }
    };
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

//! Memory stays flat over a long run: telemetry is streamed, nothing accumulates per tick.
//! The full 100 000-tick soak is `cargo bench --bench soak`; this is the fast variant.

mod common;

#[test]
fn memory_stays_flat_over_many_ticks() {
    let csv = std::env::temp_dir().join(format!("oxycut-soak-test-{}.csv", std::process::id()));
    let chunks = common::soak::soak(20_000, 2_000, (96, 72), &csv, |_| {});
    let _ = std::fs::remove_file(&csv);
    let (Some(first), Some(last)) = (chunks.first(), chunks.last()) else {
        panic!("no chunks")
    };
    // On Linux the memory check must run: an unreadable /proc is a failure, not a skip.
    if cfg!(target_os = "linux") {
        assert!(
            first.rss_kib > 0 && last.rss_kib > 0,
            "no VmRSS in /proc/self/status: the memory check cannot run"
        );
    }
    if first.rss_kib > 0 {
        // Allow allocator noise, not growth per tick (18 000 ticks × even 64 B would be ≥ 1.1 MiB).
        assert!(
            last.rss_kib <= first.rss_kib + 1024,
            "RSS grew from {} to {} KiB",
            first.rss_kib,
            last.rss_kib
        );
    }
}

//! Shared by the development probes.

use oxycut_sim::kerf::CutOutcome;

/// The cut along the path, every other station: `#` through, `s` sealed, `.` neither.
pub fn station_line(outcome: &CutOutcome) -> String {
    outcome
        .stations
        .iter()
        .step_by(2)
        .map(|s| match (s.through, s.sealed) {
            (true, _) => '#',
            (false, true) => 's',
            (false, false) => '.',
        })
        .collect()
}

//! The phases of a cut (paper §4 tasks, Fig. 2): what the session is doing and what a telemetry
//! sample was recorded in. Its own module so that `session` and `telemetry` both use it without
//! depending on each other; [`session::Phase`](crate::session::Phase) re-exports it.

/// The session's phase (paper §4 tasks, Fig. 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Phase {
    /// Flame-only frames → flame centroid and baseline (task 1). Oxygen off, torch still.
    Calibration,
    /// Preheating at the path's start (task 2). Oxygen off, torch still.
    Conditioning,
    /// Cutting (task 3): oxygen on, speed from the controller.
    Control,
    /// Ended cleanly (path complete or stop requested). Oxygen off, speed 0.
    Finished,
    /// Ended by a fault. Oxygen off, speed 0.
    Aborted,
}

impl Phase {
    /// The phase's name in telemetry: `calibration`, `conditioning`, `control`, `finished`,
    /// `aborted`.
    pub fn name(self) -> &'static str {
        match self {
            Phase::Calibration => "calibration",
            Phase::Conditioning => "conditioning",
            Phase::Control => "control",
            Phase::Finished => "finished",
            Phase::Aborted => "aborted",
        }
    }

    /// Whether the session has ended (finished or aborted).
    pub fn is_stopped(self) -> bool {
        matches!(self, Phase::Finished | Phase::Aborted)
    }
}

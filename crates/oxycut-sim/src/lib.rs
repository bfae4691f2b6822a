//! The physics simulator of `oxycut`: a steel plate under a moving oxy-fuel torch, the cut it
//! leaves, and the eye-in-hand camera that watches it — so that
//! [`CuttingSession::run`](oxycut::session::CuttingSession::run) cuts simulated steel with exactly
//! the code that cuts real steel, and the paper's experiment (§7) can be rerun.
//!
//! | module | concept | source |
//! |---|---|---|
//! | [`steel`] | EN 1993-1-2 properties, enthalpy tables | EN 1993-1-2 §3 |
//! | [`thermal`] | 2.5-D explicit finite differences, Gaussian flame, surface losses | `notes/simulator-physics.md` |
//! | [`rosenthal`] | Bessel K0, Rosenthal's moving-source solutions (for tests) | Rosenthal 1941; A&S 9.8 |
//! | [`kerf`] | oxidation above ignition, removal, drag, top-edge melt runoff and re-seal, cut outcome | notes |
//! | [`camera`] | Planck emission through the visor to RGB8, flame, sparks, noise | notes |
//! | [`rig`] | [`SimRig`](rig::SimRig): the plate as a `Camera` + `Torch` | paper §7 |
//! | [`experiment`] | the paper's nine cuts (three plates × slow / fast / controlled) | paper §7 |
//!
//! Every constant names its source; those fitted to make the model's outcome match the paper's
//! qualitative findings are marked *calibrated* with the reason. The physics and its sources are
//! in the repository's `SIM_STATUS.md`; `oxycut experiment` (the `oxycut-cli` crate) runs the
//! experiment and draws its figures.

#![deny(missing_docs)]
#![forbid(unsafe_code)]

use oxycut::validate::InvalidParameter;
pub(crate) use oxycut::validate::{non_negative, positive, unit_interval};

pub mod camera;
pub mod experiment;
pub mod kerf;
pub mod rig;
pub mod rosenthal;
pub mod steel;
pub mod thermal;

/// Errors of the simulator.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// A parameter is out of its documented range.
    #[error("invalid simulator parameter `{field}` = {value}: {reason}")]
    InvalidParameter {
        /// The parameter.
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// The rule it breaks.
        reason: &'static str,
    },
    /// An explicit time step above the stability limit was requested.
    #[error("time step {dt} s exceeds the explicit stability limit {limit} s")]
    UnstableStep {
        /// The requested step, s.
        dt: f64,
        /// `1/(2α_max(1/dx² + 1/dy² + 1/dz²))`, s.
        limit: f64,
    },
    /// The session could not be built or failed to run.
    #[error("session: {0}")]
    Session(String),
    /// Writing telemetry failed.
    #[error("telemetry: {0}")]
    Telemetry(String),
}

impl From<InvalidParameter> for SimError {
    fn from(e: InvalidParameter) -> Self {
        SimError::InvalidParameter {
            field: e.field,
            value: e.value,
            reason: e.reason,
        }
    }
}

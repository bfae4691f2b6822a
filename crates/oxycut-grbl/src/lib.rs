//! `GrblTorch`: a [Grbl 1.1](https://github.com/gnea/grbl) motion controller over a serial byte
//! stream as the [`oxycut::hardware::Torch`] of an oxy-fuel cutting rig.
//!
//! - [`protocol`]: Grbl 1.1's line protocol as pure functions (parsing responses and status
//!   reports, formatting jog commands, the real-time bytes), after Grbl's `interface.md`,
//!   `jogging.md`, `commands.md` and `settings.md` (gnea/grbl, `doc/markdown/`).
//! - [`GrblTorch`]: start-up, jog streaming with character-counting flow control, the oxygen
//!   valve on a coolant or spindle output, the protective stop.
//! - `serial` (feature `serial`): opening a real serial port.
//!
//! Grbl has no watchdog of its own: when `apply` is no longer called, the queued jog travel
//! (about [`GrblParams::lead_ticks`] ticks) runs out and the machine stops.
#![deny(missing_docs)]
#![forbid(unsafe_code)]

pub mod protocol;
#[cfg(feature = "serial")]
pub mod serial;
mod torch;

pub use torch::{GrblError, GrblParams, GrblSettings, GrblTorch, OxygenOutput, ParamsError};

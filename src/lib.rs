#![doc = include_str!("../README.md")]
#![deny(missing_docs)]
#![forbid(unsafe_code)]

pub mod conditioning;
pub mod control;
pub mod hardware;
pub mod path;
pub mod replay;
pub mod session;
#[cfg(feature = "sim")]
pub mod sim;
pub mod state;
pub mod synthetic;
pub mod telemetry;
pub mod vision;

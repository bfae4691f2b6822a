#![doc = include_str!("../README.md")]
#![deny(missing_docs)]
#![forbid(unsafe_code)]

pub mod conditioning;
#[cfg(feature = "serde")]
pub mod config;
pub mod control;
pub mod frame;
pub mod hardware;
pub mod path;
pub mod phase;
pub mod replay;
pub mod session;
pub mod state;
pub mod synthetic;
pub mod telemetry;
pub mod validate;
pub mod vision;

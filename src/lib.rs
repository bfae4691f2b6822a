#![doc = include_str!("../README.md")]
#![deny(missing_docs)]
#![forbid(unsafe_code)]

pub mod control;
pub mod path;
pub mod state;
pub mod synthetic;
pub mod vision;

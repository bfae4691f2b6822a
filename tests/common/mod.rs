pub mod invariants;
#[cfg(feature = "csv")]
pub mod soak;

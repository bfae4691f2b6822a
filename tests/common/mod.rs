pub mod invariants;
pub mod soak;

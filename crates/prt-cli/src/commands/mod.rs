pub mod eval;
pub mod size;
pub mod synth;
pub mod plot;

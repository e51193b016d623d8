pub mod eval;
pub mod plot;
pub mod size;
pub mod synth;

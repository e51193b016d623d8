pub mod eval;
pub mod synth;

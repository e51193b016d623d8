//! What is wrong with one pod's step: the value, and the rule it broke.
//! [`ErrorKind::PodStep`](crate::ErrorKind::PodStep) puts the pod, its
//! route and the step number in front.

use crate::error::{Axis, Num};

/// Why one pod's step cannot be applied.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PodProblem {
    /// `dt_s`: zero, negative, NaN or infinite.
    #[error("{field} = {} must be finite and positive", Num(*value))]
    NotPositive { field: &'static str, value: f64 },

    /// `speed_mps`: negative, NaN or infinite.
    #[error("{field} = {} must be finite and not negative", Num(*value))]
    Negative { field: &'static str, value: f64 },

    /// `s_m` or `accel_mps2`: NaN or infinite.
    #[error("{field} = {} must be finite", Num(*value))]
    NotFinite { field: &'static str, value: f64 },

    /// The new position is behind the pod's (by more than
    /// [`POSITION_TOLERANCE_M`](super::POSITION_TOLERANCE_M)).
    #[error("s_m = {} m goes back from s = {} m", Num(*s_m), Num(*previous_s_m))]
    Backwards { s_m: f64, previous_s_m: f64 },

    /// The new position is beyond the track's end (by more than the tolerance).
    #[error("s_m = {} m is past the end of the track at {} m", Num(*s_m), Num(*length_m))]
    PastEnd { s_m: f64, length_m: f64 },

    /// The step's mean speed, or the sharpest curvature under it, is
    /// outside the loss map (which does not extrapolate).
    #[error(
        "{} = {} (the step's {}, at s = {} m) is outside the loss map, whose largest is {}",
        axis.field(), Num(*value),
        match axis { Axis::Speed => "mean speed", Axis::Curvature => "sharpest curvature" },
        Num(*s_m), Num(*bound)
    )]
    OutsideLossMap {
        axis: Axis,
        value: f64,
        bound: f64,
        s_m: f64,
    },

    /// A power that came out infinite or NaN (a step of absurd numbers: a
    /// dt of 1e-300 s).
    #[error(
        "{field} = {} is not finite: the step's numbers are too large to evaluate",
        Num(*value)
    )]
    NonFinitePower { field: &'static str, value: f64 },
}

impl PodProblem {
    /// The input (or power) whose value is wrong: `dt_s`, `s_m`,
    /// `speed_mps`, `accel_mps2`, `curvature_per_m`, `power_traction_w`.
    pub fn field(&self) -> &'static str {
        match *self {
            PodProblem::NotPositive { field, .. }
            | PodProblem::Negative { field, .. }
            | PodProblem::NotFinite { field, .. }
            | PodProblem::NonFinitePower { field, .. } => field,
            PodProblem::Backwards { .. } | PodProblem::PastEnd { .. } => "s_m",
            PodProblem::OutsideLossMap { axis, .. } => axis.field(),
        }
    }

    /// The wrong value.
    pub fn value(&self) -> f64 {
        match *self {
            PodProblem::NotPositive { value, .. }
            | PodProblem::Negative { value, .. }
            | PodProblem::NotFinite { value, .. }
            | PodProblem::NonFinitePower { value, .. }
            | PodProblem::OutsideLossMap { value, .. } => value,
            PodProblem::Backwards { s_m, .. } | PodProblem::PastEnd { s_m, .. } => s_m,
        }
    }

    /// Where along the track, m, if the problem is at a place.
    pub fn s_m(&self) -> Option<f64> {
        match *self {
            PodProblem::Backwards { s_m, .. }
            | PodProblem::PastEnd { s_m, .. }
            | PodProblem::OutsideLossMap { s_m, .. } => Some(s_m),
            _ => None,
        }
    }

    pub fn is_outside_loss_map(&self) -> bool {
        matches!(self, PodProblem::OutsideLossMap { .. })
    }
}

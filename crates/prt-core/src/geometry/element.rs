//! Alignment elements as railway alignments are designed: lines, circular
//! arcs and clothoids, each with a length and a grade.

use serde::{Deserialize, Serialize};

use super::MAX_GRADE_PERMILLE;
use crate::error::{Error, ErrorKind, GradeAt, Result, RouteId};

/// Which way a curve turns, seen in the direction of travel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Direction {
    Left,
    Right,
}

impl Direction {
    fn sign(self) -> f64 {
        match self {
            Direction::Left => 1.0,
            Direction::Right => -1.0,
        }
    }
}

/// The shape of one alignment element.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ElementKind {
    /// A straight.
    Line,
    /// A circular arc of constant radius.
    Arc { radius_m: f64, direction: Direction },
    /// A clothoid (Euler spiral): curvature linear in arc length from
    /// 1/start_radius to 1/end_radius; `None` is a straight end (curvature 0).
    Clothoid {
        start_radius_m: Option<f64>,
        end_radius_m: Option<f64>,
        direction: Direction,
    },
}

/// One alignment element, as railway alignments are designed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Element {
    pub kind: ElementKind,
    pub length_m: f64,
    /// Rise per 1000 m of run along this element (positive uphill), at
    /// most [`MAX_GRADE_PERMILLE`] either way.
    pub grade_permille: f64,
}

impl Element {
    pub fn line(length_m: f64) -> Element {
        Element {
            kind: ElementKind::Line,
            length_m,
            grade_permille: 0.0,
        }
    }

    pub fn arc(length_m: f64, radius_m: f64, direction: Direction) -> Element {
        Element {
            kind: ElementKind::Arc {
                radius_m,
                direction,
            },
            length_m,
            grade_permille: 0.0,
        }
    }

    pub fn clothoid(
        length_m: f64,
        start_radius_m: Option<f64>,
        end_radius_m: Option<f64>,
        direction: Direction,
    ) -> Element {
        Element {
            kind: ElementKind::Clothoid {
                start_radius_m,
                end_radius_m,
                direction,
            },
            length_m,
            grade_permille: 0.0,
        }
    }

    pub fn with_grade_permille(mut self, grade_permille: f64) -> Element {
        self.grade_permille = grade_permille;
        self
    }

    /// "line", "arc" or "clothoid".
    pub fn kind_name(&self) -> &'static str {
        match self.kind {
            ElementKind::Line => "line",
            ElementKind::Arc { .. } => "arc",
            ElementKind::Clothoid { .. } => "clothoid",
        }
    }

    pub(super) fn validate(&self, route: &RouteId, index: usize) -> Result<()> {
        let kind = self.kind_name();
        let bad = |field: &'static str, value: f64, reason: &'static str| {
            Error::from(ErrorKind::InvalidElement {
                route: route.clone(),
                index,
                kind,
                field,
                value,
                reason,
            })
        };
        if !(self.length_m.is_finite() && self.length_m > 0.0) {
            return Err(bad(
                "length_m",
                self.length_m,
                "must be finite and positive",
            ));
        }
        if !self.grade_permille.is_finite() {
            return Err(bad("grade_permille", self.grade_permille, "must be finite"));
        }
        if self.grade_permille.abs() > MAX_GRADE_PERMILLE {
            return Err(ErrorKind::GradeTooSteep {
                route: route.clone(),
                at: GradeAt::Element { index, kind },
                grade_permille: self.grade_permille,
                max_permille: MAX_GRADE_PERMILLE,
            }
            .into());
        }
        let radius_ok = |r: f64| r.is_finite() && r > 0.0;
        match self.kind {
            ElementKind::Line => {}
            ElementKind::Arc { radius_m, .. } => {
                if !radius_ok(radius_m) {
                    return Err(bad("radius_m", radius_m, "must be finite and positive"));
                }
            }
            ElementKind::Clothoid {
                start_radius_m,
                end_radius_m,
                ..
            } => {
                if let Some(r) = start_radius_m
                    && !radius_ok(r)
                {
                    return Err(bad(
                        "start_radius_m",
                        r,
                        "must be finite and positive (null for a straight end)",
                    ));
                }
                if let Some(r) = end_radius_m
                    && !radius_ok(r)
                {
                    return Err(bad(
                        "end_radius_m",
                        r,
                        "must be finite and positive (null for a straight end)",
                    ));
                }
            }
        }
        Ok(())
    }

    /// Signed curvature at the start and at the end, 1/m.
    pub(super) fn end_curvatures(&self) -> (f64, f64) {
        let k = |r: Option<f64>| r.map_or(0.0, |r| 1.0 / r);
        match self.kind {
            ElementKind::Line => (0.0, 0.0),
            ElementKind::Arc {
                radius_m,
                direction,
            } => {
                let c = direction.sign() / radius_m;
                (c, c)
            }
            ElementKind::Clothoid {
                start_radius_m,
                end_radius_m,
                direction,
            } => (
                direction.sign() * k(start_radius_m),
                direction.sign() * k(end_radius_m),
            ),
        }
    }
}

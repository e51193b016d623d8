//! A route of alignment elements, prepared: each element's start, its
//! curvature as a linear function of s, its heading and elevation, and the
//! position integrated element by element.

use super::element::Element;
use super::route::Pose;
use super::sampler::{JointSample, PartGrid, Point, Sink, Want};
use super::track::Track;
#[cfg(target_arch = "x86_64")]
use crate::arith;
use crate::error::{ErrorKind, Result, RouteId};
use crate::numeric::{gl5, grow, within};

/// One element, prepared: where it starts, and its curvature, heading,
/// elevation and grade at `u`, the arc length from its start.
struct PreparedElement {
    start_m: f64,
    length_m: f64,
    k0: f64,
    /// dκ/ds along the element.
    k_slope: f64,
    heading0: f64,
    z0: f64,
    grade: f64,
}

impl PreparedElement {
    fn curvature(&self, u: f64) -> f64 {
        self.k0 + self.k_slope * u
    }
    /// The integral of the curvature.
    fn heading(&self, u: f64) -> f64 {
        self.heading0 + u * (self.k0 + 0.5 * self.k_slope * u)
    }
    fn end_m(&self) -> f64 {
        self.start_m + self.length_m
    }
    /// ∫ (cos θ, sin θ) du from u0 to u1 within this element.
    fn displacement(&self, u0: f64, u1: f64) -> (f64, f64) {
        let h = u1 - u0;
        if h <= 0.0 {
            return (0.0, 0.0);
        }
        let kmax = self.curvature(u0).abs().max(self.curvature(u1).abs());
        let panels = ((kmax * h / 0.25).ceil() as usize).max(1);
        let w = h / panels as f64;
        let (mut dx, mut dy) = (0.0, 0.0);
        for p in 0..panels {
            let (a, b) = (u0 + p as f64 * w, u0 + (p + 1) as f64 * w);
            dx += gl5(|u| self.heading(u).cos(), a, b);
            dy += gl5(|u| self.heading(u).sin(), a, b);
        }
        (dx, dy)
    }
}

/// A route of alignment elements laid end to end from its start pose.
pub(super) struct Alignment {
    start: Pose,
    elements: Vec<PreparedElement>,
    pub(super) length_m: f64,
}

impl Alignment {
    pub(super) fn new(route: &RouteId, start: Pose, elements: &[Element]) -> Result<Alignment> {
        if elements.is_empty() {
            return Err(ErrorKind::NoElements {
                route: route.clone(),
            }
            .into());
        }
        let mut prepared = Vec::with_capacity(elements.len());
        let (mut s, mut heading, mut z) = (0.0, start.heading_rad, start.z_m);
        for (index, el) in elements.iter().enumerate() {
            el.validate(route, index)?;
            let (k0, k1) = el.end_curvatures();
            let p = PreparedElement {
                start_m: s,
                length_m: el.length_m,
                k0,
                k_slope: (k1 - k0) / el.length_m,
                heading0: heading,
                z0: z,
                grade: el.grade_permille / 1000.0,
            };
            s += el.length_m;
            heading = p.heading(el.length_m);
            z += p.grade * el.length_m;
            prepared.push(p);
        }
        Ok(Alignment {
            start,
            elements: prepared,
            length_m: s,
        })
    }

    /// Points at ascending arc lengths `s` within the alignment. Positions
    /// are integrated only if `want.positions`, and only at samples.
    pub(super) fn eval(&self, s: &[f64], want: Want, emit: &mut impl Sink) {
        // joints closer than this to a sample count as lying on it
        let joint_tol = 1e-9 * self.length_m.max(1.0);
        let last = self.elements.len() - 1;
        let (mut k, mut x, mut y) = (0usize, self.start.x_m, self.start.y_m);
        // where the position was last integrated to, and in which element
        let (mut s_pos, mut k_pos) = (0.0f64, 0usize);
        for (idx, &s) in s.iter().enumerate() {
            while k < last && self.elements[k].end_m() <= s + joint_tol {
                k += 1;
            }
            let el = &self.elements[k];
            let u = within(s - el.start_m, el.length_m);
            if want.positions && want.is_sample(idx) {
                // integrate the position from the last sample across any joints
                while k_pos < k {
                    let e = &self.elements[k_pos];
                    let (dx, dy) =
                        e.displacement((s_pos - e.start_m).clamp(0.0, e.length_m), e.length_m);
                    x += dx;
                    y += dy;
                    s_pos = e.end_m();
                    k_pos += 1;
                }
                let (dx, dy) = el.displacement((s_pos - el.start_m).clamp(0.0, el.length_m), u);
                x += dx;
                y += dy;
                s_pos = s;
            }
            let curvature = el.curvature(u);
            let left_curvature = if k > 0 && u <= joint_tol {
                let before = &self.elements[k - 1];
                before.curvature(before.length_m)
            } else {
                curvature
            };
            emit.take(Point {
                x,
                y,
                z: el.z0 + el.grade * u,
                heading: el.heading(u),
                curvature,
                left_curvature,
                grade: el.grade,
            });
        }
    }

    /// The joints between elements: their s and the larger |κ| of their two sides.
    pub(super) fn joints(&self) -> Vec<(f64, f64)> {
        self.elements
            .windows(2)
            .map(|w| {
                (
                    w[1].start_m,
                    w[0].curvature(w[0].length_m).abs().max(w[1].k0.abs()),
                )
            })
            .collect()
    }
}

impl Alignment {
    /// The summary's columns (elevation, heading, |κ|, the middles' κ) at the
    /// grid points of `at`, appended to `t`: the values of [`Alignment::eval`],
    /// computed element by element in loops over slices rather than point by
    /// point through a sink.
    pub(super) fn fill_summary(&self, at: &PartGrid, t: &mut Track, joints: &mut Vec<JointSample>) {
        #[cfg(target_arch = "x86_64")]
        if arith::wide_vectors_available() {
            // SAFETY: the processor has the features `fill_summary_wide` is compiled for
            return unsafe { self.fill_summary_wide(at, t, joints) };
        }
        self.fill_summary_with(at, t, joints)
    }

    /// [`Alignment::fill_summary`] compiled for AVX-512, whose slice loops
    /// then run eight samples at a time. The same operations in the same
    /// order (nothing is fused), so the same results bit for bit.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    fn fill_summary_wide(&self, at: &PartGrid, t: &mut Track, joints: &mut Vec<JointSample>) {
        self.fill_summary_with(at, t, joints)
    }

    #[inline(always)]
    fn fill_summary_with(&self, at: &PartGrid, t: &mut Track, joints: &mut Vec<JointSample>) {
        let joint_tol = 1e-9 * self.length_m.max(1.0);
        let last = self.elements.len() - 1;
        let mut k = at.ks.start;
        for (e, el) in self.elements.iter().enumerate() {
            if k == at.ks.end {
                break;
            }
            // this element's points: up to the first that `eval` would give the next one
            let k_end = if e == last {
                at.ks.end
            } else {
                let end_m = el.end_m();
                at.grid.first(k, at.ks.end, |s| {
                    end_m <= within(s - at.start_m, at.length_m) + joint_tol
                })
            };
            let u = |k: usize| within(at.local_s(k) - el.start_m, el.length_m);
            // samples: the even grid indices in k..k_end
            let (i0, i1) = (k.div_ceil(2), k_end.div_ceil(2));
            let from = grow(&mut t.z_m, i1 - i0);
            grow(&mut t.heading_rad, i1 - i0);
            grow(&mut t.limit_curvature_per_m, i1 - i0);
            for (((i, z), h), lim) in (i0..i1)
                .zip(&mut t.z_m[from..])
                .zip(&mut t.heading_rad[from..])
                .zip(&mut t.limit_curvature_per_m[from..])
            {
                let u = u(2 * i);
                *z = el.z0 + el.grade * u;
                *h = el.heading(u) + at.heading_offset;
                *lim = el.curvature(u).abs();
            }
            // the first sample on a joint: the curvature before it
            if i0 < i1 {
                let u0 = u(2 * i0);
                let left = if 2 * i0 == at.ks.start && at.joint_left.is_some() {
                    at.joint_left
                } else if e > 0 && u0 <= joint_tol {
                    let before = &self.elements[e - 1];
                    Some(before.curvature(before.length_m))
                } else {
                    None
                };
                if let Some(left) = left.map(f64::abs)
                    && left != t.limit_curvature_per_m[from]
                {
                    joints.push((i0, left));
                }
            }
            // middles: the odd grid indices
            let (j0, j1) = (k / 2, k_end / 2);
            let from = grow(&mut t.segment_curvature_per_m, j1 - j0);
            for (j, c) in (j0..j1).zip(&mut t.segment_curvature_per_m[from..]) {
                *c = el.curvature(u(2 * j + 1));
            }
            k = k_end;
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::geometry::{Direction, Element, Route};
    use approx::assert_relative_eq;
    use std::f64::consts::PI;

    #[test]
    fn arc_closes_a_circle() {
        let r = 20.0;
        let t = Route::from_elements("c", vec![Element::arc(2.0 * PI * r, r, Direction::Left)])
            .sample(0.1)
            .unwrap();
        assert_relative_eq!(*t.x_m.last().unwrap(), 0.0, epsilon = 1e-9);
        assert_relative_eq!(*t.y_m.last().unwrap(), 0.0, epsilon = 1e-9);
        assert_relative_eq!(
            *t.heading_rad.last().unwrap(),
            2.0 * PI,
            max_relative = 1e-12
        );
        // every sample lies on the circle about (0, R)
        for i in 0..t.sample_count() {
            assert_relative_eq!(t.x_m[i].hypot(t.y_m[i] - r), r, max_relative = 1e-12);
        }
        assert!(
            t.curvature_per_m
                .iter()
                .all(|&k| (k - 1.0 / r).abs() < 1e-15)
        );
    }

    #[test]
    fn right_arc_turns_clockwise() {
        let t = Route::from_elements("c", vec![Element::arc(10.0, 10.0, Direction::Right)])
            .sample(0.1)
            .unwrap();
        assert!(t.curvature_per_m[5] < 0.0);
        assert_relative_eq!(*t.heading_rad.last().unwrap(), -1.0, max_relative = 1e-12);
        assert!(*t.y_m.last().unwrap() < 0.0);
    }

    #[test]
    fn clothoid_curvature_is_linear_and_matches_fresnel_series() {
        // from straight to R = 50 over 40 m: A^2 = R L = 2000
        let (l, r) = (40.0, 50.0);
        let t = Route::from_elements(
            "k",
            vec![Element::clothoid(l, None, Some(r), Direction::Left)],
        )
        .sample(0.01)
        .unwrap();
        let mid = t.sample_count() / 2;
        assert_relative_eq!(t.curvature_per_m[mid], 0.5 / r, max_relative = 1e-9);
        assert_relative_eq!(
            *t.heading_rad.last().unwrap(),
            l / (2.0 * r),
            max_relative = 1e-12
        );
        // x = L (1 - θ²/10 + θ⁴/216), y = L (θ/3 - θ³/42 + θ⁵/1320), θ = L / 2R
        let th: f64 = l / (2.0 * r);
        let x = l * (1.0 - th.powi(2) / 10.0 + th.powi(4) / 216.0 - th.powi(6) / 9360.0);
        let y = l * (th / 3.0 - th.powi(3) / 42.0 + th.powi(5) / 1320.0 - th.powi(7) / 75600.0);
        assert_relative_eq!(*t.x_m.last().unwrap(), x, max_relative = 1e-9);
        assert_relative_eq!(*t.y_m.last().unwrap(), y, max_relative = 1e-8);
    }

    #[test]
    fn grade_gives_elevation() {
        let t = Route::from_elements(
            "g",
            vec![
                Element::line(100.0).with_grade_permille(20.0),
                Element::line(50.0).with_grade_permille(-10.0),
            ],
        )
        .sample(0.5)
        .unwrap();
        assert_relative_eq!(t.z_m[200], 2.0, max_relative = 1e-12);
        assert_relative_eq!(*t.z_m.last().unwrap(), 1.5, max_relative = 1e-12);
        assert_eq!(t.grade[199], 0.02);
        assert_eq!(t.grade[200], -0.01);
    }
}

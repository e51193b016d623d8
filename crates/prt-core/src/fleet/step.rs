//! One pod's step: its motion (given by the simulator, or worked out from
//! an acceleration) checked, and the power over it computed as
//! [`crate::power::evaluate`] computes one segment's.

use super::near::{self, Hint, Near, Span};
use super::problem::PodProblem;
use super::track::{At, PodTrack, Rows, loss_curvature_per_m, sample_value};
use super::{POSITION_TOLERANCE_M, Pod};
use crate::error::Axis;
use crate::loss_map::LossMap;
use crate::power::{aero_power_w, grade_power_w};
use crate::vehicle::Vehicle;

/// How a pod moved over a step of `dt_s`: under constant acceleration for
/// the first `moving_s` of it, from its state to `s_m`, reaching
/// `speed_reached_mps`, and then at `speed_mps` (the same, unless it was
/// stopped at the track's end or came to rest for the rest of the step).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Motion {
    pub dt_s: f64,
    pub moving_s: f64,
    pub s_m: f64,
    pub speed_reached_mps: f64,
    pub speed_mps: f64,
}

fn check_dt(dt_s: f64) -> Result<(), PodProblem> {
    if dt_s.is_finite() && dt_s > 0.0 {
        Ok(())
    } else {
        Err(PodProblem::NotPositive {
            field: "dt_s",
            value: dt_s,
        })
    }
}

/// The simulator moved the pod to `s_m` at `speed_mps`: checked, and held
/// to the pod's place and the track's end within [`POSITION_TOLERANCE_M`].
#[inline(always)]
pub(crate) fn advanced(
    t: &PodTrack,
    pod: &Pod,
    dt_s: f64,
    s_m: f64,
    speed_mps: f64,
) -> Result<Motion, PodProblem> {
    check_dt(dt_s)?;
    if !(speed_mps.is_finite() && speed_mps >= 0.0) {
        return Err(PodProblem::Negative {
            field: "speed_mps",
            value: speed_mps,
        });
    }
    if !s_m.is_finite() {
        return Err(PodProblem::NotFinite {
            field: "s_m",
            value: s_m,
        });
    }
    let mut s1 = s_m;
    if s1 < pod.s_m {
        if s1 < pod.s_m - POSITION_TOLERANCE_M {
            return Err(PodProblem::Backwards {
                s_m,
                previous_s_m: pod.s_m,
            });
        }
        s1 = pod.s_m;
    }
    let length_m = t.length_m();
    if s1 > length_m {
        if s1 > length_m + POSITION_TOLERANCE_M {
            return Err(PodProblem::PastEnd { s_m, length_m });
        }
        s1 = length_m;
    }
    Ok(Motion {
        dt_s,
        moving_s: dt_s,
        s_m: s1,
        speed_reached_mps: speed_mps,
        speed_mps,
    })
}

/// The pod under `accel_mps2` for `dt_s`: v = v0 + a t until it comes to
/// rest (a braking pod does not reverse), and stopped at the track's end if
/// it gets there, with the speed it had there taken off as at a buffer.
#[inline(always)]
pub(crate) fn accelerated(
    t: &PodTrack,
    pod: &Pod,
    dt_s: f64,
    accel_mps2: f64,
) -> Result<Motion, PodProblem> {
    check_dt(dt_s)?;
    if !accel_mps2.is_finite() {
        return Err(PodProblem::NotFinite {
            field: "accel_mps2",
            value: accel_mps2,
        });
    }
    let (s0, v0, length_m) = (pod.s_m, pod.speed_mps, t.length_m());
    let v_end = v0 + accel_mps2 * dt_s;
    let (mut moving_s, mut reached) = if v_end < 0.0 {
        ((v0 / -accel_mps2).min(dt_s), 0.0)
    } else {
        (dt_s, v_end)
    };
    let mut s1 = s0 + 0.5 * (v0 + reached) * moving_s;
    let mut v1 = reached;
    if s1 >= length_m {
        let room = length_m - s0;
        let ve = (v0 * v0 + 2.0 * accel_mps2 * room).max(0.0).sqrt();
        moving_s = if room > 0.0 && v0 + ve > 0.0 {
            (2.0 * room / (v0 + ve)).min(dt_s)
        } else {
            0.0
        };
        reached = ve;
        s1 = length_m;
        v1 = 0.0;
    }
    Ok(Motion {
        dt_s,
        moving_s,
        s_m: s1,
        speed_reached_mps: reached,
        speed_mps: v1,
    })
}

/// What a step needs of the fleet's settings.
pub(crate) struct Physics<'a> {
    pub vehicle: &'a Vehicle,
    pub loss_map: &'a LossMap,
    pub headwind_mps: f64,
    /// ½ m k_W and ½ J_Y, as the evaluation has them.
    pub half_m: f64,
    pub half_j: f64,
}

impl<'a> Physics<'a> {
    pub fn new(vehicle: &'a Vehicle, loss_map: &'a LossMap, headwind_mps: f64) -> Physics<'a> {
        Physics {
            vehicle,
            loss_map,
            headwind_mps,
            half_m: 0.5 * vehicle.effective_mass_kg(),
            half_j: 0.5 * vehicle.yaw_inertia_kgm2,
        }
    }

    /// E = ½ m k_W v² + ½ J_Y ω², ω = v κ_body: in the evaluation's order
    /// of operations, so at a sample it is the evaluation's value to the bit.
    #[inline(always)]
    pub fn kinetic_j<R: Rows + ?Sized>(&self, rows: &R, at: At, speed_mps: f64) -> f64 {
        let omega = speed_mps * sample_value(rows, at, |r| r.body_curvature_per_m);
        self.half_m * speed_mps * speed_mps + self.half_j * omega * omega
    }

    /// The pod after `motion` ([`Physics::apply`]), read from the pod's
    /// window when the step stays inside its segment, else from the track
    /// (and the window moved to where the pod ends up).
    #[inline(always)]
    pub fn step(
        &self,
        t: &PodTrack,
        pod: &Pod,
        motion: &Motion,
        near: &mut Near,
    ) -> Result<Pod, PodProblem> {
        if near.holds(pod.s_m, motion.s_m) {
            // PodTrack::locate's sample and fraction, to the bit: the
            // window's segment holds both ends and everything between
            let (j, s_lo_m) = (near.window.j, near.s_lo_m);
            let step_m = t.track.segment_length_m(j);
            let locate = |s_m: f64| At {
                j,
                w: (s_m - s_lo_m) / step_m,
            };
            let (next, _) = self.apply(t, &near.window, locate, pod, motion, &mut near.hint)?;
            Ok(next)
        } else if let Some((s_next_m, next)) = near.next_segment(t, pod.s_m, motion.s_m) {
            // into the next segment: PodTrack::locate's numbers again, with
            // the window's two rows and the one after them
            let (j, s_lo_m, s_hi_m) = (near.window.j, near.s_lo_m, near.s_hi_m);
            let (step_m, next_step_m) =
                (t.track.segment_length_m(j), t.track.segment_length_m(j + 1));
            debug_assert!(motion.s_m < s_next_m);
            let locate = |s_m: f64| {
                if s_m < s_hi_m {
                    At {
                        j,
                        w: (s_m - s_lo_m) / step_m,
                    }
                } else {
                    At {
                        j: j + 1,
                        w: (s_m - s_hi_m) / next_step_m,
                    }
                }
            };
            let span = Span {
                j,
                rows: &near.window.rows,
                next,
            };
            let (next, b) = self.apply(t, &span, locate, pod, motion, &mut near.hint)?;
            near.refill(t, b);
            Ok(next)
        } else {
            let locate = |s_m: f64| t.locate(s_m);
            let (next, b) = self.apply(t, &t.rows[..], locate, pod, motion, &mut near.hint)?;
            near.refill(t, b);
            Ok(next)
        }
    }

    /// The pod after `motion`, and where it ends up: powers over the step
    /// and the energies summed, computed as the evaluation computes a
    /// segment (see the module [`crate::fleet`]), from `rows` (which hold
    /// every sample the stretch touches) as `locate` places arc lengths.
    /// The pod itself is not touched.
    #[inline(always)]
    fn apply<R: Rows + ?Sized>(
        &self,
        t: &PodTrack,
        rows: &R,
        locate: impl Fn(f64) -> At,
        pod: &Pod,
        motion: &Motion,
        hint: &mut Hint,
    ) -> Result<(Pod, At), PodProblem> {
        let track = &t.track;
        let (s0, v0) = (pod.s_m, pod.speed_mps);
        let (a, b) = (locate(s0), locate(motion.s_m));
        let kinetic_j = self.kinetic_j(rows, b, motion.speed_mps);
        let d_kin = kinetic_j - pod.kinetic_j;
        let dt = motion.dt_s;
        let p_kin = d_kin / dt;
        let vm = 0.5 * (v0 + motion.speed_reached_mps);
        let mut p_aero = aero_power_w(self.vehicle, vm, self.headwind_mps);
        let z_m = sample_value(rows, b, |r| r.z_m);
        let (curvature, grade, s_mid) = if a.w == 0.0 && b.w == 0.0 && b.j == a.j + 1 {
            // exactly one segment: the evaluation's own numbers
            let i = a.j;
            (
                rows.row(i).segment_curvature_per_m,
                // by the reciprocal, as the evaluation's blocks form the grade
                (z_m - pod.z_m) * (1.0 / track.segment_length_m(i)),
                0.5 * (track.s_at(i) + track.s_at(i + 1)),
            )
        } else {
            let s_mid = 0.5 * (s0 + motion.s_m);
            let ds = motion.s_m - s0;
            let grade = if ds > 0.0 {
                (z_m - pod.z_m) / ds
            } else {
                // standing: the slope under the pod
                let j = a.j.min(t.segment_count() - 1);
                (rows.row(j + 1).z_m - rows.row(j).z_m) / track.segment_length_m(j)
            };
            (loss_curvature_per_m(rows, locate(s_mid)), grade, s_mid)
        };
        let map = self.loss_map;
        let outside = |axis: Axis| {
            let o = map.outside(axis, vm, t.sharpest_per_m(a, b));
            PodProblem::OutsideLossMap {
                axis,
                value: o.value,
                bound: o.bound,
                s_m: s_mid,
            }
        };
        let mut p_loss = near::power_loss_w(map, hint, vm, curvature).map_err(outside)?;
        if !t.covered && !map.covers_curvature(t.sharpest_per_m(a, b)) {
            return Err(outside(Axis::Curvature));
        }
        let mut p_grade = grade_power_w(self.vehicle, grade, vm);
        if motion.moving_s < dt {
            // at rest (or held at the end) for the rest of the step
            let r = motion.moving_s / dt;
            p_aero *= r;
            p_loss *= r;
            p_grade *= r;
        }
        let p_total = p_kin + p_aero + p_loss + p_grade;
        if !p_total.is_finite() {
            let (field, value) = [
                ("power_kinetic_w", p_kin),
                ("power_aero_w", p_aero),
                ("power_loss_w", p_loss),
                ("power_grade_w", p_grade),
            ]
            .into_iter()
            .find(|(_, p)| !p.is_finite())
            .unwrap_or(("power_traction_w", p_total));
            return Err(PodProblem::NonFinitePower { field, value });
        }
        let mut next = *pod;
        next.energy_net_j += p_total * dt;
        if p_total > 0.0 {
            next.energy_motoring_j += p_total * dt;
        } else {
            next.energy_braking_j += p_total * dt;
        }
        next.energy_kinetic_j += d_kin;
        next.energy_aero_j += p_aero * dt;
        next.energy_loss_j += p_loss * dt;
        next.energy_grade_j += p_grade * dt;
        next.power_kinetic_w = p_kin;
        next.power_aero_w = p_aero;
        next.power_loss_w = p_loss;
        next.power_grade_w = p_grade;
        next.power_traction_w = p_total;
        next.time_s += dt;
        next.distance_m += motion.s_m - s0;
        next.s_m = motion.s_m;
        next.speed_mps = motion.speed_mps;
        next.kinetic_j = kinetic_j;
        next.z_m = z_m;
        next.steps += 1;
        Ok((next, b))
    }
}

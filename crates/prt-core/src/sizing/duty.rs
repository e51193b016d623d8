//! A route's duty cycle as sizing reads it when it is driven at minimum
//! time (other drivings give their full trace): through the summary's fast
//! path (reused buffers, v² between the profile and the
//! powers), keeping only the four columns of a [`Trace`] sizing needs.
//!
//! A full trace costs eleven columns and the traced sampler; sizing a batch
//! must cost at most twice its evaluation, so it takes the evaluation's own
//! path and keeps `t_s`, `s_m`, `speed_mps` and `power_traction_w` (the
//! other columns of the `Trace` it gives stay empty).

use crate::error::Result;
use crate::evaluate::Settings;
use crate::geometry::{Route, Track};
use crate::memory::{self, MemoryBudget};
use crate::power::{self, Rows, Trace};
use crate::profile;

/// The four columns sizing reads, filled row by row.
struct Duty(Trace);

impl Rows for Duty {
    #[inline(always)]
    fn row(&mut self, track: &Track, i: usize, time_s: f64, speed_mps: f64, _: f64, p: [f64; 5]) {
        let t = &mut self.0;
        t.s_m.push(track.s_at(i));
        t.t_s.push(time_s);
        t.speed_mps.push(speed_mps);
        t.power_traction_w.push(p[4]);
    }
}

/// The minimum-time duty cycle of `route`: a [`Trace`] with `t_s`, `s_m`,
/// `speed_mps` and `power_traction_w` only, the same numbers as the
/// evaluation's summary (held from `budget` while it runs).
pub(crate) fn duty_cycle(
    route: &Route,
    settings: &Settings,
    budget: Option<&MemoryBudget>,
) -> Result<Trace> {
    settings.validate()?;
    let prepared = route.prepare()?;
    let samples = prepared.sample_count(settings.step_m)?;
    // a trace's worth: four columns beside the working memory of a summary
    let _held = budget.map(|b| b.take(memory::working_bytes(samples as u64, true)));
    let mut duty = Duty(Trace::default());
    for column in [
        &mut duty.0.s_m,
        &mut duty.0.t_s,
        &mut duty.0.speed_mps,
        &mut duty.0.power_traction_w,
    ] {
        column.reserve_exact(samples);
    }
    memory::with_scratch(|track, v2| {
        prepared.sample_for_summary_into(
            settings.step_m,
            prepared.minimum_time_spacing(),
            track,
        )?;
        profile::minimum_time_squared_into(track, &settings.limits, v2)?;
        power::evaluate_squared_rows(
            track,
            v2,
            &settings.vehicle,
            &settings.loss_map,
            settings.headwind_mps,
            Some(&mut duty),
        )
    })?;
    Ok(duty.0)
}

#[cfg(test)]
mod tests {
    use approx::assert_relative_eq;

    use super::*;
    use crate::{Driving, evaluate_route, synth};

    /// The fast path's columns are the full trace's, to rounding.
    #[test]
    fn the_duty_cycle_is_the_traces_columns() {
        let settings = Settings::default();
        for route in synth::routes(6, 3, &Default::default()) {
            let full = evaluate_route(&route, &settings, &Driving::MinimumTime, true)
                .unwrap()
                .trace
                .unwrap();
            let duty = duty_cycle(&route, &settings, None).unwrap();
            assert_eq!(duty.t_s.len(), full.t_s.len());
            for (a, b) in [
                (&duty.t_s, &full.t_s),
                (&duty.s_m, &full.s_m),
                (&duty.speed_mps, &full.speed_mps),
                (&duty.power_traction_w, &full.power_traction_w),
            ] {
                for (x, y) in a.iter().zip(b) {
                    assert_relative_eq!(*x, *y, max_relative = 1e-9, epsilon = 1e-6);
                }
            }
        }
    }
}

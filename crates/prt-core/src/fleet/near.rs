//! What a pod keeps of the track under it and of the loss map's cell it
//! last fell in, so that a step that stays inside one segment reads no
//! track memory and searches no axis: pods spread over long routes would
//! otherwise miss the cache on their track row at every step.
//!
//! The copy is only a cache: it holds the rows of one segment exactly as
//! the track has them, and is used only when a step starts in that segment
//! and ends in it or in the next one, so it need not follow the fleet's
//! commit (a failed step may leave it on a segment the pod never reached;
//! the next step then reads the track).

use super::track::{At, PodTrack, Row, Rows};
use crate::error::Axis;
use crate::loss_map::LossMap;

/// Rows j and j + 1 of a track: all that a stretch inside segment j reads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Window {
    pub j: usize,
    pub rows: [Row; 2],
}

impl Rows for Window {
    #[inline(always)]
    fn row(&self, j: usize) -> &Row {
        if j == self.j {
            &self.rows[0]
        } else {
            &self.rows[1]
        }
    }
}

/// A window's rows and the track's next one (j + 2): all that a stretch
/// from segment j into segment j + 1 reads.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Span<'a> {
    pub j: usize,
    pub rows: &'a [Row; 2],
    pub next: &'a Row,
}

impl Rows for Span<'_> {
    #[inline(always)]
    fn row(&self, j: usize) -> &Row {
        match j.wrapping_sub(self.j) {
            0 => &self.rows[0],
            1 => &self.rows[1],
            _ => self.next,
        }
    }
}

/// The loss map's cell (speed and curvature brackets) a pod's last
/// lookup fell in; its next one usually falls there too.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Hint {
    speed_index: u16,
    curvature_index: u16,
}

/// A pod's segment ([`Window`], between `s_lo_m` and `s_hi_m`) and its
/// loss-map [`Hint`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Near {
    /// The arc lengths of samples j and j + 1 ([`crate::Track::s_at`]);
    /// NaN when the window holds nothing, which no position falls in.
    pub s_lo_m: f64,
    pub s_hi_m: f64,
    pub window: Window,
    pub hint: Hint,
}

impl Default for Near {
    fn default() -> Near {
        Near {
            s_lo_m: f64::NAN,
            s_hi_m: f64::NAN,
            window: Window {
                j: 0,
                rows: [Row::default(); 2],
            },
            hint: Hint::default(),
        }
    }
}

impl Near {
    /// Whether a stretch from `s0_m` to `s1_m` (not before it) lies inside
    /// the window's segment: at or after sample j, before sample j + 1.
    #[inline(always)]
    pub fn holds(&self, s0_m: f64, s1_m: f64) -> bool {
        self.s_lo_m <= s0_m && s1_m < self.s_hi_m
    }

    /// The arc length of sample j + 2 and the track's row there, when a
    /// stretch from `s0_m` to `s1_m` goes from the window's segment into
    /// the next one and ends there (before sample j + 2).
    #[inline(always)]
    pub fn next_segment<'a>(
        &self,
        t: &'a PodTrack,
        s0_m: f64,
        s1_m: f64,
    ) -> Option<(f64, &'a Row)> {
        if !(self.s_lo_m <= s0_m && s0_m < self.s_hi_m && self.s_hi_m <= s1_m) {
            return None;
        }
        let j = self.window.j + 2;
        let next = t.rows.get(j)?;
        let s_next_m = t.track.s_at(j);
        (s1_m < s_next_m).then_some((s_next_m, next))
    }

    /// Takes the segment under `at` from the track (none at the end).
    #[inline(always)]
    pub fn refill(&mut self, t: &PodTrack, at: At) {
        let j = at.j;
        if j + 1 >= t.rows.len() {
            self.s_lo_m = f64::NAN;
            self.s_hi_m = f64::NAN;
            return;
        }
        self.s_lo_m = t.track.s_at(j);
        self.s_hi_m = t.track.s_at(j + 1);
        self.window = Window {
            j,
            rows: [t.rows[j], t.rows[j + 1]],
        };
    }

    /// Asks the cache for the track rows a step out of the window into the
    /// next segment reads (j + 1 and j + 2), without waiting for them:
    /// done some pods ahead, the step finds them there. They come from
    /// memory, or a cache level far from the core, at most pods' crossings.
    #[inline(always)]
    pub fn prefetch_next(&self, t: &PodTrack) {
        if self.s_lo_m.is_nan() {
            return;
        }
        let j = self.window.j;
        if let Some(row) = t.rows.get(j + 1) {
            prefetch(row);
        }
        if let Some(row) = t.rows.get(j + 2) {
            prefetch(row);
        }
    }
}

/// Asks the cache for the line holding `row`.
#[inline(always)]
fn prefetch(row: &Row) {
    prefetch_at((row as *const Row).cast::<i8>());
}

/// Asks the cache for every line `item` lies on: the pod state a step
/// streams through, some pods ahead, as the hardware's prefetcher does
/// not keep up with three streams and the track's rows at once.
#[inline(always)]
pub(crate) fn prefetch_lines<T>(item: &T) {
    let start = (item as *const T).cast::<i8>();
    let mut offset = 0;
    while offset < std::mem::size_of::<T>() + 63 {
        // a prefetch past the item reads nothing: wrapping_add keeps the
        // arithmetic defined without a dereference
        prefetch_at(start.wrapping_add(offset));
        offset += 64;
    }
}

#[inline(always)]
fn prefetch_at(address: *const i8) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        // SAFETY: a prefetch reads nothing and cannot fault, whatever the
        // address; SSE is part of every x86_64 target.
        unsafe { _mm_prefetch::<_MM_HINT_T0>(address) }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = address;
}

/// [`LossMap::power_loss_w`], trying the pod's last cell first: inside
/// it, the map's own bracket weights and bilinear interpolation in the
/// map's order of operations (so the same bits); elsewhere the map's
/// lookup, and the cell it fell in remembered.
#[inline(always)]
pub(crate) fn power_loss_w(
    map: &LossMap,
    hint: &mut Hint,
    speed_mps: f64,
    curvature_per_m: f64,
) -> Result<f64, Axis> {
    let (speeds, curvatures) = (map.speeds_mps(), map.curvatures_per_m());
    let k = curvature_per_m.abs();
    let (i, j) = (hint.speed_index as usize, hint.curvature_index as usize);
    if let (Some(si), Some(cj)) = (inside(speeds, i, speed_mps), inside(curvatures, j, k)) {
        let lerp = |a: f64, b: f64, t: f64| (1.0 - t) * a + t * b;
        return Ok(lerp(
            lerp(map.cell_w(i, j), map.cell_w(i, j + 1), cj),
            lerp(map.cell_w(i + 1, j), map.cell_w(i + 1, j + 1), cj),
            si,
        ));
    }
    let p = map.power_loss_w(speed_mps, curvature_per_m)?;
    hint.speed_index = cell_of(speeds, speed_mps);
    hint.curvature_index = cell_of(curvatures, k);
    Ok(p)
}

/// The weight of `x` in `axis`'s cell `i`, if it lies there (at or after
/// its start, before its end), as the map works it out.
#[inline(always)]
fn inside(axis: &[f64], i: usize, x: f64) -> Option<f64> {
    let (a, b) = (*axis.get(i)?, *axis.get(i + 1)?);
    (a <= x && x < b).then(|| (x - a) / (b - a))
}

/// The cell of `axis` that `x` falls in (clamped to the axis), as a hint.
fn cell_of(axis: &[f64], x: f64) -> u16 {
    let upper = axis.partition_point(|&a| a <= x);
    let cell = upper.saturating_sub(1).min(axis.len().saturating_sub(2));
    u16::try_from(cell).unwrap_or(0)
}

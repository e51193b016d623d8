//! The natural cubic spline's second derivatives: a tridiagonal system,
//! solved by the Thomas algorithm.
//!
//! With chord lengths h_j = |P_{j+1} − P_j| (in plan), the chords' slopes
//! s_j = (y_{j+1} − y_j) / h_j and second derivatives m_j at the waypoints,
//! the spline is C2 where, at each inner waypoint j,
//!
//! ```text
//! h_{j−1} m_{j−1} + 2 (h_{j−1} + h_j) m_j + h_j m_{j+1} = 6 (s_j − s_{j−1})
//! ```
//!
//! for each coordinate y of x, y and z; natural ends set m_0 = m_n = 0. The
//! matrix is strictly diagonally dominant (2 (h_{j−1} + h_j) against
//! h_{j−1} + h_j off the diagonal), so elimination without pivoting is
//! stable.
//!
//! The system takes its rows one at a time, as the caller measures the
//! chords, and eliminates each as it comes (the forward sweep); the caller
//! then takes the m_j one at a time, last first (the back substitution).
//! Each sweep is a chain, each row waiting on the one before (the forward
//! sweep on a division a row, for the reciprocal of its diagonal); taken a
//! row at a time, they run alongside the caller's own work on each chord
//! and span, where sweeps of their own would only wait.

/// The natural spline's system, forward-swept as far as its rows have come.
pub(super) struct NaturalSystem {
    /// The reciprocal of each row's diagonal after elimination, which both
    /// sweeps multiply by: one division a row.
    inv_diag: Vec<f64>,
    /// Each row's right-hand sides after elimination, at its waypoint's
    /// index (index 0, for m_0, holds zeros).
    rhs: Vec<[f64; 3]>,
}

impl NaturalSystem {
    /// An empty system for a spline of `chords` chords.
    #[inline(always)]
    pub(super) fn with_chords(chords: usize) -> NaturalSystem {
        let mut rhs = Vec::with_capacity(chords);
        rhs.push([0.0; 3]);
        NaturalSystem {
            inv_diag: Vec::with_capacity(chords.saturating_sub(1)),
            rhs,
        }
    }

    /// The row of the next inner waypoint j, between chords j − 1 and j of
    /// widths `h` and slopes `s`, eliminated against the row before (whose
    /// upper diagonal, like this row's lower, is h_{j−1}).
    #[inline(always)]
    pub(super) fn push_row(&mut self, h: [f64; 2], s: [[f64; 3]; 2]) {
        let mut diag = 2.0 * (h[0] + h[1]);
        let mut rhs: [f64; 3] = std::array::from_fn(|c| 6.0 * (s[1][c] - s[0][c]));
        if let Some(&prev_inv_diag) = self.inv_diag.last() {
            // the row before's right-hand sides are the last pushed
            let prev = self.rhs[self.rhs.len() - 1];
            let w = h[0] * prev_inv_diag;
            diag -= w * h[0];
            rhs = std::array::from_fn(|c| rhs[c] - w * prev[c]);
        }
        self.inv_diag.push(1.0 / diag);
        self.rhs.push(rhs);
    }

    /// m_j of inner waypoint j (1 ≤ j < n, its row pushed) by back
    /// substitution from m_{j+1} (m_n = 0): `h` is the width of chord j,
    /// the row's upper diagonal.
    #[inline(always)]
    pub(super) fn substitute(&self, j: usize, h: f64, next: [f64; 3]) -> [f64; 3] {
        let (rhs, inv_diag) = (self.rhs[j], self.inv_diag[j - 1]);
        std::array::from_fn(|c| (rhs[c] - h * next[c]) * inv_diag)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::Rng;
    use nalgebra::DMatrix;

    /// m_0 … m_n of the natural spline of chord widths `h` and slopes `s`.
    fn second_derivatives(h: &[f64], s: &[[f64; 3]]) -> Vec<[f64; 3]> {
        let mut system = NaturalSystem::with_chords(h.len());
        for j in 1..h.len() {
            system.push_row([h[j - 1], h[j]], [s[j - 1], s[j]]);
        }
        let n = h.len();
        let mut m = vec![[0.0; 3]; n + 1];
        for j in (1..n).rev() {
            m[j] = system.substitute(j, h[j], m[j + 1]);
        }
        m
    }

    /// The largest difference between m_1 … m_{n−1} and nalgebra's dense LU
    /// solution of the same system, relative to that solution's largest
    /// entry, over each of the three coordinates.
    fn lu_difference(h: &[f64], s: &[[f64; 3]], m: &[[f64; 3]]) -> f64 {
        let size = h.len() - 1;
        let a = DMatrix::from_fn(size, size, |r, c| {
            if r == c {
                2.0 * (h[r] + h[r + 1])
            } else if c + 1 == r {
                h[r]
            } else if r + 1 == c {
                h[r + 1]
            } else {
                0.0
            }
        });
        let b = DMatrix::from_fn(size, 3, |r, c| 6.0 * (s[r + 1][c] - s[r][c]));
        let want = a
            .lu()
            .solve(&b)
            .expect("a diagonally dominant matrix is regular");
        (0..3)
            .map(|c| {
                let scale = (0..size).map(|r| want[(r, c)].abs()).fold(0.0, f64::max);
                let diff = (0..size)
                    .map(|r| (m[r + 1][c] - want[(r, c)]).abs())
                    .fold(0.0, f64::max);
                if scale > 0.0 { diff / scale } else { diff }
            })
            .fold(0.0, f64::max)
    }

    /// The swept system agrees with nalgebra's dense LU to 1e-12 (relative
    /// to the solution's largest entry) on random chords: 1 to 12 inner
    /// rows, widths over four decades, slopes of either sign; the ends are
    /// zero.
    #[test]
    fn thomas_solve_is_dense_lu_on_random_chords() {
        let mut rng = Rng::new(11);
        let mut worst = 0.0f64;
        for case in 0..500 {
            let chords = 2 + case % 12;
            let h: Vec<f64> = (0..chords).map(|_| rng.log_uniform(0.01, 100.0)).collect();
            let s: Vec<[f64; 3]> = (0..chords)
                .map(|_| std::array::from_fn(|_| rng.uniform(-2.0, 2.0)))
                .collect();
            let m = second_derivatives(&h, &s);
            assert_eq!(m.len(), chords + 1);
            assert_eq!((m[0], m[chords]), ([0.0; 3], [0.0; 3]));
            worst = worst.max(lu_difference(&h, &s, &m));
        }
        println!("worst relative difference from LU {worst:e}");
        assert!(worst < 1e-12, "worst relative difference from LU {worst:e}");
    }

    /// The natural spline's second derivatives are those of nalgebra's
    /// dense LU on the same system, to 1e-12 relative, on random waypoint
    /// sets of 3 to 40 points (spacings 0.2–50 m, turns up to ±2.5 rad);
    /// a single chord has no inner waypoint, so both its ends are zero.
    #[test]
    fn natural_second_derivatives_are_dense_lu() {
        let mut rng = Rng::new(5);
        let mut worst = 0.0f64;
        for case in 0..300 {
            let count = 3 + case % 38;
            let (mut p, mut heading) = ([0.0f64; 3], rng.uniform(-3.0, 3.0));
            let mut points = vec![p];
            for _ in 1..count {
                let spacing = rng.log_uniform(0.2, 50.0);
                heading += rng.uniform(-2.5, 2.5);
                p = [
                    p[0] + spacing * heading.cos(),
                    p[1] + spacing * heading.sin(),
                    p[2] + rng.uniform(-1.0, 1.0),
                ];
                points.push(p);
            }
            let h: Vec<f64> = points
                .windows(2)
                .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
                .collect();
            let s: Vec<[f64; 3]> = points
                .windows(2)
                .zip(&h)
                .map(|(w, &h)| std::array::from_fn(|c| (w[1][c] - w[0][c]) / h))
                .collect();
            let m = second_derivatives(&h, &s);
            assert_eq!(m.len(), count);
            assert_eq!((m[0], m[count - 1]), ([0.0; 3], [0.0; 3]));
            worst = worst.max(lu_difference(&h, &s, &m));
        }
        println!("worst relative difference from LU {worst:e}");
        assert!(worst < 1e-12, "worst relative difference from LU {worst:e}");
        assert_eq!(second_derivatives(&[2.0], &[[0.5; 3]]), vec![[0.0; 3]; 2]);
    }
}

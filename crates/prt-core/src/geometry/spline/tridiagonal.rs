//! The natural cubic spline's second derivatives: a tridiagonal system,
//! solved by the Thomas algorithm.
//!
//! With chord lengths h_j = |P_{j+1} − P_j| (in plan) and second derivatives
//! m_j at the waypoints, the spline is C2 where, at each inner waypoint j,
//!
//! ```text
//! h_{j−1} m_{j−1} + 2 (h_{j−1} + h_j) m_j + h_j m_{j+1}
//!     = 6 ((y_{j+1} − y_j) / h_j − (y_j − y_{j−1}) / h_{j−1})
//! ```
//!
//! for each coordinate y of x, y and z; natural ends set m_0 = m_n = 0. The
//! matrix is strictly diagonally dominant (2 (h_{j−1} + h_j) against
//! h_{j−1} + h_j off the diagonal), so elimination without pivoting is
//! stable.

/// The second derivatives m_0 … m_n (each [x, y, z]) of the natural cubic
/// spline through `points` at the chord lengths `h` (n of them), with
/// m_0 = m_n = 0.
///
/// This and the two functions below are always inlined: `Spline::new`
/// compiles with the whole solve in its body, as one function.
#[inline(always)]
pub(super) fn natural_second_derivatives(points: &[[f64; 3]], h: &[f64]) -> Vec<[f64; 3]> {
    let n = h.len();
    let mut m = vec![[0.0f64; 3]; n + 1];
    if n >= 2 {
        let (mut diag, mut rhs) = natural_system(points, h);
        // the lower diagonal of row r is h[r] (= h[j − 1]), the upper h[r + 1]
        solve(&h[..n - 1], &mut diag, &h[1..], &mut rhs, &mut m[1..n]);
    }
    m
}

/// The system for the inner second derivatives m_1 … m_{n−1} (n ≥ 2), row
/// r for waypoint j = r + 1: its diagonal and its right-hand sides, each
/// built as collected (not zeroed first). The lower diagonal of row r is
/// `h[r]`, the upper `h[r + 1]`.
#[inline(always)]
fn natural_system(points: &[[f64; 3]], h: &[f64]) -> (Vec<f64>, Vec<[f64; 3]>) {
    let diag = h.windows(2).map(|w| 2.0 * (w[0] + w[1])).collect();
    let rhs = (1..h.len())
        .map(|j| {
            std::array::from_fn(|c| {
                6.0 * ((points[j + 1][c] - points[j][c]) / h[j]
                    - (points[j][c] - points[j - 1][c]) / h[j - 1])
            })
        })
        .collect();
    (diag, rhs)
}

/// Solves the tridiagonal system
///
/// ```text
/// lower[r] x[r−1] + diag[r] x[r] + upper[r] x[r+1] = rhs[r]
/// ```
///
/// for three right-hand sides at once, into `x`, by the Thomas algorithm
/// (Gaussian elimination without pivoting: the matrix must be diagonally
/// dominant, or otherwise need no pivoting). `lower[0]` is not read, and
/// the last `upper` multiplies a zero; the forward sweep overwrites `diag`
/// and `rhs`.
#[inline(always)]
fn solve(lower: &[f64], diag: &mut [f64], upper: &[f64], rhs: &mut [[f64; 3]], x: &mut [[f64; 3]]) {
    let size = diag.len();
    // forward sweep
    for r in 1..size {
        let w = lower[r] / diag[r - 1];
        diag[r] -= w * upper[r - 1];
        let prev = rhs[r - 1];
        for (x, p) in rhs[r].iter_mut().zip(prev) {
            *x -= w * p;
        }
    }
    // back substitution
    for r in (0..size).rev() {
        for c in 0..3 {
            let next = if r + 1 < size { x[r + 1][c] } else { 0.0 };
            x[r][c] = (rhs[r][c] - upper[r] * next) / diag[r];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::Rng;
    use nalgebra::DMatrix;

    /// The largest difference between `x` and nalgebra's dense LU solution
    /// of the same system, relative to that solution's largest entry, over
    /// each of the three right-hand sides.
    fn lu_difference(
        lower: &[f64],
        diag: &[f64],
        upper: &[f64],
        rhs: &[[f64; 3]],
        x: &[[f64; 3]],
    ) -> f64 {
        let size = diag.len();
        let a = DMatrix::from_fn(size, size, |r, c| {
            if r == c {
                diag[r]
            } else if c + 1 == r {
                lower[r]
            } else if r + 1 == c {
                upper[r]
            } else {
                0.0
            }
        });
        let b = DMatrix::from_fn(size, 3, |r, c| rhs[r][c]);
        let want = a
            .lu()
            .solve(&b)
            .expect("a diagonally dominant matrix is regular");
        (0..3)
            .map(|c| {
                let scale = (0..size).map(|r| want[(r, c)].abs()).fold(0.0, f64::max);
                let diff = (0..size)
                    .map(|r| (x[r][c] - want[(r, c)]).abs())
                    .fold(0.0, f64::max);
                if scale > 0.0 { diff / scale } else { diff }
            })
            .fold(0.0, f64::max)
    }

    /// The Thomas solve agrees with nalgebra's dense LU to 1e-12 (relative
    /// to the solution's largest entry) on random strictly diagonally
    /// dominant systems of 1 to 12 rows (the diagonal 1.2 to 4 times the
    /// rest of its row), entries of either sign over two decades.
    #[test]
    fn thomas_solve_is_dense_lu_on_dominant_systems() {
        let mut rng = Rng::new(11);
        let mut worst = 0.0f64;
        for case in 0..500 {
            let size = 1 + case % 12;
            // magnitudes over two decades, of either sign
            let entry = |rng: &mut Rng| {
                let m = rng.log_uniform(0.1, 10.0);
                if rng.chance(0.5) { -m } else { m }
            };
            let (mut lower, mut upper) = (vec![0.0; size], vec![0.0; size]);
            for r in 0..size {
                lower[r] = if r > 0 { entry(&mut rng) } else { 0.0 };
                upper[r] = if r + 1 < size { entry(&mut rng) } else { 0.0 };
            }
            let diag: Vec<f64> = (0..size)
                .map(|r| {
                    let off = lower[r].abs() + upper[r].abs();
                    let d = entry(&mut rng);
                    d.signum() * (off * rng.uniform(1.2, 4.0) + d.abs() * 1e-3)
                })
                .collect();
            let rhs: Vec<[f64; 3]> = (0..size)
                .map(|_| std::array::from_fn(|_| rng.uniform(-100.0, 100.0)))
                .collect();
            let mut x = vec![[0.0; 3]; size];
            let (mut d, mut b) = (diag.clone(), rhs.clone());
            solve(&lower, &mut d, &upper, &mut b, &mut x);
            worst = worst.max(lu_difference(&lower, &diag, &upper, &rhs, &x));
        }
        println!("worst relative difference from LU {worst:e}");
        assert!(worst < 1e-12, "worst relative difference from LU {worst:e}");
    }

    /// The natural spline's second derivatives are those of nalgebra's
    /// dense LU on the same system, to 1e-12 relative, on random waypoint
    /// sets of 3 to 40 points (spacings 0.2–50 m, turns up to ±2.5 rad), and
    /// the ends are zero.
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
            let m = natural_second_derivatives(&points, &h);
            assert_eq!(m.len(), count);
            assert_eq!((m[0], m[count - 1]), ([0.0; 3], [0.0; 3]));
            let (diag, rhs) = natural_system(&points, &h);
            let size = count - 2;
            worst = worst.max(lu_difference(
                &h[..size],
                &diag,
                &h[1..],
                &rhs,
                &m[1..=size],
            ));
        }
        println!("worst relative difference from LU {worst:e}");
        assert!(worst < 1e-12, "worst relative difference from LU {worst:e}");
    }
}

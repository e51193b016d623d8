//! A decimal `w · 10^q` of at most 19 digits as the nearest f64, by
//! Eisel–Lemire (as fast_float and Rust's own `f64::from_str` compute it),
//! for the powers of ten a waypoint's coordinates have.
//!
//! A coordinate printed shortest (`1.0000000000000007`, what serde_json and
//! Python write) has 16 or 17 digits, too many for Clinger's exact product
//! or quotient. Its digits are already read into `w` by the caller;
//! handing the text to `fast_float2` would read them a second time. Here
//! `w` times a 128-bit approximation of 5^q gives the f64's 53 bits, or
//! says it cannot decide (a product too close to a halfway point), and
//! then the caller asks `fast_float2`, whose big-decimal fallback decides.
//!
//! This is fast_float's `compute_float` for f64 (Lemire, "Number Parsing
//! at a Gigabyte per Second", 2021), cut to the normal range: with
//! |q| ≤ 27 the value is far from subnormals and from infinity.

/// The powers of ten taken: 10^-27 … 10^27.
const Q_MIN: i32 = -27;
const Q_MAX: i32 = 27;

/// The f64 nearest `w · 10^q`; `None` where `w` is 0 or `q` beyond ±27.
#[inline]
pub(super) fn nearest(w: u64, q: i64) -> Option<f64> {
    if w == 0 || !(i64::from(Q_MIN)..=i64::from(Q_MAX)).contains(&q) {
        return None;
    }
    let q = q as i32;
    let lz = w.leading_zeros();
    let w = w << lz;
    // the product's high 64 bits need only the table entry's high half,
    // unless its bits below the 55 kept are all ones (a carry may come)
    let (hi5, lo5) = POW5[(q - Q_MIN) as usize];
    let full = u128::from(w) * u128::from(hi5);
    let (mut lo, mut hi) = (full as u64, (full >> 64) as u64);
    const PRECISION_MASK: u64 = u64::MAX >> 55;
    if hi & PRECISION_MASK == PRECISION_MASK {
        let second_hi = ((u128::from(w) * u128::from(lo5)) >> 64) as u64;
        lo = lo.wrapping_add(second_hi);
        if second_hi > lo {
            hi += 1;
        }
    }
    // (fast_float gives up where `lo` is all ones and q is outside -27..=55,
    // the product then perhaps just short of a halfway point: never here)
    let upper = (hi >> 63) as i32;
    let mut mantissa = hi >> (upper + 64 - 52 - 3);
    // the binary exponent: ⌊q·log2(10)⌋ + 63, biased
    let mut power2 = ((q.wrapping_mul(152_170 + 65_536) >> 16) + 63) + upper - lz as i32 + 1023;
    if power2 <= 0 {
        return None;
    }
    // exactly halfway between two f64s (a product with no bits below):
    // round to even, which the step below would round up
    if lo <= 1
        && (-4..=23).contains(&q)
        && mantissa & 3 == 1
        && (mantissa << (upper + 64 - 52 - 3)) == hi
    {
        mantissa &= !1;
    }
    mantissa += mantissa & 1;
    mantissa >>= 1;
    if mantissa >= 2 << 52 {
        mantissa = 1 << 52;
        power2 += 1;
    }
    mantissa &= !(1 << 52);
    if power2 >= 0x7ff {
        return None;
    }
    Some(f64::from_bits(mantissa | (power2 as u64) << 52))
}

/// 5^q for q in `Q_MIN..=Q_MAX` as 128 bits (high, low), its top bit set:
/// for q ≥ 0 the power itself, shifted up (exact: 5^27 < 2^63); for q < 0
/// ⌊2^b / 5^-q⌋ + 1 with b = 127 + ⌈log2 5^-q⌉, which is in [2^127, 2^128),
/// rounded up so the product never falls short (fast_float's table).
const POW5: [(u64, u64); (Q_MAX - Q_MIN + 1) as usize] = {
    let mut table = [(0, 0); (Q_MAX - Q_MIN + 1) as usize];
    let mut q = Q_MIN;
    while q <= Q_MAX {
        let mut p = 1u128;
        let mut k = 0;
        while k < q.unsigned_abs() {
            p *= 5;
            k += 1;
        }
        let c = if q >= 0 {
            p << p.leading_zeros()
        } else {
            // 2^b / p as (2^(b-64) / p)·2^64 + (2^(b-64) mod p)·2^64 / p,
            // every part within 128 bits as p < 2^63
            let z = 128 - (p - 1).leading_zeros();
            let top = 1u128 << (z + 127 - 64);
            let (q1, r1) = (top / p, top % p);
            (q1 << 64) + (r1 << 64) / p + 1
        };
        table[(q - Q_MIN) as usize] = ((c >> 64) as u64, c as u64);
        q += 1;
    }
    table
};

#[cfg(test)]
mod tests {
    use super::*;

    /// The table is fast_float's at its ends and in between.
    #[test]
    fn powers_of_five_are_fast_floats() {
        let at = |q: i32| POW5[(q - Q_MIN) as usize];
        assert_eq!(at(-27), (0x9e74d1b791e07e48, 0x775ea264cf55347e));
        assert_eq!(at(-3), (0x83126e978d4fdf3b, 0x645a1cac083126ea));
        assert_eq!(at(-2), (0xa3d70a3d70a3d70a, 0x3d70a3d70a3d70a4));
        assert_eq!(at(-1), (0xcccccccccccccccc, 0xcccccccccccccccd));
        assert_eq!(at(0), (0x8000000000000000, 0));
        assert_eq!(at(27), (0xcecb8f27f4200f3a, 0));
    }

    /// Every answer is the correctly rounded one (Rust's own parse, which
    /// is): shortest and long decimals, halfway cases, and where the
    /// product cannot decide, no answer rather than a wrong one.
    #[test]
    fn nearest_is_correctly_rounded() {
        let mut rng = crate::synth::Rng::new(27);
        let mut answered = 0;
        for k in 0..200_000u64 {
            let w = match k % 4 {
                0 => rng.next_u64(),
                1 => rng.next_u64() >> (rng.next_u64() % 64),
                2 => rng.next_u64() % 100_000_000_000_000_000,
                // halfway-like: an f64's mantissa and a half, times a power of 2
                _ => ((rng.next_u64() >> 11) * 2 + 1) << (rng.next_u64() % 10),
            };
            let q = (rng.next_u64() % 55) as i64 - 27;
            let expected: f64 = format!("{w}e{q}").parse().unwrap();
            if let Some(v) = nearest(w, q) {
                assert_eq!(v.to_bits(), expected.to_bits(), "{w}e{q}");
                answered += 1;
            }
        }
        assert!(answered > 199_000, "{answered}");
        // exactly halfway: an odd 54-bit w·5^q, times 2^q, rounds to even
        for q in 0..=22 {
            let p = 5u64.pow(q);
            // w·p in (2^53, 2^54) for w in (span, 2·span]
            let span = (1u64 << 53) / p;
            let mut w = (span + 1) | 1;
            while u128::from(w) * u128::from(p) < 1 << 54 {
                let expected: f64 = format!("{w}e{q}").parse().unwrap();
                assert_eq!(
                    nearest(w, q.into()).map(f64::to_bits),
                    Some(expected.to_bits()),
                    "{w}e{q}"
                );
                w += 2 * (1 + rng.next_u64() % (span / 32 + 1));
            }
        }
        assert_eq!(nearest(0, 0), None);
        assert_eq!(nearest(1, 28), None);
        assert_eq!(nearest(1, -28), None);
        assert_eq!(
            nearest(9_007_199_254_740_993, 0),
            Some(9_007_199_254_740_992.0)
        );
        assert_eq!(
            nearest(9_007_199_254_740_995, 0),
            Some(9_007_199_254_740_996.0)
        );
    }
}

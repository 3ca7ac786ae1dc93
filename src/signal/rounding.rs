//! Rounding of bin positions without a call into libm (the portable x86-64
//! baseline has no rounding instruction, and the family search rounds a few
//! hundred thousand positions per signal). Each equals the std method it
//! replaces for every input, or where said, for the inputs it is used on.

/// `x.round()` for x ≥ 0, inline where x + 0.5 is exact (1 ≤ x < 2⁵²):
/// there ⌊x + 0.5⌋ is the rounding half away from zero.
#[inline]
pub(crate) fn round(x: f64) -> f64 {
    if (1.0..4.0e15).contains(&x) {
        ((x + 0.5) as u64) as f64
    } else {
        x.round()
    }
}

/// `x.ceil() as usize`, for every x: the truncation, plus one where it is
/// below x (both saturate alike for negative, huge and NaN values).
#[inline]
pub(crate) fn ceil_usize(x: f64) -> usize {
    let t = x as usize;
    t.saturating_add(((t as f64) < x) as usize)
}

/// `round(a / b)` for a, b > 0 from the product with `inv_b` = 1 / b: the
/// product is within a few units in the last place of the quotient, so
/// their roundings differ only where the quotient lies that close to a
/// half-integer, and there (or for a quotient too large for the margin) the
/// division is done.
#[inline]
pub(crate) fn round_div(a: f64, b: f64, inv_b: f64) -> f64 {
    let t = a * inv_b + 0.5;
    if t < 1.0e8 {
        // t > 0: the truncation is the floor.
        let k = (t as i64) as f64;
        let frac = t - k;
        if frac > 1.0e-6 && frac < 1.0 - 1.0e-6 {
            return k;
        }
    }
    round(a / b)
}

/// `(a / b).ceil() as usize` for a ≥ 0, b > 0 from the product with
/// `inv_b` = 1 / b, as [`round_div`]: where the product lies within 10⁻⁶
/// of an integer (or is too large for the margin) the division is done.
#[inline]
pub(crate) fn ceil_div(a: f64, b: f64, inv_b: f64) -> usize {
    let t = a * inv_b;
    if (0.0..1.0e8).contains(&t) {
        let k = t as i64;
        let frac = t - k as f64;
        if frac > 1.0e-6 && frac < 1.0 - 1.0e-6 {
            return k as usize + 1;
        }
    }
    ceil_usize(a / b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_the_std_roundings() {
        let mut xs = vec![0.0, -0.0, 0.5, 1.0, 1.5, 2.5, 0.49999999999999994, 1.4999999999999998, 3.999_999_999_999_999_6e15, 4.0e15, 1e300];
        xs.extend([-0.5, -3.2, f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 2f64.powi(53), 2f64.powi(53) + 2.0]);
        let mut v = 0.37f64;
        for _ in 0..100_000 {
            v = (v * 1.000_37 + 0.013) % 60_000.0;
            xs.push(v);
            xs.push(v.floor() + 0.5);
            xs.push(v.floor());
        }
        for &x in &xs {
            if x >= 0.0 {
                assert_eq!(round(x).to_bits(), x.round().to_bits(), "round {x}");
            }
            assert_eq!(ceil_usize(x), x.ceil() as usize, "ceil {x}");
        }
    }

    /// Quotients on and a few units in the last place beside integers, and
    /// arbitrary ones, as the radius of a comb harmonic asks for them.
    #[test]
    fn ceil_div_equals_the_ceiling_of_the_quotient() {
        let mut on_integer = 0;
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        for trial in 0..300_000 {
            let b = 0.01 + (next() % 1_000_000) as f64 * 1e-6;
            let k = (next() % 200_000) as f64;
            let a = match trial % 3 {
                0 => k * b,
                1 => f64::from_bits((k * b).to_bits().wrapping_add(next() % 5).wrapping_sub(2)),
                _ => (next() % 100_000_000) as f64 * 1e-3,
            };
            if a < 0.0 {
                continue;
            }
            on_integer += ((a / b).fract().min(1.0 - (a / b).fract()) < 1e-9) as usize;
            assert_eq!(ceil_div(a, b, 1.0 / b), (a / b).ceil() as usize, "{a} / {b}");
        }
        assert!(on_integer > 50_000, "{on_integer}");
    }
}

//! Elementary functions for the kernels, in forms that vectorize: written without calls or
//! branches, so that a loop over many particles or cells runs them in SIMD lanes.

/// (exp(−x), 1 − exp(−x)) for x ≥ 0, each to a few units in the last place (the second
/// also for small x, where 1 − exp(−x) ≈ x), without branches, so that a loop over many
/// particles vectorizes: x = k ln 2 − r with |r| ≤ ln 2 / 2 (Cody–Waite), expm1(−r) by its
/// Taylor series to the 13th power (truncation below 10⁻¹⁷ relative), and
/// exp(−x) − 1 = 2^k expm1(r') + (2^k − 1). Arguments above 700 are taken as 700
/// (exp(−700) ≈ 10⁻³⁰⁴).
#[inline(always)]
pub fn decay_pair(x: f64) -> (f64, f64) {
    // ln 2 split so that k ln2_hi is exact for |k| < 2^11 (fdlibm's constants).
    const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
    const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
    const INV_LN2: f64 = std::f64::consts::LOG2_E;
    const C: [f64; 12] = [
        1.0 / 2.0,
        1.0 / 6.0,
        1.0 / 24.0,
        1.0 / 120.0,
        1.0 / 720.0,
        1.0 / 5040.0,
        1.0 / 40320.0,
        1.0 / 362880.0,
        1.0 / 3628800.0,
        1.0 / 39916800.0,
        1.0 / 479001600.0,
        1.0 / 6227020800.0,
    ];
    let y = -x.min(700.0);
    let k = (y * INV_LN2).round_ties_even();
    let r = (y - k * LN2_HI) - k * LN2_LO;
    let mut q = C[11];
    for c in C[..11].iter().rev() {
        q = q * r + c;
    }
    // expm1(r) = r + r² q(r).
    let p = r + r * r * q;
    let s = f64::from_bits(((k as i64 + 1023) as u64) << 52);
    (s * p + s, -(s * p + (s - 1.0)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decay_pair_is_the_exponential_to_a_few_ulp() {
        let mut worst = [0.0f64; 2];
        let mut x = 1e-12;
        while x < 800.0 {
            for f in [1.0, 1.000_000_1, 1.37, 2.9, 3.9] {
                let x = x * f;
                let (e, m) = decay_pair(x);
                let (ew, mw) = ((-x).exp(), -(-x).exp_m1());
                let xe = x.min(700.0);
                let ew = if x > 700.0 { (-xe).exp() } else { ew };
                worst[0] = worst[0].max(((e - ew) / ew).abs());
                worst[1] = worst[1].max(((m - mw) / mw).abs());
            }
            x *= 1.01;
        }
        assert!(worst[0] < 1e-15 && worst[1] < 1e-15, "relative errors {worst:?}");
        assert_eq!(decay_pair(0.0), (1.0, 0.0));
        assert_eq!(decay_pair(f64::INFINITY).1, 1.0);
    }
}

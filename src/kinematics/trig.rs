//! Sine and cosine of many angles at once, written so that a group of [`LANES`](super::batch::LANES)
//! angles compiles to vector instructions (no table, no branch per lane, no libm call).
//!
//! Angles in radians. For `x = j·π/2 + r` with `j = round(x · 2/π)` and `|r| ≤ π/4`:
//!
//! ```text
//! r        = ((x − j·C₁) − j·C₂) − j·C₃        (Cody–Waite: C₁ + C₂ + C₃ = π/2 to 119 bits;
//!                                              C₁, C₂ have 33 significant bits, so j·C₁ and
//!                                              j·C₂ are exact for |j| < 2²⁰)
//! sin r    = r + r³·S(r²)                       S: Taylor series of (sin r − r)/r³ to r¹⁸
//! cos r    = (1 − r²/2) + r⁴·C(r²)              C: Taylor series of (cos r − 1 + r²/2)/r⁴ to r¹⁶,
//!                                              the rounding of 1 − r²/2 carried separately
//! (sin x, cos x) = (sin r, cos r), (cos r, −sin r), (−sin r, −cos r), (−cos r, sin r)  for j mod 4
//! ```
//!
//! The truncated terms are below `(π/4)²¹/21! ≈ 1e-22` (sine) and `(π/4)²²/22! ≈ 6e-24` (cosine);
//! the results are within 1 ulp of libm's (`tests/trig.rs` checks it over seeded samples of
//! `[−2π, 2π]` and `[−10⁵, 10⁵]`). Angles with `|x| ≥` [`REDUCED_MAX`] (where `j·C₁` stops being
//! exact) and non-finite angles go to libm's `sin_cos`, one lane at a time.

/// Largest `|x|` \[rad\] reduced here: `2¹⁹ · π/2`, so that `|j| ≤ 2¹⁹ + 1 < 2²⁰`.
pub const REDUCED_MAX: f64 = 823_549.6654336213;

const C1: f64 = 1.5707963267341256;
const C2: f64 = 6.077100506303966e-11;
const C3: f64 = 2.0222662487959506e-21;
/// `1.5 · 2⁵²`: adding and subtracting it rounds a number below 2⁵¹ to the nearest integer.
const ROUNDER: f64 = 6_755_399_441_055_744.0;

/// `(−1)ᵏ/(2k+3)!` for `k = 0 … 8`: `(sin r − r)/r³ = S(r²)`.
const SIN: [f64; 9] = [
    -0.16666666666666666,
    0.008333333333333333,
    -0.0001984126984126984,
    2.7557319223985893e-06,
    -2.505210838544172e-08,
    1.6059043836821613e-10,
    -7.647163731819816e-13,
    2.8114572543455206e-15,
    -8.22063524662433e-18,
];

/// `(−1)ᵏ/(2k+4)!` for `k = 0 … 7`: `(cos r − 1 + r²/2)/r⁴ = C(r²)`.
const COS: [f64; 8] = [
    0.041666666666666664,
    -0.001388888888888889,
    2.48015873015873e-05,
    -2.755731922398589e-07,
    2.08767569878681e-09,
    -1.1470745597729725e-11,
    4.779477332387385e-14,
    -1.5619206968586225e-16,
];

/// `(sin x, cos x)` of one angle, by the same operations as each lane of [`sin_cos_lanes`] (so the
/// two agree bit for bit).
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    let (s, c) = sin_cos_lanes(&[x]);
    (s[0], c[0])
}

/// `(sin xₗ, cos xₗ)` for every lane `l`.
#[inline(always)]
pub fn sin_cos_lanes<const L: usize>(x: &[f64; L]) -> ([f64; L], [f64; L]) {
    let mut s = [0.0; L];
    let mut c = [0.0; L];
    let mut far = false;
    for l in 0..L {
        let xl = x[l];
        // Non-finite or far angles: reduced as 0 here, replaced below.
        let near = xl.abs() < REDUCED_MAX;
        far |= !near;
        let xl = if near { xl } else { 0.0 };
        let jr = (xl * std::f64::consts::FRAC_2_PI + ROUNDER) - ROUNDER;
        let quadrant = (jr + ROUNDER).to_bits();
        // r = rh + rl: `t` is exact; `rl` holds the rounding error of `rh` and the C₃ part.
        let t = xl - jr * C1;
        let rh = t - jr * C2;
        let rl = ((t - rh) - jr * C2) - jr * C3;
        let r = rh;
        let z = r * r;
        let mut ps = SIN[8];
        for k in (0..8).rev() {
            ps = ps * z + SIN[k];
        }
        let hz = 0.5 * z;
        // sin(rh + rl) ≈ sin rh + rl·(1 − rh²/2); cos(rh + rl) ≈ cos rh − rl·rh.
        let sr = r + ((rl - hz * rl) + r * z * ps);
        let mut pc = COS[7];
        for k in (0..7).rev() {
            pc = pc * z + COS[k];
        }
        let w = 1.0 - hz;
        let cr = w + ((((1.0 - w) - hz) - r * rl) + z * z * pc);
        let swap = quadrant & 1 == 1;
        let (a, b) = if swap { (cr, sr) } else { (sr, cr) };
        // Sign of the sine: negative in quadrants 2, 3; of the cosine: in quadrants 1, 2.
        let sign_s = (quadrant & 2) << 62;
        let sign_c = (quadrant.wrapping_add(1) & 2) << 62;
        s[l] = f64::from_bits(a.to_bits() ^ sign_s);
        c[l] = f64::from_bits(b.to_bits() ^ sign_c);
    }
    if far {
        for l in 0..L {
            if x[l].abs() >= REDUCED_MAX || x[l].is_nan() {
                (s[l], c[l]) = x[l].sin_cos();
            }
        }
    }
    (s, c)
}

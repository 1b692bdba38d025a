//! Sine and cosine of many angles at once, written so that a group of [`LANES`](super::batch::LANES)
//! angles compiles to vector instructions (no table, no branch per lane, no libm call).
//!
//! Angles in radians. For `x = j·π/2 + r` with `j = round(x · 2/π)` and `|r| ≤ π/4`:
//!
//! ```text
//! r = rₕ + rₗ = ((x − j·C₁) − j·C₂) − j·C₃    (Cody–Waite: C₁ + C₂ + C₃ = π/2 to 119 bits;
//!                                              C₁, C₂ have 33 significant bits, so j·C₁ and
//!                                              j·C₂ are exact for |j| < 2²⁰; rₗ carries the
//!                                              rounding of rₕ and the C₃ part)
//! sin r ≈ rₕ + (rₗ(1 − rₕ²/2) + rₕ³·S(rₕ²))    S ≈ (sin r − r)/r³, degree 6 in r²
//! cos r ≈ (1 − rₕ²/2) − rₕrₗ + rₕ⁴·C(rₕ²)      C ≈ (cos r − 1 + r²/2)/r⁴, degree 5 in r²; the
//!                                              rounding of 1 − rₕ²/2 carried separately
//! (sin x, cos x) = (sin r, cos r), (cos r, −sin r), (−sin r, −cos r), (−cos r, sin r)  for j mod 4
//! ```
//!
//! `S` and `C` are the Taylor series (to `r²⁶`, exact rationals) economised on `|r| ≤ π/4`: their
//! top Chebyshev terms dropped while the dropped terms sum below 2e-17 (`S`, a relative error below
//! 1.4e-17 of `sin r`) and 2.6e-17 (`C`, the same for `cos r`), then rounded to `f64`. The results
//! are within 1 ulp of libm's, about 97 % of them equal (`tests/trig.rs` checks the 1 ulp over
//! seeded samples up to `|x| = 10⁵`, subnormals and the quadrant boundaries). Angles with
//! `|x| ≥` [`REDUCED_MAX`] (where `j·C₁` stops being exact) and non-finite angles go to libm's
//! `sin_cos`, one lane at a time.

/// Largest `|x|` \[rad\] reduced here: `2¹⁹ · π/2`, so that `|j| ≤ 2¹⁹ + 1 < 2²⁰`.
pub const REDUCED_MAX: f64 = 823_549.6654336213;

const C1: f64 = 1.5707963267341256;
const C2: f64 = 6.077100506303966e-11;
const C3: f64 = 2.0222662487959506e-21;
/// `1.5 · 2⁵²`: adding and subtracting it rounds a number below 2⁵¹ to the nearest integer.
const ROUNDER: f64 = 6_755_399_441_055_744.0;

/// `S(z) ≈ (sin r − r)/r³`, `z = r²`: the Taylor series to `z¹³` economised on `[0, (π/4)²]`
/// (Chebyshev terms dropped while their sum stays below 2e-17), degree 6.
const SIN: [f64; 7] = [
    -0.16666666666666666,
    0.008333333333333331,
    -0.00019841269841265065,
    2.7557319219339963e-06,
    -2.5052106232697e-08,
    1.6058531654927026e-10,
    -7.586699059819358e-13,
];

/// `C(z) ≈ (cos r − 1 + r²/2)/r⁴`, `z = r²`: the Taylor series to `z¹³` economised the same way
/// (dropped terms below 2.6e-17), degree 5.
const COS: [f64; 6] = [
    0.041666666666666664,
    -0.0013888888888887398,
    2.4801587298766363e-05,
    -2.7557317272036996e-07,
    2.087614632531677e-09,
    -1.1382636115964061e-11,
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
        let mut ps = SIN[6];
        for k in (0..6).rev() {
            ps = ps * z + SIN[k];
        }
        let hz = 0.5 * z;
        // sin(rh + rl) ≈ sin rh + rl·(1 − rh²/2); cos(rh + rl) ≈ cos rh − rl·rh.
        let sr = r + ((rl - hz * rl) + r * z * ps);
        let mut pc = COS[5];
        for k in (0..5).rev() {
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

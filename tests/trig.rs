//! elude's sine and cosine (`kinematics::trig`) against libm's: within 1 ulp over seeded samples of
//! small, medium and large angles, at the quadrant boundaries and the ends of the reduced range,
//! libm's own result beyond it and for non-finite angles, and the lane form equal to the scalar one
//! bit for bit.

mod common;

use elude::kinematics::trig::{REDUCED_MAX, sin_cos, sin_cos_lanes};

/// The distance in units in the last place between two finite numbers of the same sign (0 when
/// equal, `±0` included).
fn ulps(a: f64, b: f64) -> u64 {
    if a == b {
        return 0;
    }
    assert!(a.is_finite() && b.is_finite() && a.signum() == b.signum(), "{a} vs {b}");
    (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
}

fn check(x: f64) {
    let (s, c) = sin_cos(x);
    let (ls, lc) = x.sin_cos();
    assert!(ulps(s, ls) <= 1, "sin({x:e}) = {s:e}, libm {ls:e}");
    assert!(ulps(c, lc) <= 1, "cos({x:e}) = {c:e}, libm {lc:e}");
}

#[test]
fn within_one_ulp_of_libm_over_seeded_samples() {
    let mut rng = common::rng(11);
    for (range, count) in
        [(std::f64::consts::FRAC_PI_4, 200_000), (7.0, 400_000), (1e3, 200_000), (1e5, 200_000)]
    {
        for x in common::uniform(&mut rng, count, -range, range) {
            check(x);
        }
    }
    // Small and tiny angles, subnormals included.
    for x in common::uniform(&mut rng, 100_000, -1e-3, 1e-3) {
        check(x);
        check(x * 1e-300);
    }
}

#[test]
fn within_one_ulp_at_quadrant_boundaries_and_range_ends() {
    for j in -2000i32..=2000 {
        let x = j as f64 * std::f64::consts::FRAC_PI_2;
        let (mut below, mut above) = (x, x);
        for _ in 0..3 {
            (below, above) = (below.next_down(), above.next_up());
            check(below);
            check(above);
        }
        check(x);
        check(x + std::f64::consts::FRAC_PI_4);
        check(x - std::f64::consts::FRAC_PI_4);
    }
    for x in [0.0, -0.0, f64::MIN_POSITIVE, 1e-300, REDUCED_MAX, -REDUCED_MAX, 1e6, -3e7, 1e300] {
        check(x);
        check(x.next_down());
        check(x.next_up());
    }
}

#[test]
fn non_finite_angles_give_libms_answer() {
    for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let (s, c) = sin_cos(x);
        assert!(s.is_nan() && c.is_nan(), "{x}: {s}, {c}");
    }
    // A lane far out does not change its neighbours.
    let (s, c) = sin_cos_lanes(&[0.5, f64::NAN, 2e9, -1.0]);
    assert!(s[1].is_nan() && c[1].is_nan());
    assert_eq!((s[2], c[2]), 2e9f64.sin_cos());
    assert_eq!((s[0].to_bits(), c[3].to_bits()), (sin_cos(0.5).0.to_bits(), sin_cos(-1.0).1.to_bits()));
}

#[test]
fn lanes_equal_the_scalar_form_bit_for_bit() {
    let mut rng = common::rng(12);
    let xs = common::uniform(&mut rng, 80_000, -20.0, 20.0);
    for x in xs.chunks_exact(8) {
        let x: [f64; 8] = x.try_into().unwrap();
        let (s, c) = sin_cos_lanes(&x);
        for l in 0..8 {
            let (s1, c1) = sin_cos(x[l]);
            assert_eq!((s[l].to_bits(), c[l].to_bits()), (s1.to_bits(), c1.to_bits()), "x = {:e}", x[l]);
        }
    }
}

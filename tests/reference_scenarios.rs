//! The paper's reference scenarios (paper notes): with avoidance every scenario stays collision-free
//! with no iteration-limit hit and an end-effector error ≤ 1e-6 m (Newton, ε_lim = 1e-6); without
//! avoidance the arm collides.

use elude::suite;

const OBSTACLE_SCENARIOS: [&str; 8] = [
    "s61_euclid_external",
    "s61_euclid_internal",
    "s61_euclid_limited",
    "s621_pseudo_circle_internal",
    "s622_superquadric_rect_limited",
    "s63_cyclic_obstacle",
    "s64_moving_fixed_ee",
    "s64_moving_linear",
];

fn summary(name: &str, variant: &str) -> elude::report::Summary {
    suite::run(&suite::builtin(name).unwrap().resolve(Some(variant)).unwrap()).unwrap().summary
}

#[test]
fn avoidance_keeps_clear_and_tracks_while_no_avoidance_collides() {
    for name in OBSTACLE_SCENARIOS {
        let a = summary(name, "avoid");
        assert!(a.clearance_min.unwrap() > 0.0, "{name}/avoid collides: {:?}", a.clearance_min);
        assert_eq!(a.nmax_hits, 0, "{name}/avoid");
        assert!(a.converged_all, "{name}/avoid: {:?}", a.statuses);
        assert!(a.ee_error_max <= 1e-6, "{name}/avoid: ee_error_max {}", a.ee_error_max);
        // The external penalty acts only once a constraint is violated (h > 0): violations are its
        // mechanism. The barriers never let h reach 0.
        if name != "s61_euclid_external" {
            assert_eq!(a.violated_samples, 0, "{name}/avoid");
        } else {
            assert!(a.violated_samples > 0);
        }
        let b = summary(name, "no_avoid");
        assert!(b.clearance_min.unwrap() < 0.0, "{name}/no_avoid does not collide: {:?}", b.clearance_min);
        let c = summary(name, "eps1e-3");
        assert!(c.ee_error_max <= 1e-3, "{name}/eps1e-3: {}", c.ee_error_max);
    }
}

#[test]
fn moving_obstacle_with_fixed_end_effector_keeps_the_error_below_a_micrometre() {
    let s = summary("s64_moving_fixed_ee", "avoid");
    assert!(s.ee_error_max <= 1e-6, "steady end-effector error {}", s.ee_error_max);
    assert!(s.clearance_min.unwrap() > 0.0);
}

//! The paper's reference scenarios (paper notes): with avoidance every scenario stays collision-free
//! with no iteration-limit hit and an end-effector error ≤ 1e-6 m (Newton, ε_lim = 1e-6); without
//! avoidance the arm collides.

use elude::runs::suite;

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

fn summary(name: &str, variant: &str) -> elude::runs::report::Summary {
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

/// Newton with the quadratic warm start (`predict`), with Jacobian reuse (`reuse`) and with both
/// (`fast`) solve the same equations to the same tolerance: every avoidance property holds, the joint
/// trajectories agree with the every-iteration Newton run, and they need fewer `J_e`.
#[test]
fn jacobian_reuse_and_extrapolated_warm_start_reach_the_same_solutions() {
    let run = |name: &str, variant: &str| {
        suite::run(&suite::builtin(name).unwrap().resolve(Some(variant)).unwrap()).unwrap()
    };
    for name in OBSTACLE_SCENARIOS.iter().chain(["s63_cyclic_free"].iter()) {
        let base_variant = if *name == "s63_cyclic_free" { "newton" } else { "avoid" };
        let base = run(name, base_variant);
        let jacobians = |r: &elude::runs::suite::RunOutput| -> usize {
            r.trajectory.samples.iter().filter_map(|s| s.report.map(|r| r.jacobians)).sum()
        };
        for variant in ["predict", "reuse", "fast"] {
            let r = run(name, variant);
            let s = &r.summary;
            assert!(s.converged_all, "{name}/{variant}: {:?}", s.statuses);
            assert_eq!(s.nmax_hits, 0, "{name}/{variant}");
            assert!(s.ee_error_max <= 1e-6, "{name}/{variant}: ee_error_max {}", s.ee_error_max);
            if let (Some(a), Some(b)) = (s.clearance_min, base.summary.clearance_min) {
                assert!(a > 0.0, "{name}/{variant} collides");
                assert!((a - b).abs() < 1e-4, "{name}/{variant}: clearance {a} vs {b}");
            }
            let dq =
                r.trajectory.q.iter().zip(&base.trajectory.q).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
            // Minimum displacement is neutrally stable along the self-motion: differences within
            // ε_lim accumulate along the path (s63 runs 15000 samples, ~1e-6 each), elsewhere
            // the obstacle terms pin the self-motion down.
            let bound = if *name == "s63_cyclic_free" { 2e-2 } else { 1e-3 };
            assert!(dq < bound, "{name}/{variant}: joint trajectories differ by {dq} rad");
            assert!(
                jacobians(&r) < jacobians(&base),
                "{name}/{variant}: {} vs {} J_e",
                jacobians(&r),
                jacobians(&base)
            );
        }
    }
}

//! The per-run promise gap: how far the exact clearance falls below what the satisfied constraints
//! promise. For circles the constraints are exact (Euclidean distance, eqs. 48–55; the closest point
//! with the paper's eq. 57), so the gap can never be positive, avoidance or not; for the chosen points
//! on a rectangle it is measured and reported.

use elude::runs::suite;

fn summary(name: &str, variant: &str) -> elude::runs::report::Summary {
    suite::run(&suite::builtin(name).unwrap().resolve(Some(variant)).unwrap()).unwrap().summary
}

#[test]
fn exact_constructions_never_over_promise() {
    for name in ["s61_euclid_limited", "s621_pseudo_circle_internal"] {
        for variant in ["avoid", "no_avoid"] {
            let s = summary(name, variant);
            let gap = s.promise_gap_max.expect("the circle scenarios are monitored");
            assert!(gap <= 1e-9, "{name}/{variant}: gap {gap}");
        }
    }
}

#[test]
fn chosen_points_report_their_gap() {
    let s = summary("s64_moving_linear", "no_avoid");
    let gap = s.promise_gap_max.expect("monitored");
    assert!(gap.is_finite());
    // Seven points do not cover whole links: the arm passes closer than the points promise.
    assert!(gap > 0.0, "gap {gap}");
}

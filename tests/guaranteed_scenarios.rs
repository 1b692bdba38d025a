//! The rectangle scenarios of the suite with the guaranteed margin stay collision-free.

use elude::runs::suite;

#[test]
fn rectangle_scenarios_with_guaranteed_margin_are_collision_free() {
    for name in ["s622_superquadric_rect_limited", "s64_moving_fixed_ee", "s64_moving_linear"] {
        let file = suite::builtin(name).expect("builtin");
        let scenario = file.resolve(Some("guaranteed")).expect("variant");
        let out = suite::run(&scenario).expect("run");
        let s = &out.summary;
        let clearance = s.clearance_min.expect("clearance");
        eprintln!(
            "{name}/guaranteed: clearance_min {clearance:.4} m, nmax_hits {}, ee_error_max {:.2e}",
            s.nmax_hits, s.ee_error_max
        );
        assert!(clearance > 0.0, "{name}: clearance {clearance}");
        assert_eq!(s.nmax_hits, 0, "{name}");
    }
}

//! Bad obstacle input: a clear error or a reported status, never a panic or NaN.

use elude::runs::scenario::ScenarioFile;
use elude::runs::suite;

const BASE: &str = r#"
name = "bad"
dt = 0.001
q0 = [0.0, -0.2, -0.20731050549194796, 1.8761866106178868]
[robot]
builtin = "planar_4r"
link_radius = 0.05
[task]
kind = "planar"
[limits]
unbounded_velocity = true
[path]
kind = "line"
from = [1.5, 0.2]
to = [1.3, 0.4]
duration = 0.2
[[objective]]
kind = "min_displacement"
[[obstacles]]
shape = @SHAPE@
pose = { xyz = [@X@, @Y@, 0.0] }
[[obstacles.constraints]]
kind = @KIND@
margin = 0.05
weight = 0.006
penalty = @PENALTY@
"#;

fn scenario(shape: &str, xy: (f64, f64), kind: &str, penalty: &str) -> String {
    BASE.replace("@SHAPE@", shape)
        .replace("@X@", &xy.0.to_string())
        .replace("@Y@", &xy.1.to_string())
        .replace("@KIND@", kind)
        .replace("@PENALTY@", penalty)
}

fn build_err(text: &str) -> String {
    let f = ScenarioFile::parse(text, "bad", None).unwrap();
    match f.resolve(None).and_then(|s| s.build()) {
        Ok(_) => panic!("expected an error for\n{text}"),
        Err(e) => e.to_string(),
    }
}

const LIMITED: &str = r#"{ kind = "limited_internal", h0 = -0.2 }"#;

#[test]
fn obstacle_overlapping_the_arm_at_the_start_is_reported() {
    // A circle centred on the second joint (0.5, 0): the arm starts inside it.
    for penalty in [LIMITED, r#"{ kind = "internal" }"#, r#"{ kind = "external" }"#] {
        let text = scenario(r#"{ kind = "circle", r = 0.2 }"#, (0.5, 0.0), r#""euclidean""#, penalty);
        let f = ScenarioFile::parse(&text, "bad", None).unwrap();
        let out = suite::run(&f.resolve(None).unwrap()).unwrap();
        let s = &out.summary;
        assert!(s.clearance_initial.unwrap() < 0.0, "the overlap at k = 0 is reported");
        assert!(s.violated_samples > 0, "violated constraints are counted: {s:?}");
        assert!(out.trajectory.q.iter().all(|v| v.is_finite()));
        assert!(s.ee_error_max.is_finite());
    }
}

#[test]
fn zero_or_negative_semi_axes_are_errors() {
    for shape in [
        r#"{ kind = "circle", r = 0.0 }"#,
        r#"{ kind = "ellipse", a = -0.3, b = 0.2 }"#,
        r#"{ kind = "super_ellipse", a = 0.46, b = 0.0, n = 4 }"#,
        r#"{ kind = "circle", r = nan }"#,
    ] {
        let e = build_err(
            &scenario(shape, (1.0, 1.4), r#""points""#, LIMITED)
                .replace("kind = \"points\"", "kind = \"points\"\npoints = [[1, 0.5]]"),
        );
        assert!(e.contains("shape") || e.contains("semi") || e.contains("> 0"), "{e}");
    }
}

#[test]
fn non_convex_or_non_quadric_shapes_are_errors_where_convexity_is_assumed() {
    // The closed-form closest point (eqs. 39–45) needs a quadric.
    let e = build_err(&scenario(
        r#"{ kind = "super_ellipse", a = 0.46, b = 0.2, n = 4 }"#,
        (1.0, 1.4),
        r#""closest_point""#,
        LIMITED,
    ));
    assert!(e.contains("quadric"), "{e}");
    // A zero exponent index is not a superquadric.
    let e = build_err(
        &scenario(
            r#"{ kind = "super_ellipse", a = 0.46, b = 0.2, n = 0 }"#,
            (1.0, 1.4),
            r#""points""#,
            LIMITED,
        )
        .replace("kind = \"points\"", "kind = \"points\"\npoints = [[1, 0.5]]"),
    );
    assert!(e.contains('n'), "{e}");
    // A taper so steep that the half-width changes sign inside the shape.
    let e = build_err(
        &scenario(
            r#"{ kind = "trapezoid2d", a = 0.5, m = 1.0, d = 0.2, n = 1 }"#,
            (1.0, 1.4),
            r#""points""#,
            LIMITED,
        )
        .replace("kind = \"points\"", "kind = \"points\"\npoints = [[1, 0.5]]"),
    );
    assert!(!e.is_empty(), "{e}");
}

#[test]
fn non_negative_h0_and_bad_points_are_errors() {
    for h0 in ["0.0", "0.5", "nan"] {
        let e = build_err(&scenario(
            r#"{ kind = "circle", r = 0.4 }"#,
            (1.0, 1.4),
            r#""euclidean""#,
            &format!(r#"{{ kind = "limited_internal", h0 = {h0} }}"#),
        ));
        assert!(e.contains("h0"), "{e}");
    }
    let e = build_err(
        &scenario(r#"{ kind = "circle", r = 0.4 }"#, (1.0, 1.4), r#""points""#, LIMITED)
            .replace("kind = \"points\"", "kind = \"points\"\npoints = [[7, 0.5]]"),
    );
    assert!(e.contains("link"), "{e}");
    let e = build_err(&scenario(r#"{ kind = "circle", r = 0.4 }"#, (1.0, 1.4), r#""points""#, LIMITED));
    assert!(e.contains("points"), "{e}");
    let e = build_err(&scenario(r#"{ kind = "circle", r = 0.4 }"#, (1.0, 1.4), r#""nearest""#, LIMITED));
    assert!(e.contains("nearest") && e.contains("closest_point"), "{e}");
}

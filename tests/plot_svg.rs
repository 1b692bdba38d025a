//! Checks of the SVG figures: well-formed documents, labels present, degenerate inputs.

use elude::runs::plot::{
    ArmFrame, Capsule2d, Panel, Polyline, Series, configurations_svg, panels_svg, step_series_svg,
    time_series_svg,
};

/// A planar arm with unit-ish links: base, joint origins and tip.
fn arm(q: &[f64], lengths: &[f64]) -> Vec<[f64; 2]> {
    let mut pts = vec![[0.0, 0.0]];
    let (mut x, mut y, mut a) = (0.0, 0.0, 0.0);
    for (qi, li) in q.iter().zip(lengths) {
        a += qi;
        x += li * f64::cos(a);
        y += li * f64::sin(a);
        pts.push([x, y]);
    }
    pts
}

/// A closed circle outline with `n` vertices.
fn circle(c: [f64; 2], r: f64, n: usize) -> Polyline {
    let points = (0..n)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            [c[0] + r * a.cos(), c[1] + r * a.sin()]
        })
        .collect();
    Polyline { points, closed: true, ..Default::default() }
}

/// Frames of a 3-link arm sweeping, with an obstacle moving when `moving`.
fn frames(n: usize, moving: bool) -> Vec<ArmFrame> {
    (0..n)
        .map(|i| {
            let s = i as f64 / (n.max(2) - 1) as f64;
            let q = [0.3 + 0.8 * s, -0.6 + 0.5 * s, -0.4 + 0.3 * s];
            let c = if moving { [0.9 + 0.4 * s, 1.1] } else { [1.0, 1.2] };
            ArmFrame {
                t: 0.25 * i as f64,
                joints: arm(&q, &[0.8, 0.7, 0.5]),
                obstacles: vec![circle(c, 0.15, 32)],
                ..Default::default()
            }
        })
        .collect()
}

/// Checks the document is plausibly well-formed SVG.
fn assert_svg(svg: &str) {
    let s = svg.trim();
    assert!(s.starts_with("<svg"), "does not start with <svg: {}", &s[..s.len().min(80)]);
    assert!(s.ends_with("</svg>"), "does not end with </svg>");
    assert!(!s.contains("NaN"), "contains NaN");
    assert!(!s.contains("inf"), "contains inf");
    assert_eq!(s.matches("<svg").count(), 1);
    assert_eq!(s.matches("<text").count(), s.matches("</text>").count());
}

/// The text contents of all `<text>` elements.
fn texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|chunk| {
            let start = chunk.find('>')? + 1;
            let end = chunk.find("</text>")?;
            Some(chunk[start..end].trim().to_string())
        })
        .collect()
}

/// Number of points of each `<polyline>`.
fn polyline_sizes(svg: &str) -> Vec<usize> {
    svg.split("<polyline")
        .skip(1)
        .filter_map(|chunk| {
            let start = chunk.find("points=\"")? + 8;
            let end = start + chunk[start..].find('"')?;
            Some(chunk[start..end].split_whitespace().count())
        })
        .collect()
}

#[test]
fn configurations_has_labels_title_and_one_polyline_per_configuration() {
    let fr = frames(13, false);
    let path: Vec<[f64; 2]> = fr.iter().map(|f| f.joints[3]).collect();
    let svg = configurations_svg("Fig. 14 — internal penalization", &fr, &path, &[]).unwrap();
    assert_svg(&svg);
    let t = texts(&svg);
    for wanted in ["Fig. 14 — internal penalization", "x [m]", "y [m]"] {
        assert!(t.iter().any(|s| s == wanted), "missing text {wanted:?} in {t:?}");
    }
    assert!(t.iter().any(|s| s.contains("t = 0.00 … 3.00 s")), "{t:?}");
    assert!(t.iter().any(|s| s.contains("every 0.25 s")), "{t:?}");
    // Each 3-link configuration is one polyline through 4 points.
    let sizes = polyline_sizes(&svg);
    assert_eq!(sizes.iter().filter(|&&n| n == 4).count(), fr.len(), "{sizes:?}");
    // The fixed obstacle is drawn once (33 points with the closing one).
    assert_eq!(sizes.iter().filter(|&&n| n == 33).count(), 1, "{sizes:?}");
    // Joint dots: 3 per configuration plus the base.
    assert!(svg.matches("<circle").count() >= 4 * fr.len());
}

#[test]
fn moving_obstacle_is_drawn_at_each_time() {
    let fr = frames(5, true);
    let svg = configurations_svg("moving", &fr, &[], &[circle([1.0, 0.0], 0.3, 16)]).unwrap();
    assert_svg(&svg);
    let sizes = polyline_sizes(&svg);
    assert_eq!(sizes.iter().filter(|&&n| n == 33).count(), 5, "{sizes:?}");
}

#[test]
fn configurations_bounds_include_everything() {
    // An extra curve far away must widen the axes: its coordinates appear among the tick labels.
    let fr = frames(3, false);
    let far = Polyline { points: vec![[4.0, -3.0], [4.5, -3.0]], ..Default::default() };
    let svg = configurations_svg("bounds", &fr, &[], &[far]).unwrap();
    assert_svg(&svg);
    let labels: Vec<f64> = texts(&svg).iter().filter_map(|s| s.parse().ok()).collect();
    assert!(labels.iter().any(|&v| v >= 4.0), "{labels:?}");
    assert!(labels.iter().any(|&v| v <= -3.0), "{labels:?}");
}

#[test]
fn configurations_degenerate_inputs() {
    assert_svg(&configurations_svg("empty", &[], &[], &[]).unwrap());
    let one = ArmFrame { t: 0.0, joints: vec![[0.0, 0.0]], ..Default::default() };
    let svg = configurations_svg("one", &[one], &[[0.0, 0.0]], &[]).unwrap();
    assert_svg(&svg);
    assert!(texts(&svg).iter().any(|s| s == "t = 0.00 s"));
    let nan = ArmFrame {
        t: f64::NAN,
        joints: vec![[0.0, 0.0], [f64::NAN, 1.0], [1.0, f64::INFINITY], [1.0, 1.0]],
        obstacles: vec![
            Polyline { points: vec![[f64::NAN, 0.0]], closed: true, dashed: true },
            Polyline::default(),
        ],
        capsules: vec![Capsule2d { a: [f64::NAN, 0.0], b: [1.0, 1.0], radius: 0.1 }],
    };
    assert_svg(&configurations_svg("nan", &[nan.clone(), nan], &[[f64::NAN, 0.0]], &[]).unwrap());
    let huge = ArmFrame { t: 1.0, joints: vec![[1e300, -1e300], [0.0, 0.0]], ..Default::default() };
    assert_svg(&configurations_svg("huge", &[huge], &[], &[]).unwrap());
}

#[test]
fn time_series_labels_and_legend() {
    let s1 = Series {
        name: "joint 1".into(),
        points: (0..50).map(|i| [i as f64 * 0.1, (i as f64 * 0.2).sin()]).collect(),
    };
    let s2 = Series {
        name: "joint 2".into(),
        points: (0..50).map(|i| [i as f64 * 0.1, (i as f64 * 0.3).cos()]).collect(),
    };
    let svg = time_series_svg("Fig. 15 — torque", "t [s]", "torque [N·m]", &[s1.clone(), s2], false).unwrap();
    assert_svg(&svg);
    let t = texts(&svg);
    for wanted in ["Fig. 15 — torque", "t [s]", "torque [N·m]", "joint 1", "joint 2"] {
        assert!(t.iter().any(|s| s == wanted), "missing {wanted:?} in {t:?}");
    }
    // One series: no legend.
    let svg = time_series_svg("one", "t [s]", "clearance [m]", &[s1], false).unwrap();
    assert_svg(&svg);
    assert!(!texts(&svg).iter().any(|s| s == "joint 1"));
}

#[test]
fn time_series_degenerate_inputs() {
    let cases: Vec<Vec<Series>> = vec![
        vec![],
        vec![Series { name: "empty".into(), points: vec![] }],
        vec![Series { name: "single".into(), points: vec![[1.0, 2.0]] }],
        vec![Series { name: "constant".into(), points: (0..10).map(|i| [i as f64, 3.0]).collect() }],
        vec![Series { name: "constant x".into(), points: vec![[2.0, 1.0], [2.0, 5.0]] }],
        vec![Series { name: "zeros".into(), points: (0..10).map(|i| [i as f64, 0.0]).collect() }],
        vec![Series {
            name: "nan".into(),
            points: vec![
                [0.0, 1.0],
                [1.0, f64::NAN],
                [f64::INFINITY, 2.0],
                [3.0, 1e-3],
                [4.0, -1.0],
                [5.0, 2.0],
            ],
        }],
        vec![Series { name: "all nan".into(), points: vec![[f64::NAN, f64::NAN]] }],
        vec![Series { name: "huge".into(), points: vec![[0.0, 1e300], [1.0, -1e300], [2.0, 1.0]] }],
        vec![Series { name: "tiny".into(), points: vec![[0.0, 1e-300], [1.0, 2e-300]] }],
    ];
    for series in &cases {
        for log in [false, true] {
            let svg = time_series_svg("degenerate", "t [s]", "error [m]", series, log)
                .unwrap_or_else(|e| panic!("{series:?} log={log}: {e}"));
            assert_svg(&svg);
            assert!(texts(&svg).iter().any(|s| s == "error [m]"));
        }
        assert_svg(&step_series_svg("degenerate", "t [s]", "iterations", series).unwrap());
    }
}

#[test]
fn log_axis_has_decade_labels() {
    let s = Series {
        name: "error".into(),
        points: (0..40).map(|i| [i as f64 * 0.05, 10f64.powi(-(i % 9)) * 0.5]).collect(),
    };
    let zero = Series { name: "exact".into(), points: vec![[0.0, 0.0], [2.0, 0.0]] };
    let svg = time_series_svg("Fig. 26 — error", "t [s]", "error [m]", &[s, zero], true).unwrap();
    assert_svg(&svg);
    let t = texts(&svg);
    assert!(t.iter().any(|s| s == "1e-9"), "{t:?}");
    assert!(t.iter().any(|s| s == "1e0"), "{t:?}");
}

#[test]
fn step_series_has_integer_labels() {
    let s = Series {
        name: "iterations".into(),
        points: (0..100).map(|i| [i as f64 * 0.01, (1 + i % 4) as f64]).collect(),
    };
    let svg = step_series_svg("Fig. 22 — iterations", "t [s]", "iterations", &[s]).unwrap();
    assert_svg(&svg);
    let t = texts(&svg);
    assert!(t.iter().any(|s| s == "iterations"));
    assert!(t.iter().any(|s| s == "0"), "{t:?}");
    assert!(t.iter().any(|s| s == "4"), "{t:?}");
    assert!(!t.iter().any(|s| s == "4.0"), "{t:?}");
}

#[test]
fn write_examples() {
    let dir = std::env::temp_dir().join("elude-plot-examples");
    std::fs::create_dir_all(&dir).unwrap();
    let fr = frames(13, true);
    let path: Vec<[f64; 2]> = fr.iter().map(|f| f.joints[3]).collect();
    let zone = circle([1.0, 1.2], 0.3, 48);
    let svg = configurations_svg("Mobile obstacle avoidance", &fr, &path, &[zone]).unwrap();
    std::fs::write(dir.join("configurations.svg"), svg).unwrap();
    let fixed = frames(30, false);
    let svg = configurations_svg("Fixed obstacle, 30 configurations", &fixed, &[], &[]).unwrap();
    std::fs::write(dir.join("configurations_fixed.svg"), svg).unwrap();
    let svg = time_series_svg("No data", "t [s]", "clearance [m]", &[], false).unwrap();
    std::fs::write(dir.join("empty.svg"), svg).unwrap();
    let series: Vec<Series> = (1..=3)
        .map(|j| Series {
            name: format!("joint {j}"),
            points: (0..300)
                .map(|i| [i as f64 * 0.01, (j as f64 * i as f64 * 0.01).sin() * j as f64])
                .collect(),
        })
        .collect();
    let svg = time_series_svg("Joint torques", "t [s]", "torque [N·m]", &series, false).unwrap();
    std::fs::write(dir.join("torques.svg"), svg).unwrap();
    let err = Series {
        name: "error".into(),
        points: (0..300)
            .map(|i| [i as f64 * 0.01, if i % 50 == 0 { 0.0 } else { 1e-4 * (-(i as f64) * 0.05).exp() }])
            .collect(),
    };
    let svg = time_series_svg("End-effector error", "t [s]", "error [m]", &[err], true).unwrap();
    std::fs::write(dir.join("error.svg"), svg).unwrap();
    let it = Series {
        name: "iterations".into(),
        points: (0..60).map(|i| [i as f64 * 0.05, (1 + (i * 7) % 5) as f64]).collect(),
    };
    let svg = step_series_svg("Iterations per sample", "t [s]", "iterations", &[it]).unwrap();
    std::fs::write(dir.join("iterations.svg"), svg).unwrap();
}

/// Every point of a capsule's outline is at its radius from its segment, and the outline goes round
/// it (a circle when the ends coincide).
#[test]
fn capsule_outline_is_at_the_radius_from_the_segment() {
    for c in [
        Capsule2d { a: [0.0, 0.0], b: [1.0, 0.5], radius: 0.1 },
        Capsule2d { a: [0.3, -0.2], b: [0.3, -0.2], radius: 0.05 },
        Capsule2d { a: [-1.0, 2.0], b: [-1.0, 1.0], radius: 0.2 },
    ] {
        let pts = c.outline(12);
        assert_eq!(pts.len(), 26);
        for p in &pts {
            let (dx, dy) = (c.b[0] - c.a[0], c.b[1] - c.a[1]);
            let l2 = dx * dx + dy * dy;
            let s = if l2 > 0.0 {
                (((p[0] - c.a[0]) * dx + (p[1] - c.a[1]) * dy) / l2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let d = (p[0] - c.a[0] - s * dx).hypot(p[1] - c.a[1] - s * dy);
            assert!((d - c.radius).abs() < 1e-12, "{c:?}: {p:?} at {d}");
        }
        // The signed area (shoelace) is the capsule's area up to the polygon's chords.
        let area: f64 =
            pts.iter().zip(pts.iter().cycle().skip(1)).map(|(p, q)| p[0] * q[1] - q[0] * p[1]).sum::<f64>()
                / 2.0;
        let len = (c.b[0] - c.a[0]).hypot(c.b[1] - c.a[1]);
        let exact = std::f64::consts::PI * c.radius * c.radius + 2.0 * c.radius * len;
        assert!(area.abs() < exact && area.abs() > 0.97 * exact, "{c:?}: {area} vs {exact}");
    }
}

/// One panel per curve with its name; a band is a shaded rectangle with its two bounds; bad data
/// (NaN, infinite bands, no points, no panels) still gives a document.
#[test]
fn panels_have_names_and_bands() {
    let panels: Vec<Panel> = (0..3)
        .map(|i| Panel {
            name: format!("joint {i}"),
            y_label: "q [rad]".into(),
            points: (0..50).map(|k| [k as f64 * 0.1, (k as f64 * 0.2).sin() * (i + 1) as f64]).collect(),
            band: (i != 1).then_some((-1.5, 1.5)),
        })
        .collect();
    let svg = panels_svg("joints", "t [s]", &panels).unwrap();
    assert_svg(&svg);
    let t = texts(&svg);
    for i in 0..3 {
        assert!(t.iter().any(|s| s == &format!("joint {i}")), "{t:?}");
    }
    assert_eq!(t.iter().filter(|s| *s == "q [rad]").count(), 3);
    // Two bands (the middle panel has none): shaded green rectangles.
    assert_eq!(svg.matches("fill=\"#2CA02C\"").count(), 2);
    let bad = vec![
        Panel {
            name: "nan".into(),
            points: vec![[0.0, f64::NAN], [1.0, 2.0]],
            band: Some((f64::NEG_INFINITY, 1.0)),
            ..Default::default()
        },
        Panel { name: "empty".into(), ..Default::default() },
        Panel {
            name: "reversed".into(),
            points: vec![[0.0, 1.0]],
            band: Some((2.0, -2.0)),
            ..Default::default()
        },
    ];
    assert_svg(&panels_svg("bad", "t [s]", &bad).unwrap());
    assert_svg(&panels_svg("none", "t [s]", &[]).unwrap());
}

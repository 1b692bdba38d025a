//! The accuracy study: the guaranteed margin has no false-safe point over 10⁶ points per shape, the
//! paper's literal margin has many on the rectangle of s622, and the study is reproducible.

use elude::avoidance::clearance::TrueShape;
use elude::avoidance::constraint::MarginMode;
use elude::avoidance::obstacle::{Enclosed, Superquadric};
use elude::runs::accuracy::{StudyConfig, study};

#[test]
fn guaranteed_margin_has_no_false_safe_point() {
    let config = StudyConfig {
        samples: 1_000_000,
        modes: vec![MarginMode::Guaranteed],
        // Points beyond the box grown by d_s cannot be closer than d_s: nothing is lost by the tighter box.
        box_margin_factor: 1.05,
        scatter_points: 0,
        // Shapes with a parry true shape (16 of 19); the three measured against the superquadric
        // itself run in the next test (in parallel).
        cases: StudyConfig::default().cases.into_iter().filter(|c| c.exact.is_some()).collect(),
        ..StudyConfig::default()
    };
    assert_no_false_safe(&config);
}

/// The ellipse, the ellipsoid and the cone frustum: the true shape is the superquadric, distances
/// by dense sampling of its surface checked by the support-map lower bound (one test per shape, so
/// that the three run in parallel).
fn assert_no_false_safe_on_superquadric(index: usize, samples: usize, seed: u64) {
    let cases: Vec<_> = StudyConfig::default().cases.into_iter().filter(|c| c.exact.is_none()).collect();
    assert_eq!(cases.len(), 3);
    let config = StudyConfig {
        samples,
        seed,
        modes: vec![MarginMode::Guaranteed],
        box_margin_factor: 1.05,
        scatter_points: 0,
        cases: vec![cases[index].clone()],
        ..StudyConfig::default()
    };
    assert_no_false_safe(&config);
}

#[test]
fn guaranteed_margin_has_no_false_safe_point_on_the_first_superquadric() {
    assert_no_false_safe_on_superquadric(0, 1_000_000, StudyConfig::default().seed);
}

#[test]
fn guaranteed_margin_has_no_false_safe_point_on_the_second_superquadric() {
    assert_no_false_safe_on_superquadric(1, 1_000_000, StudyConfig::default().seed);
}

// The third shape's exact distances are the slowest: its 10⁶ points as two seeded halves that run
// in parallel (two different streams of the study's generator).
#[test]
fn guaranteed_margin_has_no_false_safe_point_on_the_third_superquadric_first_half() {
    assert_no_false_safe_on_superquadric(2, 500_000, StudyConfig::default().seed);
}

#[test]
fn guaranteed_margin_has_no_false_safe_point_on_the_third_superquadric_second_half() {
    assert_no_false_safe_on_superquadric(2, 500_000, StudyConfig::default().seed + 1);
}

fn assert_no_false_safe(config: &StudyConfig) {
    let report = study(config).expect("study");
    assert_eq!(report.cases.len(), config.cases.len());
    for c in &report.cases {
        let r = &c.modes[0];
        assert_eq!(r.mode, MarginMode::Guaranteed);
        assert_eq!(c.samples, config.samples);
        assert_eq!(
            r.false_safe, 0,
            "{}: {} false-safe points (worst accepted {:?})",
            c.name, r.false_safe, r.worst_accepted_clearance
        );
        assert!(r.worst_accepted_clearance.is_some_and(|w| w >= config.margin), "{}", c.name);
    }
}

#[test]
fn paper_margin_is_false_safe_on_the_s622_rectangle_and_study_is_reproducible() {
    let config = StudyConfig {
        samples: 20_000,
        cases: StudyConfig::default()
            .cases
            .into_iter()
            .filter(|c| c.name == "rect_p8" || c.name == "ellipse")
            .collect(),
        ..StudyConfig::default()
    };
    let a = study(&config).expect("study");
    let b = study(&config).expect("study");
    assert_eq!(a, b);
    assert_eq!(a.to_json().expect("json"), b.to_json().expect("json"));
    let rect = a.cases.iter().find(|c| c.name == "rect_p8").expect("rect");
    let paper = rect.modes.iter().find(|m| m.mode == MarginMode::Paper).expect("paper");
    let guaranteed = rect.modes.iter().find(|m| m.mode == MarginMode::Guaranteed).expect("guaranteed");
    assert!(paper.false_safe_rate > 0.05, "paper false-safe rate {}", paper.false_safe_rate);
    assert!(paper.worst_accepted_clearance.is_some_and(|w| w < 0.01));
    assert_eq!(guaranteed.false_safe, 0);
    let other = study(&StudyConfig { seed: 7, ..config.clone() }).expect("study");
    assert_ne!(other, a);
}

#[test]
fn enclosing_fit_of_the_s622_rectangle() {
    let shape = Superquadric::SuperEllipse { a: 0.46, b: 0.2, n: 4 };
    let rect = TrueShape::rectangle(0.46, 0.2);
    let fit = shape.enclosing_offset(Enclosed::Exact(&rect), 0.2).expect("fit");
    assert!(fit.scale > 1.0 && fit.scale < 1.1, "scale {}", fit.scale);
    assert!(fit.gap() < 1e-4, "gap {}", fit.gap());
    // Dense check of the rounded corner of the offset rectangle: strictly inside S'.
    for i in 0..=100_000 {
        let t = i as f64 / 100_000.0 * std::f64::consts::FRAC_PI_2;
        let x = [0.46 + 0.2 * t.cos(), 0.2 + 0.2 * t.sin(), 0.0];
        assert!(fit.shape.value(&x) < 0.0, "corner point {x:?}");
    }
    // The fit is tight: a slightly smaller scale misses the corner.
    let smaller = shape.inflated(0.2).unwrap().scaled(fit.lower * (1.0 - 1e-4)).unwrap();
    let worst = (0..=100_000)
        .map(|i| {
            let t = i as f64 / 100_000.0 * std::f64::consts::FRAC_PI_2;
            smaller.value(&[0.46 + 0.2 * t.cos(), 0.2 + 0.2 * t.sin(), 0.0])
        })
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(worst > 0.0);
    // Closed form for circles.
    let c = Superquadric::Circle { r: 0.3 }
        .enclosing_offset(Enclosed::Exact(&TrueShape::circle(0.3)), 0.2)
        .unwrap();
    assert!((c.scale - 1.0).abs() < 1e-5);
}

/// The dual fit around a superquadric's own offset: every offset point `y + ds·n(y)` (ellipse and
/// ellipsoid surface points with their outward normals) is strictly inside the fit, and a scale
/// 1e-4 below the sampled lower bound misses some of them.
#[test]
fn enclosing_fit_of_an_ellipse_and_an_ellipsoid_is_certified_and_tight() {
    let ds = 0.2;
    let offset_points = |a: f64, b: f64, c: Option<f64>| -> Vec<[f64; 3]> {
        let mut v = vec![];
        let (nt, np) = if c.is_some() { (400, 800) } else { (1, 200_000) };
        for i in 0..nt {
            let t = if c.is_some() {
                (i as f64 + 0.5) / nt as f64 * std::f64::consts::PI
            } else {
                0.5 * std::f64::consts::PI
            };
            for j in 0..np {
                let p = j as f64 / np as f64 * 2.0 * std::f64::consts::PI;
                let cz = c.unwrap_or(1.0);
                let y = [
                    a * t.sin() * p.cos(),
                    b * t.sin() * p.sin(),
                    if c.is_some() { cz * t.cos() } else { 0.0 },
                ];
                let g = [y[0] / (a * a), y[1] / (b * b), if c.is_some() { y[2] / (cz * cz) } else { 0.0 }];
                let gn = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
                v.push([y[0] + ds * g[0] / gn, y[1] + ds * g[1] / gn, y[2] + ds * g[2] / gn]);
            }
        }
        v
    };
    for (shape, pts) in [
        (Superquadric::Ellipse { a: 0.5, b: 0.25 }, offset_points(0.5, 0.25, None)),
        (Superquadric::Ellipsoid { a: 0.5, b: 0.3, c: 0.2 }, offset_points(0.5, 0.3, Some(0.2))),
    ] {
        let fit = shape.enclosing_offset(Enclosed::Itself, ds).expect("fit");
        assert!(fit.gap() < 0.05, "{shape:?}: gap {}", fit.gap());
        assert!(fit.lower <= fit.bound && fit.bound < fit.scale);
        for x in &pts {
            assert!(fit.shape.value(x) < 0.0, "{shape:?}: offset point {x:?} outside the fit");
        }
        let smaller = shape.inflated(ds).unwrap().scaled(fit.lower * (1.0 - 1e-4)).unwrap();
        assert!(pts.iter().any(|x| smaller.value(x) > 0.0), "{shape:?}: fit not tight");
    }
}

#[test]
fn guaranteed_mode_errors_on_non_convex_taper() {
    let shape = Superquadric::Trapezoid2d { a: 1.0, m: 0.95, d: 1.0, n: 1 };
    assert!(!shape.is_convex());
    assert!(MarginMode::Guaranteed.constraint_surface(&shape, 0.1, None).is_err());
    assert!(MarginMode::Guaranteed.constraint_surface(&Superquadric::Circle { r: 0.3 }, -1.0, None).is_err());
}

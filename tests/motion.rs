//! Obstacle poses over time.

use approx::assert_relative_eq;
use elude::avoidance::obstacle::{CosineBlend, Motion, MotionSpec, Pose, PoseParams, Static, Waypoints};
use elude::scalar::Dual64;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn assert_pose_eq(a: &Pose, b: &Pose) {
    for i in 0..3 {
        assert_relative_eq!(a.translation[i], b.translation[i], epsilon = 1e-14);
        for j in 0..3 {
            assert_relative_eq!(a.rotation[i][j], b.rotation[i][j], epsilon = 1e-14);
        }
    }
}

#[test]
fn planar_pose_matches_params_and_maps_points() {
    let p = Pose::planar(1.0, 1.4, 0.3);
    assert_pose_eq(&p, &PoseParams::planar(1.0, 1.4, 0.3).pose());
    // the obstacle's x axis points along (cos 0.3, sin 0.3) in the base frame
    let x = p.to_base(&[1.0, 0.0, 0.0]);
    assert_relative_eq!(x[0], 1.0 + 0.3f64.cos(), epsilon = 1e-15);
    assert_relative_eq!(x[1], 1.4 + 0.3f64.sin(), epsilon = 1e-15);
    assert_eq!(Pose::identity().to_local(&[0.1, 0.2, 0.3]), [0.1, 0.2, 0.3]);
    assert_eq!(Pose::default(), Pose::identity());
}

#[test]
fn to_local_inverts_to_base() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for _ in 0..100 {
        let pose = Pose::from_params(&PoseParams {
            xyz: std::array::from_fn(|_| rng.random_range(-2.0..2.0)),
            rpy: std::array::from_fn(|_| rng.random_range(-3.0..3.0)),
        });
        let x: [f64; 3] = std::array::from_fn(|_| rng.random_range(-2.0..2.0));
        let back = pose.to_local(&pose.to_base(&x));
        for i in 0..3 {
            assert_relative_eq!(back[i], x[i], epsilon = 1e-13);
        }
        // generic: the dual part is Rᵀ applied to the direction
        let xd: [Dual64; 3] = std::array::from_fn(|i| Dual64::new(x[i], f64::from(u8::from(i == 1))));
        let l = pose.to_local(&xd);
        let lr = pose.to_local(&x);
        for j in 0..3 {
            assert_relative_eq!(l[j].re, lr[j], epsilon = 1e-15);
            assert_relative_eq!(l[j].eps, pose.rotation[1][j], epsilon = 1e-15);
        }
    }
}

#[test]
fn paper_moving_rectangle() {
    let m = CosineBlend::paper_rectangle();
    let built =
        CosineBlend::new(PoseParams::planar(2.0, 2.1, 0.6), PoseParams::planar(1.1, 1.0, -0.5), 0.2, 2.2)
            .unwrap();
    assert_eq!(m, built);
    let start = Pose::planar(2.0, 2.1, 0.6);
    let end = Pose::planar(1.1, 1.0, -0.5);
    for t in [-1.0, 0.0, 0.1, 0.2] {
        assert_pose_eq(&m.pose(t), &start);
    }
    for t in [2.2, 2.5, 10.0] {
        assert_pose_eq(&m.pose(t), &end);
    }
    // midpoint: the average pose
    assert_relative_eq!(m.blend(1.2), 0.5, epsilon = 1e-15);
    assert_pose_eq(&m.pose(1.2), &Pose::planar(1.55, 1.55, 0.05));
    // s(t) = ½ − ½ cos(π (t − 0.2)/2), increasing
    let mut prev = 0.0;
    for k in 0..=200 {
        let t = 0.2 + 2.0 * k as f64 / 200.0;
        let s = m.blend(t);
        assert_relative_eq!(s, 0.5 - 0.5 * (std::f64::consts::PI * (t - 0.2) / 2.0).cos(), epsilon = 1e-15);
        assert!(s >= prev);
        prev = s;
    }
    assert_eq!(m.times(), (0.2, 2.2));
    assert_eq!(*m.from(), PoseParams::planar(2.0, 2.1, 0.6));
    assert_eq!(*m.to(), PoseParams::planar(1.1, 1.0, -0.5));
}

#[test]
fn cosine_blend_validation() {
    let p = PoseParams::default();
    assert!(CosineBlend::new(p, p, 1.0, 1.0).is_err());
    assert!(CosineBlend::new(p, p, 1.0, 0.5).is_err());
    assert!(CosineBlend::new(p, p, f64::NAN, 1.0).is_err());
    let bad = PoseParams { xyz: [0.0, f64::INFINITY, 0.0], rpy: [0.0; 3] };
    let e = CosineBlend::new(p, bad, 0.0, 1.0).unwrap_err().to_string();
    assert!(e.contains("to.xyz[1]"), "{e}");
    let e = CosineBlend::new(p, p, 2.0, 1.0).unwrap_err().to_string();
    assert!(e.contains("t1") && e.contains("after t0"), "{e}");
}

#[test]
fn waypoints_interpolate_and_hold() {
    let a = PoseParams { xyz: [0.0, 0.0, 0.0], rpy: [0.0, 0.0, 0.0] };
    let b = PoseParams { xyz: [1.0, 2.0, 3.0], rpy: [0.1, 0.2, 0.3] };
    let c = PoseParams { xyz: [1.0, 0.0, -1.0], rpy: [0.0, 0.0, -0.5] };
    let w = Waypoints::new(vec![0.0, 1.0, 3.0], vec![a, b, c]).unwrap();
    assert_eq!(w.params(-1.0), a);
    assert_eq!(w.params(0.0), a);
    assert_eq!(w.params(1.0), b);
    assert_eq!(w.params(3.0), c);
    assert_eq!(w.params(7.0), c);
    let mid = w.params(0.5);
    assert_relative_eq!(mid.xyz[..], [0.5, 1.0, 1.5][..], epsilon = 1e-15);
    assert_relative_eq!(mid.rpy[..], [0.05, 0.1, 0.15][..], epsilon = 1e-15);
    let q = w.params(2.5); // 3/4 of the way from b to c
    assert_relative_eq!(q.xyz[..], [1.0, 0.5, 0.0][..], epsilon = 1e-15);
    assert_relative_eq!(q.rpy[..], [0.025, 0.05, -0.3][..], epsilon = 1e-15);
    assert_pose_eq(&w.pose(2.5), &q.pose());
    assert_eq!(w.times(), &[0.0, 1.0, 3.0]);
    assert_eq!(w.poses().len(), 3);
    // a single waypoint is a static pose
    let one = Waypoints::new(vec![1.0], vec![b]).unwrap();
    assert_eq!(one.params(0.0), b);
    assert_eq!(one.params(5.0), b);
}

#[test]
fn waypoints_validation() {
    let p = PoseParams::default();
    assert!(Waypoints::new(vec![], vec![]).is_err());
    assert!(matches!(
        Waypoints::new(vec![0.0, 1.0], vec![p]),
        Err(elude::Error::Dimension { expected: 2, got: 1, .. })
    ));
    let e = Waypoints::new(vec![0.0, 1.0, 1.0], vec![p; 3]).unwrap_err().to_string();
    assert!(e.contains("times[2]") && e.contains("strictly increasing"), "{e}");
    assert!(Waypoints::new(vec![0.0, -1.0], vec![p; 2]).is_err());
    assert!(Waypoints::new(vec![0.0, f64::NAN], vec![p; 2]).is_err());
    let bad = PoseParams { xyz: [0.0; 3], rpy: [f64::NAN, 0.0, 0.0] };
    let e = Waypoints::new(vec![0.0, 1.0], vec![p, bad]).unwrap_err().to_string();
    assert!(e.contains("poses[1].rpy[0]"), "{e}");
}

#[test]
fn static_and_trait_objects() {
    let p = Pose::planar(1.0, 1.4, 0.0);
    let motions: Vec<Box<dyn Motion>> = vec![
        Box::new(Static(p)),
        Box::new(CosineBlend::paper_rectangle()),
        Box::new(Waypoints::new(vec![0.0], vec![PoseParams::planar(1.0, 1.4, 0.0)]).unwrap()),
    ];
    assert_pose_eq(&motions[0].pose(3.0), &p);
    assert_pose_eq(&motions[2].pose(3.0), &p);
    assert_pose_eq(&motions[1].pose(1.2), &Pose::planar(1.55, 1.55, 0.05));
}

#[test]
fn scenario_syntax() {
    let spec: MotionSpec = toml::from_str(
        r#"
kind = "cosine_blend"
from = { xyz = [2.0, 2.1, 0.0], rpy = [0.0, 0.0, 0.6] }
to = { xyz = [1.1, 1.0, 0.0], rpy = [0.0, 0.0, -0.5] }
t0 = 0.2
t1 = 2.2
"#,
    )
    .unwrap();
    let m = spec.build().unwrap();
    assert_pose_eq(&m.pose(1.2), &CosineBlend::paper_rectangle().pose(1.2));
    let spec: MotionSpec = toml::from_str("kind = \"static\"\npose = { xyz = [1.0, 1.4, 0.0] }").unwrap();
    assert_pose_eq(&spec.build().unwrap().pose(0.0), &Pose::planar(1.0, 1.4, 0.0));
    let spec: MotionSpec =
        toml::from_str("kind = \"waypoints\"\ntimes = [0.0, 0.0]\nposes = [{ xyz = [0.0, 0.0, 0.0] }, { xyz = [1.0, 0.0, 0.0] }]")
            .unwrap();
    assert!(spec.build().is_err());
    assert!(
        toml::from_str::<MotionSpec>("kind = \"static\"\npose = { xyz = [0.0, 0.0, 0.0], w = 1 }").is_err()
    );
    assert!(toml::from_str::<MotionSpec>("kind = \"spin\"").is_err());
}

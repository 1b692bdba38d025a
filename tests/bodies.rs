//! Link collision bodies from URDF `<collision>` elements (`elude::model::bodies`): every shape kind, the
//! franka_ros capsule idiom, STL meshes (the Panda and UR5 collision meshes from `../shared/robots`,
//! skipped with a message when absent), enclosing sets that contain every hull vertex, exact point
//! distances against a brute-force computation, and errors naming the element.

use std::path::{Path, PathBuf};

use approx::assert_relative_eq;
use elude::Chain;
use elude::model::bodies::{Body, Shape, load_bodies, load_bodies_file};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn data(name: &str) -> PathBuf {
    Path::new(ROOT).join("tests/data/bodies").join(name)
}

fn shared() -> Option<PathBuf> {
    let dir = Path::new(ROOT).join("../shared/robots");
    if dir.join("panda.urdf").is_file() {
        Some(dir)
    } else {
        println!("bodies: SKIPPED: {} not found (the shared folder is absent)", dir.display());
        None
    }
}

fn chain_of(path: &Path, tip: &str) -> Chain {
    elude::model::urdf::load_file(path, None, Some(tip), &[]).unwrap()
}

/// A fresh temporary folder for this test.
fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("elude-bodies-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Checks that every check point lies in the enclosing set, with an independent point-to-segment
/// distance; returns the volume ratio.
fn check_enclosing(b: &Body) -> f64 {
    let e = b.enclosing().unwrap();
    for p in b.shape.check_points() {
        let x = b.to_joint(&p);
        let inside = e.spheres.iter().any(|(c, r)| norm(&sub(&x, c)) <= r + 1e-12)
            || e.capsules.iter().any(|(a, c, r)| {
                let ab = sub(c, a);
                let s = (dot(&sub(&x, a), &ab) / dot(&ab, &ab)).clamp(0.0, 1.0);
                let q = [a[0] + s * ab[0], a[1] + s * ab[1], a[2] + s * ab[2]];
                norm(&sub(&x, &q)) <= r + 1e-12
            });
        assert!(inside, "{} ({}): point {x:?} outside {}", b.link, b.source, e.describe());
    }
    let ratio = e.volume_ratio();
    assert!(ratio >= 1.0 - 1e-9, "{}: ratio {ratio}", b.link);
    ratio
}

#[test]
fn every_shape_kind_loads_in_the_joint_frame() {
    let path = data("shapes.urdf");
    let chain = chain_of(&path, "tip");
    let parts = load_bodies_file(&path, &chain, &[]).unwrap();
    assert_eq!(parts.len(), chain.dof() + 1);
    // Base: the box.
    assert_eq!(parts[0].len(), 1);
    assert_eq!(parts[0][0].shape, Shape::Box { half_extents: [0.1, 0.1, 0.05] });
    // l1: the cylinder + 2 spheres are one capsule; the lone small cylinder stays.
    let kinds: Vec<&str> = parts[1].iter().map(|b| b.shape.kind()).collect();
    assert_eq!(kinds, ["capsule", "cylinder"]);
    match parts[1][0].shape {
        Shape::Capsule { half_length, radius } => {
            assert_relative_eq!(half_length, 0.2, epsilon = 1e-12);
            assert_relative_eq!(radius, 0.05, epsilon = 1e-12);
        }
        ref s => panic!("{s:?}"),
    }
    assert_relative_eq!(parts[1][0].origin.trans[2], 0.2, epsilon = 1e-12);
    // l2: the ASCII mesh, scaled (2, 1, 3): a tetrahedron of volume 0.1³/6 · 6.
    let mesh = parts[2].iter().find(|b| b.shape.kind() == "mesh").unwrap();
    // STL stores f32: relative 1e-7.
    assert_relative_eq!(mesh.shape.volume(), 1e-3, max_relative = 1e-6);
    assert!(mesh.source.contains("tetra_ascii.stl"));
    // The tip's box is folded into q1's frame: tip_joint (z 0.3, Ry(π/2)) then its origin z 0.02.
    let tip_box = parts[2].iter().find(|b| b.link == "tip").unwrap();
    for (a, b) in tip_box.origin.trans.iter().zip([0.02, 0.0, 0.3]) {
        assert_relative_eq!(*a, b, epsilon = 1e-12);
    }
    for b in parts.iter().flatten() {
        let r = check_enclosing(b);
        println!("bodies: shapes.urdf {} {} ratio {r:.3}", b.link, b.shape.kind());
    }
}

/// A binary STL of the same tetrahedron as `tetra_ascii.stl`.
fn binary_tetra(path: &Path) {
    let v = [[0.0f32, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.1, 0.0], [0.0, 0.0, 0.1]];
    let tris = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
    let mut bytes = vec![0u8; 80];
    bytes.extend_from_slice(&(tris.len() as u32).to_le_bytes());
    for t in tris {
        bytes.extend_from_slice(&[0u8; 12]);
        for i in t {
            for c in v[i] {
                bytes.extend_from_slice(&c.to_le_bytes());
            }
        }
        bytes.extend_from_slice(&[0u8; 2]);
    }
    std::fs::write(path, bytes).unwrap();
}

fn one_link_urdf(collision: &str) -> String {
    format!(
        r#"<robot name="one">
  <link name="base"/>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <link name="arm"><collision name="c0"><geometry>{collision}</geometry></collision></link>
</robot>"#
    )
}

fn load_one(collision: &str, package_path: &[PathBuf], base: Option<&Path>) -> elude::Result<Vec<Vec<Body>>> {
    let text = one_link_urdf(collision);
    // The chain from a valid geometry (the chain loader rejects some bad radii itself).
    let good = one_link_urdf(r#"<sphere radius="0.1"/>"#);
    let chain = elude::model::urdf::load_str(&good, "one.urdf", None, None, &[]).unwrap();
    load_bodies(&text, "one.urdf", &chain, package_path, base)
}

#[test]
fn binary_and_ascii_stl_and_package_uris_give_the_same_hull() {
    let dir = temp_dir("binary");
    std::fs::create_dir_all(dir.join("pkg/meshes")).unwrap();
    binary_tetra(&dir.join("pkg/meshes/tetra.stl"));
    let roots = [dir.join("nowhere"), dir.clone()];
    let bin = load_one(r#"<mesh filename="package://pkg/meshes/tetra.stl"/>"#, &roots, None).unwrap();
    let ascii = load_one(r#"<mesh filename="tetra_ascii.stl"/>"#, &[], Some(&data(""))).unwrap();
    let (Shape::Mesh { points: pb, .. }, Shape::Mesh { points: pa, .. }) =
        (&bin[1][0].shape, &ascii[1][0].shape)
    else {
        panic!("not meshes")
    };
    assert_eq!(pb.len(), 4);
    assert_eq!(pa.len(), 4);
    assert_relative_eq!(bin[1][0].shape.volume(), 1e-3 / 6.0, max_relative = 1e-6);
    assert_relative_eq!(bin[1][0].shape.volume(), ascii[1][0].shape.volume(), max_relative = 1e-12);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_collision_input_names_the_element() {
    let dir = temp_dir("bad");
    std::fs::write(dir.join("empty.stl"), [vec![0u8; 80], 0u32.to_le_bytes().to_vec()].concat()).unwrap();
    let roots = [dir.join("first"), dir.join("second")];
    let e = load_one(r#"<mesh filename="package://robot/meshes/gone.stl"/>"#, &roots, None).unwrap_err();
    let m = e.to_string();
    assert!(m.contains("package://robot/meshes/gone.stl") && m.contains("link 'arm'"), "{m}");
    for r in &roots {
        assert!(m.contains(&r.join("robot/meshes/gone.stl").display().to_string()), "{m}");
    }
    let cases = [
        (r#"<mesh filename="empty.stl"/>"#, "no triangle"),
        (r#"<mesh filename="flat_ascii.stl"/>"#, "degenerate"),
        (r#"<box size="0.1 0 0.2"/>"#, "<box> size y"),
        (r#"<sphere radius="-0.1"/>"#, "<sphere> radius"),
        (r#"<cylinder radius="0.1" length="NaN"/>"#, "<cylinder> length"),
        (r#"<mesh filename="tetra_ascii.stl" scale="1 0 1"/>"#, "scale"),
    ];
    for (geometry, what) in cases {
        let base = if geometry.contains("empty") { dir.clone() } else { data("") };
        let m = load_one(geometry, &[], Some(&base)).unwrap_err().to_string();
        assert!(m.contains("link 'arm' <collision> 0 ('c0')") && m.contains(what), "{geometry}: {m}");
        println!("bodies: {geometry} -> {m}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn panda_and_ur5_meshes_load_and_are_enclosed() {
    let Some(dir) = shared() else { return };
    for (file, tip) in [("panda.urdf", "panda_hand_tcp"), ("ur5.urdf", "tool0")] {
        let path = dir.join(file);
        let chain = chain_of(&path, tip);
        let parts = load_bodies_file(&path, &chain, std::slice::from_ref(&dir)).unwrap();
        // Every link on the chain with a <collision> has a body, and every part holds one.
        let text = std::fs::read_to_string(&path).unwrap();
        let robot = urdf_rs::read_from_string(&text).unwrap();
        for l in chain.links() {
            let has = robot.links.iter().any(|u| u.name == l.name && !u.collision.is_empty());
            let got = parts.iter().flatten().filter(|b| b.link == l.name).count();
            assert_eq!(has, got > 0, "{file}: link {}", l.name);
        }
        assert!(parts.iter().all(|p| !p.is_empty()), "{file}: a part without a body");
        for b in parts.iter().flatten() {
            assert_eq!(b.shape.kind(), "mesh");
            let r = check_enclosing(b);
            let e = b.enclosing().unwrap();
            println!(
                "bodies: {file} {:<16} hull {:>3} vertices, {} primitives, volume ratio {r:.3}",
                b.link,
                b.shape.check_points().len(),
                e.spheres.len() + e.capsules.len()
            );
            assert!(r < 3.0, "{file} {}: volume ratio {r}", b.link);
        }
    }
}

#[test]
fn panda_collision_cylinder_and_spheres_are_capsules() {
    let Some(dir) = shared() else { return };
    let path = dir.join("panda_collision.urdf");
    let chain = chain_of(&path, "panda_hand_tcp");
    let text = std::fs::read_to_string(&path).unwrap();
    let robot = urdf_rs::read_from_string(&text).unwrap();
    let on_chain = |n: &str| chain.links().iter().any(|l| l.name == n);
    let count = |pred: &dyn Fn(&urdf_rs::Geometry) -> bool| {
        robot
            .links
            .iter()
            .filter(|l| on_chain(&l.name))
            .flat_map(|l| &l.collision)
            .filter(|c| pred(&c.geometry))
            .count()
    };
    let cylinders = count(&|g| matches!(g, urdf_rs::Geometry::Cylinder { .. }));
    let spheres = count(&|g| matches!(g, urdf_rs::Geometry::Sphere { .. }));
    let parts = load_bodies_file(&path, &chain, &[]).unwrap();
    let bodies: Vec<&Body> = parts.iter().flatten().collect();
    let capsules = bodies.iter().filter(|b| b.shape.kind() == "capsule").count();
    println!("bodies: panda_collision.urdf: {cylinders} cylinders, {spheres} spheres -> {capsules} capsules");
    assert_eq!(cylinders, 11);
    assert_eq!(spheres, 2 * cylinders);
    assert_eq!(capsules, cylinders);
    assert_eq!(bodies.len(), capsules);
    for b in &bodies {
        assert_relative_eq!(check_enclosing(b), 1.0, max_relative = 1e-12);
    }
}

/// Closest point of triangle `abc` to `p` (Ericson, Real-Time Collision Detection, 5.1.5).
fn closest_on_triangle(p: &[f64; 3], a: &[f64; 3], b: &[f64; 3], c: &[f64; 3]) -> [f64; 3] {
    let (ab, ac, ap) = (sub(b, a), sub(c, a), sub(p, a));
    let (d1, d2) = (dot(&ab, &ap), dot(&ac, &ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return *a;
    }
    let bp = sub(p, b);
    let (d3, d4) = (dot(&ab, &bp), dot(&ac, &bp));
    if d3 >= 0.0 && d4 <= d3 {
        return *b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return lerp(a, &ab, d1 / (d1 - d3));
    }
    let cp = sub(p, c);
    let (d5, d6) = (dot(&ab, &cp), dot(&ac, &cp));
    if d6 >= 0.0 && d5 <= d6 {
        return *c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return lerp(a, &ac, d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return lerp(b, &sub(c, b), (d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = 1.0 / (va + vb + vc);
    let (v, w) = (vb * denom, vc * denom);
    [a[0] + ab[0] * v + ac[0] * w, a[1] + ab[1] * v + ac[1] * w, a[2] + ab[2] * v + ac[2] * w]
}

#[test]
fn point_and_sphere_distance_to_panda_hulls_match_brute_force() {
    let Some(dir) = shared() else { return };
    let path = dir.join("panda.urdf");
    let chain = chain_of(&path, "panda_hand_tcp");
    let parts = load_bodies_file(&path, &chain, std::slice::from_ref(&dir)).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let (mut samples, mut worst) = (0, 0.0_f64);
    for b in parts.iter().flatten() {
        let Shape::Mesh { points, triangles } = &b.shape else { panic!("{}: not a mesh", b.link) };
        let lo: [f64; 3] =
            std::array::from_fn(|i| points.iter().map(|p| p[i]).fold(f64::INFINITY, f64::min) - 0.1);
        let hi: [f64; 3] =
            std::array::from_fn(|i| points.iter().map(|p| p[i]).fold(f64::NEG_INFINITY, f64::max) + 0.1);
        let mut n = 0;
        while n < 200 {
            let x: [f64; 3] = std::array::from_fn(|i| rng.random_range(lo[i]..hi[i]));
            // Outside the convex hull: in front of some face plane.
            let outside = triangles.iter().any(|t| {
                let [a, bb, c] = t.map(|i| points[i as usize]);
                dot(&cross(&sub(&bb, &a), &sub(&c, &a)), &sub(&x, &a)) > 1e-9
            });
            if !outside {
                continue;
            }
            let brute = triangles
                .iter()
                .map(|t| {
                    let [a, bb, c] = t.map(|i| points[i as usize]);
                    norm(&sub(&x, &closest_on_triangle(&x, &a, &bb, &c)))
                })
                .fold(f64::INFINITY, f64::min);
            let radius = rng.random_range(0.0..0.05);
            let parry = b.shape.distance_to_point(x) - radius;
            worst = worst.max((parry - (brute - radius)).abs());
            // The clearance monitor's own exact point–hull distance (used for ball obstacles).
            let ours =
                elude::avoidance::clearance::bodies::point_shape_signed_distance(&b.shape, &x) - radius;
            assert!(
                (ours - (brute - radius)).abs() <= 1e-9,
                "{}: clearance {ours} brute {}",
                b.link,
                brute - radius
            );
            worst = worst.max((ours - (brute - radius)).abs());
            assert!(
                (parry - (brute - radius)).abs() <= 1e-9,
                "{}: parry {parry} brute {}",
                b.link,
                brute - radius
            );
            n += 1;
            samples += 1;
        }
    }
    println!(
        "bodies: {samples} sphere centres outside Panda hulls, largest |parry − brute force| = {worst:.2e} m"
    );
}

fn sub(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

fn norm(a: &[f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

fn lerp(a: &[f64; 3], d: &[f64; 3], s: f64) -> [f64; 3] {
    [a[0] + s * d[0], a[1] + s * d[1], a[2] + s * d[2]]
}

#[test]
fn inspect_lists_bodies_with_a_package_path() {
    let Some(dir) = shared() else { return };
    let run = |extra: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_elude"))
            .args(["inspect", dir.join("panda.urdf").to_str().unwrap(), "--tip", "panda_hand_tcp"])
            .args(extra)
            .output()
            .unwrap()
    };
    let out = run(&["--package-path", "/nonexistent", "--package-path", dir.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(text.contains("links on the chain, root first:"), "{text}");
    assert!(text.contains("collision bodies (9;"), "{text}");
    assert_eq!(text.matches("volume ratio").count(), 9, "{text}");
    // Without a package path the report says why; with a wrong one it is an error naming the path.
    let text = String::from_utf8_lossy(&run(&[]).stdout).into_owned();
    assert!(text.contains("collision bodies: not loaded:"), "{text}");
    // … and names where a package root goes for each front end.
    assert!(text.contains("--package-path DIR") && text.contains("[robot] package_path"), "{text}");
    let out = run(&["--package-path", "/nonexistent"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("/nonexistent/example-robot-data"));
}

//! The whole-body scenarios: self-collision avoidance keeps the arm clear of itself (exact
//! self-clearance > 0) while the tip tracks to 1e-6 and the hard limits hold; without it the arm
//! hits itself. The Panda scenarios read `../shared/robots` and are skipped, with a message, when
//! it is absent. Also: bad whole-body input in scenario files is refused with a clear error.

use elude::runs::report::Summary;
use elude::runs::scenario::ScenarioFile;
use elude::runs::suite;

fn run(name: &str, variant: &str) -> Option<Summary> {
    let file = suite::builtin(name).unwrap();
    if let Some(missing) = file.missing_robot() {
        eprintln!("skipping {name}: {} not found", missing.display());
        return None;
    }
    Some(suite::run(&file.resolve(Some(variant)).unwrap()).unwrap().summary)
}

fn assert_clear_and_tracking(name: &str, s: &Summary) {
    assert!(s.self_clearance_min.unwrap() > 0.0, "{name}: {s:?}");
    assert!(s.ee_error_max <= 1e-6, "{name}: {s:?}");
    assert!(s.qdot_ratio_max <= 1.0 && s.position_limit_violations == 0, "{name}: {s:?}");
}

#[test]
fn arm7_self_sweep_avoids_itself_and_collides_without() {
    let avoid = run("arm7_self_sweep", "avoid").unwrap();
    assert_clear_and_tracking("arm7_self_sweep/avoid", &avoid);
    let no_self = run("arm7_self_sweep", "no_self").unwrap();
    assert!(no_self.self_clearance_min.unwrap() < 0.0, "{no_self:?}");
    assert_eq!(no_self.self_clearance_pair.as_deref(), Some("base – tool"));
}

#[test]
fn panda_self_sweep_avoids_itself_and_collides_without() {
    let Some(avoid) = run("panda_self_sweep", "avoid") else { return };
    assert_clear_and_tracking("panda_self_sweep/avoid", &avoid);
    let no_self = run("panda_self_sweep", "no_self").unwrap();
    assert!(no_self.self_clearance_min.unwrap() < 0.0, "{no_self:?}");
}

#[test]
fn panda_meshes_moving_sphere_and_self_collision() {
    let Some(avoid) = run("panda_mesh_self", "avoid") else { return };
    assert_clear_and_tracking("panda_mesh_self/avoid", &avoid);
    assert!(avoid.clearance_min.unwrap() > 0.0, "{avoid:?}");
    let no_avoid = run("panda_mesh_self", "no_avoid").unwrap();
    assert!(no_avoid.clearance_min.unwrap() < 0.0, "{no_avoid:?}");
}

/// The view colours each link by its self-clearance too: at every drawn time the smallest of the
/// links' self-clearances is the run's self-clearance, and in the run without self-collision
/// avoidance some link is drawn in contact.
#[test]
fn arm7_self_sweep_view_reads_each_links_self_clearance() {
    let file = suite::builtin("arm7_self_sweep").unwrap();
    for (variant, hits) in [("avoid", false), ("no_self", true)] {
        let out = suite::run(&file.resolve(Some(variant)).unwrap()).unwrap();
        let html = out.view;
        let start = html.find(r#"id="elude-data">"#).unwrap() + r#"id="elude-data">"#.len();
        let end = start + html[start..].find("</script>").unwrap();
        let data: serde_json::Value = serde_json::from_str(&html[start..end]).unwrap();
        assert!(data["self_margin"].as_f64().unwrap() > 0.0, "{variant}");
        let run = data["self_clearance"].as_array().unwrap();
        let links = data["links"].as_array().unwrap();
        let mut touching = false;
        for (i, c) in run.iter().enumerate() {
            let per_link: Vec<f64> = links.iter().filter_map(|l| l["self_clearance"][i].as_f64()).collect();
            let least = per_link.iter().copied().fold(f64::INFINITY, f64::min);
            assert!((least - c.as_f64().unwrap()).abs() <= 2e-6, "{variant} at {i}: {least} vs {c}");
            // Both links of the nearest pair show it.
            assert!(per_link.iter().filter(|d| (**d - least).abs() <= 2e-6).count() >= 2, "{variant} at {i}");
            touching |= least < 0.0;
        }
        assert_eq!(touching, hits, "{variant}");
    }
}

fn build_err(toml: &str) -> String {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let built =
        ScenarioFile::parse(toml, "bad", Some(&dir)).and_then(|f| f.resolve(None)).and_then(|s| s.build());
    built.err().map(|e| e.to_string()).unwrap_or_default()
}

const BASE: &str = r#"
dt = 0.001
q0 = [0.0, 0.5, 0.0, -1.0, 0.0, 0.5, 0.0]
[task]
kind = "position"
[path]
kind = "fixed"
point = [0.3, 0.0, 0.9]
duration = 0.01
"#;

#[test]
fn bad_whole_body_input_is_refused() {
    let planar = "dt = 0.001\nq0 = [0.0, 0.3, 0.9, 1.6]\n[task]\nkind = \"planar\"\n[path]\nkind = \"fixed\"\npoint = [0.7, 0.7]\nduration = 0.01\n";
    let e = build_err(&format!("{planar}[robot]\nbuiltin = \"planar_4r\"\ngeometry = \"collision\"\n"));
    assert!(e.contains("needs a URDF robot"), "{e}");
    let e = build_err(&format!("{BASE}[robot]\nbuiltin = \"arm7\"\ngeometry = \"meshes\"\n"));
    assert!(e.contains("collision") && e.contains("segments"), "{e}");
    let e =
        build_err(&format!("{BASE}[robot]\nbuiltin = \"arm7\"\nsrdf = \"nowhere.srdf\"\n[self_collision]\n"));
    assert!(e.contains("nowhere.srdf"), "{e}");
    let e = build_err(&format!("{BASE}[robot]\nbuiltin = \"arm7\"\n[self_collision]\nmargin = -0.1\n"));
    assert!(e.contains("margin"), "{e}");
    let e = build_err(&format!(
        "{BASE}[robot]\nbuiltin = \"arm7\"\n[self_collision]\npenalty = {{ kind = \"limited_internal\", h0 = 0.1 }}\n"
    ));
    assert!(e.contains("h0"), "{e}");
    let e = build_err(&format!("{BASE}[robot]\nbuiltin = \"arm7\"\n[self_collision]\nweight = nan\n"));
    assert!(e.contains("weight"), "{e}");
}

#[test]
fn an_srdf_naming_a_link_the_robot_lacks_is_refused() {
    let dir = std::env::temp_dir().join(format!("elude-srdf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let srdf = dir.join("bad.srdf");
    std::fs::write(
        &srdf,
        r#"<robot name="arm7"><disable_collisions link1="link2" link2="gripper" reason="Never"/></robot>"#,
    )
    .unwrap();
    let e = build_err(&format!(
        "{BASE}[robot]\nbuiltin = \"arm7\"\nsrdf = \"{}\"\n[self_collision]\n",
        srdf.display()
    ));
    assert!(e.contains("gripper") && e.contains("link7"), "{e}");
}

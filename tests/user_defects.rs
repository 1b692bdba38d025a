//! Defects a new user met, each fixed and kept fixed: links without a collision radius next to
//! obstacles, a missing file reported twice, `--q` with spaces, `--out` folders with and without
//! `--variant`, and the table's columns left unexplained.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use elude::runs::scenario::ScenarioFile;

const BIN: &str = env!("CARGO_BIN_EXE_elude");
const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// A scenario on `tests/data/mesh_arm.urdf` (meshes on link1 and link3, a cylinder on link2) with
/// one sphere obstacle.
const MESH_ARM: &str = r#"
name = "mesh_arm"
dt = 0.001
q0 = [0.0, 0.3, 0.6]
[robot]
urdf = "mesh_arm.urdf"
geometry = "segments"   # the link_radius rule is the segment model's
[task]
kind = "position"
[path]
kind = "fixed"
point = [0.3, 0.0, 0.5]
duration = 0.01
[[objective]]
kind = "min_displacement"
[[obstacles]]
name = "ball"
shape = { kind = "sphere", r = 0.1 }
pose = { xyz = [0.5, 0.0, 0.3], rpy = [0.0, 0.0, 0.0] }
[[obstacles.constraints]]
kind = "euclidean"
margin = 0.05
weight = 0.01
penalty = { kind = "limited_internal", h0 = -0.2 }
"#;

fn data_dir() -> PathBuf {
    Path::new(ROOT).join("tests/data")
}

fn build(text: &str, dir: &Path, variant: Option<&str>) -> elude::Result<elude::runs::scenario::Built> {
    ScenarioFile::parse(text, "t", Some(dir))?.resolve(variant)?.build()
}

#[test]
fn mesh_links_near_obstacles_need_a_link_radius() {
    let e = build(MESH_ARM, &data_dir(), None).expect_err("mesh links without link_radius").to_string();
    // The bodies without a radius are named (the last body holds link3 and the fixed tool link);
    // link2 has its cylinder.
    assert!(e.contains("link1") && e.contains("link3+tool") && !e.contains("link2"), "{e}");
    assert!(e.contains("[robot] link_radius"), "{e}");

    // With a default radius, it fills the mesh links only.
    let with = MESH_ARM.replace("urdf = \"mesh_arm.urdf\"", "urdf = \"mesh_arm.urdf\"\nlink_radius = 0.03");
    let built = build(&with, &data_dir(), None).expect("with link_radius");
    assert_eq!(built.scene.radii(), &[0.03, 0.04, 0.03]);

    // Without obstacles the radii are not used, and nothing is asked for.
    let free = &MESH_ARM[..MESH_ARM.find("[[obstacles]]").unwrap()];
    build(free, &data_dir(), None).expect("no obstacles");
}

#[test]
fn the_shared_panda_without_link_radius_is_refused() {
    let urdf = Path::new(ROOT).join("../shared/robots/panda.urdf");
    if !urdf.is_file() {
        eprintln!(
            "user_defects: SKIPPED the Panda: {} not found (the shared folder is absent)",
            urdf.display()
        );
        return;
    }
    let text = std::fs::read_to_string(data_dir().join("panda_pose.toml")).unwrap();
    let line = text.lines().find(|l| l.starts_with("link_radius")).expect("panda_pose.toml sets link_radius");
    let without = text.replace(line, "");
    let e = build(&without, &data_dir(), Some("avoid")).expect_err("Panda without link_radius").to_string();
    assert!(e.contains("panda_link1") && e.contains("link_radius"), "{e}");
    build(&text, &data_dir(), Some("avoid")).expect("the file as given");

    // The same Panda with primitive collision geometry needs no default radius.
    if Path::new(ROOT).join("../shared/robots/panda_collision.urdf").is_file() {
        let primitives = without.replace("panda.urdf", "panda_collision.urdf");
        let built = build(&primitives, &data_dir(), Some("avoid")).expect("panda_collision.urdf");
        assert!(built.scene.radii().iter().all(|&r| r > 0.0), "{:?}", built.scene.radii());
    }
}

/// A fresh, empty folder under the target's temporary directory.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("user_defects").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn elude(cwd: &Path, args: &[&str]) -> Output {
    Command::new(BIN).current_dir(cwd).args(args).output().unwrap()
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

#[test]
fn a_missing_file_is_reported_once_with_its_path() {
    let dir = scratch("missing");
    let os = std::fs::read(dir.join("missing")).unwrap_err().to_string();
    for args in [
        &["run", "missing.toml"][..],
        &["inspect", "missing.urdf"],
        &["fk", "missing.urdf", "--tip", "x", "--q", "0"],
    ] {
        let out = elude(&dir, args);
        let err = text(&out.stderr);
        assert!(!out.status.success(), "{args:?}");
        assert!(err.contains(args[1]), "{args:?}: the message names the file: {err}");
        assert_eq!(err.matches(&os).count(), 1, "{args:?}: the reason once: {err}");
    }
}

#[test]
fn fk_accepts_spaces_around_the_commas() {
    let urdf = Path::new(ROOT).join("robots/planar_4r.urdf");
    let urdf = urdf.to_str().unwrap();
    let fk = |q: &str| elude(Path::new(ROOT), &["fk", urdf, "--tip", "tip", "--q", q]);
    let tight = fk("0,0.1,-0.2,0.3");
    let spaced = fk(" 0, 0.1 , -0.2,  0.3 ");
    assert!(tight.status.success() && spaced.status.success(), "{}", text(&spaced.stderr));
    assert_eq!(tight.stdout, spaced.stdout);

    let bad = fk("0, 0.1, zero, 0.3");
    let err = text(&bad.stderr);
    assert!(!bad.status.success());
    assert!(err.contains("'zero' is not a number") && err.contains("comma separated"), "{err}");
}

/// A quick scenario on the planar 4R (10 samples), with variants `fast` and `newton` or none.
fn quick_scenario(dir: &Path, variants: bool) -> PathBuf {
    let mut t = String::from(
        r#"
name = "quick"
dt = 0.001
q0 = [0.0, 0.3, 0.8682793757156588, 1.6465052572677625]
[robot]
builtin = "planar_4r"
[task]
kind = "planar"
[limits]
unbounded_velocity = true
[path]
kind = "fixed"
point = [0.7, 0.7683098861837907]
duration = 0.01
[[objective]]
kind = "min_displacement"
"#,
    );
    if variants {
        t.push_str("[variants.fast]\nsolver = { rule = \"inversion_free\" }\n[variants.newton]\n");
    }
    let file = dir.join(if variants { "quick_variants.toml" } else { "quick.toml" });
    std::fs::write(&file, t).unwrap();
    file
}

fn run_ok(dir: &Path, args: &[&str]) -> String {
    let out = elude(dir, args);
    assert!(out.status.success(), "{args:?}: {}", text(&out.stderr));
    text(&out.stdout)
}

#[test]
fn out_folder_has_one_subfolder_per_variant_with_or_without_variant() {
    let dir = scratch("out");
    let with = quick_scenario(&dir, true);
    let with = with.to_str().unwrap();

    run_ok(&dir, &["run", with, "--out", "one", "--variant", "fast"]);
    assert!(dir.join("one/fast/summary.json").is_file());
    assert!(!dir.join("one/summary.json").exists(), "--variant writes where the full run would");

    run_ok(&dir, &["run", with, "--out", "all"]);
    for v in ["fast", "newton"] {
        assert!(dir.join("all").join(v).join("summary.json").is_file(), "{v}");
    }
    assert!(!dir.join("all/summary.json").exists());

    // A scenario without variants writes into the folder itself.
    let without = quick_scenario(&dir, false);
    run_ok(&dir, &["run", without.to_str().unwrap(), "--out", "plain"]);
    assert!(dir.join("plain/summary.json").is_file());

    // The default folder follows the same rule.
    run_ok(&dir, &["run", with, "--variant", "newton"]);
    assert!(dir.join("elude-out/quick/newton/summary.json").is_file());

    let help = text(&elude(&dir, &["run", "--help"]).stdout);
    assert!(help.contains("<out>/<variant>/"), "{help}");
}

#[test]
fn every_table_explains_its_columns() {
    let dir = scratch("table");
    let file = quick_scenario(&dir, false);
    let stdout = run_ok(&dir, &["run", file.to_str().unwrap(), "--out", "o"]);
    let header = stdout.lines().find(|l| l.starts_with("scenario")).expect("a table header");
    let legend: Vec<&str> = stdout.lines().map(str::trim_start).collect();
    for heading in header.split_whitespace().skip(2) {
        assert!(
            legend.iter().any(|l| l.starts_with(heading) && l.len() > heading.len() + 10),
            "column '{heading}' is not explained in\n{stdout}"
        );
    }
    assert!(stdout.contains("gap_max") && stdout.contains("over-promised"), "{stdout}");
}

/// Output piped into a reader that has gone (`elude run … | head -0`) ends the program quietly
/// with status 0, not with a panic: the pipe's read end is closed before the run prints.
#[test]
fn a_closed_stdout_ends_the_program_quietly() {
    let dir = scratch("closed_stdout");
    let mut child = Command::new(BIN)
        .current_dir(&dir)
        .args(["run", "s61_euclid_limited", "--variant", "avoid", "--out", "out"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let stderr = text(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(out.status.success(), "{:?}: {stderr}", out.status);
}

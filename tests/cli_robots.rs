//! `elude inspect` and `elude fk` on every URDF in `robots/` and, when present, `../shared/robots/`:
//! the built binary exits 0 and `fk` prints the documented JSON fields with the right shapes.

use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_elude");
const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn urdfs(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "urdf"))
        .collect();
    v.sort();
    v
}

/// `inspect` on `file` (default chain, or up to `tip`): the tip link it reports, and the DOF.
fn inspect(file: &Path, tip: Option<&str>) -> (String, usize) {
    let mut cmd = Command::new(BIN);
    cmd.arg("inspect").arg(file);
    if let Some(t) = tip {
        cmd.args(["--tip", t]);
    }
    let out = cmd.output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(
        out.status.success(),
        "inspect {}: {}\n{}",
        file.display(),
        text,
        String::from_utf8_lossy(&out.stderr)
    );
    let tip = text
        .lines()
        .find_map(|l| l.strip_prefix("tip link:"))
        .unwrap_or_else(|| panic!("inspect {}: no tip line in\n{text}", file.display()))
        .trim()
        .to_string();
    let dof: usize = text
        .lines()
        .find_map(|l| l.strip_prefix("DOF:"))
        .and_then(|l| l.split_whitespace().next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("inspect {}: no DOF line in\n{text}", file.display()));
    (tip, dof)
}

/// The tip for `fk`: the shared README's tips for the vendor files (their trees have several leaves).
fn tip_for(file: &Path) -> Option<&'static str> {
    match file.file_stem()?.to_str()? {
        "panda" | "panda_collision" => Some("panda_hand_tcp"),
        "ur5" => Some("tool0"),
        "kinova_j2s6s200" => Some("j2s6s200_end_effector"),
        // A tree: the serial chain from the root through the torso to the left hand.
        "dual_panda_torso" => Some("left_panda_hand_tcp"),
        _ => None,
    }
}

fn check_fk(file: &Path, tip: &str, dof: usize) {
    let q: Vec<String> = (0..dof).map(|i| format!("{:.3}", 0.1 * (i as f64 + 1.0) - 0.3)).collect();
    let out =
        Command::new(BIN).arg("fk").arg(file).args(["--tip", tip, "--q", &q.join(",")]).output().unwrap();
    assert!(
        out.status.success(),
        "fk {} --tip {tip}: {}",
        file.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let pos = v["position"].as_array().unwrap();
    assert_eq!(pos.len(), 3);
    assert!(pos.iter().all(|x| x.as_f64().unwrap().is_finite()));
    let rot = v["rotation"].as_array().unwrap();
    assert_eq!(rot.len(), 3);
    // The rotation is orthonormal.
    let r: Vec<Vec<f64>> =
        rot.iter().map(|row| row.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()).collect();
    for i in 0..3 {
        for j in 0..3 {
            let d: f64 = (0..3).map(|k| r[i][k] * r[j][k]).sum();
            assert!((d - f64::from(u8::from(i == j))).abs() < 1e-12, "{}: R R^T", file.display());
        }
    }
    let jac = v["jacobian"].as_array().unwrap();
    assert_eq!(jac.len(), 6, "{}", file.display());
    for row in jac {
        assert_eq!(row.as_array().unwrap().len(), dof, "{}", file.display());
    }
}

fn check_dir(dir: &Path) -> usize {
    let files = urdfs(dir);
    for f in &files {
        let (tip, dof) = inspect(f, tip_for(f));
        check_fk(f, &tip, dof);
    }
    files.len()
}

#[test]
fn inspect_and_fk_on_the_repository_robots() {
    let n = check_dir(&Path::new(ROOT).join("robots"));
    assert!(n >= 2, "robots/ holds {n} URDF files");
}

#[test]
fn inspect_and_fk_on_the_shared_robots() {
    let dir = Path::new(ROOT).join("../shared/robots");
    if !dir.is_dir() {
        eprintln!(
            "cli_robots: SKIPPED the shared robots: {} not found (the shared folder is absent)",
            dir.display()
        );
        return;
    }
    let n = check_dir(&dir);
    assert!(n >= 3, "{} holds {n} URDF files", dir.display());
}

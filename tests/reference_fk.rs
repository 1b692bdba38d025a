//! Forward kinematics and Jacobians of real-world URDFs against reference values computed with
//! Pinocchio (`../shared/reference/<robot>_fk.json`), at every sample, to 1e-12 absolute.

use std::path::Path;

use approx::assert_abs_diff_eq;
use elude::kinematics::forward::{jacobian, tip_pose};
use serde_json::Value;

const SHARED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared");
const TOL: f64 = 1e-12;

fn floats(v: &Value, what: &str) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("{what}: not an array"))
        .iter()
        .map(|x| x.as_f64().unwrap_or_else(|| panic!("{what}: not a number: {x}")))
        .collect()
}

fn check(robot: &str) {
    let reference = Path::new(SHARED).join("reference").join(format!("{robot}_fk.json"));
    if !reference.exists() {
        eprintln!(
            "reference_fk: SKIPPED {robot}: reference file {} not found (the shared folder is absent)",
            reference.display()
        );
        return;
    }
    let text = std::fs::read_to_string(&reference).expect("read reference");
    let data: Value = serde_json::from_str(&text).expect("reference JSON");
    let urdf = Path::new(SHARED).join(data["urdf"].as_str().expect("urdf field"));
    let root = data["root_link"].as_str().expect("root_link");
    let tip = data["tip_link"].as_str().expect("tip_link");
    let chain = elude::model::urdf::load_file(&urdf, Some(root), Some(tip), &[])
        .unwrap_or_else(|e| panic!("{robot}: loading {}: {e}", urdf.display()));
    let dof = data["dof"].as_u64().expect("dof") as usize;
    assert_eq!(chain.dof(), dof, "{robot}: DOF");
    let names: Vec<&str> =
        data["joint_names"].as_array().expect("joint_names").iter().filter_map(|n| n.as_str()).collect();
    assert_eq!(chain.joint_names(), names, "{robot}: joint order");
    let samples = data["samples"].as_array().expect("samples");
    assert_eq!(samples.len(), 200, "{robot}: sample count");
    for (i, s) in samples.iter().enumerate() {
        let q = floats(&s["q"], "q");
        let pose = tip_pose(&chain, &q).expect("tip pose");
        let p = floats(&s["position"], "position");
        for a in 0..3 {
            assert_abs_diff_eq!(pose.p[a], p[a], epsilon = TOL);
        }
        let rows = s["rotation"].as_array().expect("rotation");
        for (r, row) in rows.iter().enumerate() {
            let row = floats(row, "rotation row");
            for c in 0..3 {
                assert_abs_diff_eq!(pose.r[r][c], row[c], epsilon = TOL);
            }
        }
        let jac = jacobian(&chain, &q).expect("jacobian");
        let rows = s["jacobian"].as_array().expect("jacobian");
        assert_eq!(rows.len(), 6, "{robot}: sample {i}: jacobian rows");
        for (r, row) in rows.iter().enumerate() {
            let row = floats(row, "jacobian row");
            assert_eq!(row.len(), dof);
            for c in 0..dof {
                let (got, want) = (jac[(r, c)], row[c]);
                assert!(
                    (got - want).abs() <= TOL,
                    "{robot}: sample {i}: J[{r}][{c}] = {got:e}, reference {want:e} (diff {:e})",
                    (got - want).abs()
                );
            }
        }
        // The JSON view agrees with the kernels.
        if i == 0 {
            let json = elude::kinematics::forward::fk_json(&chain, &q).expect("fk_json");
            assert_eq!(json["position"].as_array().map(Vec::len), Some(3));
            assert_eq!(json["rotation"].as_array().map(Vec::len), Some(3));
            assert_eq!(json["jacobian"].as_array().map(Vec::len), Some(6));
            assert_abs_diff_eq!(json["position"][0].as_f64().unwrap_or(f64::NAN), p[0], epsilon = TOL);
            assert_abs_diff_eq!(
                json["jacobian"][5][0].as_f64().unwrap_or(f64::NAN),
                jac[(5, 0)],
                epsilon = 0.0
            );
        }
    }
}

#[test]
fn panda_matches_reference() {
    check("panda");
}

#[test]
fn ur5_matches_reference() {
    check("ur5");
}

#[test]
fn kinova_matches_reference() {
    check("kinova");
}

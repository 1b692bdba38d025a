//! `elude ik`: the built binary solves a pose (checked with `elude fk`), a position and a planar
//! target, reports `not_found` with exit status 1 for an unreachable one, and refuses bad input with
//! exit status 2 and a message that names the argument and its valid range.

use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_elude");
const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn ik(args: &[&str]) -> Output {
    Command::new(BIN).arg("ik").args(args).current_dir(ROOT).output().unwrap()
}

fn json(out: &Output) -> serde_json::Value {
    serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("{e}: {}\n{}", String::from_utf8_lossy(&out.stdout), stderr(out)))
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).to_string()
}

fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

#[test]
fn a_pose_is_solved_and_fk_confirms_it() {
    // The tip pose of a configuration, from `elude fk`, as the target.
    let q0 = "0.3,0.5,-0.2,-1.2,0.4,0.8,0.1";
    let fk = Command::new(BIN)
        .args(["fk", "robots/arm7.urdf", "--tip", "tool", "--q", q0])
        .current_dir(ROOT)
        .output()
        .unwrap();
    let fk = json(&fk);
    let p = floats(&fk["position"]);
    let r: Vec<Vec<f64>> = fk["rotation"].as_array().unwrap().iter().map(floats).collect();
    // URDF roll-pitch-yaw of R = Rz(y) Ry(p) Rx(r).
    let pitch = (-r[2][0]).asin();
    let (roll, yaw) = (r[2][1].atan2(r[2][2]), r[1][0].atan2(r[0][0]));
    let pose = format!("{},{},{},{roll},{pitch},{yaw}", p[0], p[1], p[2]);
    let out = ik(&[
        "robots/arm7.urdf",
        "--tip",
        "tool",
        "--pose",
        &pose,
        "--attempts",
        "200",
        "--timeout-ms",
        "1e5",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let v = json(&out);
    assert_eq!(v["status"], "solved");
    assert_eq!(v["task"], "pose");
    for key in ["position_error", "orientation_error", "time_us"] {
        assert!(v[key].as_f64().unwrap() >= 0.0, "{key}");
    }
    assert!(v["position_error"].as_f64().unwrap() <= 1e-5);
    assert!(v["orientation_error"].as_f64().unwrap() <= 1e-5);
    assert!(v["attempts"].as_u64().unwrap() >= 1);
    let q = floats(&v["q"]);
    assert_eq!(q.len(), 7);
    let qs: Vec<String> = q.iter().map(|x| x.to_string()).collect();
    let check = Command::new(BIN)
        .args(["fk", "robots/arm7.urdf", "--tip", "tool", "--q", &qs.join(",")])
        .current_dir(ROOT)
        .output()
        .unwrap();
    let reached = floats(&json(&check)["position"]);
    let d: f64 = (0..3).map(|a| (reached[a] - p[a]).powi(2)).sum::<f64>().sqrt();
    assert!(d <= 1e-5, "fk of the solution is {d} m from the target");
}

#[test]
fn position_and_planar_targets_and_a_tolerance() {
    let out = ik(&[
        "robots/arm7.urdf",
        "--tip",
        "tool",
        "--position",
        "0.5, 0.1, 0.6",
        "--tolerance",
        "1e-8",
        "--attempts",
        "100",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let v = json(&out);
    assert_eq!(v["task"], "position");
    assert!(v["position_error"].as_f64().unwrap() <= 1e-8);
    let out =
        ik(&["robots/planar_4r.urdf", "--tip", "tip", "--position", "0.7,0.9", "--seed", "0.1,0.2,0.3,0.4"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_eq!(json(&out)["task"], "planar");
}

#[test]
fn an_unreachable_target_exits_1_with_not_found() {
    let out = ik(&[
        "robots/arm7.urdf",
        "--tip",
        "tool",
        "--position",
        "3,0,0",
        "--attempts",
        "5",
        "--timeout-ms",
        "1e5",
    ]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let v = json(&out);
    assert_eq!(v["status"], "not_found");
    assert_eq!(v["attempts"], 5);
    assert!(floats(&v["q"]).iter().all(|x| x.is_finite()));
    assert!(v["position_error"].as_f64().unwrap() > 1.0);
}

#[test]
fn bad_input_exits_2_and_names_the_argument() {
    let arm = ["robots/arm7.urdf", "--tip", "tool"];
    let cases: &[(&[&str], &[&str])] = &[
        (&["--position", "0.5,0,nan"], &["target.position[2]", "finite"]),
        (&["--position", "0.5,0,x"], &["'x' is not a number"]),
        (&["--pose", "0.5,0,0.5"], &["--pose has 3 values", "roll,pitch,yaw"]),
        (&["--position", "0.5"], &["--position has 1 values", "x,y,z"]),
        (&["--position", "0.5,0,0.5", "--seed", "0,0"], &["--seed has 2 values", "7 joints", "joint7"]),
        (&["--position", "0.5,0,0.5", "--timeout-ms", "0"], &["--timeout-ms", "> 0"]),
        (&["--position", "0.5,0,0.5", "--tolerance", "-1"], &["--tolerance", "> 0"]),
        (&["--position", "0.5,0,0.5", "--attempts", "0"], &["--attempts", "at least 1"]),
        (&["--position", "0.5,0,0.5", "--package-path", "no/such/dir"], &["--package-path", "not a folder"]),
        (&[], &["--pose", "--position"]),
        (&["--pose", "0,0,0,0,0,0", "--position", "0,0,0"], &["cannot be used with"]),
    ];
    for (extra, needles) in cases {
        let mut args: Vec<&str> = arm.to_vec();
        args.extend_from_slice(extra);
        let out = ik(&args);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{extra:?}: {err}");
        assert!(out.stdout.is_empty(), "{extra:?}");
        for n in *needles {
            assert!(err.contains(n), "{extra:?}: '{n}' not in {err}");
        }
    }
    let out = ik(&["robots/arm7.urdf", "--tip", "hand", "--position", "0.5,0,0.5"]);
    assert_eq!(out.status.code(), Some(2));
    let err = stderr(&out);
    assert!(err.contains("'hand' not found") && err.contains("tool"), "{err}");
    let out = ik(&["robots/missing.urdf", "--tip", "tool", "--position", "0.5,0,0.5"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("missing.urdf"));
}

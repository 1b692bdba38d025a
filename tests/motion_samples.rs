//! Sensed obstacle motion replayed from CSV ([`SampledMotion`]): zero-order hold of the samples, a
//! report rate that holds between report times, seeded Gaussian noise per report (deterministic, with
//! the stated standard deviation), bad files named with their line, and scenario files whose CSV path
//! is relative to the scenario's folder.

use std::path::{Path, PathBuf};

use elude::avoidance::obstacle::{Motion, MotionSpec, Pose, PoseParams, SampledMotion};
use elude::runs::scenario::ScenarioFile;

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/samples").join(name)
}

/// The rows of `ball.csv`, with their times in integer milliseconds for an independent reference.
fn ball_rows() -> Vec<(u64, PoseParams)> {
    let p = |xyz: [f64; 3], rpy: [f64; 3]| PoseParams { xyz, rpy };
    vec![
        (0, p([0.30, -0.70, 0.70], [0.0, 0.0, 0.0])),
        (100, p([0.30, -0.62, 0.70], [0.0, 0.0, 0.1])),
        (250, p([0.31, -0.50, 0.69], [0.05, 0.0, 0.2])),
        (300, p([0.31, -0.46, 0.69], [0.05, 0.02, 0.3])),
        (500, p([0.32, -0.38, 0.68], [0.1, 0.02, 0.4])),
    ]
}

/// The CSV pose held at `ms` milliseconds: the last row at or before it (the first before it).
fn held(ms: u64) -> Pose {
    let rows = ball_rows();
    let i = rows.iter().rposition(|(t, _)| *t <= ms).unwrap_or(0);
    rows[i].1.pose()
}

#[test]
fn zero_order_hold_returns_exactly_the_csv_pose() {
    let m = SampledMotion::load_csv(&data("ball.csv")).unwrap();
    assert_eq!(m.times(), &[0.0, 0.1, 0.25, 0.3, 0.5]);
    let dt = 1e-3;
    for k in 0..800u64 {
        assert_eq!(m.pose(k as f64 * dt), held(k), "t = {k} ms");
    }
    // between, on and around the samples; before the first and after the last
    assert_eq!(m.pose(-1.0), held(0));
    assert_eq!(m.pose(0.2499999), held(100));
    assert_eq!(m.pose(0.25), held(250));
    assert_eq!(m.pose(1e6), held(500));
    // in memory: the same motion
    let rows = ball_rows();
    let mem = SampledMotion::new(
        rows.iter().map(|(t, _)| *t as f64 / 1000.0).collect(),
        rows.iter().map(|r| r.1).collect(),
    )
    .unwrap();
    assert_eq!(mem, m);
}

#[test]
fn report_rate_holds_the_pose_between_report_times() {
    let dt = 1e-3;
    for rate in [30u64, 10, 7] {
        let m = SampledMotion::load_csv(&data("ball.csv")).unwrap().with_rate(rate as f64).unwrap();
        assert_eq!(m.rate_hz(), Some(rate as f64));
        for k in 0..800u64 {
            // report j = ⌊t·rate⌋ at j/rate s; the CSV pose held then: rows with t_i·rate ≤ j
            let j = k * rate / 1000;
            let rows = ball_rows();
            let i = rows.iter().rposition(|(t, _)| t * rate <= j * 1000).unwrap_or(0);
            assert_eq!(m.pose(k as f64 * dt), rows[i].1.pose(), "rate {rate} Hz, t = {k} ms");
            assert_eq!(m.report(k as f64 * dt).0, j, "rate {rate} Hz, t = {k} ms");
        }
    }
    // at 30 Hz the 0.25 s sample is first seen at the report 8/30 s = 0.2667 s, not before; the 0.1 s
    // sample at the report 3/30 s that coincides with it
    let m = SampledMotion::load_csv(&data("ball.csv")).unwrap().with_rate(30.0).unwrap();
    assert_eq!(m.pose(0.0999), held(0));
    assert_eq!(m.pose(0.1), held(100));
    assert_eq!(m.pose(0.266), held(100));
    assert_eq!(m.pose(8.0 / 30.0), held(250));
}

#[test]
fn noise_is_seeded_per_report_and_has_the_stated_deviation() {
    let base = PoseParams { xyz: [0.4, -0.2, 0.6], rpy: [0.1, -0.2, 0.3] };
    let sigma = 0.002;
    let rate = 100.0;
    let make = |seed: u64| {
        SampledMotion::new(vec![0.0], vec![base])
            .unwrap()
            .with_rate(rate)
            .unwrap()
            .with_noise(sigma, seed)
            .unwrap()
    };
    let (a, b, other) = (make(1), make(1), make(2));
    let n = 20_000;
    let mut offsets = Vec::with_capacity(n);
    for j in 0..n {
        let t = (j as f64 + 0.5) / rate;
        let p = a.pose(t);
        // deterministic: the same for the same seed, the same within the report, rotation untouched
        assert_eq!(p, b.pose(t));
        assert_eq!(p, a.pose(t + 0.3 / rate));
        assert_eq!(p, a.pose(j as f64 / rate + 1e-12));
        assert_eq!(p.rotation, base.pose().rotation);
        assert_ne!(p.translation, other.pose(t).translation);
        let d: [f64; 3] = std::array::from_fn(|i| p.translation[i] - base.xyz[i]);
        let n_j = a.noise_offset(j as u64);
        for i in 0..3 {
            approx::assert_abs_diff_eq!(d[i], n_j[i], epsilon = 1e-15);
        }
        offsets.push(d);
    }
    let nf = n as f64;
    for c in 0..3 {
        let mean = offsets.iter().map(|d| d[c]).sum::<f64>() / nf;
        let var = offsets.iter().map(|d| (d[c] - mean).powi(2)).sum::<f64>() / (nf - 1.0);
        let std = var.sqrt();
        let kurt = offsets.iter().map(|d| ((d[c] - mean) / std).powi(4)).sum::<f64>() / nf;
        eprintln!("axis {c}: mean {mean:.3e} m, std {std:.5e} m (σ = {sigma}), kurtosis {kurt:.3}");
        // the mean within 5 standard errors, the deviation within 4 % (the standard error of a
        // sample standard deviation is σ/√(2n) = 0.5 %), Gaussian tails: kurtosis 3 ± 0.2
        assert!(mean.abs() <= 5.0 * sigma / nf.sqrt(), "axis {c}: mean {mean}");
        assert!((std / sigma - 1.0).abs() <= 0.04, "axis {c}: std {std}");
        assert!((kurt - 3.0).abs() <= 0.2, "axis {c}: kurtosis {kurt}");
        // independent across axes and from one report to the next
        let corr = |f: &dyn Fn(usize) -> (f64, f64)| {
            (0..n - 1).map(|j| f(j).0 * f(j).1).sum::<f64>() / ((nf - 1.0) * sigma * sigma)
        };
        let across = corr(&|j| (offsets[j][c], offsets[j][(c + 1) % 3]));
        let lag = corr(&|j| (offsets[j][c], offsets[j + 1][c]));
        assert!(across.abs() <= 0.04 && lag.abs() <= 0.04, "axis {c}: {across}, {lag}");
    }
    // without a rate the reports are the CSV samples: one offset per sample, held between samples
    let m = SampledMotion::load_csv(&data("ball.csv")).unwrap().with_noise(sigma, 7).unwrap();
    assert_eq!(m.pose(0.11), m.pose(0.2));
    assert_ne!(m.pose(0.2), m.pose(0.26));
    let d = m.noise_offset(1);
    let want = held(100).translation;
    assert_eq!(m.pose(0.15).translation, std::array::from_fn(|i| want[i] + d[i]));
    // zero noise: none
    let quiet = SampledMotion::load_csv(&data("ball.csv")).unwrap().with_noise(0.0, 7).unwrap();
    assert_eq!(quiet.pose(0.15), held(100));
}

fn load_err(name: &str) -> String {
    SampledMotion::load_csv(&data(name)).unwrap_err().to_string()
}

#[test]
fn bad_csv_files_are_errors_naming_the_line() {
    let e = load_err("bad_header.csv");
    assert!(e.contains("bad_header.csv line 1") && e.contains("t,x,y,z,roll,pitch,yaw"), "{e}");
    let e = load_err("bad_columns.csv");
    assert!(
        e.contains("bad_columns.csv line 3") && e.contains("7 comma-separated") && e.contains("got 6"),
        "{e}"
    );
    let e = load_err("bad_number.csv");
    assert!(
        e.contains("bad_number.csv line 5 (y)") && e.contains("'zero'") && e.contains("finite number"),
        "{e}"
    );
    let e = load_err("non_increasing.csv");
    assert!(
        e.contains("non_increasing.csv line 4 (t)") && e.contains("increasing") && e.contains("line 3"),
        "{e}"
    );
    let e = load_err("empty.csv");
    assert!(
        e.contains("empty.csv") && e.contains("no header") && e.contains("t,x,y,z,roll,pitch,yaw"),
        "{e}"
    );
    let e = load_err("header_only.csv");
    assert!(e.contains("header_only.csv") && e.contains("at least one sample"), "{e}");
    // a missing file: the path tried, and the reason once, also when the chain is printed
    let missing = data("missing.csv").display().to_string();
    let e = SampledMotion::load_csv(&data("missing.csv")).unwrap_err();
    let spec = MotionSpec::Samples { file: data("missing.csv"), rate_hz: None, noise: 0.0, seed: 0 };
    let within = spec.build().unwrap_err().within("obstacles[0].motion");
    for shown in
        [e.to_string(), format!("{:#}", anyhow::Error::from(e)), format!("{:#}", anyhow::Error::from(within))]
    {
        assert_eq!(shown.matches(&missing).count(), 1, "{shown}");
        assert_eq!(shown.matches("os error").count(), 1, "{shown}");
    }
    // in memory
    let e = SampledMotion::parse_csv("t,x,y,z,roll,pitch,yaw\n0,0,0,0,0,0,nan\n", "<camera>")
        .unwrap_err()
        .to_string();
    assert!(e.contains("<camera> line 2 (yaw)"), "{e}");
    assert!(SampledMotion::new(vec![], vec![]).is_err());
    let p = PoseParams::default();
    let e = SampledMotion::new(vec![0.0, 0.0], vec![p, p]).unwrap_err().to_string();
    assert!(e.contains("samples.times[1]"), "{e}");
    let m = SampledMotion::new(vec![0.0], vec![p]).unwrap();
    for bad in [0.0, -30.0, f64::NAN, f64::INFINITY] {
        assert!(m.clone().with_rate(bad).unwrap_err().to_string().contains("rate_hz"));
    }
    for bad in [-0.001, f64::NAN] {
        assert!(m.clone().with_noise(bad, 1).unwrap_err().to_string().contains("noise"));
    }
}

#[test]
fn motion_spec_reads_the_csv() {
    let text =
        format!("kind = \"samples\"\nfile = {:?}\nrate_hz = 30\nnoise = 0.002\nseed = 1", data("ball.csv"));
    let spec: MotionSpec = toml::from_str(&text).unwrap();
    let want = SampledMotion::load_csv(&data("ball.csv"))
        .unwrap()
        .with_rate(30.0)
        .unwrap()
        .with_noise(0.002, 1)
        .unwrap();
    let built = spec.build().unwrap();
    for k in 0..700 {
        let t = k as f64 * 1e-3;
        assert_eq!(built.pose(t), want.pose(t));
    }
    // defaults: no rate, no noise
    let spec: MotionSpec =
        toml::from_str(&format!("kind = \"samples\"\nfile = {:?}", data("ball.csv"))).unwrap();
    assert_eq!(spec.build().unwrap().pose(0.26), held(250));
    let e = toml::from_str::<MotionSpec>("kind = \"samples\"\nfile = \"b.csv\"\nrate = 30")
        .unwrap_err()
        .to_string();
    assert!(e.contains("rate") && e.contains("rate_hz"), "{e}");
    let spec: MotionSpec =
        toml::from_str(&format!("kind = \"samples\"\nfile = {:?}\nrate_hz = 0", data("ball.csv"))).unwrap();
    assert!(spec.build().unwrap_err().to_string().contains("rate_hz"));
    // relative files resolve against a folder; absolute ones stay
    let mut spec: MotionSpec = toml::from_str("kind = \"samples\"\nfile = \"ball.csv\"").unwrap();
    spec.resolve_files(&data(""));
    assert_eq!(spec.build().unwrap().pose(0.26), held(250));
    spec.resolve_files(Path::new("/elsewhere"));
    assert!(matches!(&spec, MotionSpec::Samples { file, .. } if *file == data("ball.csv")));
}

#[test]
fn scenario_csv_is_relative_to_the_scenario_folder() {
    let file = ScenarioFile::load(&data("sensed_ball.toml")).unwrap();
    let scenario = file.resolve(None).unwrap();
    let built = scenario.build().unwrap();
    let motion = &built.scene.obstacles()[0].motion;
    let want = SampledMotion::load_csv(&data("ball.csv"))
        .unwrap()
        .with_rate(30.0)
        .unwrap()
        .with_noise(0.002, 1)
        .unwrap();
    for k in 0..700 {
        let t = k as f64 * 1e-3;
        assert_eq!(motion.pose(t), want.pose(t));
    }
    let out = elude::runs::suite::run(&scenario).unwrap();
    let s = &out.summary;
    eprintln!(
        "sensed_ball: clearance_min {:?}, iterations max {}, ee_error_max {:.3e} m",
        s.clearance_min, s.iterations_max, s.ee_error_max
    );
    assert!(s.converged_all && s.ee_error_max <= 1e-6, "{s:?}");
    assert!(s.clearance_min.unwrap() > 0.0, "{s:?}");

    // a missing CSV: the scenario error names the path tried (in the scenario's folder), the reason once
    let text = std::fs::read_to_string(data("sensed_ball.toml")).unwrap().replace("ball.csv\"", "lost.csv\"");
    let f = ScenarioFile::parse(&text, "sensed_ball", Some(&data(""))).unwrap();
    let e = f.resolve(None).unwrap().build().unwrap_err();
    let tried = data("lost.csv").display().to_string();
    for shown in [e.to_string(), format!("{:#}", anyhow::Error::from(e))] {
        assert_eq!(shown.matches(&tried).count(), 1, "{shown}");
        assert_eq!(shown.matches("os error").count(), 1, "{shown}");
        assert!(shown.contains("obstacles[0] (ball).motion"), "{shown}");
    }
    // without a folder (built-in scenarios) a relative file is relative to the current directory,
    // which for tests is the package root
    let text = text.replace("lost.csv\"", "tests/data/samples/ball.csv\"");
    let f = ScenarioFile::parse(&text, "sensed_ball", None).unwrap();
    let built = f.resolve(None).unwrap().build().unwrap();
    assert_eq!(built.scene.obstacles()[0].motion.pose(0.2).rotation, held(100).rotation);
}

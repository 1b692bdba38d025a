//! Prints the README's performance table from the last `cargo bench` run: the median of every
//! criterion benchmark (from `target/criterion/**/new/estimates.json`), the elude/k ratios, and the
//! fitted scaling exponents (log-log least squares).
//!
//! ```text
//! cargo bench --bench tracking --bench micro -- --warm-up-time 1 --measurement-time 3
//! cargo run --release --example perf_table            # or: ... -- path/to/criterion
//! ```

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// `(median, lower, upper)` of the 95% confidence interval of the median [ns].
type Est = (f64, f64, f64);

fn collect(dir: &Path, out: &mut BTreeMap<String, Est>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for e in entries.flatten() {
        let p = e.path();
        if !p.is_dir() {
            continue;
        }
        let (est, bench) = (p.join("new/estimates.json"), p.join("new/benchmark.json"));
        if est.is_file() && bench.is_file() {
            let read = |f: &Path| -> Option<serde_json::Value> {
                serde_json::from_str(&std::fs::read_to_string(f).ok()?).ok()
            };
            if let (Some(est), Some(bench)) = (read(&est), read(&bench)) {
                let id = bench["full_id"].as_str().unwrap_or_default().to_string();
                let m = &est["median"];
                let ci = &m["confidence_interval"];
                if let (Some(v), Some(lo), Some(hi)) =
                    (m["point_estimate"].as_f64(), ci["lower_bound"].as_f64(), ci["upper_bound"].as_f64())
                {
                    out.insert(id, (v, lo, hi));
                }
            }
        }
        collect(&p, out);
    }
}

/// Slope of the least-squares line through `(ln x, ln y)`.
fn loglog_slope(points: &[(f64, f64)]) -> f64 {
    let pts: Vec<(f64, f64)> = points.iter().map(|&(x, y)| (x.ln(), y.ln())).collect();
    linear_fit(&pts).0
}

/// `(slope, intercept)` of the least-squares line.
fn linear_fit(pts: &[(f64, f64)]) -> (f64, f64) {
    let n = pts.len() as f64;
    let (sx, sy) = pts.iter().fold((0.0, 0.0), |(a, b), &(x, y)| (a + x, b + y));
    let (mx, my) = (sx / n, sy / n);
    let sxy: f64 = pts.iter().map(|&(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = pts.iter().map(|&(x, _)| (x - mx) * (x - mx)).sum();
    let slope = sxy / sxx;
    (slope, my - slope * mx)
}

fn us(ns: f64) -> String {
    let u = ns / 1000.0;
    if u >= 100.0 {
        format!("{u:.0}")
    } else if u >= 10.0 {
        format!("{u:.1}")
    } else {
        format!("{u:.2}")
    }
}

fn main() {
    let dir = std::env::args().nth(1).map(PathBuf::from).unwrap_or_else(|| {
        let target = std::env::var_os("CARGO_TARGET_DIR")
            .map(PathBuf::from)
            .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target"));
        target.join("criterion")
    });
    let mut est = BTreeMap::new();
    collect(&dir, &mut est);
    if est.is_empty() {
        eprintln!("no criterion results under {}; run `cargo bench` first", dir.display());
        std::process::exit(1);
    }
    println!("| benchmark | median (µs) | 95% CI of the median (µs) |");
    println!("|---|---:|---:|");
    for (id, (m, lo, hi)) in &est {
        println!("| `{id}` | {} | {} – {} |", us(*m), us(*lo), us(*hi));
    }
    let get = |id: &str| est.get(id).map(|e| e.0);
    println!();
    println!("| ratio (same run) | value | target |");
    println!("|---|---:|---:|");
    for (num, den, target) in [
        ("4r/s61_euclid_limited/newton", "k/4r_circle", "≤ 0.25"),
        ("4r/s61_euclid_limited/newton_predict", "k/4r_circle", "≤ 0.25"),
        ("4r/s61_euclid_limited/newton_reuse", "k/4r_circle", "≤ 0.25"),
        ("4r/s61_euclid_limited/newton_fast", "k/4r_circle", "≤ 0.25"),
        ("4r/s63_cyclic_free/newton", "k/4r_circle", ""),
        ("4r/s63_cyclic_free/newton_predict", "k/4r_circle", ""),
        ("4r/s63_cyclic_free/newton_reuse", "k/4r_circle", ""),
        ("4r/s63_cyclic_free/newton_fast", "k/4r_circle", ""),
        ("arm6d/panda/0", "k/panda_6d", ""),
        ("arm6d/panda/10", "k/panda_6d", "≤ 1.5"),
        ("arm6d/panda/0_predict", "k/panda_6d", ""),
        ("arm6d/panda/10_predict", "k/panda_6d", "≤ 1.5"),
        ("arm6d/panda/0_reuse", "k/panda_6d", ""),
        ("arm6d/panda/10_reuse", "k/panda_6d", "≤ 1.5"),
        ("arm6d/panda/0_fast", "k/panda_6d", ""),
        ("arm6d/panda/10_fast", "k/panda_6d", "≤ 1.5"),
        ("arm6d/panda/10_internal", "k/panda_6d", "≤ 1.5"),
        ("arm6d/panda/10_internal_predict", "k/panda_6d", "≤ 1.5"),
        ("arm6d/panda/10_internal_fast", "k/panda_6d", "≤ 1.5"),
        ("arm6d/arm7/10_internal", "k/arm7_6d", ""),
        ("arm6d/arm7/10_internal_predict", "k/arm7_6d", ""),
        ("arm6d/arm7/10_internal_fast", "k/arm7_6d", ""),
        ("arm6d/arm7/0", "k/arm7_6d", ""),
        ("arm6d/arm7/10", "k/arm7_6d", ""),
        ("arm6d/arm7/0_predict", "k/arm7_6d", ""),
        ("arm6d/arm7/10_predict", "k/arm7_6d", ""),
        ("arm6d/arm7/0_reuse", "k/arm7_6d", ""),
        ("arm6d/arm7/10_reuse", "k/arm7_6d", ""),
        ("arm6d/arm7/0_fast", "k/arm7_6d", ""),
        ("arm6d/arm7/10_fast", "k/arm7_6d", ""),
    ] {
        if let (Some(a), Some(b)) = (get(num), get(den)) {
            println!("| `{num}` / `{den}` | {:.3} | {target} |", a / b);
        }
    }
    println!();
    let joints: Vec<(f64, f64)> = [4, 8, 16, 32]
        .iter()
        .filter_map(|&n| get(&format!("planar_nr/{n}")).map(|m| (n as f64, m)))
        .collect();
    if joints.len() >= 2 {
        println!(
            "- cost vs joints (planar n-R, n = {}): fitted exponent {:.2} (log-log least squares)",
            joints.iter().map(|p| p.0.to_string()).collect::<Vec<_>>().join(", "),
            loglog_slope(&joints)
        );
    }
    for arm in ["arm7", "panda"] {
        let obs: Vec<(f64, f64)> = [1, 10, 100]
            .iter()
            .filter_map(|&k| get(&format!("arm6d/{arm}/{k}")).map(|m| (k as f64, m)))
            .collect();
        if obs.len() >= 2 {
            let (slope, intercept) = linear_fit(&obs);
            println!(
                "- cost vs obstacles ({arm}, 1, 10, 100 obstacles): fitted exponent {:.2} (log-log); linear fit {} µs + {} µs per obstacle",
                loglog_slope(&obs),
                us(intercept),
                us(slope)
            );
        }
    }
}

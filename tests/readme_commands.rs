//! The README's commands, as written: every line of its ```` ```sh ```` blocks runs (from a scratch
//! folder that sees the repository's `scenarios/` and `robots/`) and must succeed. `elude ARGS` and
//! `cargo run --release [-- ARGS]` run this build's `elude` binary (a nested cargo would wait for the
//! build lock this test run holds); `cargo test …` is the command running this test and is skipped.
//! `.ci/run` also runs `cargo run --release` itself.

use std::path::{Path, PathBuf};
use std::process::Command;

const README: &str = include_str!("../README.md");

/// The lines of the README's `sh` blocks, without comments.
fn sh_lines() -> Vec<String> {
    let mut out = vec![];
    let mut inside = false;
    for line in README.lines() {
        let t = line.trim();
        if let Some(info) = t.strip_prefix("```") {
            inside = !inside && info.trim() == "sh";
            continue;
        }
        if inside {
            let command = t.split(" #").next().unwrap_or("").trim();
            if !command.is_empty() && !command.starts_with('#') {
                out.push(command.to_string());
            }
        }
    }
    out
}

/// Words of a command line, with double quotes grouping words.
fn words(line: &str) -> Vec<String> {
    let mut out = vec![];
    let mut word = String::new();
    let mut quoted = false;
    let mut any = false;
    for c in line.chars() {
        match c {
            '"' => {
                quoted = !quoted;
                any = true;
            }
            c if c.is_whitespace() && !quoted => {
                if any || !word.is_empty() {
                    out.push(std::mem::take(&mut word));
                }
                any = false;
            }
            c => word.push(c),
        }
    }
    if any || !word.is_empty() {
        out.push(word);
    }
    out
}

/// The arguments of the `elude` binary a README line runs, or `None` for `cargo test`.
fn elude_args(line: &str) -> Option<Vec<String>> {
    let w = words(line);
    match w.iter().map(String::as_str).collect::<Vec<_>>().as_slice() {
        ["elude", ..] => Some(w[1..].to_vec()),
        ["cargo", "run", "--release"] => Some(vec![]),
        ["cargo", "run", "--release", "--", ..] => Some(w[4..].to_vec()),
        ["cargo", "test", ..] => None,
        ["cargo", "install", ..] => None,
        // The Python package's commands: run by python/run_tests.sh (in .ci/run).
        ["pip", ..]
        | ["python", ..]
        | ["python3", ..]
        | ["pytest", ..]
        | ["bash", "python/run_tests.sh", ..] => None,
        _ => panic!("README: `{line}` is not a command this test knows how to run"),
    }
}

/// A fresh folder `name` with links to the repository's `scenarios/` and `robots/`.
fn scratch(name: &str) -> PathBuf {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("readme_commands").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    for sub in ["scenarios", "robots"] {
        #[cfg(unix)]
        std::os::unix::fs::symlink(repo.join(sub), dir.join(sub)).unwrap();
        #[cfg(not(unix))]
        panic!("this test links {sub}/ into a scratch folder: unix only");
    }
    dir
}

#[test]
fn every_sh_command_of_the_readme_runs() {
    let lines = sh_lines();
    assert!(lines.iter().any(|l| l == "cargo run --release"), "the quick start's main job: {lines:?}");
    assert!(
        lines.iter().any(|l| l.starts_with("cargo test --release")),
        "the quick start's tests: {lines:?}"
    );
    let dir = scratch("all");
    let mut ran = 0;
    for line in &lines {
        let Some(args) = elude_args(line) else {
            eprintln!("not run here: {line}");
            continue;
        };
        let out = Command::new(env!("CARGO_BIN_EXE_elude")).args(&args).current_dir(&dir).output().unwrap();
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success(),
            "README command `{line}` failed:\n{stdout}\n{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(!stdout.trim().is_empty(), "`{line}` printed nothing");
        ran += 1;
    }
    assert!(ran >= 5, "{ran} commands ran");
    // The main job wrote every run's outputs, the 3-D view included, and ended with verdicts.
    let runs: Vec<PathBuf> = std::fs::read_dir(dir.join("elude-out"))
        .unwrap()
        .flatten()
        .flat_map(|scenario| std::fs::read_dir(scenario.path()).into_iter().flatten().flatten())
        .map(|variant| variant.path())
        .filter(|p| p.join("summary.json").exists())
        .collect();
    assert!(runs.len() >= 30, "{} run folders", runs.len());
    for r in &runs {
        for f in ["summary.json", "trajectory.csv", "view.html", "joints.svg", "joint_velocities.svg"] {
            assert!(r.join(f).exists(), "{} has no {f}", r.display());
        }
    }
}

#[test]
fn the_main_job_ends_with_verdicts_and_the_output_folder() {
    let dir = scratch("main");
    let out = Command::new(env!("CARGO_BIN_EXE_elude"))
        .args(["suite", "--only", "s61_euclid_limited,s3d_jump_reach"])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(out.status.success());
    let stdout = String::from_utf8_lossy(&out.stdout);
    let tail: Vec<&str> = stdout.lines().rev().take(6).collect();
    assert!(tail[0].contains("elude-out/<scenario>/<variant>/"), "{stdout}");
    let verdicts = stdout.split("verdicts:").nth(1).expect("a verdicts section");
    let limited = verdicts.lines().find(|l| l.trim_start().starts_with("s61_euclid_limited:")).unwrap();
    assert!(
        limited.contains("collision-free") && limited.contains("without avoidance it collides"),
        "{limited}"
    );
    // s3d_jump_reach's unlimited variant breaks the limits and its limited one lags: both are said.
    let jump = verdicts.lines().find(|l| l.trim_start().starts_with("s3d_jump_reach:")).unwrap();
    assert!(jump.contains("paper breaks the joint limits") && jump.contains("lagged"), "{jump}");
    assert!(!jump.contains("all joints within limits"), "{jump}");
    // No progress bar without a terminal.
    assert!(
        !String::from_utf8_lossy(&out.stderr).contains("runs,"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The README's scenario example (its `toml` block with `dt`) is a valid scenario that runs, and each
/// of its variants does what the verdict then says: clear with avoidance, colliding without.
#[test]
fn the_readme_scenario_example_runs() {
    let mut blocks = vec![];
    let mut current: Option<String> = None;
    for line in README.lines() {
        match (&mut current, line.trim().strip_prefix("```")) {
            (None, Some("toml")) => current = Some(String::new()),
            (Some(_), Some(_)) => blocks.push(current.take().unwrap()),
            (Some(text), None) => {
                text.push_str(line);
                text.push('\n');
            }
            _ => {}
        }
    }
    let example = blocks.iter().find(|b| b.contains("\ndt = ")).expect("a full scenario example");
    let file = elude::ScenarioFile::parse(example, "example", None).unwrap();
    assert_eq!(file.main_variants(), ["avoid", "no_avoid"]);
    let run = |v: &str| elude::runs::suite::run(&file.resolve(Some(v)).unwrap()).unwrap().summary;
    let (avoid, free) = (run("avoid"), run("no_avoid"));
    assert!(avoid.converged_all && avoid.clearance_min.unwrap() > 0.0, "{avoid:?}");
    assert!(free.clearance_min.unwrap() < 0.0, "{free:?}");
}

//! Scenario files: variants override fields, invalid files get errors that name the field and the
//! valid choices.

use elude::runs::scenario::ScenarioFile;
use elude::runs::suite;

const BASE: &str = r#"
name = "t"
dt = 0.001
q0 = [0.0, 0.3, 0.8682793757156588, 1.6465052572677625]
[robot]
builtin = "planar_4r"
[task]
kind = "planar"
[path]
kind = "fixed"
point = [0.7, 0.7683098861837907]
duration = 0.01
[[objective]]
kind = "min_displacement"
[variants.fast]
solver = { eps_lim = 1e-3, rule = "inversion_free" }
"#;

fn err_of(text: &str) -> String {
    match ScenarioFile::parse(text, "t", None).and_then(|f| f.resolve(None)).and_then(|s| s.build()) {
        Ok(_) => panic!("expected an error"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn variants_override_nested_fields() {
    let f = ScenarioFile::parse(BASE, "t", None).unwrap();
    assert_eq!(f.variant_names(), vec!["fast"]);
    let s = f.resolve(Some("fast")).unwrap();
    assert_eq!(s.spec.solver.eps_lim, 1e-3);
    assert_eq!(s.spec.solver.n_max, 50);
    let e = f.resolve(Some("slow")).unwrap_err().to_string();
    assert!(e.contains("slow") && e.contains("fast"), "{e}");
}

#[test]
fn misspelt_field_names_the_field_and_the_valid_ones() {
    let e = err_of(&BASE.replace("[task]\nkind", "[task]\nknid"));
    assert!(e.contains("knid") && e.contains("kind"), "{e}");
    let e = err_of(&BASE.replace("duration = 0.01", "duratoin = 0.01"));
    assert!(e.contains("duratoin") && e.contains("duration"), "{e}");
    let e = err_of(&BASE.replace("kind = \"planar\"", "kind = \"planer\""));
    assert!(e.contains("planer") && e.contains("planar") && e.contains("pose"), "{e}");
    let e = err_of(&BASE.replace("kind = \"fixed\"", "kind = \"spiral\""));
    assert!(e.contains("spiral") && e.contains("circle"), "{e}");
}

#[test]
fn inconsistent_values_are_errors() {
    let e = err_of(&BASE.replace("q0 = [0.0, 0.3,", "q0 = [0.3,"));
    assert!(e.contains("q0") && e.contains('4'), "{e}");
    let e = err_of(&BASE.replace("builtin = \"planar_4r\"", "builtin = \"planar_four\""));
    assert!(e.contains("planar_four") && e.contains("planar_4r"), "{e}");
    let e = err_of(&BASE.replace("dt = 0.001", "dt = -1.0"));
    assert!(e.contains("dt"), "{e}");
    let e = err_of(&BASE.replace("duration = 0.01", "duration = nan"));
    assert!(e.contains("duration"), "{e}");
}

#[test]
fn every_builtin_scenario_and_variant_resolves_and_builds() {
    for f in suite::builtins().unwrap() {
        assert!(!f.variant_names().is_empty(), "{}", f.name);
        if let Some(missing) = f.missing_robot() {
            eprintln!("skipping the build of {}: {} not found", f.name, missing.display());
            continue;
        }
        for v in f.variant_names() {
            f.resolve(Some(v)).unwrap().build().unwrap();
        }
    }
}

/// `main` lists the variants `elude suite` runs, in its order; without it every variant is main; a
/// name that is no variant, or a value that is no list, is an error naming the valid variants.
#[test]
fn main_variants_are_checked_and_kept_in_order() {
    let with_main =
        |main: &str| format!("main = {main}\n{BASE}\n[variants.slow]\nsolver = {{ n_max = 80 }}\n");
    let f = ScenarioFile::parse(&with_main(r#"["slow", "fast"]"#), "t", None).unwrap();
    assert_eq!(f.main_variants(), ["slow", "fast"]);
    assert_eq!(f.variant_names(), ["fast", "slow"]);
    let f = ScenarioFile::parse(BASE, "t", None).unwrap();
    assert_eq!(f.main_variants(), f.variant_names());
    let e = ScenarioFile::parse(&with_main(r#"["fast", "quick"]"#), "t", None).unwrap_err().to_string();
    assert!(e.contains("\"quick\"") && e.contains("valid: fast, slow"), "{e}");
    let e = ScenarioFile::parse(&with_main(r#""fast""#), "t", None).unwrap_err().to_string();
    assert!(e.contains("expected a list of variant names"), "{e}");
    // Every built-in scenario's main variants are among its variants and include `avoid` when it has one.
    for f in suite::builtins().unwrap() {
        let main = f.main_variants();
        assert!(!main.is_empty(), "{}", f.name);
        if f.variant_names().contains(&"avoid") {
            assert!(main.contains(&"avoid"), "{}: {main:?}", f.name);
        }
    }
}

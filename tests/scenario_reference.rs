//! `docs/scenarios.md` against the scenario parser: every key and every `kind` the serde structures
//! accept appears in its section of the page, and every key the page lists is accepted.
//!
//! The accepted keys are read from the parser itself: a probe key (or `kind`) that does not exist is
//! put at each place of a valid document, and the parser's error lists the valid names (the structures
//! deny unknown fields). A key added to a structure without documentation makes this test fail.

use elude::ScenarioFile;
use toml::{Table, Value};

const DOC: &str = include_str!("../docs/scenarios.md");
const PROBE: &str = "__probe__";

/// A valid document to put probes into: arm7, a position task, one obstacle with one constraint.
fn base() -> Table {
    r#"
dt = 0.01
q0 = [0.0, 0.6, 0.0, -1.4, 0.0, 0.9, 0.0]
[robot]
builtin = "arm7"
[task]
kind = "position"
[path]
kind = "fixed"
point = [0.6, 0.0, 0.42]
duration = 0.02
[[obstacles]]
shape = { kind = "sphere", r = 0.05 }
pose = { xyz = [0.3, 0.3, 0.8] }
[[obstacles.constraints]]
kind = "euclidean"
weight = 0.01
penalty = { kind = "limited_internal", h0 = -0.2 }
"#
    .parse()
    .unwrap()
}

/// The names the parser lists after rejecting the probe in `doc`.
fn listed(doc: Table) -> Vec<String> {
    listed_or_accepted(doc).unwrap_or_else(|text| panic!("the probe was accepted:\n{text}"))
}

/// [`listed`], or the document's text when the parser accepts the probe (serde ignores unknown keys
/// of a unit variant such as `penalty = { kind = "external" }`).
fn listed_or_accepted(doc: Table) -> Result<Vec<String>, String> {
    let text = toml::to_string(&doc).unwrap();
    let message = match ScenarioFile::parse(&text, "probe", None).and_then(|f| f.resolve(None)) {
        Ok(_) => return Err(text),
        Err(e) => e.to_string(),
    };
    let at = message
        .find(&format!("unknown field `{PROBE}`"))
        .or_else(|| message.find(&format!("unknown variant `{PROBE}`")))
        .unwrap_or_else(|| panic!("no unknown-name error for the probe: {message}\n{text}"));
    let quoted = format!("`{PROBE}`");
    let rest = &message[at + message[at..].find(&quoted).unwrap() + quoted.len()..];
    let rest = rest.lines().next().unwrap_or("");
    if rest.contains("there are no fields") {
        return Ok(vec![]);
    }
    let names: Vec<String> = rest.split('`').skip(1).step_by(2).map(String::from).collect();
    assert!(!names.is_empty(), "no names listed: {message}");
    Ok(names)
}

/// The lines of the section that starts with the heading `heading` (a whole line), up to the next
/// heading of any level.
fn section(heading: &str) -> Vec<&'static str> {
    let mut lines = DOC.lines();
    lines
        .by_ref()
        .find(|l| l.trim() == heading)
        .unwrap_or_else(|| panic!("no heading `{heading}` in docs/scenarios.md"));
    lines.take_while(|l| !l.starts_with('#')).collect()
}

/// The backticked names in the first column of the section's table rows.
fn first_column(lines: &[&str]) -> Vec<String> {
    lines
        .iter()
        .filter(|l| l.starts_with("| `"))
        .filter_map(|l| l.split('`').nth(1).map(String::from))
        .collect()
}

/// The rows of a kind table for `kind`: its own row and the continuation rows (`| |`).
fn kind_rows(lines: &[&str], kind: &str) -> String {
    let start = lines
        .iter()
        .position(|l| l.starts_with(&format!("| `{kind}` |")))
        .unwrap_or_else(|| panic!("no row for kind `{kind}`"));
    let mut rows = vec![lines[start]];
    rows.extend(lines[start + 1..].iter().take_while(|l| l.starts_with("| |")));
    rows.join("\n")
}

fn probe_table(path: &str) -> Vec<String> {
    let mut t = Table::new();
    t.insert(PROBE.into(), Value::Integer(1));
    listed(set(path, Value::Table(t)))
}

fn probe_kind(path: &str, extra: &[(&str, Value)]) -> Vec<String> {
    let mut t = Table::new();
    t.insert("kind".into(), Value::String(PROBE.into()));
    for (k, v) in extra {
        t.insert(k.to_string(), v.clone());
    }
    listed(set(path, Value::Table(t)))
}

fn probe_variant_fields(path: &str, kind: &str) -> Vec<String> {
    let mut t = Table::new();
    t.insert("kind".into(), Value::String(kind.into()));
    t.insert(PROBE.into(), Value::Integer(1));
    listed(set(path, Value::Table(t)))
}

/// `base()` with `value` at the dotted `path` (numbers index arrays; missing tables are created).
fn set(path: &str, value: Value) -> Table {
    fn go(here: &mut Value, keys: &[&str], value: Value) {
        match here {
            Value::Table(t) if keys.len() == 1 => {
                t.insert(keys[0].to_string(), value);
            }
            Value::Table(t) => go(
                t.entry(keys[0].to_string()).or_insert_with(|| Value::Table(Table::new())),
                &keys[1..],
                value,
            ),
            Value::Array(a) => {
                let i: usize = keys[0].parse().unwrap();
                if keys.len() == 1 {
                    a[i] = value;
                } else {
                    go(&mut a[i], &keys[1..], value);
                }
            }
            other => panic!("{other} is not a table or an array"),
        }
    }
    let mut root = Value::Table(base());
    go(&mut root, &path.split('.').collect::<Vec<_>>(), value);
    match root {
        Value::Table(t) => t,
        _ => unreachable!(),
    }
}

fn assert_documented(place: &str, accepted: &[String], documented: &[String]) {
    for k in accepted {
        assert!(
            documented.contains(k),
            "{place}: `{k}` is accepted but not documented (documented: {documented:?})"
        );
    }
    for k in documented {
        assert!(
            accepted.contains(k),
            "{place}: `{k}` is documented but not accepted (accepted: {accepted:?})"
        );
    }
}

/// Every name in `names` appears backticked in `text`.
fn assert_mentioned(place: &str, names: &[String], text: &str) {
    for n in names {
        assert!(text.contains(&format!("`{n}`")), "{place}: `{n}` is not mentioned in:\n{text}");
    }
}

#[test]
fn top_level_and_simple_tables() {
    // The top level also has the file-level keys `main` and `variants`, read before the document.
    let mut top = listed({
        let mut d = base();
        d.insert(PROBE.into(), Value::Integer(1));
        d
    });
    top.extend(["main".to_string(), "variants".to_string()]);
    assert_documented("top level", &top, &first_column(&section("## Top level")));
    for (path, heading) in [
        ("robot", "## `[robot]`"),
        ("task", "## `[task]`"),
        ("solver", "## `[solver]`"),
        ("limits", "## `[limits]`"),
        ("figures", "## `[figures]`"),
        ("start", "## `[start]`"),
        ("self_collision", "## `[self_collision]`"),
        ("obstacles.0", "## `[[obstacles]]`"),
        ("obstacles.0.pose", "### `pose`"),
        ("obstacles.0.constraints.0", "### `obstacles.constraints`"),
    ] {
        assert_documented(path, &probe_table(path), &first_column(&section(heading)));
    }
}

#[test]
fn closed_choices_are_listed_in_their_rows() {
    let row = |heading: &str, key: &str| -> String {
        section(heading).iter().find(|l| l.starts_with(&format!("| `{key}` |"))).unwrap().to_string()
    };
    for (path, heading, key) in [
        ("task.kind", "## `[task]`", "kind"),
        ("robot.geometry", "## `[robot]`", "geometry"),
        ("solver.rule", "## `[solver]`", "rule"),
        ("solver.jacobian", "## `[solver]`", "jacobian"),
        ("solver.warm_start", "## `[solver]`", "warm_start"),
        ("obstacles.0.constraints.0.kind", "### `obstacles.constraints`", "kind"),
        ("obstacles.0.constraints.0.margin_mode", "### `obstacles.constraints`", "margin_mode"),
    ] {
        let names = listed(set(path, Value::String(PROBE.into())));
        assert_mentioned(path, &names, &row(heading, key));
    }
    let profile = listed(set(
        "path",
        Value::Table(
            r#"kind = "poses"
profile = "__probe__"
points = [{ t = 0.0, xyz = [0.6, 0.0, 0.42] }, { t = 1.0, xyz = [0.6, 0.1, 0.42] }]"#
                .parse()
                .unwrap(),
        ),
    ));
    assert_mentioned("path.profile", &profile, &row("### `kind = \"poses\"`", "profile"));
}

#[test]
fn path_and_objective_kinds_have_their_sections() {
    let kinds = probe_kind("path", &[]);
    assert!(kinds.len() >= 5, "{kinds:?}");
    for kind in &kinds {
        let fields = probe_variant_fields("path", kind);
        let lines = section(&format!("### `kind = \"{kind}\"`"));
        // The knot table of `poses` follows its own table.
        let own: Vec<&str> = lines.iter().take_while(|l| !l.starts_with("A knot of")).copied().collect();
        assert_documented(&format!("path kind {kind}"), &fields, &first_column(&own));
    }
    // A knot of a `poses` path.
    let mut knot = Table::new();
    knot.insert(PROBE.into(), Value::Integer(1));
    let mut path = Table::new();
    path.insert("kind".into(), Value::String("poses".into()));
    path.insert("points".into(), Value::Array(vec![Value::Table(knot)]));
    let fields = listed(set("path", Value::Table(path)));
    let lines = section("### `kind = \"poses\"`");
    let knots: Vec<&str> = lines.iter().skip_while(|l| !l.starts_with("A knot of")).copied().collect();
    assert_documented("path knot", &fields, &first_column(&knots));
    // Objective terms.
    let objective = |t: Table| Value::Array(vec![Value::Table(t)]);
    let mut probe = Table::new();
    probe.insert("kind".into(), Value::String(PROBE.into()));
    let kinds = listed(set("objective", objective(probe)));
    assert!(kinds.len() >= 3, "{kinds:?}");
    for kind in &kinds {
        let mut t = Table::new();
        t.insert("kind".into(), Value::String(kind.clone()));
        t.insert(PROBE.into(), Value::Integer(1));
        let fields = listed(set("objective", objective(t)));
        assert_documented(
            &format!("objective kind {kind}"),
            &fields,
            &first_column(&section(&format!("### `kind = \"{kind}\"`"))),
        );
    }
}

#[test]
fn obstacle_kinds_are_listed_with_their_keys() {
    for (path, heading, extra) in [
        ("obstacles.0.shape", "### `obstacles.shape`", vec![]),
        ("obstacles.0.exact", "### `obstacles.exact`", vec![]),
        ("obstacles.0.motion", "### `obstacles.motion`", vec![]),
        ("obstacles.0.constraints.0.penalty", "### `obstacles.constraints.penalty`", vec![]),
    ] {
        let lines = section(heading);
        let kinds = probe_kind(path, &extra);
        assert!(!kinds.is_empty());
        // Every accepted kind has a row, and every row names an accepted kind.
        assert_documented(
            path,
            &kinds,
            &first_column(&lines).into_iter().filter(|k| k != "kind").collect::<Vec<_>>(),
        );
        for kind in &kinds {
            let mut t = Table::new();
            t.insert("kind".into(), Value::String(kind.clone()));
            t.insert(PROBE.into(), Value::Integer(1));
            // A kind without keys may accept the probe (see `listed_or_accepted`): no keys then.
            let fields = listed_or_accepted(set(path, Value::Table(t))).unwrap_or_default();
            let rows = kind_rows(&lines, kind);
            assert_mentioned(&format!("{path} kind {kind}"), &fields, &rows);
            if fields.is_empty() {
                assert!(rows.contains("none"), "{path} kind {kind}: keys none, documented as {rows}");
            }
        }
    }
}

#[test]
fn the_minimal_file_of_the_page_runs() {
    let start = DOC.find("```toml\n").unwrap() + 8;
    let end = start + DOC[start..].find("```").unwrap();
    let file = ScenarioFile::parse(&DOC[start..end], "minimal", None).unwrap();
    let out = elude::runs::suite::run(&file.resolve(None).unwrap()).unwrap();
    assert!(out.summary.converged_all && out.summary.ee_error_max < 1e-5, "{:?}", out.summary);
}

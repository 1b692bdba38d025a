//! Malformed URDF documents give a clear `Error::Urdf` that names the element and the valid choices.

use elude::Error;
use elude::model::urdf::load_str;

/// A valid 2R chain `a -> b -> c`; the cases below break one thing at a time.
fn robot(links: &str, joints: &str) -> String {
    format!("<?xml version=\"1.0\"?>\n<robot name=\"r\">\n{links}\n{joints}\n</robot>\n")
}

const LINKS: &str = r#"<link name="a"/><link name="b"/><link name="c"/>"#;

fn joint(name: &str, parent: &str, child: &str) -> String {
    format!(
        r#"<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>
           <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
           <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#
    )
}

fn good() -> String {
    robot(LINKS, &(joint("j1", "a", "b") + &joint("j2", "b", "c")))
}

/// Loads `text` (default root and tip) and returns the error's element and message.
fn fail(text: &str) -> (String, String) {
    fail_with(text, None, None)
}

fn fail_with(text: &str, root: Option<&str>, tip: Option<&str>) -> (String, String) {
    match load_str(text, "test.urdf", root, tip, &[]) {
        Ok(c) => panic!("expected an error, got a chain of {} DOF", c.dof()),
        Err(Error::Urdf { file, element, message }) => {
            assert_eq!(file, "test.urdf");
            (element, message)
        }
        Err(other) => panic!("expected Error::Urdf, got {other}"),
    }
}

#[test]
fn the_baseline_document_loads() {
    let chain = load_str(&good(), "test.urdf", None, None, &[]).expect("valid document");
    assert_eq!(chain.dof(), 2);
    assert_eq!(chain.root_link(), "a");
    assert_eq!(chain.tip_link(), "c");
}

#[test]
fn broken_xml() {
    let text = good().replace("</robot>", "");
    let (element, message) = fail(&text);
    assert_eq!(element, "document");
    assert!(message.contains("not a readable URDF"), "{message}");
    let (_, message) = fail("this is not XML at all");
    assert!(message.contains("not a readable URDF"), "{message}");
    let (_, message) = fail("");
    assert!(message.contains("not a readable URDF"), "{message}");
}

#[test]
fn missing_link() {
    let text =
        robot(r#"<link name="a"/><link name="b"/>"#, &(joint("j1", "a", "b") + &joint("j2", "b", "c")));
    let (element, message) = fail(&text);
    assert_eq!(element, "joint 'j2'");
    assert!(message.contains("child link 'c' not found"), "{message}");
    assert!(message.contains("links: a, b"), "{message}");
    let text = robot(LINKS, &(joint("j1", "x", "b") + &joint("j2", "b", "c")));
    let (_, message) = fail(&text);
    assert!(message.contains("parent link 'x' not found; links: a, b, c"), "{message}");
}

#[test]
fn cycle() {
    // a -> b -> c -> b would give b two parents; a true cycle b -> c -> b with `a` isolated.
    let text = robot(LINKS, &(joint("j1", "b", "c") + &joint("j2", "c", "b")));
    let (element, message) = fail(&text);
    assert_eq!(element, "robot");
    assert!(message.contains("cycle"), "{message}");
    assert!(message.contains('b') && message.contains('c'), "{message}");
    // A joint from a link to itself.
    let text = robot(LINKS, &(joint("j1", "a", "b") + &joint("j2", "c", "c")));
    let (element, message) = fail(&text);
    assert_eq!(element, "joint 'j2'");
    assert!(message.contains("cycle"), "{message}");
}

#[test]
fn two_parents() {
    let text = robot(LINKS, &(joint("j1", "a", "c") + &joint("j2", "b", "c")));
    let (element, message) = fail(&text);
    assert_eq!(element, "link 'c'");
    assert!(message.contains("two parent joints, 'j1' and 'j2'"), "{message}");
}

#[test]
fn two_roots() {
    let links = r#"<link name="a"/><link name="b"/><link name="c"/><link name="d"/>"#;
    let text = robot(links, &(joint("j1", "a", "b") + &joint("j2", "d", "c")));
    let (element, message) = fail(&text);
    assert_eq!(element, "robot");
    assert!(message.contains("several root links"), "{message}");
    assert!(message.contains("a, d"), "{message}");
}

#[test]
fn unknown_tip() {
    let (element, message) = fail_with(&good(), None, Some("x"));
    assert_eq!(element, "robot");
    assert_eq!(message, "tip link 'x' not found; links: a, b, c");
}

#[test]
fn unknown_root() {
    let (_, message) = fail_with(&good(), Some("nope"), None);
    assert_eq!(message, "root link 'nope' not found; links: a, b, c");
}

#[test]
fn tip_not_below_root() {
    let (_, message) = fail_with(&good(), Some("b"), Some("a"));
    assert!(message.contains("tip link 'a' is not below root link 'b'"), "{message}");
    assert!(message.contains("links below 'b': c"), "{message}");
}

#[test]
fn several_leaves_need_a_tip() {
    let links = r#"<link name="a"/><link name="b"/><link name="c"/><link name="d"/>"#;
    let text = robot(links, &(joint("j1", "a", "b") + &joint("j2", "b", "c") + &joint("j3", "b", "d")));
    let (_, message) = fail(&text);
    assert!(message.contains("several leaf links below root 'a': c, d; pass a tip link"), "{message}");
    let chain = load_str(&text, "test.urdf", None, Some("d"), &[]).expect("with a tip");
    assert_eq!(chain.dof(), 2);
    assert_eq!(chain.locked(), &[("j2".to_string(), 0.0)]);
}

#[test]
fn zero_axis() {
    let text = good().replacen(r#"<axis xyz="0 0 1"/>"#, r#"<axis xyz="0 0 0"/>"#, 1);
    let (element, message) = fail(&text);
    assert_eq!(element, "joint 'j1'");
    assert!(message.contains("<axis>") && message.contains("non-zero"), "{message}");
}

#[test]
fn nan_in_an_origin() {
    let text = good().replacen(r#"xyz="0 0 0.1""#, r#"xyz="0 NaN 0.1""#, 1);
    let (element, message) = fail(&text);
    assert_eq!(element, "joint 'j1'");
    assert!(message.contains("<origin>") && message.contains("finite"), "{message}");
    let text = good().replacen(r#"rpy="0 0 0""#, r#"rpy="inf 0 0""#, 1);
    let (_, message) = fail(&text);
    assert!(message.contains("<origin>") && message.contains("finite"), "{message}");
}

#[test]
fn revolute_without_limit() {
    let text =
        good().replacen(r#"<limit lower="-1" upper="1" effort="1" velocity="1"/>"#, "<!-- no limit -->", 1);
    let (element, message) = fail(&text);
    assert_eq!(element, "joint 'j1'");
    assert!(message.contains("revolute joint needs a <limit"), "{message}");
}

#[test]
fn inverted_limit() {
    let text = good().replacen(r#"lower="-1" upper="1""#, r#"lower="1" upper="-1""#, 1);
    let (_, message) = fail(&text);
    assert!(message.contains("lower <= upper"), "{message}");
}

#[test]
fn unknown_locked_joint() {
    let err = load_str(&good(), "test.urdf", None, None, &[("j9".into(), 0.0)]).expect_err("unknown joint");
    let message = err.to_string();
    assert!(message.contains("locked joint 'j9' not found; joints: j1, j2"), "{message}");
}

#[test]
fn no_actuated_joint() {
    let text = good().replace("type=\"revolute\"", "type=\"fixed\"");
    let (_, message) = fail(&text);
    assert!(message.contains("no actuated joint"), "{message}");
}

#[test]
fn duplicate_names() {
    let text = robot(r#"<link name="a"/><link name="a"/>"#, "");
    let (element, message) = fail(&text);
    assert_eq!(element, "link 'a'");
    assert!(message.contains("defined twice"), "{message}");
    let text = robot(LINKS, &(joint("j1", "a", "b") + &joint("j1", "b", "c")));
    let (element, _) = fail(&text);
    assert_eq!(element, "joint 'j1'");
}

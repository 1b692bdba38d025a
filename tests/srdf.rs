//! SRDF `disable_collisions` parsing: the Panda and UR5 files of example-robot-data (when the shared
//! folder is present), and the errors for malformed documents.

use std::path::Path;

use elude::model::srdf::{load_srdf, parse_srdf};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn shared(rel: &str) -> Option<std::path::PathBuf> {
    let p = Path::new(ROOT).join("../shared/robots/example-robot-data/robots").join(rel);
    if p.exists() {
        Some(p)
    } else {
        println!("srdf: SKIPPED {}: not found (the shared folder is absent)", p.display());
        None
    }
}

#[test]
fn panda_srdf_pairs() {
    let Some(path) = shared("panda_description/srdf/panda.srdf") else { return };
    let s = load_srdf(&path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert_eq!(s.pairs.len(), text.matches("<disable_collisions").count());
    assert_eq!(s.pairs.len(), 35);
    assert!(s.disabled("panda_hand", "panda_leftfinger"));
    assert!(s.disabled("panda_leftfinger", "panda_hand"));
    assert_eq!(s.reason("panda_link3", "panda_hand"), Some("Never"));
    assert!(s.pairs.iter().all(|(_, _, r)| ["Adjacent", "Never", "Default"].contains(&r.as_str())));
    // link0 and link7 are far apart along the chain and may collide: not disabled.
    assert!(!s.disabled("panda_link0", "panda_link7"));
    let mut links: Vec<&str> = s.pairs.iter().flat_map(|(a, b, _)| [a.as_str(), b.as_str()]).collect();
    links.sort_unstable();
    links.dedup();
    s.check_links(&links).unwrap();
    // A robot without the hand: the first SRDF link it lacks is named, with the valid names.
    let arm: Vec<&str> =
        links.iter().copied().filter(|l| !l.contains("hand") && !l.contains("finger")).collect();
    let msg = s.check_links(&arm).unwrap_err().to_string();
    let first_missing =
        s.pairs.iter().flat_map(|(a, b, _)| [a.as_str(), b.as_str()]).find(|l| !arm.contains(l)).unwrap();
    assert!(msg.contains(&format!("link '{first_missing}' not found")), "{msg}");
    assert!(msg.contains("panda_link0, "), "{msg}");
    assert!(msg.contains("panda.srdf"), "{msg}");
}

#[test]
fn ur5_srdf_pairs() {
    let Some(path) = shared("ur_description/srdf/ur5.srdf") else { return };
    let s = load_srdf(&path).unwrap();
    assert_eq!(s.pairs.len(), 10);
    assert!(s.disabled("shoulder_link", "base_link"));
    assert!(s.disabled("wrist_3_link", "wrist_2_link"));
    assert!(!s.disabled("base_link", "forearm_link"));
    assert!(s.pairs.iter().all(|(_, _, r)| r.is_empty()), "UR5 gives no reasons");
    let links = [
        "base_link",
        "shoulder_link",
        "upper_arm_link",
        "forearm_link",
        "wrist_1_link",
        "wrist_2_link",
        "wrist_3_link",
    ];
    s.check_links(&links).unwrap();
    let msg = s.check_links(&links[..6]).unwrap_err().to_string();
    assert!(msg.contains("link 'wrist_3_link' not found; valid: base_link, shoulder_link"), "{msg}");
}

fn err(text: &str) -> String {
    parse_srdf(text, "<string>").unwrap_err().to_string()
}

#[test]
fn missing_link_attributes_name_the_element() {
    let m = err(
        "<robot>\n<disable_collisions link1=\"a\" link2=\"b\"/>\n<disable_collisions link1=\"a\"/>\n</robot>",
    );
    assert!(m.contains("disable_collisions #2 (line 3)"), "{m}");
    assert!(m.contains("link2 is missing"), "{m}");
    let m = err("<robot><disable_collisions link2=\"b\" reason=\"Never\"></disable_collisions></robot>");
    assert!(m.contains("disable_collisions #1") && m.contains("link1 is missing"), "{m}");
    let m = err("<robot><disable_collisions link1=\" \" link2=\"b\"/></robot>");
    assert!(m.contains("link1 is empty"), "{m}");
}

#[test]
fn malformed_xml_is_an_error() {
    let m = err("<robot><disable_collisions link1=\"a\" link2=\"b\"/></robt>");
    assert!(m.starts_with("<string>: line 1: malformed XML"), "{m}");
    let m = err("<robot>\n<disable_collisions link1=\"a\" link2=\"b\"/>\n");
    assert!(m.contains("<robot>") && m.contains("not closed"), "{m}");
    let m = err("<robot><disable_collisions link1=\"a link2=\"b\"/></robot>");
    assert!(m.contains("<string>:"), "{m}");
    let m = err("<robot><disable_collisions link1=\"a\" link1=\"b\"/></robot>");
    assert!(m.contains("disable_collisions #1") && m.contains("malformed attribute"), "{m}");
    let m = err("<rbot/>");
    assert!(m.contains("root element must be <robot>"), "{m}");
    let m = err("");
    assert!(m.contains("no root element"), "{m}");
    let m = err("<robot/><robot/>");
    assert!(m.contains("second root"), "{m}");
}

#[test]
fn other_elements_are_skipped() {
    let s = parse_srdf(
        r#"<?xml version="1.0"?><!-- c --><robot name="r">
             <group name="arm"><joint name="j1"/><disable_collisions link1="x" link2="y"/></group>
             <disable_collisions link1="a" link2="b" reason="Adjacent"/>
           </robot>"#,
        "<string>",
    )
    .unwrap();
    assert_eq!(s.pairs, vec![("a".into(), "b".into(), "Adjacent".into())]);
}

#[test]
fn missing_file_is_an_io_error() {
    let m = load_srdf("/nonexistent/x.srdf").unwrap_err().to_string();
    assert!(m.starts_with("cannot read /nonexistent/x.srdf"), "{m}");
}

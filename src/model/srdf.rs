//! SRDF (Semantic Robot Description Format) `disable_collisions` entries: the link pairs whose
//! self-collision is never checked.
//!
//! An SRDF file (MoveIt's companion to a URDF) lists, as children of its `<robot>` root,
//!
//! ```xml
//! <disable_collisions link1="panda_link1" link2="panda_link2" reason="Adjacent"/>
//! ```
//!
//! one element per pair whose collision bodies touch by design (adjacent links, `Adjacent`), can
//! never meet (`Never`), or always overlap (`Default`). Self-collision avoidance skips these pairs.
//! Only `disable_collisions` is read; every other element (`group`, `group_state`, `end_effector`,
//! `virtual_joint`, `passive_joint`, …) is skipped. `reason` is optional (empty when absent).
//!
//! Pairs are unordered: [`Srdf::disabled`] answers for `(a, b)` and `(b, a)` alike. Names are the
//! URDF link names; [`Srdf::check_links`] checks them against a robot.
//!
//! The document is parsed with `quick-xml` (already in the dependency tree through `urdf-rs`);
//! malformed XML, a root other than `<robot>`, and a `disable_collisions` element without a non-empty
//! `link1` or `link2` are errors ([`Error::Urdf`], whose message names the file, the element with its
//! line, and what would be valid).

use std::path::Path;

use quick_xml::events::{BytesStart, Event};

use crate::error::{Error, Result};

/// The `disable_collisions` pairs of an SRDF document.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Srdf {
    /// `(link1, link2, reason)` in document order (`reason` is empty when the attribute is absent).
    pub pairs: Vec<(String, String, String)>,
    /// Where the document came from (a file name, or `<string>`), for error messages.
    pub source: String,
}

impl Srdf {
    /// Whether collisions between links `a` and `b` are disabled (order-insensitive).
    pub fn disabled(&self, a: &str, b: &str) -> bool {
        self.pairs.iter().any(|(l1, l2, _)| (l1 == a && l2 == b) || (l1 == b && l2 == a))
    }

    /// The reason given for the pair `(a, b)` (order-insensitive), if it is disabled.
    pub fn reason(&self, a: &str, b: &str) -> Option<&str> {
        self.pairs
            .iter()
            .find(|(l1, l2, _)| (l1 == a && l2 == b) || (l1 == b && l2 == a))
            .map(|(_, _, r)| r.as_str())
    }

    /// Checks that every link named in the SRDF is one of `links` (the robot's link names).
    ///
    /// The error ([`Error::NotFound`] within the source) names the first SRDF link, in document
    /// order, that the robot lacks, and lists the valid names.
    pub fn check_links(&self, links: &[&str]) -> Result<()> {
        for (i, (l1, l2, _)) in self.pairs.iter().enumerate() {
            for name in [l1, l2] {
                if !links.contains(&name.as_str()) {
                    return Err(Error::NotFound {
                        kind: "link",
                        name: name.clone(),
                        valid: links.join(", "),
                    }
                    .within(format!(
                        "{}: disable_collisions #{} (link1=\"{l1}\" link2=\"{l2}\")",
                        self.source,
                        i + 1
                    )));
                }
            }
        }
        Ok(())
    }
}

/// Reads and parses an SRDF file (see [`parse_srdf`]).
pub fn load_srdf(path: impl AsRef<Path>) -> Result<Srdf> {
    let path = path.as_ref();
    let text =
        std::fs::read_to_string(path).map_err(|error| Error::Io { path: path.to_path_buf(), error })?;
    parse_srdf(&text, &path.display().to_string())
}

/// The 1-based line of byte offset `pos` in `text`.
fn line_of(text: &str, pos: u64) -> usize {
    let pos = usize::try_from(pos).unwrap_or(usize::MAX).min(text.len());
    text.as_bytes()[..pos].iter().filter(|&&b| b == b'\n').count() + 1
}

/// Parses the `disable_collisions` entries of an SRDF document; `source` names it in errors (a file
/// name, or `<string>`).
pub fn parse_srdf(text: &str, source: &str) -> Result<Srdf> {
    let err = |element: String, message: String| Error::Urdf { file: source.to_string(), element, message };
    let mut reader = quick_xml::Reader::from_str(text);
    let mut depth = 0usize;
    let mut root_seen = false;
    let mut open: Vec<String> = Vec::new();
    let mut pairs = Vec::new();
    loop {
        let start = reader.buffer_position();
        let event = reader.read_event().map_err(|e| {
            let line = line_of(text, reader.error_position());
            err(format!("line {line}"), format!("malformed XML: {e}"))
        })?;
        match event {
            Event::Start(ref e) | Event::Empty(ref e) => {
                let empty = matches!(event, Event::Empty(_));
                let name = String::from_utf8_lossy(e.name().as_ref()).into_owned();
                let line = line_of(text, start);
                if depth == 0 {
                    if root_seen {
                        return Err(err(
                            format!("<{name}> (line {line})"),
                            "a second root element; an SRDF document has one <robot> root".into(),
                        ));
                    }
                    if name != "robot" {
                        return Err(err(
                            format!("<{name}> (line {line})"),
                            "root element must be <robot> (an SRDF document)".into(),
                        ));
                    }
                    root_seen = true;
                } else if depth == 1 && name == "disable_collisions" {
                    let index = pairs.len() + 1;
                    let element = format!("disable_collisions #{index} (line {line})");
                    pairs.push(read_pair(e, &element, &err)?);
                }
                if !empty {
                    depth += 1;
                    open.push(name);
                }
            }
            Event::End(_) => {
                depth = depth.saturating_sub(1);
                open.pop();
            }
            Event::Eof => break,
            _ => {}
        }
    }
    if let Some(name) = open.last() {
        return Err(err(
            format!("<{name}>"),
            "malformed XML: element not closed before the end of the document".into(),
        ));
    }
    if !root_seen {
        return Err(err("document".into(), "no root element; an SRDF document has one <robot> root".into()));
    }
    Ok(Srdf { pairs, source: source.to_string() })
}

/// `(link1, link2, reason)` of one `disable_collisions` element.
fn read_pair(
    e: &BytesStart<'_>,
    element: &str,
    err: &impl Fn(String, String) -> Error,
) -> Result<(String, String, String)> {
    let mut link1 = None;
    let mut link2 = None;
    let mut reason = String::new();
    for attr in e.attributes() {
        let attr = attr.map_err(|a| err(element.into(), format!("malformed attribute: {a}")))?;
        let value = attr
            .unescape_value()
            .map_err(|a| err(element.into(), format!("malformed attribute value: {a}")))?
            .trim()
            .to_string();
        match attr.key.as_ref() {
            b"link1" => link1 = Some(value),
            b"link2" => link2 = Some(value),
            b"reason" => reason = value,
            _ => {}
        }
    }
    let need = |v: Option<String>, key: &str| match v {
        Some(v) if !v.is_empty() => Ok(v),
        Some(_) => Err(err(element.into(), format!("attribute {key} is empty; it must name a link"))),
        None => Err(err(
            element.into(),
            format!("attribute {key} is missing; required: link1, link2 (link names), optional: reason"),
        )),
    };
    let l1 = need(link1, "link1")?;
    let l2 = need(link2, "link2")?;
    Ok((l1, l2, reason))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pairs_are_unordered() {
        let s = parse_srdf(
            r#"<robot name="r"><disable_collisions link1="a" link2="b" reason="Adjacent"/></robot>"#,
            "<string>",
        )
        .unwrap();
        assert!(s.disabled("a", "b") && s.disabled("b", "a"));
        assert!(!s.disabled("a", "c"));
        assert_eq!(s.reason("b", "a"), Some("Adjacent"));
    }
}

//! Loading a serial chain from a URDF description.
//!
//! The document is parsed with `urdf-rs`; elude then checks the kinematic tree itself (urdf-rs does
//! not): unique link and joint names, every joint's parent and child link exists, one parent joint per
//! link, no cycle, exactly one root link, finite origins, finite non-zero axes on moving joints, and
//! `<limit>` elements on revolute and prismatic joints. Every failure is an [`Error::Urdf`] that names
//! the file, the element and, where there is a closed set of choices, the valid ones. No input makes the
//! loader panic.
//!
//! # Conventions
//!
//! * Frames: the chain's base frame is the root link's frame; every pose and Jacobian is expressed in
//!   it. Joint origins follow URDF: translation `xyz` then fixed-axis roll-pitch-yaw `rpy`
//!   (see [`crate::model::joint`]).
//! * Units: metres, radians, kilograms, kg·m² (as URDF).
//! * The chain is the path from the root link to the tip link. By default the root is the unique link
//!   without a parent and the tip the unique leaf below the root; with several leaves (grippers,
//!   sensors) the tip must be named.
//! * Joints off the path (fingers, other branches) are dropped; the moving ones are recorded in
//!   [`Chain::locked`] at the value given in `locked`, or 0.
//! * Joints on the path named in `locked` are fixed at that value. Mimic joints on the path are also
//!   locked, at the value given in `locked` or 0 (elude does not couple joints).
//! * Continuous joints keep their `<limit>` (velocity, effort) if any, but their position range is
//!   `[−π, π]` (see [`Joint::range`]).
//! * Link data: [`Link::inertial`] comes from `<inertial>` (absent, or mass and inertia all zero, means
//!   none); [`Link::collision_radius`] from the first `<collision>` whose geometry is a cylinder, a
//!   capsule or a sphere (boxes and meshes are ignored, so a scene with obstacles then needs a default
//!   radius: [`crate::error::Error::LinkRadius`]); the full collision geometry, meshes and boxes included,
//!   is read by [`crate::model::bodies::load_bodies`]. Link data is checked only for links on the chain.

use std::collections::{HashMap, HashSet};
use std::fmt;
use std::path::{Path, PathBuf};

use crate::model::bodies::{Body, Enclosing};

use crate::error::{Error, Result};
use crate::model::chain::Chain;
use crate::model::joint::{Inertial, Joint, JointKind, Limits, Link, Origin};
use crate::scalar::rpy_matrix;

/// Loads the chain from `root` to `tip` from URDF text.
///
/// `source` names the document in error messages (a file name, or `<string>`). `root` defaults to the
/// unique link without a parent, `tip` to the unique leaf below the root. `locked` fixes joints at a
/// value (radians or metres); see the [module documentation](self) for joints off the chain and mimic
/// joints.
pub fn load_str(
    text: &str,
    source: &str,
    root: Option<&str>,
    tip: Option<&str>,
    locked: &[(String, f64)],
) -> Result<Chain> {
    Tree::parse(text, source)?.chain(root, tip, locked)
}

/// Loads the chain from `root` to `tip` from a URDF file (see [`load_str`]); messages name the file.
pub fn load_file(
    path: &Path,
    root: Option<&str>,
    tip: Option<&str>,
    locked: &[(String, f64)],
) -> Result<Chain> {
    let text = read(path)?;
    load_str(&text, &file_label(path), root, tip, locked)
}

/// The names of all the links of URDF text, the whole tree (not only a chain's path), in document
/// order: what an SRDF's names are checked against ([`crate::model::srdf::Srdf::check_links`]).
/// Errors as [`load_str`] for a document that is not a valid tree.
pub fn link_names(text: &str, source: &str) -> Result<Vec<String>> {
    Ok(Tree::parse(text, source)?.robot.links.iter().map(|l| l.name.clone()).collect())
}

/// The link names of a URDF file (see [`link_names`]); messages name the file.
pub fn link_names_file(path: &Path) -> Result<Vec<String>> {
    link_names(&read(path)?, &file_label(path))
}

/// Describes the chain that [`load_str`] would build with no locked joints (collision bodies not
/// read: [`ChainReport::bodies`] is `None`).
pub fn inspect_str(text: &str, source: &str, root: Option<&str>, tip: Option<&str>) -> Result<ChainReport> {
    let chain = load_str(text, source, root, tip, &[])?;
    Ok(ChainReport { source: source.to_string(), chain, bodies: None })
}

/// Describes the chain in a URDF file (see [`inspect_str`]).
pub fn inspect_file(path: &Path, root: Option<&str>, tip: Option<&str>) -> Result<ChainReport> {
    let text = read(path)?;
    inspect_str(&text, &file_label(path), root, tip)
}

/// [`inspect_file`] with the collision bodies and their enclosing sets
/// ([`crate::model::bodies::load_bodies`], meshes looked up in `package_path` and the file's folder).
///
/// With `strict`, a body that cannot be loaded is an error; otherwise the report says why the bodies
/// are missing ([`ChainReport::bodies`] holds `Err(message)`).
pub fn inspect_file_with_bodies(
    path: &Path,
    root: Option<&str>,
    tip: Option<&str>,
    package_path: &[PathBuf],
    strict: bool,
) -> Result<ChainReport> {
    let text = read(path)?;
    let mut report = inspect_str(&text, &file_label(path), root, tip)?;
    let loaded =
        crate::model::bodies::load_bodies(&text, &report.source, &report.chain, package_path, path.parent())
            .and_then(|parts| {
                parts
                    .into_iter()
                    .map(|bodies| {
                        bodies.into_iter().map(|b| b.enclosing().map(|e| (b, e))).collect::<Result<Vec<_>>>()
                    })
                    .collect::<Result<Vec<_>>>()
            });
    report.bodies = Some(match loaded {
        Ok(parts) => Ok(parts),
        Err(e) if !strict => Err(e.to_string()),
        Err(e) => return Err(e),
    });
    Ok(report)
}

/// A loaded chain with the document it came from; its [`Display`](fmt::Display) is the text of
/// `elude inspect`: robot name, root, tip, DOF, every joint on the path, locked joints and links.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainReport {
    /// The document's name (file name or `<string>`).
    pub source: String,
    /// The chain.
    pub chain: Chain,
    /// The collision bodies per part (`[0]` the base, `[k + 1]` actuated joint `k`, as
    /// [`crate::model::bodies::load_bodies`]) with their enclosing sets; `Err` says why they could not be
    /// loaded; `None` when not asked for.
    #[expect(clippy::type_complexity, reason = "parts of bodies with their enclosing sets")]
    pub bodies: Option<std::result::Result<Vec<Vec<(Body, Enclosing)>>, String>>,
}

fn read(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|error| Error::Io { path: path.to_path_buf(), error })
}

fn file_label(path: &Path) -> String {
    path.file_name().map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into_owned())
}

/// A parsed and checked URDF tree.
struct Tree {
    source: String,
    robot: urdf_rs::Robot,
    /// Index of each link by name.
    link_index: HashMap<String, usize>,
    /// For each link, the index of its parent joint.
    parent_joint: Vec<Option<usize>>,
    /// For each link, the indices of its child joints.
    child_joints: Vec<Vec<usize>>,
    /// For each joint, whether it has a `<limit>` element.
    has_limit: Vec<bool>,
    /// The root link.
    root: usize,
}

impl Tree {
    fn err(&self, element: impl Into<String>, message: impl Into<String>) -> Error {
        urdf_error(&self.source, element, message)
    }

    fn parse(text: &str, source: &str) -> Result<Tree> {
        let err = |element: &str, message: String| urdf_error(source, element, message);
        let robot = urdf_rs::read_from_string(text).map_err(|e| {
            err(
                "document",
                format!(
                    "not a readable URDF <robot> document (malformed XML, a missing required element or \
                     attribute, or a value that is not a number): {e}"
                ),
            )
        })?;
        if robot.links.is_empty() {
            return Err(err("robot", "the robot has no <link> element".into()));
        }
        let mut link_index = HashMap::new();
        for (i, l) in robot.links.iter().enumerate() {
            if link_index.insert(l.name.clone(), i).is_some() {
                return Err(err(&format!("link '{}'", l.name), "link name defined twice".into()));
            }
        }
        let mut joint_names = HashSet::new();
        for j in &robot.joints {
            if !joint_names.insert(j.name.as_str()) {
                return Err(err(&format!("joint '{}'", j.name), "joint name defined twice".into()));
            }
        }
        let scan = scan_limits(text);
        let has_limit: Vec<bool> = robot.joints.iter().map(|j| scan.present(j)).collect();
        let link_list = || names(robot.links.iter().map(|l| l.name.as_str()));
        let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
        let mut child_joints: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
        for (ji, j) in robot.joints.iter().enumerate() {
            let element = format!("joint '{}'", j.name);
            let find = |what: &str, name: &str| {
                link_index.get(name).copied().ok_or_else(|| {
                    err(&element, format!("{what} link '{name}' not found; links: {}", link_list()))
                })
            };
            let p = find("parent", &j.parent.link)?;
            let c = find("child", &j.child.link)?;
            if p == c {
                return Err(err(
                    &element,
                    format!("parent and child are the same link '{}' (a cycle)", j.child.link),
                ));
            }
            if let Some(other) = parent_joint[c] {
                return Err(err(
                    &format!("link '{}'", j.child.link),
                    format!(
                        "has two parent joints, '{}' and '{}'; a URDF tree gives each link one parent",
                        robot.joints[other].name, j.name
                    ),
                ));
            }
            parent_joint[c] = Some(ji);
            child_joints[p].push(ji);
            check_joint(j, has_limit[ji]).map_err(|m| err(&element, m))?;
        }
        // Cycles: with one parent per link, a walk up the parents that takes more steps than there
        // are links never reaches a root.
        let n = robot.links.len();
        let up = |l: usize| parent_joint[l].map(|j| link_index[&robot.joints[j].parent.link]);
        for start in 0..n {
            let mut l = start;
            let mut steps = 0;
            while let Some(p) = up(l) {
                l = p;
                steps += 1;
                if steps > n {
                    // `l` is on the cycle: collect it.
                    let mut cycle = vec![robot.links[l].name.as_str()];
                    let mut m = up(l);
                    while let Some(x) = m.filter(|&x| x != l && cycle.len() <= n) {
                        cycle.push(robot.links[x].name.as_str());
                        m = up(x);
                    }
                    return Err(err(
                        "robot",
                        format!("the joints form a cycle through links {}", names(cycle.into_iter())),
                    ));
                }
            }
        }
        let roots: Vec<usize> = (0..n).filter(|&i| parent_joint[i].is_none()).collect();
        let root = match roots.as_slice() {
            [r] => *r,
            [] => return Err(err("robot", "no root link (every link has a parent)".into())),
            _ => {
                return Err(err(
                    "robot",
                    format!(
                        "several root links (links without a parent joint): {}; a URDF tree has exactly \
                         one root",
                        names(roots.iter().map(|&i| robot.links[i].name.as_str()))
                    ),
                ));
            }
        };
        Ok(Tree {
            source: source.to_string(),
            robot,
            link_index,
            parent_joint,
            child_joints,
            has_limit,
            root,
        })
    }

    fn link_name(&self, i: usize) -> &str {
        &self.robot.links[i].name
    }

    fn all_links(&self) -> String {
        names(self.robot.links.iter().map(|l| l.name.as_str()))
    }

    /// The links below `root`, `root` included, in depth-first order.
    fn descendants(&self, root: usize) -> Vec<usize> {
        let mut out = Vec::new();
        let mut stack = vec![root];
        while let Some(l) = stack.pop() {
            out.push(l);
            for &j in self.child_joints[l].iter().rev() {
                stack.push(self.link_index[&self.robot.joints[j].child.link]);
            }
        }
        out
    }

    fn chain(&self, root: Option<&str>, tip: Option<&str>, locked: &[(String, f64)]) -> Result<Chain> {
        let root = match root {
            None => self.root,
            Some(r) => *self.link_index.get(r).ok_or_else(|| {
                self.err("robot", format!("root link '{r}' not found; links: {}", self.all_links()))
            })?,
        };
        let tip = match tip {
            Some(t) => *self.link_index.get(t).ok_or_else(|| {
                self.err("robot", format!("tip link '{t}' not found; links: {}", self.all_links()))
            })?,
            None => {
                let leaves: Vec<usize> = self
                    .descendants(root)
                    .into_iter()
                    .filter(|&l| l != root && self.child_joints[l].is_empty())
                    .collect();
                match leaves.as_slice() {
                    [t] => *t,
                    [] => {
                        return Err(self.err(
                            "robot",
                            format!("root link '{}' has no child link: no chain", self.link_name(root)),
                        ));
                    }
                    _ => {
                        return Err(self.err(
                            "robot",
                            format!(
                                "several leaf links below root '{}': {}; pass a tip link",
                                self.link_name(root),
                                names(leaves.iter().map(|&l| self.link_name(l)))
                            ),
                        ));
                    }
                }
            }
        };
        // The path, walking up from the tip.
        let mut path = Vec::new();
        let mut l = tip;
        while l != root {
            match self.parent_joint[l] {
                Some(j) => {
                    path.push(j);
                    l = self.link_index[&self.robot.joints[j].parent.link];
                }
                None => {
                    let below = self.descendants(root);
                    return Err(self.err(
                        "robot",
                        format!(
                            "tip link '{}' is not below root link '{}'; links below '{}': {}",
                            self.link_name(tip),
                            self.link_name(root),
                            self.link_name(root),
                            names(below.iter().filter(|&&b| b != root).map(|&b| self.link_name(b)))
                        ),
                    ));
                }
            }
        }
        path.reverse();
        if path.is_empty() {
            return Err(self.err(
                "robot",
                format!("root and tip are the same link '{}': no chain", self.link_name(root)),
            ));
        }

        // Locked joints: check the names and values given, then add mimic joints on the path and
        // moving joints off it.
        let mut given: HashMap<&str, f64> = HashMap::new();
        for (name, v) in locked {
            let element = format!("joint '{name}'");
            if !self.robot.joints.iter().any(|j| j.name == *name) {
                return Err(self.err(
                    element,
                    format!(
                        "locked joint '{name}' not found; joints: {}",
                        names(self.robot.joints.iter().map(|j| j.name.as_str()))
                    ),
                ));
            }
            if !v.is_finite() {
                return Err(self.err(element, format!("locked value {v} must be finite")));
            }
            if given.insert(name.as_str(), *v).is_some() {
                return Err(self.err(element, "locked twice"));
            }
        }
        let on_path: HashSet<usize> = path.iter().copied().collect();
        let mut locked_out = Vec::new();
        for (ji, j) in self.robot.joints.iter().enumerate() {
            let moving = matches!(
                j.joint_type,
                urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous | urdf_rs::JointType::Prismatic
            );
            let value = given.get(j.name.as_str()).copied();
            if value.is_some() || (moving && (!on_path.contains(&ji) || j.mimic.is_some())) {
                locked_out.push((j.name.clone(), value.unwrap_or(0.0)));
            }
        }

        let mut joints = Vec::with_capacity(path.len());
        let mut links = vec![self.link(root)?];
        for &ji in &path {
            let j = &self.robot.joints[ji];
            joints.push(self.joint(ji)?);
            links.push(self.link(self.link_index[&j.child.link])?);
        }
        let name = if self.robot.name.is_empty() { self.source.clone() } else { self.robot.name.clone() };
        Chain::new(name, joints, links, locked_out).map_err(|e| match e {
            Error::Chain(m) => self.err("robot", m),
            other => other,
        })
    }

    /// The elude joint of a (checked) URDF joint on the path.
    fn joint(&self, ji: usize) -> Result<Joint> {
        let j = &self.robot.joints[ji];
        let kind = match j.joint_type {
            urdf_rs::JointType::Revolute => JointKind::Revolute,
            urdf_rs::JointType::Continuous => JointKind::Continuous,
            urdf_rs::JointType::Prismatic => JointKind::Prismatic,
            urdf_rs::JointType::Fixed => JointKind::Fixed,
            ref other => {
                return Err(self.err(
                    format!("joint '{}'", j.name),
                    format!(
                        "type {other:?} is not supported on the chain; supported: revolute, continuous, \
                         prismatic, fixed"
                    ),
                ));
            }
        };
        let has_limit = kind != JointKind::Fixed && self.has_limit[ji];
        let limits = has_limit.then(|| Limits {
            lower: j.limit.lower,
            upper: j.limit.upper,
            velocity: finite_or_zero(j.limit.velocity),
            effort: finite_or_zero(j.limit.effort),
        });
        Ok(Joint {
            name: j.name.clone(),
            kind,
            parent: j.parent.link.clone(),
            child: j.child.link.clone(),
            origin: Origin { xyz: j.origin.xyz.0, rpy: j.origin.rpy.0 },
            axis: j.axis.xyz.0,
            limits,
        })
    }

    /// The elude link of URDF link `i`, with its data checked.
    fn link(&self, i: usize) -> Result<Link> {
        let l = &self.robot.links[i];
        let element = format!("link '{}'", l.name);
        let inertial = {
            let u = &l.inertial;
            let t = &u.inertia;
            let values = [u.mass.value, t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz];
            let pose = u.origin.xyz.iter().chain(u.origin.rpy.iter());
            if values.iter().chain(pose).any(|v| !v.is_finite()) {
                return Err(self.err(element, "<inertial>: mass, origin and inertia must be finite"));
            }
            if u.mass.value < 0.0 {
                return Err(self.err(element, format!("<inertial>: mass {} must be >= 0", u.mass.value)));
            }
            if values.iter().all(|&v| v == 0.0) {
                None
            } else {
                Some(Inertial {
                    mass: u.mass.value,
                    com: u.origin.xyz.0,
                    rotation: rpy_matrix(u.origin.rpy.0),
                    inertia: [[t.ixx, t.ixy, t.ixz], [t.ixy, t.iyy, t.iyz], [t.ixz, t.iyz, t.izz]],
                })
            }
        };
        let collision_radius = l.collision.iter().find_map(|c| match c.geometry {
            urdf_rs::Geometry::Cylinder { radius, .. }
            | urdf_rs::Geometry::Capsule { radius, .. }
            | urdf_rs::Geometry::Sphere { radius } => Some(radius),
            _ => None,
        });
        if let Some(r) = collision_radius.filter(|r| !(r.is_finite() && *r >= 0.0)) {
            return Err(self.err(element, format!("<collision> radius {r} must be finite and >= 0")));
        }
        Ok(Link { name: l.name.clone(), inertial, collision_radius })
    }
}

fn finite_or_zero(v: f64) -> f64 {
    if v.is_finite() { v } else { 0.0 }
}

fn urdf_error(source: &str, element: impl Into<String>, message: impl Into<String>) -> Error {
    Error::Urdf { file: source.to_string(), element: element.into(), message: message.into() }
}

/// `a, b, c`.
fn names<'a>(it: impl Iterator<Item = &'a str>) -> String {
    it.collect::<Vec<_>>().join(", ")
}

/// Checks one joint on its own; the message says what is wrong and what would be valid.
fn check_joint(j: &urdf_rs::Joint, has_limit: bool) -> std::result::Result<(), String> {
    let (xyz, rpy) = (j.origin.xyz.0, j.origin.rpy.0);
    if xyz.iter().chain(rpy.iter()).any(|v| !v.is_finite()) {
        return Err(format!("<origin> xyz {xyz:?} rpy {rpy:?}: every value must be a finite number"));
    }
    let kind = match j.joint_type {
        urdf_rs::JointType::Revolute => "revolute",
        urdf_rs::JointType::Prismatic => "prismatic",
        urdf_rs::JointType::Continuous => "continuous",
        _ => return Ok(()),
    };
    let axis = j.axis.xyz.0;
    let norm = axis.iter().map(|a| a * a).sum::<f64>().sqrt();
    if !(norm.is_finite() && norm > 1e-12) {
        return Err(format!("<axis> xyz {axis:?} must be a finite non-zero vector"));
    }
    if kind == "continuous" {
        return Ok(());
    }
    if !has_limit {
        return Err(format!(
            "a {kind} joint needs a <limit lower=\"..\" upper=\"..\" velocity=\"..\"/> element"
        ));
    }
    let (lo, hi) = (j.limit.lower, j.limit.upper);
    if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
        return Err(format!("<limit> lower {lo} upper {hi}: need finite values with lower <= upper"));
    }
    Ok(())
}

/// Which `<joint>` elements of the text have a `<limit>` child. urdf-rs fills an absent `<limit>` with
/// zeros, so presence is read from the text itself.
#[derive(Debug, Default)]
struct LimitScan {
    /// Names of the `<joint>` elements found.
    seen: HashSet<String>,
    /// Names of those with a `<limit>` child.
    limited: HashSet<String>,
}

impl LimitScan {
    /// Whether joint `j` has a `<limit>` element. Elements with the same name (a `<transmission>`'s
    /// `<joint>`) are merged; a joint the scan did not find (unusual markup) counts as limited unless
    /// its limit values are all the defaults.
    fn present(&self, j: &urdf_rs::Joint) -> bool {
        if self.seen.contains(&j.name) {
            self.limited.contains(&j.name)
        } else {
            let l = &j.limit;
            !(l.lower == 0.0 && l.upper == 0.0 && l.velocity == 0.0 && l.effort == 0.0)
        }
    }
}

fn scan_limits(text: &str) -> LimitScan {
    // Blank out comments so that commented-out elements do not count.
    let mut b = text.as_bytes().to_vec();
    let mut i = 0;
    while let Some(s) = find(&b, i, b"<!--") {
        let e = find(&b, s + 4, b"-->").map_or(b.len(), |e| e + 3);
        b[s..e].iter_mut().for_each(|c| *c = b' ');
        i = e;
    }
    let mut scan = LimitScan::default();
    let mut i = 0;
    while let Some(s) = find(&b, i, b"<joint") {
        let after = s + b"<joint".len();
        if !b.get(after).is_some_and(|&c| c.is_ascii_whitespace() || c == b'>' || c == b'/') {
            i = after;
            continue;
        }
        let Some(tag_end) = tag_end(&b, after) else { break };
        let tag = &b[after..tag_end];
        let self_closing = tag.last() == Some(&b'/');
        let body_end = if self_closing { tag_end } else { find(&b, tag_end, b"</joint").unwrap_or(b.len()) };
        if let Some(name) = attribute(tag, b"name") {
            if !self_closing && has_element(&b[tag_end..body_end], b"<limit") {
                scan.limited.insert(name.clone());
            }
            scan.seen.insert(name);
        }
        i = body_end.max(tag_end + 1);
    }
    scan
}

/// The first position of `pat` in `b` at or after `from`.
fn find(b: &[u8], from: usize, pat: &[u8]) -> Option<usize> {
    if from >= b.len() {
        return None;
    }
    b[from..].windows(pat.len()).position(|w| w == pat).map(|p| p + from)
}

/// The position of the `>` that closes a start tag whose attributes begin at `from` (quotes respected).
fn tag_end(b: &[u8], from: usize) -> Option<usize> {
    let mut quote = None;
    for (k, &c) in b.iter().enumerate().skip(from) {
        match (quote, c) {
            (None, b'"' | b'\'') => quote = Some(c),
            (Some(q), _) if c == q => quote = None,
            (None, b'>') => return Some(k),
            _ => {}
        }
    }
    None
}

/// The value of attribute `name` in the attribute text of a start tag.
fn attribute(tag: &[u8], name: &[u8]) -> Option<String> {
    let mut i = 0;
    while let Some(p) = find(tag, i, name) {
        i = p + name.len();
        let before_ok = p == 0 || tag[p - 1].is_ascii_whitespace();
        let mut k = i;
        while tag.get(k).is_some_and(|c| c.is_ascii_whitespace()) {
            k += 1;
        }
        if !before_ok || tag.get(k) != Some(&b'=') {
            continue;
        }
        k += 1;
        while tag.get(k).is_some_and(|c| c.is_ascii_whitespace()) {
            k += 1;
        }
        let q = *tag.get(k)?;
        if q != b'"' && q != b'\'' {
            return None;
        }
        let end = tag[k + 1..].iter().position(|&c| c == q)? + k + 1;
        return Some(String::from_utf8_lossy(&tag[k + 1..end]).into_owned());
    }
    None
}

/// Whether `body` contains an element that starts with `open` (e.g. `<limit`).
fn has_element(body: &[u8], open: &[u8]) -> bool {
    let mut i = 0;
    while let Some(p) = find(body, i, open) {
        let next = body.get(p + open.len());
        if next.is_none_or(|&c| c.is_ascii_whitespace() || c == b'>' || c == b'/') {
            return true;
        }
        i = p + open.len();
    }
    false
}

impl fmt::Display for ChainReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let c = &self.chain;
        writeln!(f, "robot '{}' ({})", c.name(), self.source)?;
        writeln!(f, "root link: {}", c.root_link())?;
        writeln!(f, "tip link:  {}", c.tip_link())?;
        writeln!(f, "DOF:       {} ({})", c.dof(), c.joint_names().join(", "))?;
        writeln!(f, "joints on the chain, root first:")?;
        let mut k = 0;
        for (i, j) in c.joints().iter().enumerate() {
            let actuated = c.segments().get(k).is_some_and(|s| s.joint == i);
            let tag = if actuated {
                k += 1;
                format!("q{}", k - 1)
            } else if j.kind.is_actuated() {
                "locked".to_string()
            } else {
                "-".to_string()
            };
            write!(f, "  {tag:>6}  {} ({}): {} -> {}", j.name, j.kind.name(), j.parent, j.child)?;
            if j.kind.is_actuated() {
                write!(f, ", axis {}", vec3(&j.axis))?;
                let (lo, hi) = j.range();
                write!(f, ", range [{}, {}]", num(lo), num(hi))?;
                if let Some(l) = j.limits {
                    write!(f, ", velocity {}, effort {}", num(l.velocity), num(l.effort))?;
                }
            }
            writeln!(f, ", origin xyz {} rpy {}", vec3(&j.origin.xyz), vec3(&j.origin.rpy))?;
        }
        if c.locked().is_empty() {
            writeln!(f, "locked joints: none")?;
        } else {
            writeln!(f, "locked joints:")?;
            for (name, v) in c.locked() {
                let on =
                    if c.joints().iter().any(|j| j.name == *name) { "on the chain" } else { "off the chain" };
                writeln!(f, "  {name} = {} ({on})", num(*v))?;
            }
        }
        writeln!(f, "links on the chain, root first:")?;
        for l in c.links() {
            write!(f, "  {}", l.name)?;
            if let Some(m) = &l.inertial {
                write!(f, ": mass {} kg, com {}", num(m.mass), vec3(&m.com))?;
            }
            if let Some(r) = l.collision_radius {
                write!(f, "{} collision radius {} m", if l.inertial.is_some() { "," } else { ":" }, num(r))?;
            }
            writeln!(f)?;
        }
        match &self.bodies {
            None => {}
            Some(Err(m)) => writeln!(f, "collision bodies: not loaded: {m}")?,
            Some(Ok(parts)) => {
                let n: usize = parts.iter().map(Vec::len).sum();
                writeln!(
                    f,
                    "collision bodies ({n}; frames: base for links before q0, else the moving frame of the \
                     link's joint):"
                )?;
                for (k, part) in parts.iter().enumerate() {
                    let frame = if k == 0 { "base".to_string() } else { format!("q{}", k - 1) };
                    for (b, e) in part {
                        writeln!(
                            f,
                            "  {frame:>6}  {}: {} {} at {} ({})",
                            b.link,
                            b.shape.kind(),
                            b.shape.size(),
                            vec3(&b.origin.trans),
                            b.source
                        )?;
                        writeln!(f, "          enclosing: {}", e.describe())?;
                    }
                }
            }
        }
        Ok(())
    }
}

/// A number in short form (`0.5`, `-3.14159`).
fn num(v: f64) -> String {
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".to_string() } else { s.to_string() }
}

fn vec3(v: &[f64; 3]) -> String {
    format!("[{}, {}, {}]", num(v[0]), num(v[1]), num(v[2]))
}

//! URDF in: the legs are the chains from the root link to each leaf link (or to the links
//! named as tools); `fixed` joints are folded into the next joint's origin (or the tool).

use super::number_list;
use crate::dh::{Affine, Joint, JointKind, Link};
use crate::error::{Error, Location, Result};
use crate::model::{Constraint, Leg, Model};
use nalgebra::{Isometry3, Unit, Vector3};
use roxmltree::{Document, Node};
use std::collections::HashMap;

/// A model read from URDF, with what was ignored.
#[derive(Debug, Clone)]
pub struct Imported {
    /// The model: one leg per tool link, general joints, mimic joints as constraints.
    pub model: Model,
    /// What the reader left out (visuals, inertias, links that are no leg), one line each.
    pub notes: Vec<String>,
}

/// One `<joint>` element.
struct UJoint<'a> {
    name: &'a str,
    line: u32,
    /// `None` for a fixed joint.
    kind: Option<JointKind>,
    origin: Isometry3<f64>,
    parent: &'a str,
    child: &'a str,
    axis: Unit<Vector3<f64>>,
    min: f64,
    max: f64,
    /// (joint followed, multiplier, offset, line)
    mimic: Option<(&'a str, f64, f64, u32)>,
}

/// Reads a URDF document; `file` names it in messages. The legs end at `tool_links`, or at
/// every leaf link when it is empty (links with no moving joint on their way are skipped).
pub fn read(file: &str, text: &str, tool_links: &[String]) -> Result<Imported> {
    let doc = Document::parse(text).map_err(|e| {
        Error::input(
            Location::file(file).at_line(e.pos().row.into()),
            format!("not well-formed XML: {e}"),
        )
    })?;
    let at = |node: Node, what: String| {
        let line = doc.text_pos_at(node.range().start).row;
        Location::file(file).at_line(line.into()).at_field(what)
    };
    let robot = doc.root_element();
    if robot.tag_name().name() != "robot" {
        return Err(Error::input(
            at(robot, robot.tag_name().name().to_string()),
            "expected a <robot> element (a URDF document)",
        ));
    }
    let mut links: Vec<(&str, u32)> = Vec::new();
    let mut joints: Vec<UJoint> = Vec::new();
    let mut ignored: HashMap<&str, usize> = HashMap::new();
    for node in robot.children().filter(Node::is_element) {
        match node.tag_name().name() {
            "link" => {
                let name = required(&node, "name", || at(node, "link".into()))?;
                if links.iter().any(|l| l.0 == name) {
                    return Err(Error::input(
                        at(node, format!("link '{name}'")),
                        "duplicate link name",
                    ));
                }
                links.push((name, doc.text_pos_at(node.range().start).row));
                for c in node.children().filter(Node::is_element) {
                    *ignored.entry(c.tag_name().name()).or_default() += 1;
                }
            }
            "joint" => {
                let j = read_joint(&node, &|what| at(node, what))?;
                if joints.iter().any(|o| o.name == j.name) {
                    return Err(Error::input(
                        at(node, format!("joint '{}'", j.name)),
                        "duplicate joint name",
                    ));
                }
                joints.push(j);
            }
            other => *ignored.entry(other).or_default() += 1,
        }
    }
    let tree = Tree::new(file, &links, &joints)?;
    let tools: Vec<&str> = if tool_links.is_empty() {
        links
            .iter()
            .map(|l| l.0)
            .filter(|l| !tree.children.contains_key(l) && *l != tree.root)
            .collect()
    } else {
        let mut tools = Vec::new();
        for t in tool_links {
            if !links.iter().any(|l| l.0 == t) {
                return Err(Error::input(
                    Location::file(file),
                    format!(
                        "no link '{t}' to end a leg at (links are: {})",
                        links.iter().map(|l| l.0).collect::<Vec<_>>().join(", ")
                    ),
                ));
            }
            tools.push(t.as_str());
        }
        tools
    };

    let mut notes = Vec::new();
    let mut legs: Vec<Leg> = Vec::new();
    // The moving joints of each leg, to say which leaves branch off another leg.
    let mut chains: Vec<(&str, Vec<usize>)> = Vec::new();
    let mut constraints: Vec<Constraint> = Vec::new();
    // URDF joint -> global index of its first appearance on a leg.
    let mut global: HashMap<usize, usize> = HashMap::new();
    let mut count = 0;
    for tool in tools {
        let path = tree.path_to(tool);
        let moving: Vec<usize> = path
            .iter()
            .copied()
            .filter(|&j| joints[j].kind.is_some())
            .collect();
        if moving.is_empty() {
            if !tool_links.is_empty() {
                return Err(Error::input(
                    Location::file(file),
                    format!(
                        "link '{tool}' is fixed to the root link '{}': no joint moves it",
                        tree.root
                    ),
                ));
            }
            notes.push(format!(
                "link '{tool}' is fixed to the root link: not a leg"
            ));
            continue;
        }
        // Joints named `<leg>_<name>` on every joint of the leg are called `<name>`.
        let prefix = format!("{tool}_");
        let strip = moving.iter().all(|&j| {
            joints[j]
                .name
                .strip_prefix(&prefix)
                .is_some_and(|n| !n.is_empty())
        });
        let mut pending = Isometry3::identity();
        let mut leg_joints = Vec::new();
        for &ji in &path {
            let u = &joints[ji];
            let Some(kind) = u.kind else {
                pending *= u.origin;
                continue;
            };
            let name = if strip {
                &u.name[prefix.len()..]
            } else {
                u.name
            };
            if name.contains('.') {
                return Err(Error::input(
                    Location::file(file)
                        .at_line(u.line.into())
                        .at_field(format!("joint '{}'", u.name)),
                    "a joint name must contain no '.' (it separates leg and joint in tables)",
                ));
            }
            let link = Link::General {
                origin: pending * u.origin,
                axis: u.axis,
            };
            pending = Isometry3::identity();
            leg_joints.push(Joint::with_link(name, kind, link, u.min, u.max));
            match global.get(&ji) {
                // A joint shared by several legs moves them together.
                Some(&first) => constraints.push(Constraint {
                    joint: count,
                    terms: vec![(first, 1.0)],
                    psi_gain: 0.0,
                    offset: 0.0,
                }),
                None => {
                    global.insert(ji, count);
                }
            }
            count += 1;
        }
        legs.push(Leg::new(tool, Isometry3::identity(), pending, leg_joints));
        chains.push((tool, moving));
    }
    notes.extend(leg_choice(&tree, &joints, &chains, !tool_links.is_empty()));
    if legs.is_empty() {
        return Err(Error::input(
            Location::file(file),
            "no leg: no chain from the root link has a moving joint",
        ));
    }
    for (ji, u) in joints.iter().enumerate() {
        let (Some((target, multiplier, offset, line)), Some(&g)) = (u.mimic, global.get(&ji))
        else {
            continue;
        };
        let loc = || {
            Location::file(file)
                .at_line(line.into())
                .at_field(format!("joint '{}' mimic", u.name))
        };
        let t = joints
            .iter()
            .position(|o| o.name == target)
            .ok_or_else(|| Error::input(loc(), format!("no joint '{target}' to follow")))?;
        let Some(&gt) = global.get(&t) else {
            return Err(Error::input(
                loc(),
                format!("joint '{target}' is fixed or on no leg: nothing to follow"),
            ));
        };
        if joints[t].kind != u.kind {
            return Err(Error::input(
                loc(),
                format!(
                    "'{}' and '{target}' are not of one kind: a multiplier cannot mix units",
                    u.name
                ),
            ));
        }
        constraints.push(Constraint {
            joint: g,
            terms: vec![(gt, multiplier)],
            psi_gain: 0.0,
            offset,
        });
    }
    let name = robot.attribute("name").unwrap_or("robot");
    let mut model = Model::new(name, legs, constraints, 0.0, None).map_err(|e| match e {
        Error::Input { message, .. } => Error::input(Location::file(file), message),
        other => other,
    })?;
    let mut kinds: Vec<_> = ignored.into_iter().collect();
    kinds.sort();
    if !kinds.is_empty() {
        let list: Vec<String> = kinds.iter().map(|(k, n)| format!("{n} <{k}>")).collect();
        notes.push(format!("ignored (kinematics only): {}", list.join(", ")));
    }
    model.notes = format!("read from URDF {file}. {}", notes.join(". "));
    Ok(Imported { model, notes })
}

/// Which links end the legs and why, and each leaf whose moving joints all lie on another
/// leg's chain (a rotor, a sensor or a frame hung off a leg, taken as a leg of its own unless
/// `--tool-links` names the legs).
fn leg_choice(
    tree: &Tree,
    joints: &[UJoint],
    chains: &[(&str, Vec<usize>)],
    named: bool,
) -> Vec<String> {
    let list: Vec<String> = chains
        .iter()
        .map(|(t, m)| {
            format!(
                "{t} ({} joint{})",
                m.len(),
                if m.len() == 1 { "" } else { "s" }
            )
        })
        .collect();
    let mut notes = vec![if named {
        format!(
            "legs end at the links given by --tool-links: {}",
            list.join(", ")
        )
    } else {
        format!(
            "legs end at every leaf link with a moving joint on its way from the root link '{}' (--tool-links names others): {}",
            tree.root,
            list.join(", ")
        )
    }];
    if named {
        return notes;
    }
    for (tool, moving) in chains {
        let Some((other, _)) = chains
            .iter()
            .find(|(o, m)| o != tool && m.len() > moving.len() && m.starts_with(moving))
        else {
            continue;
        };
        let last = moving.last().map_or(tree.root, |&j| joints[j].child);
        notes.push(format!(
            "leaf link '{tool}' is taken as a leg, but its {} moving joint{} also move{} leg '{other}' (it hangs off link '{last}'): a rotor, sensor or frame rather than a leg? Name the legs' last links with --tool-links",
            moving.len(),
            if moving.len() == 1 { "" } else { "s" },
            if moving.len() == 1 { "s" } else { "" },
        ));
    }
    notes
}

/// The joint tree: the root link, each link's parent joint and child joints.
struct Tree<'a> {
    root: &'a str,
    /// Link -> the joint it is the child of.
    parent: HashMap<&'a str, usize>,
    /// Link -> the joints it is the parent of.
    children: HashMap<&'a str, Vec<usize>>,
    /// Joint -> its parent link.
    up: Vec<&'a str>,
}

impl<'a> Tree<'a> {
    fn new(file: &str, links: &[(&'a str, u32)], joints: &[UJoint<'a>]) -> Result<Self> {
        let joint_at = |j: &UJoint| {
            Location::file(file)
                .at_line(j.line.into())
                .at_field(format!("joint '{}'", j.name))
        };
        let mut parent: HashMap<&str, usize> = HashMap::new();
        let mut children: HashMap<&str, Vec<usize>> = HashMap::new();
        for (i, j) in joints.iter().enumerate() {
            for l in [j.parent, j.child] {
                if !links.iter().any(|k| k.0 == l) {
                    return Err(Error::input(joint_at(j), format!("no link '{l}'")));
                }
            }
            if let Some(&o) = parent.get(j.child) {
                return Err(Error::input(
                    joint_at(j),
                    format!(
                        "link '{}' is also the child of joint '{}' (line {}): closed loops are not supported",
                        j.child, joints[o].name, joints[o].line
                    ),
                ));
            }
            parent.insert(j.child, i);
            children.entry(j.parent).or_default().push(i);
        }
        let roots: Vec<&str> = links
            .iter()
            .map(|l| l.0)
            .filter(|l| !parent.contains_key(l))
            .collect();
        let root = match roots.as_slice() {
            [r] => *r,
            [] => {
                return Err(Error::input(
                    Location::file(file),
                    "no root link: the joints form a closed loop",
                ));
            }
            many => {
                return Err(Error::input(
                    Location::file(file),
                    format!(
                        "several root links ({}): a URDF is one tree",
                        many.join(", ")
                    ),
                ));
            }
        };
        // Every link must hang from the root; one that does not sits on a loop.
        for &(l, line) in links {
            let mut at = l;
            for _ in 0..=links.len() {
                match parent.get(at) {
                    Some(&j) => at = joints[j].parent,
                    None => break,
                }
            }
            if at != root {
                return Err(Error::input(
                    Location::file(file)
                        .at_line(line.into())
                        .at_field(format!("link '{l}'")),
                    format!(
                        "not connected to the root link '{root}': its joints form a closed loop"
                    ),
                ));
            }
        }
        Ok(Tree {
            root,
            parent,
            children,
            up: joints.iter().map(|j| j.parent).collect(),
        })
    }

    /// The joints from the root to `link`, in order.
    fn path_to(&self, link: &str) -> Vec<usize> {
        let mut path = Vec::new();
        let mut at = link;
        while let Some(&j) = self.parent.get(at) {
            path.push(j);
            at = self.up[j];
        }
        path.reverse();
        path
    }
}

fn required<'a>(node: &Node<'a, '_>, attr: &str, at: impl Fn() -> Location) -> Result<&'a str> {
    node.attribute(attr).ok_or_else(|| {
        Error::input(
            at(),
            format!("<{}> needs a '{attr}' attribute", node.tag_name().name()),
        )
    })
}

/// `N` numbers of attribute `attr` of `node` (`default` when absent).
fn numbers<const N: usize>(
    node: &Node,
    attr: &str,
    default: [f64; N],
    at: &dyn Fn(String) -> Location,
    what: &str,
) -> Result<[f64; N]> {
    let Some(text) = node.attribute(attr) else {
        return Ok(default);
    };
    number_list::<N>(text).ok_or_else(|| {
        Error::input(
            at(what.to_string()),
            format!(
                "<{} {attr}=\"{text}\">: expected {N} finite number{}",
                node.tag_name().name(),
                if N == 1 { "" } else { "s" }
            ),
        )
    })
}

fn read_joint<'a>(node: &Node<'a, '_>, at: &dyn Fn(String) -> Location) -> Result<UJoint<'a>> {
    let name = required(node, "name", || at("joint".into()))?;
    let what = format!("joint '{name}'");
    let line = node.document().text_pos_at(node.range().start).row;
    let kind_name = required(node, "type", || at(what.clone()))?;
    let (kind, bounded) = match kind_name {
        "revolute" => (Some(JointKind::Revolute), true),
        "continuous" => (Some(JointKind::Revolute), false),
        "prismatic" => (Some(JointKind::Prismatic), true),
        "fixed" => (None, false),
        "floating" | "planar" => {
            return Err(Error::input(
                at(what),
                format!(
                    "a {kind_name} joint is not supported: a leg is a serial chain of revolute, continuous, prismatic and fixed joints"
                ),
            ));
        }
        other => {
            return Err(Error::input(
                at(what),
                format!(
                    "unknown joint type '{other}' (expected revolute, continuous, prismatic or fixed)"
                ),
            ));
        }
    };
    let child = |tag: &str| node.children().find(|c| c.has_tag_name(tag));
    let link_of = |tag: &str| -> Result<&'a str> {
        let c = child(tag).ok_or_else(|| Error::input(at(what.clone()), format!("no <{tag}>")))?;
        required(&c, "link", || at(what.clone()))
    };
    let (parent, child_link) = (link_of("parent")?, link_of("child")?);
    let origin = match child("origin") {
        None => Isometry3::identity(),
        Some(o) => {
            let xyz = numbers(&o, "xyz", [0.0; 3], at, &what)?;
            let [r, p, y] = numbers(&o, "rpy", [0.0; 3], at, &what)?;
            let rotation = Affine::rot_z(y)
                .compose(&Affine::rot_y(p))
                .compose(&Affine::rot_x(r));
            Affine {
                r: rotation.r,
                p: Vector3::from(xyz),
            }
            .to_isometry()
        }
    };
    let axis = match child("axis") {
        None => Vector3::x_axis(),
        // The specification ignores a fixed joint's axis; published files write "0 0 0".
        Some(_) if kind.is_none() => Vector3::x_axis(),
        Some(a) => {
            let v = Vector3::from(numbers(&a, "xyz", [1.0, 0.0, 0.0], at, &what)?);
            let n = v.norm();
            if n < 1e-9 {
                return Err(Error::input(
                    at(what),
                    format!("axis {v:?} is not a direction (norm {n})"),
                ));
            }
            Unit::new_normalize(v)
        }
    };
    let (min, max) = if bounded {
        let limit = child("limit").ok_or_else(|| {
            Error::input(
                at(what.clone()),
                format!("a {kind_name} joint needs a <limit>"),
            )
        })?;
        let [lower] = numbers(&limit, "lower", [0.0], at, &what)?;
        let [upper] = numbers(&limit, "upper", [0.0], at, &what)?;
        if lower > upper {
            return Err(Error::input(
                at(what),
                format!("limits are reversed: lower {lower} > upper {upper}"),
            ));
        }
        (lower, upper)
    } else {
        (f64::NEG_INFINITY, f64::INFINITY)
    };
    let mimic = match child("mimic") {
        None => None,
        Some(m) => {
            let target = required(&m, "joint", || at(what.clone()))?;
            let [multiplier] = numbers(&m, "multiplier", [1.0], at, &what)?;
            let [offset] = numbers(&m, "offset", [0.0], at, &what)?;
            let mline = node.document().text_pos_at(m.range().start).row;
            Some((target, multiplier, offset, mline))
        }
    };
    Ok(UJoint {
        name,
        line,
        kind,
        origin,
        parent,
        child: child_link,
        axis,
        min,
        max,
        mimic,
    })
}

//! Models from URDF: links with inertials; revolute, continuous, prismatic,
//! fixed and floating joints. Bodies are ordered depth-first from the root
//! link, a link's child joints in the byte order of their names — the order
//! Pinocchio's URDF parser gives them (urdfdom keeps joints in a map keyed by
//! name), whatever their order in the file. Fixed joints are not joints: the
//! child link's inertia is merged into its parent body (and its children
//! hang from the parent with the composed placement). The root link is the
//! fixed world unless a free root joint is asked for (Pinocchio's
//! `root_joint=JointModelFreeFlyer()`), when it becomes the first body.
//!
//! One difference from Pinocchio: a `continuous` joint is a revolute joint
//! with one coordinate, its angle (Pinocchio stores cos and sin, nq = 2).

use std::collections::BTreeMap;

use crate::model::{JointKind, Model, ModelError};
use crate::spatial::{Inertia, M3, Se3, V3};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Root {
    Fixed,
    Free,
}

fn err(m: impl Into<String>) -> ModelError {
    ModelError::Structure(m.into())
}

fn triple(node: Option<roxmltree::Node>, attr: &str, default: V3, what: &str) -> Result<V3, ModelError> {
    let Some(n) = node else { return Ok(default) };
    let Some(text) = n.attribute(attr) else { return Ok(default) };
    let v: Vec<f64> = text
        .split_whitespace()
        .map(|t| t.parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| err(format!("{what}: `{attr}=\"{text}\"` is not three numbers")))?;
    if v.len() != 3 || v.iter().any(|x| !x.is_finite()) {
        return Err(err(format!("{what}: `{attr}=\"{text}\"` is not three finite numbers")));
    }
    Ok(V3::new(v[0], v[1], v[2]))
}

fn origin(node: roxmltree::Node, what: &str) -> Result<Se3, ModelError> {
    let o = node.children().find(|c| c.has_tag_name("origin"));
    Ok(Se3::from_xyz_rpy(triple(o, "xyz", V3::zeros(), what)?, triple(o, "rpy", V3::zeros(), what)?))
}

fn number(node: roxmltree::Node, attr: &str, what: &str) -> Result<f64, ModelError> {
    let t = node.attribute(attr).ok_or_else(|| err(format!("{what}: missing `{attr}`")))?;
    t.trim().parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| err(format!("{what}: `{attr}=\"{t}\"` is not a number")))
}

fn link_inertia(link: roxmltree::Node) -> Result<Inertia, ModelError> {
    let name = link.attribute("name").unwrap_or("?");
    let Some(inertial) = link.children().find(|c| c.has_tag_name("inertial")) else {
        return Ok(Inertia::zero());
    };
    let what = format!("link `{name}` inertial");
    let o = origin(inertial, &what)?;
    let mass = inertial.children().find(|c| c.has_tag_name("mass")).map(|m| number(m, "value", &what)).transpose()?.unwrap_or(0.0);
    let i = inertial.children().find(|c| c.has_tag_name("inertia"));
    let g = |a: &str| -> Result<f64, ModelError> { i.map_or(Ok(0.0), |n| number(n, a, &what)) };
    let local = M3::new(g("ixx")?, g("ixy")?, g("ixz")?, g("ixy")?, g("iyy")?, g("iyz")?, g("ixz")?, g("iyz")?, g("izz")?);
    Ok(Inertia { mass, com: o.pos, rot_inertia: o.rot * local * o.rot.transpose() })
}

/// Parse a URDF document into a model (gravity −9.81 m/s² along z).
pub fn parse(text: &str, root: Root) -> Result<Model, ModelError> {
    let doc = roxmltree::Document::parse(text).map_err(|e| err(format!("not valid XML: {e}")))?;
    let robot = doc.root_element();
    if !robot.has_tag_name("robot") {
        return Err(err("the root element is not <robot>"));
    }
    let links: BTreeMap<&str, roxmltree::Node> =
        robot.children().filter(|c| c.has_tag_name("link")).filter_map(|l| Some((l.attribute("name")?, l))).collect();
    let joints: Vec<roxmltree::Node> = robot.children().filter(|c| c.has_tag_name("joint")).collect();
    let mut children: BTreeMap<&str, Vec<roxmltree::Node>> = BTreeMap::new();
    let mut is_child = std::collections::BTreeSet::new();
    for j in &joints {
        let name = j.attribute("name").unwrap_or("?");
        let link_of = |tag: &str| -> Result<&str, ModelError> {
            j.children()
                .find(|c| c.has_tag_name(tag))
                .and_then(|c| c.attribute("link"))
                .ok_or_else(|| err(format!("joint `{name}`: no <{tag} link=…>")))
        };
        let (p, c) = (link_of("parent")?, link_of("child")?);
        for l in [p, c] {
            if !links.contains_key(l) {
                return Err(err(format!("joint `{name}` names link `{l}`, which is not defined")));
            }
        }
        if !is_child.insert(c) {
            return Err(err(format!("link `{c}` is the child of two joints: a URDF is a tree")));
        }
        children.entry(p).or_default().push(*j);
    }
    for list in children.values_mut() {
        list.sort_by(|a, b| a.attribute("name").unwrap_or("").cmp(b.attribute("name").unwrap_or("")));
    }
    let roots: Vec<&str> = links.keys().copied().filter(|l| !is_child.contains(l)).collect();
    let [root_link] = roots.as_slice() else {
        return Err(err(format!("expected one root link, found {roots:?}")));
    };
    let mut model = Model::new(V3::new(0.0, 0.0, -9.81));
    let root_body = match root {
        Root::Free => Some(model.add_joint("root_joint", JointKind::Free, None, Se3::identity(), link_inertia(links[root_link])?)?),
        Root::Fixed => None,
    };
    let mut visited = 0;
    visit(root_link, root_body, Se3::identity(), &links, &children, &mut model, &mut visited)?;
    if visited != links.len() {
        return Err(err("some links are not connected to the root"));
    }
    Ok(model)
}

/// Depth-first: each child joint in name order, then that child's subtree
/// (Pinocchio's order). `body` is the body the link belongs to and
/// `in_body` the link's frame in that body's frame.
fn visit<'a>(
    link: &'a str,
    body: Option<usize>,
    in_body: Se3,
    links: &BTreeMap<&'a str, roxmltree::Node<'a, 'a>>,
    children: &BTreeMap<&'a str, Vec<roxmltree::Node<'a, 'a>>>,
    model: &mut Model,
    visited: &mut usize,
) -> Result<(), ModelError> {
    *visited += 1;
    for j in children.get(link).map(Vec::as_slice).unwrap_or(&[]) {
        let name = j.attribute("name").unwrap_or("?");
        let child = j.children().find(|c| c.has_tag_name("child")).and_then(|c| c.attribute("link")).expect("checked");
        let placement = in_body.compose(&origin(*j, &format!("joint `{name}`"))?);
        let axis = triple(j.children().find(|c| c.has_tag_name("axis")), "xyz", V3::new(1.0, 0.0, 0.0), &format!("joint `{name}` axis"))?;
        let kind = match j.attribute("type") {
            Some("revolute" | "continuous") => Some(JointKind::Revolute { axis }),
            Some("prismatic") => Some(JointKind::Prismatic { axis }),
            Some("floating") => Some(JointKind::Free),
            Some("fixed") => None,
            other => {
                return Err(err(format!(
                    "joint `{name}`: type {other:?} is not supported (revolute, continuous, prismatic, fixed, floating)"
                )));
            }
        };
        match kind {
            Some(kind) => {
                let idx = model.add_joint(name, kind, body, placement, link_inertia(links[child])?)?;
                visit(child, Some(idx), Se3::identity(), links, children, model, visited)?;
            }
            None => {
                let inertia = link_inertia(links[child])?.transformed(&placement);
                if let Some(b) = body {
                    model.inertias[b] = model.inertias[b].add(&inertia);
                }
                visit(child, body, placement, links, children, model, visited)?;
            }
        }
    }
    Ok(())
}

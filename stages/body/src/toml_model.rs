//! Our model format (TOML): bodies in tree order, each with its joint to the
//! parent, the joint frame's placement in the parent body's frame, and the
//! body's inertia in its joint frame.
//!
//! ```toml
//! gravity = [0.0, 0.0, -9.81]
//!
//! [[body]]
//! name = "pelvis"
//! joint = { type = "free" }
//! mass = 11.0
//! com = [0.0, 0.0, 0.05]
//! inertia = [0.1, 0.09, 0.08, 0.0, 0.0, 0.0]   # Ixx Iyy Izz Ixy Ixz Iyz about the COM
//!
//! [[body]]
//! name = "thigh_r"
//! parent = "pelvis"
//! origin = { xyz = [0.0, -0.08, -0.07], rpy = [0.0, 0.0, 0.0] }
//! joint = { type = "spherical", sequence = "ZXY" }
//! mass = 8.0
//! com = [0.0, 0.0, -0.18]
//! inertia = [0.11, 0.11, 0.03, 0.0, 0.0, 0.0]
//! ```
//!
//! Joint types: `revolute` and `prismatic` (`axis`), `universal` (`axes`,
//! two), `spherical` (`sequence` of three of X, Y, Z: a Cardan sequence, so
//! the coordinates are its angles), `free`, and `fixed` (the body's inertia
//! joins its parent's). Universal and spherical joints become revolute
//! joints named `<body>_1`, `<body>_2`, … with massless bodies between them.

use serde::Deserialize;

use crate::model::{JointKind, Model, ModelError};
use crate::spatial::{Inertia, M3, Se3, V3};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    #[serde(default = "default_gravity")]
    gravity: [f64; 3],
    body: Vec<Body>,
}

fn default_gravity() -> [f64; 3] {
    [0.0, 0.0, -9.81]
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Origin {
    #[serde(default)]
    xyz: [f64; 3],
    #[serde(default)]
    rpy: [f64; 3],
}

#[derive(Debug, Deserialize)]
#[serde(tag = "type", rename_all = "lowercase", deny_unknown_fields)]
enum JointSpec {
    Revolute { axis: [f64; 3] },
    Prismatic { axis: [f64; 3] },
    Universal { axes: [[f64; 3]; 2] },
    Spherical { sequence: String },
    Free {},
    Fixed {},
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Body {
    name: String,
    parent: Option<String>,
    origin: Option<Origin>,
    joint: JointSpec,
    #[serde(default)]
    mass: f64,
    #[serde(default)]
    com: [f64; 3],
    #[serde(default)]
    inertia: [f64; 6],
}

fn v(a: [f64; 3]) -> V3 {
    V3::new(a[0], a[1], a[2])
}

/// Parse a TOML model; `source` names it in errors.
pub fn parse(text: &str, source: &str) -> Result<Model, ModelError> {
    let file: File = toml::from_str(text).map_err(|e| ModelError::Structure(format!("{source}: {e}")))?;
    let mut model = Model::new(v(file.gravity));
    // Body name → (body index it belongs to, its frame in that body).
    let mut bodies: Vec<(String, Option<usize>, Se3)> = Vec::new();
    for b in &file.body {
        let berr = |m: String| ModelError::Body { body: b.name.clone(), message: m };
        let (parent, parent_frame) = match &b.parent {
            None => (None, Se3::identity()),
            Some(p) => {
                let (_, idx, frame) =
                    bodies.iter().find(|(n, _, _)| n == p).ok_or_else(|| berr(format!("parent `{p}` is not defined above it")))?;
                (*idx, *frame)
            }
        };
        let o = b.origin.as_ref().map_or(Se3::identity(), |o| Se3::from_xyz_rpy(v(o.xyz), v(o.rpy)));
        let placement = parent_frame.compose(&o);
        let [ixx, iyy, izz, ixy, ixz, iyz] = b.inertia;
        let inertia = Inertia { mass: b.mass, com: v(b.com), rot_inertia: M3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz) };
        let chain: Vec<JointKind> = match &b.joint {
            JointSpec::Revolute { axis } => vec![JointKind::Revolute { axis: v(*axis) }],
            JointSpec::Prismatic { axis } => vec![JointKind::Prismatic { axis: v(*axis) }],
            JointSpec::Universal { axes } => {
                let (a, b) = (v(axes[0]), v(axes[1]));
                if a.cross(&b).norm() < 1e-6 * a.norm() * b.norm() {
                    return Err(berr(format!("universal joint axes {:?} and {:?} are parallel", axes[0], axes[1])));
                }
                vec![JointKind::Revolute { axis: a }, JointKind::Revolute { axis: b }]
            }
            JointSpec::Spherical { sequence } => {
                let axes: Vec<V3> = sequence
                    .chars()
                    .map(|c| match c.to_ascii_uppercase() {
                        'X' => Ok(V3::x()),
                        'Y' => Ok(V3::y()),
                        'Z' => Ok(V3::z()),
                        other => Err(berr(format!("spherical sequence `{sequence}`: `{other}` is not X, Y or Z"))),
                    })
                    .collect::<Result<_, _>>()?;
                // A Cardan sequence: three distinct axes. An Euler sequence
                // (ZXZ, …) is singular at its neutral pose, where its first
                // and third axes coincide.
                if axes.len() != 3 || axes[0] == axes[1] || axes[1] == axes[2] || axes[0] == axes[2] {
                    return Err(berr(format!(
                        "spherical sequence `{sequence}`: expected a Cardan sequence of three different axes (e.g. ZXY)"
                    )));
                }
                axes.into_iter().map(|axis| JointKind::Revolute { axis }).collect()
            }
            JointSpec::Free {} => vec![JointKind::Free],
            JointSpec::Fixed {} => vec![],
        };
        if chain.is_empty() {
            let moved = inertia.transformed(&placement);
            // Fixed to the world (no parent): no dynamics.
            if let Some(p) = parent {
                model.inertias[p] = model.inertias[p].add(&moved);
            }
            bodies.push((b.name.clone(), parent, placement));
            continue;
        }
        let mut last = parent;
        let n = chain.len();
        for (k, kind) in chain.into_iter().enumerate() {
            let name = if n == 1 { b.name.clone() } else { format!("{}_{}", b.name, k + 1) };
            let (pl, inert) = if k == 0 {
                (placement, if n == 1 { inertia } else { Inertia::zero() })
            } else {
                (Se3::identity(), if k == n - 1 { inertia } else { Inertia::zero() })
            };
            last = Some(model.add_joint(&name, kind, last, pl, inert)?);
        }
        bodies.push((b.name.clone(), last, Se3::identity()));
    }
    Ok(model)
}

/// Load a model from `.urdf` or `.toml` by extension.
pub fn load(path: &std::path::Path, root: crate::urdf::Root) -> Result<Model, ModelError> {
    let text = std::fs::read_to_string(path).map_err(|e| ModelError::Structure(format!("{}: {e}", path.display())))?;
    let name = path.display().to_string();
    match path.extension().and_then(|e| e.to_str()) {
        Some("urdf") => crate::urdf::parse(&text, root).map_err(|e| ModelError::Structure(format!("{name}: {e}"))),
        Some("toml") => parse(&text, &name),
        _ => Err(ModelError::Structure(format!("{name}: expected a .urdf or .toml model"))),
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn euler_sequences_and_parallel_universal_axes_are_refused() {
        let body = |joint: &str| {
            format!(
                "[[body]]\nname = \"a\"\njoint = {{ type = \"free\" }}\nmass = 1.0\ninertia = [0.1, 0.1, 0.1, 0.0, 0.0, 0.0]\n[[body]]\nname = \"b\"\nparent = \"a\"\njoint = {joint}\nmass = 1.0\ninertia = [0.1, 0.1, 0.1, 0.0, 0.0, 0.0]\n"
            )
        };
        let e = super::parse(&body("{ type = \"spherical\", sequence = \"ZXZ\" }"), "m.toml").unwrap_err().to_string();
        assert!(e.contains("Cardan"), "{e}");
        let e =
            super::parse(&body("{ type = \"universal\", axes = [[1.0, 0.0, 0.0], [2.0, 0.0, 0.0]] }"), "m.toml").unwrap_err().to_string();
        assert!(e.contains("parallel"), "{e}");
        let m = super::parse(&body("{ type = \"spherical\", sequence = \"ZXY\" }"), "m.toml").unwrap();
        assert_eq!((m.nq, m.nv, m.joints.len()), (10, 9, 4));
    }
}

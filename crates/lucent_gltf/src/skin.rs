//! glTF skins and morph weights → what `Model::spawn` attaches: a [`Skin`] per glTF skin
//! (joints as node indices, inverse bind matrices), and per node the morph weights its
//! mesh starts with.
//!
//! Rules (each broken one is a [`GltfError`]): `inverseBindMatrices` is a MAT4 FLOAT
//! accessor with at least one finite matrix per joint (absent: identities); every joint
//! is a node of the imported scene; a skinned node's primitives use no joint index past
//! the skin's joints. A morph weight list (the node's, else the mesh's) has one weight
//! per target, every primitive of a mesh has the same number of targets. A skinned node
//! whose primitives have no `JOINTS_0`/`WEIGHTS_0` is drawn rigid, with a warning.

use crate::accessor::Reader;
use crate::error::GltfError;
use crate::mesh::Primitive;
use crate::nodes::Node;
use gltf::json;
use gltf::json::accessor::Type;
use lucent_scene::glam::Mat4;
use std::sync::Arc;

/// A glTF skin as imported.
#[derive(Clone, Debug, PartialEq)]
pub struct Skin {
    /// The joint nodes (glTF indices), in the order of the meshes' joint indices.
    pub joints: Vec<usize>,
    /// One inverse bind matrix per joint.
    pub inverse_bind_matrices: Arc<[Mat4]>,
}

/// Converts the skins, sets [`Node::skin`] and [`Node::weights`].
pub(crate) fn convert(
    reader: &mut Reader<'_>,
    root: &json::Root,
    nodes: &mut [Node],
    in_scene: &[bool],
    primitives: &[Primitive],
    warnings: &mut Vec<String>,
) -> Result<Vec<Skin>, GltfError> {
    let file = reader.file;
    let mut skins = Vec::with_capacity(root.skins.len());
    for (s, skin) in root.skins.iter().enumerate() {
        let error = |reason: String| GltfError::Skin {
            file: file.to_owned(),
            skin: s,
            reason,
        };
        let joints: Vec<usize> = skin.joints.iter().map(|j| j.value()).collect();
        if joints.is_empty() {
            return Err(error("has no joints".into()));
        }
        if let Some(&j) = joints
            .iter()
            .find(|&&j| !in_scene.get(j).copied().unwrap_or(false))
        {
            return Err(error(format!(
                "joint node {j} is not in the imported scene"
            )));
        }
        let matrices = match skin.inverse_bind_matrices {
            None => vec![Mat4::IDENTITY; joints.len()],
            Some(accessor) => {
                let accessor = accessor.value();
                let (values, _) = reader.floats(accessor, &[Type::Mat4], "inverseBindMatrices")?;
                let matrices: Vec<Mat4> =
                    values.chunks_exact(16).map(Mat4::from_cols_slice).collect();
                if matrices.len() < joints.len() {
                    return Err(error(format!(
                        "{} inverse bind matrices for {} joints",
                        matrices.len(),
                        joints.len()
                    )));
                }
                if let Some(i) = matrices.iter().position(|m| !m.is_finite()) {
                    return Err(error(format!("inverse bind matrix {i} is not finite")));
                }
                matrices[..joints.len()].to_vec()
            }
        };
        skins.push(Skin {
            joints,
            inverse_bind_matrices: Arc::from(matrices),
        });
    }
    for (i, (node, json_node)) in nodes.iter_mut().zip(&root.nodes).enumerate() {
        let drawn: Vec<&Primitive> = node
            .primitives
            .iter()
            .filter_map(|&p| primitives.get(p))
            .collect();
        if let Some(s) = json_node.skin.map(|s| s.value()) {
            let Some(skin) = skins.get(s) else {
                return Err(GltfError::Validation {
                    file: file.to_owned(),
                    message: format!("node {i}: skin {s} does not exist"),
                });
            };
            for p in &drawn {
                let used = p.mesh.skin().map_or(0, |k| k.joint_count());
                if used > skin.joints.len() {
                    return Err(GltfError::Skin {
                        file: file.to_owned(),
                        skin: s,
                        reason: format!(
                            "mesh {} primitive {} (node {i}) uses joint index {} but the skin has {} joints",
                            p.gltf_mesh,
                            p.gltf_primitive,
                            used - 1,
                            skin.joints.len()
                        ),
                    });
                }
            }
            if drawn.iter().any(|p| p.mesh.skin().is_some()) {
                node.skin = Some(s);
            } else if !drawn.is_empty() {
                warnings.push(format!(
                    "node {i}: skin {s} but its mesh has no JOINTS_0/WEIGHTS_0; drawn rigid"
                ));
            }
        }
        let targets: Vec<usize> = drawn.iter().map(|p| p.mesh.morph_targets().len()).collect();
        let Some(&count) = targets.first() else {
            continue;
        };
        let mesh = json_node.mesh.map(|m| m.value());
        let invalid = |message: String| GltfError::Validation {
            file: file.to_owned(),
            message,
        };
        if targets.iter().any(|&t| t != count) {
            return Err(invalid(format!(
                "mesh {}: its primitives have different numbers of morph targets ({targets:?})",
                mesh.unwrap_or(0)
            )));
        }
        if count == 0 {
            continue;
        }
        let mesh_weights = mesh
            .and_then(|m| root.meshes.get(m))
            .and_then(|m| m.weights.clone());
        let (weights, whose) = match (&json_node.weights, mesh_weights) {
            (Some(w), _) => (w.clone(), format!("node {i}")),
            (None, Some(w)) => (w, format!("mesh {}", mesh.unwrap_or(0))),
            (None, None) => (vec![0.0; count], String::new()),
        };
        if weights.len() != count {
            return Err(invalid(format!(
                "{whose}: {} morph weights for {count} morph targets",
                weights.len()
            )));
        }
        if let Some(k) = weights.iter().position(|w| !w.is_finite()) {
            return Err(invalid(format!("{whose}: morph weight {k} is not finite")));
        }
        node.weights = weights;
    }
    Ok(skins)
}

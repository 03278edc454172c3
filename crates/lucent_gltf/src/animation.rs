//! glTF animations → [`lucent_scene::AnimationClip`]s of node transforms.
//!
//! Every channel's sampler is read through the checked accessor reader: input SCALAR
//! (strictly increasing, finite), output VEC3 (translation, scale) or VEC4 (rotation)
//! with one value per key, three for CUBICSPLINE (in-tangent, value, out-tangent).
//! glTF asks for FLOAT (and normalized integers for rotations); other component types
//! are read leniently as numbers (normalized ones mapped to [-1, 1] or [0, 1]).
//! Channels animating morph `weights` read SCALAR outputs, one weight per morph target
//! of the node's mesh per value; such a channel on a node without morph targets, and
//! channels whose node is not part of the imported scene, are skipped with a warning.

use crate::accessor::Reader;
use crate::error::GltfError;
use gltf::json;
use gltf::json::accessor::Type;
use gltf::json::animation::{Interpolation as GltfInterpolation, Property as GltfProperty};
use gltf::json::validation::Checked;
use lucent_scene::AnimationClip;
use lucent_scene::animation::{Channel, Interpolation, Keyframes, Property};

/// An imported animation: a clip whose channel targets index [`ImportedAnimation::nodes`].
#[derive(Clone, Debug, PartialEq)]
pub struct ImportedAnimation {
    /// The clip (`Channel::target` indexes `nodes`).
    pub clip: AnimationClip,
    /// The glTF node each target index names.
    pub nodes: Vec<usize>,
}

/// Converts every animation of `root`; `in_scene[i]` says whether node `i` is imported.
pub(crate) fn convert(
    reader: &mut Reader,
    root: &json::Root,
    in_scene: &[bool],
    tree: &[crate::Node],
    warnings: &mut Vec<String>,
) -> Result<Vec<ImportedAnimation>, GltfError> {
    let file = reader.file;
    let mut animations = Vec::new();
    for (a, animation) in root.animations.iter().enumerate() {
        let name = animation
            .name
            .clone()
            .unwrap_or_else(|| format!("animation {a}"));
        let error = |channel: usize, message: String| GltfError::Animation {
            file: file.to_owned(),
            animation: a,
            channel,
            message,
        };
        let mut nodes: Vec<usize> = Vec::new();
        let mut channels = Vec::new();
        for (c, channel) in animation.channels.iter().enumerate() {
            let node = channel.target.node.value();
            let property = match channel.target.path {
                Checked::Valid(GltfProperty::Translation) => Property::Translation,
                Checked::Valid(GltfProperty::Rotation) => Property::Rotation,
                Checked::Valid(GltfProperty::Scale) => Property::Scale,
                Checked::Valid(GltfProperty::MorphTargetWeights) => {
                    let targets = tree.get(node).map_or(0, |n| n.weights.len());
                    if targets == 0 {
                        warnings.push(format!(
                            "animation {a} channel {c}: node {node} has no morph targets; skipped"
                        ));
                        continue;
                    }
                    Property::Weights(targets)
                }
                Checked::Invalid => return Err(error(c, "invalid target path".into())),
            };
            if !in_scene.get(node).copied().unwrap_or(false) {
                warnings.push(format!(
                    "animation {a} channel {c}: node {node} is not in the imported scene; skipped"
                ));
                continue;
            }
            let sampler = animation
                .samplers
                .get(channel.sampler.value())
                .ok_or_else(|| {
                    error(
                        c,
                        format!("sampler {} does not exist", channel.sampler.value()),
                    )
                })?;
            let interpolation = match sampler.interpolation {
                Checked::Valid(GltfInterpolation::Step) => Interpolation::Step,
                Checked::Valid(GltfInterpolation::Linear) => Interpolation::Linear,
                Checked::Valid(GltfInterpolation::CubicSpline) => Interpolation::CubicSpline,
                Checked::Invalid => return Err(error(c, "invalid interpolation".into())),
            };
            let (times, _) =
                reader.floats(sampler.input.value(), &[Type::Scalar], "sampler input")?;
            let ty = match property {
                Property::Rotation => Type::Vec4,
                Property::Weights(_) => Type::Scalar,
                _ => Type::Vec3,
            };
            let (values, _) = reader.floats(sampler.output.value(), &[ty], "sampler output")?;
            let keyframes = Keyframes::new(property, interpolation, times, values)
                .map_err(|e| error(c, e.to_string()))?;
            let target = match nodes.iter().position(|&n| n == node) {
                Some(t) => t,
                None => {
                    nodes.push(node);
                    nodes.len() - 1
                }
            };
            channels.push(Channel { target, keyframes });
        }
        animations.push(ImportedAnimation {
            clip: AnimationClip { name, channels },
            nodes,
        });
    }
    Ok(animations)
}

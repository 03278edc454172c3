//! Whether an entity can be drawn this frame: the rules `sync_instances` checks before
//! an entity enters the instance store (its components' `validate` rules, and that the
//! stores hold what its material and mesh name).

use crate::error::RenderError;
use lucent_scene::{
    GlobalTransform, Material, MeshHandle, MorphWeights, SkinPose, SkinnedMesh, Textures, Transform,
};

/// The deformation components of an entity: its skin, its pose (only with a skin) and
/// its morph weights.
pub(crate) type Deform<'a> = (
    Option<&'a SkinnedMesh>,
    Option<&'a SkinPose>,
    Option<&'a MorphWeights>,
);

/// Why an entity cannot be drawn this frame (an unknown mesh or texture, a mesh lacking
/// what its textures read, an invalid component or deformation), or `None` when it can.
/// `label` names the entity.
#[allow(clippy::too_many_arguments)]
pub(crate) fn why_not_drawable(
    label: impl Fn() -> String,
    mesh: MeshHandle,
    data: Option<&lucent_scene::Mesh>,
    textures: Option<&Textures>,
    transform: &Transform,
    global: &GlobalTransform,
    material: &Material,
    (skin, pose, weights): Deform<'_>,
) -> Option<RenderError> {
    let Some(data) = data else {
        return Some(RenderError::MissingMesh {
            entity: label(),
            mesh: mesh.0,
        });
    };
    let invalid = lucent_scene::check_placement(Some(transform), global)
        .and_then(|()| material.validate())
        .and_then(|()| {
            let problem = lucent_scene::deform::deform_problem(data, skin.zip(pose), weights);
            problem.map_or(Ok(()), Err)
        })
        .err()
        .map(|reason| RenderError::InvalidComponent {
            entity: label(),
            reason,
        });
    invalid.or_else(|| missing_for_textures(label, data, textures, material))
}

/// What `material`'s textures need that the mesh or the texture store lacks.
fn missing_for_textures(
    label: impl Fn() -> String,
    data: &lucent_scene::Mesh,
    textures: Option<&Textures>,
    material: &Material,
) -> Option<RenderError> {
    let set = super::textures::TextureSet::of(material);
    if set == super::textures::TextureSet::default() {
        return None;
    }
    let [set0, set1] = material.uv_sets_read();
    if set0 && data.uvs().is_none() {
        return Some(RenderError::MissingUvs {
            entity: label(),
            mesh: data.name().to_owned(),
        });
    }
    let lacks = if set1 && data.uvs1().is_none() {
        Some("texture coordinate set 1")
    } else if set.normal.is_some() && data.tangents().is_none() {
        Some("tangents")
    } else {
        None
    };
    if let Some(what) = lacks {
        return Some(RenderError::MissingAttribute {
            entity: label(),
            mesh: data.name().to_owned(),
            what,
        });
    }
    set.handles()
        .find(|&h| textures.and_then(|t| t.get(h)).is_none())
        .map(|h| RenderError::MissingTexture {
            entity: label(),
            texture: h.0,
        })
}

/// Removals of any component that makes an entity drawable.
#[derive(bevy_ecs::system::SystemParam)]
pub(crate) struct Removals<'w, 's> {
    pub meshes: bevy_ecs::prelude::RemovedComponents<'w, 's, MeshHandle>,
    pub transforms: bevy_ecs::prelude::RemovedComponents<'w, 's, Transform>,
    pub materials: bevy_ecs::prelude::RemovedComponents<'w, 's, Material>,
    pub skins: bevy_ecs::prelude::RemovedComponents<'w, 's, SkinnedMesh>,
    pub weights: bevy_ecs::prelude::RemovedComponents<'w, 's, MorphWeights>,
    pub shadowing: bevy_ecs::prelude::RemovedComponents<'w, 's, lucent_scene::Shadowing>,
    pub layers: bevy_ecs::prelude::RemovedComponents<'w, 's, lucent_scene::RenderLayers>,
}

//! [`Model::spawn`]: the imported scene as entities.

use crate::Model;
use crate::nodes::{Light, Node, walk};
use bevy_ecs::entity::Entity;
use bevy_ecs::name::Name;
use bevy_ecs::world::World;
use lucent_scene::glam::Vec3;
use lucent_scene::{
    AnimationPlayer, Camera, ChildOf, DirectionalLight, MeshHandle, Meshes, MorphWeights,
    PointLight, SkinnedMesh, SpotLight, TextureHandle, TextureSlot, Textures, Transform,
};

/// What [`Model::spawn`] created.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Spawned {
    /// The root entity: identity [`Transform`], [`Name`] = the model's name, a child of
    /// the `parent` given (if any); the scene's root nodes are its children.
    pub root: Entity,
    /// Every other entity spawned (one per node of the scene, plus one per primitive of
    /// nodes whose mesh has several), in spawn order; **the root is not included**, so
    /// `entities.len() == summary().entities`.
    pub entities: Vec<Entity>,
    /// Cameras spawned: 1 if the scene has any (only the first: every camera of a world
    /// draws, so more would split the image), else 0. [`Model::cameras`] has them all.
    pub cameras: usize,
    /// Lights spawned (every light of the scene).
    pub lights: usize,
    /// The entity of each glTF node (by node index), `None` for nodes outside the
    /// imported scene.
    pub nodes: Vec<Option<Entity>>,
}

/// The mesh and texture handles each imported model has added to a world, by model
/// (a resource [`Model::spawn`] keeps).
#[derive(bevy_ecs::resource::Resource, Default)]
struct ModelHandles(std::collections::HashMap<u64, Handles>);

/// Per primitive and per texture of one model: its handle in the world's store.
type Handles = (Vec<Option<MeshHandle>>, Vec<Option<TextureHandle>>);

impl Model {
    /// Spawns the imported scene into `world`, under `parent` if given.
    ///
    /// Every node becomes an entity with its local [`Transform`] (so `GlobalTransform`
    /// follows once `lucent_scene::propagate_transforms` runs), a [`Name`] (the glTF name
    /// or `node {i}`) and [`ChildOf`] its parent's entity. A node drawing one primitive
    /// carries its [`MeshHandle`] and `Material` itself; with several, each is a child
    /// entity with an identity transform. Each (mesh, primitive) is added to the
    /// [`Meshes`] resource, each texture to [`Textures`], once per world: later spawns
    /// of the same model (or a clone) reuse the handles, so its copies share meshes and
    /// draw instanced (both resources are inserted if missing). The first camera and
    /// every light are components of their node's entity, in the node's frame (at its
    /// origin, looking or shining along its −Z), so they follow the node as it is
    /// animated or as `parent` moves (SPEC §6). Entities drawing a morphed mesh get its
    /// `MorphWeights`; those drawing a skinned node's primitives a `SkinnedMesh` whose
    /// joints are the joint nodes' entities. The root also gets an `AnimationPlayer` of animation
    /// 0 when the file has animations ([`Model::player`]), and the world a private
    /// resource remembering the handles above. Nothing else is added: no default light,
    /// ambient or framing camera.
    pub fn spawn(&self, world: &mut World, parent: Option<Entity>) -> Spawned {
        world.get_resource_or_insert_with(Meshes::default);
        world.get_resource_or_insert_with(Textures::default);
        world.get_resource_or_insert_with(ModelHandles::default);
        // Meshes and textures this model already added to this world are reused, so
        // placing a model many times stores (and uploads, and instances) them once.
        let (mut mesh_handles, mut texture_handles) = world
            .get_resource::<ModelHandles>()
            .and_then(|cache| cache.0.get(&self.id).cloned())
            .unwrap_or_else(|| {
                (
                    vec![None; self.primitives.len()],
                    vec![None; self.textures.len()],
                )
            });
        // Handles removed from the stores since (`lucent_scene::remove_unused_assets`)
        // are added again; handles are never reused, so a live one is still ours.
        let meshes = world.resource::<Meshes>();
        for handle in &mut mesh_handles {
            if handle.is_some_and(|h| meshes.get(h).is_none()) {
                *handle = None;
            }
        }
        let textures = world.resource::<Textures>();
        for handle in &mut texture_handles {
            if handle.is_some_and(|h| textures.get(h).is_none()) {
                *handle = None;
            }
        }
        let mut root = world.spawn((Transform::IDENTITY, Name::new(self.name.clone())));
        if let Some(parent) = parent {
            root.insert(ChildOf(parent));
        }
        let root = root.id();
        let mut entities = Vec::new();
        let mut node_entities: Vec<Option<Entity>> = vec![None; self.nodes.len()];
        let mut cameras = 0;
        let mut lights = 0;
        // Skinned nodes and the entities drawing their primitives; their skins are
        // bound once every joint has an entity.
        let mut skinned: Vec<(usize, Vec<Entity>)> = Vec::new();
        for (i, parent_node, _) in walk(&self.nodes, &self.roots) {
            let Some(node) = self.nodes.get(i) else {
                continue;
            };
            let parent_entity = parent_node
                .and_then(|p| node_entities.get(p).copied().flatten())
                .unwrap_or(root);
            let entity = world
                .spawn((
                    node.transform,
                    Name::new(node.name.clone()),
                    ChildOf(parent_entity),
                ))
                .id();
            node_entities[i] = Some(entity);
            entities.push(entity);
            let handles = (&mut mesh_handles[..], &mut texture_handles[..]);
            let drawing = self.attach_primitives(world, node, entity, handles, &mut entities);
            if node.skin.is_some() {
                skinned.push((i, drawing));
            }
            if cameras == 0 && self.attach_camera(world, node, entity) {
                cameras += 1;
            }
            if self.attach_light(world, node, entity) {
                lights += 1;
            }
        }
        self.bind_skins(world, skinned, &node_entities);
        world.resource_scope(
            |world, mut cache: bevy_ecs::change_detection::Mut<ModelHandles>| {
                // Forget models none of whose meshes or textures are stored any more (a
                // reloaded file is a new model): the cache stays as small as the stores.
                let (meshes, textures) = (world.resource::<Meshes>(), world.resource::<Textures>());
                cache.0.retain(|_, (m, t)| {
                    m.iter().flatten().any(|&h| meshes.get(h).is_some())
                        || t.iter().flatten().any(|&h| textures.get(h).is_some())
                });
                cache.0.insert(self.id, (mesh_handles, texture_handles));
            },
        );
        let spawned = Spawned {
            root,
            entities,
            cameras,
            lights,
            nodes: node_entities,
        };
        // The first animation, ready to play, on the root.
        if let Some(player) = self.player(0, &spawned) {
            world.entity_mut(root).insert(player);
        }
        spawned
    }

    /// Draws `node`'s primitives: on `entity` itself when it has one, else on a child
    /// entity each (pushed to `entities`); those of a morphed node get its weights.
    /// Returns the entities that draw.
    fn attach_primitives(
        &self,
        world: &mut World,
        node: &Node,
        entity: Entity,
        (mesh_handles, texture_handles): (&mut [Option<MeshHandle>], &mut [Option<TextureHandle>]),
        entities: &mut Vec<Entity>,
    ) -> Vec<Entity> {
        let drawn: Vec<(MeshHandle, lucent_scene::Material)> = node
            .primitives
            .iter()
            .filter_map(|&p| self.instance(world, p, mesh_handles, texture_handles))
            .collect();
        let mut drawing = Vec::new();
        match drawn.as_slice() {
            [] => {}
            [(mesh, material)] => {
                world.entity_mut(entity).insert((*mesh, *material));
                drawing.push(entity);
            }
            several => {
                for (k, (mesh, material)) in several.iter().enumerate() {
                    let child = world
                        .spawn((
                            Transform::IDENTITY,
                            Name::new(format!("{} primitive {k}", node.name)),
                            ChildOf(entity),
                            *mesh,
                            *material,
                        ))
                        .id();
                    entities.push(child);
                    drawing.push(child);
                }
            }
        }
        if !node.weights.is_empty() {
            for &e in &drawing {
                world
                    .entity_mut(e)
                    .insert(MorphWeights(node.weights.clone()));
            }
        }
        drawing
    }

    /// Puts `node`'s camera on `entity`, in the node's frame (glTF's convention: at the
    /// origin looking down −Z, +Y up), so it follows the node; whether it had one.
    fn attach_camera(&self, world: &mut World, node: &Node, entity: Entity) -> bool {
        let Some(camera) = node.camera.and_then(|c| self.cameras.get(c)) else {
            return false;
        };
        world.entity_mut(entity).insert(Camera {
            projection: camera.projection,
            ..Camera::at_entity()
        });
        true
    }

    /// Puts `node`'s light on `entity`, in the node's frame (at the origin, shining
    /// along −Z), so it follows the node; whether it had one.
    fn attach_light(&self, world: &mut World, node: &Node, entity: Entity) -> bool {
        let Some(light) = node.light.and_then(|l| self.lights.get(l)) else {
            return false;
        };
        let mut e = world.entity_mut(entity);
        match *light {
            Light::Point(l) => e.insert(PointLight {
                position: Vec3::ZERO,
                ..l
            }),
            Light::Spot(l) => e.insert(SpotLight {
                position: Vec3::ZERO,
                direction: Vec3::NEG_Z,
                ..l
            }),
            Light::Directional(l) => e.insert(DirectionalLight {
                direction: Vec3::NEG_Z,
                ..l
            }),
        };
        true
    }

    /// Gives each entity drawing a skinned node's skinned primitive its `SkinnedMesh`,
    /// once every joint node has an entity.
    fn bind_skins(
        &self,
        world: &mut World,
        skinned: Vec<(usize, Vec<Entity>)>,
        node_entities: &[Option<Entity>],
    ) {
        for (i, drawing) in skinned {
            let Some(skin) = self.nodes[i].skin.and_then(|s| self.skins.get(s)) else {
                continue;
            };
            // Import checked that every joint is in the scene, so each has an entity.
            let joints: Option<Vec<Entity>> = skin
                .joints
                .iter()
                .map(|&j| node_entities.get(j).copied().flatten())
                .collect();
            let Some(joints) = joints else { continue };
            for e in drawing {
                let mesh = world.get::<MeshHandle>(e).copied();
                let has_skin = mesh
                    .and_then(|m| {
                        world
                            .resource::<Meshes>()
                            .get(m)
                            .map(|m| m.skin().is_some())
                    })
                    .unwrap_or(false);
                if has_skin {
                    world.entity_mut(e).insert(SkinnedMesh {
                        joints: joints.clone(),
                        inverse_bind_matrices: skin.inverse_bind_matrices.clone(),
                    });
                }
            }
        }
    }

    /// A player of animation `index` (at time 0, playing, looping) for the entities of
    /// `spawned`; `None` for an unknown animation or one whose nodes were not spawned.
    /// [`Model::spawn`] puts animation 0's on the root; replace it to play another.
    pub fn player(&self, index: usize, spawned: &Spawned) -> Option<AnimationPlayer> {
        let animation = self.animations.get(index)?;
        let targets = animation
            .nodes
            .iter()
            .map(|&n| spawned.nodes.get(n).copied().flatten())
            .collect::<Option<Vec<Entity>>>()?;
        Some(AnimationPlayer::new(
            std::sync::Arc::new(animation.clip.clone()),
            targets,
        ))
    }

    /// The mesh handle and material (texture handle filled in) of primitive `p`,
    /// adding the mesh and texture to the world's stores on first use.
    fn instance(
        &self,
        world: &mut World,
        p: usize,
        mesh_handles: &mut [Option<MeshHandle>],
        texture_handles: &mut [Option<TextureHandle>],
    ) -> Option<(MeshHandle, lucent_scene::Material)> {
        let primitive = self.primitives.get(p)?;
        let imported = self.materials.get(primitive.material)?;
        // A cached handle is used only if the world's store still holds this very mesh
        // (a store replaced since would make it name another, or nothing).
        let cached = mesh_handles.get(p).copied().flatten().filter(|&h| {
            world
                .get_resource::<Meshes>()
                .and_then(|m| m.get(h))
                .is_some_and(|m| m == &*primitive.mesh)
        });
        let mesh = match cached {
            Some(handle) => handle,
            None => {
                let handle = world
                    .get_resource_or_insert_with(Meshes::default)
                    .add((*primitive.mesh).clone());
                if let Some(slot) = mesh_handles.get_mut(p) {
                    *slot = Some(handle);
                }
                handle
            }
        };
        let mut material = imported.material;
        // A texture needs its texture coordinates, a normal map tangents too; without
        // them the primitive is drawn without it (a warning said so at import).
        let mut handle_of = |slot: TextureSlot, t: Option<usize>| {
            let t = t.filter(|_| imported.can_draw(slot, &primitive.mesh))?;
            let texture = self.textures.get(t)?;
            if let Some(handle) = texture_handles.get(t).copied().flatten()
                && world
                    .get_resource::<Textures>()
                    .and_then(|s| s.shared(handle))
                    .is_some_and(|stored| std::sync::Arc::ptr_eq(&stored, texture))
            {
                return Some(handle);
            }
            let handle = world
                .get_resource_or_insert_with(Textures::default)
                .add_shared(texture.clone());
            if let Some(slot) = texture_handles.get_mut(t) {
                *slot = Some(handle);
            }
            Some(handle)
        };
        let diffuse = handle_of(TextureSlot::Diffuse, imported.texture);
        let emissive = handle_of(TextureSlot::Emissive, imported.emissive_texture);
        let normal = handle_of(TextureSlot::Normal, imported.normal_texture);
        let metallic_roughness = handle_of(
            TextureSlot::MetallicRoughness,
            imported.metallic_roughness_texture,
        );
        let occlusion = handle_of(TextureSlot::Occlusion, imported.occlusion_texture);
        material.diffuse_texture = diffuse;
        material.emissive_texture = emissive;
        material.maps.normal = normal;
        material.maps.metallic_roughness = metallic_roughness;
        material.maps.occlusion = occlusion;
        // A slot without its texture reads nothing: its transform is dropped, so an
        // untextured primitive keeps the plain pipelines.
        for slot in TextureSlot::ALL {
            let has = match slot {
                TextureSlot::Diffuse => diffuse.is_some(),
                TextureSlot::Emissive => emissive.is_some(),
                TextureSlot::Normal => normal.is_some(),
                TextureSlot::MetallicRoughness => metallic_roughness.is_some(),
                TextureSlot::Occlusion => occlusion.is_some(),
            };
            if !has {
                material.maps.uv[slot as usize] = lucent_scene::UvTransform::IDENTITY;
            }
        }
        Some((mesh, material))
    }
}

//! The retained instance store: one slot per drawable entity, updated only where the
//! scene changed.
//!
//! An entity is drawable when it has a [`MeshHandle`], a [`Transform`] and a
//! [`Material`]. [`sync_instances`] runs every frame, but touches only entities whose
//! components were added, changed or removed since the last frame (bevy_ecs change
//! detection): each gets an [`InstanceRecord`] (what the queue systems need: mesh,
//! pipeline axes, world bounds) and its 128-byte [`InstanceData`] in the instance
//! buffer. Materials are shared: equal materials use one slot of the material buffer
//! (reference-counted), so entities that differ only in colour share a pipeline and
//! a static scene with four colours uploads four materials, once.
//!
//! What it does not do: decide visibility or order (that is `queue`), or upload meshes
//! (that is `mesh_buffers`, on first use by a visible draw).

use super::drawable::{Deform, Removals};
use crate::error::RenderError;
use crate::gpu::array::GpuArray;
use crate::gpu::data::{InstanceData, MaterialData};
use crate::pipeline::{Alpha, Faces, LightKinds, PipelineKey};
use bevy_ecs::entity::EntityHashMap;
use bevy_ecs::name::Name;
use bevy_ecs::prelude::*;
use lucent_scene::{
    Aabb, GlobalTransform, InheritedVisibility, Material, MeshHandle, Meshes, MorphWeights,
    SkinPose, SkinnedMesh, Textures, Transform, WorldBounds,
};
use rustc_hash::FxHashMap as HashMap;

/// What the queue systems need to know about one drawable entity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct InstanceRecord {
    pub entity: Entity,
    pub mesh: MeshHandle,
    /// The pipeline of its (first) draw, without the frame's light kinds (see
    /// [`InstanceRecord::key`]). Blended two-sided entities draw twice: back faces with
    /// `faces = Back`, then this key's front faces.
    pub key: PipelineKey,
    pub texture: super::textures::TextureSet,
    pub blended: bool,
    pub two_sided: bool,
    pub bounds: Aabb,
    /// `lucent_scene::Shadowing`: it casts shadows, and shadows fall on it.
    pub shadowing: lucent_scene::Shadowing,
    /// `lucent_scene::RenderLayers`: the cameras that draw it.
    pub layers: u32,
    material_slot: u32,
    /// Joint matrices and morph weights of a deformed instance.
    pose: Option<super::poses::PoseRange>,
    /// Its transform, for cluster culling (`None`: deformed, or a singular transform).
    pub frame: Option<super::clusters::InstanceFrame>,
}

impl InstanceRecord {
    /// The pipeline drawing this instance's `faces` under the frame's light kinds.
    fn key(&self, lights: LightKinds, faces: Faces) -> PipelineKey {
        let mut key = self.key;
        if !key.unlit {
            key.lights = LightKinds {
                shadows: false,
                ..lights
            };
        }
        key.faces = faces;
        // The record's key has `shadows` set where the entity receives them.
        key.with_shadows(lights.shadows && self.key.shadows)
    }

    /// The pipeline of this instance's (front or only) draw under the frame's lights.
    pub fn draw_key(&self, lights: LightKinds) -> PipelineKey {
        self.key(lights, self.key.faces)
    }

    /// The back-face pipeline of a two-sided blended instance.
    pub fn back_key(&self, lights: LightKinds) -> PipelineKey {
        self.key(lights, Faces::Back)
    }
}

/// Materials by value, each stored once in the material buffer.
pub(crate) struct MaterialTable {
    pub gpu: GpuArray<MaterialData>,
    by_bits: HashMap<[u32; 64], u32>,
    refs: Vec<u32>,
    free: Vec<u32>,
}

impl Default for MaterialTable {
    fn default() -> Self {
        Self {
            gpu: GpuArray::new("materials"),
            by_bits: HashMap::default(),
            refs: Vec::new(),
            free: Vec::new(),
        }
    }
}

impl MaterialTable {
    /// The slot holding `data`, stored now if no entity uses it yet.
    fn acquire(&mut self, data: MaterialData) -> u32 {
        let bits = data.bits();
        if let Some(&slot) = self.by_bits.get(&bits) {
            self.refs[slot as usize] += 1;
            return slot;
        }
        let slot = self.free.pop().unwrap_or(self.refs.len() as u32);
        if slot as usize == self.refs.len() {
            self.refs.push(0);
        }
        self.refs[slot as usize] = 1;
        self.by_bits.insert(bits, slot);
        self.gpu.set(slot, data, data);
        slot
    }

    fn release(&mut self, slot: u32) {
        let refs = &mut self.refs[slot as usize];
        *refs -= 1;
        if *refs == 0 {
            let bits = self.gpu.as_slice()[slot as usize].bits();
            self.by_bits.remove(&bits);
            self.free.push(slot);
        }
    }
}

/// What culling reads per slot, packed densely so the per-frame frustum loop streams
/// through memory.
#[derive(Clone, Copy, Debug)]
pub(crate) struct CullEntry {
    pub bounds: Aabb,
    pub kind: SlotKind,
    /// Instances with equal classes draw alike (same pipeline key without lights,
    /// mesh, texture and sidedness), so consecutive ones can share an instanced draw.
    pub class: u32,
    /// The entity's render layers (a camera draws it when they meet its own).
    pub layers: u32,
}

/// Whether a slot is free, opaque or blended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum SlotKind {
    Free,
    Opaque,
    Blended,
}

/// Every drawable entity's slot, record and GPU data.
#[derive(Resource)]
pub(crate) struct Instances {
    /// By slot; `None` for a free slot.
    pub records: Vec<Option<InstanceRecord>>,
    /// By slot, parallel to `records`.
    pub cull: Vec<CullEntry>,
    /// Blended instances.
    pub blended: usize,
    /// Draw classes by what they are (never freed: one per distinct combination).
    classes: HashMap<(PipelineKey, MeshHandle, super::textures::TextureSet, bool), u32>,
    slots: EntityHashMap<u32>,
    free: Vec<u32>,
    pub data: GpuArray<InstanceData>,
    pub materials: MaterialTable,
    pub poses: super::poses::PoseStore,
    /// A blended instance was added, removed or changed material this frame (the
    /// transparent membership must be rebuilt).
    pub transparent_membership_changed: bool,
    /// A blended instance moved this frame (its sort key changed).
    pub transparent_moved: bool,
    /// An opaque instance was added, removed or changed pipeline, mesh or texture this
    /// frame (the opaque groups must be rebuilt).
    pub opaque_membership_changed: bool,
    /// An opaque instance moved or changed colour this frame (only its instance data
    /// changes, unless it entered or left the view).
    pub opaque_moved: bool,
    /// Entities that could not be drawn last frame, checked again every frame.
    invalid: Vec<Entity>,
    /// Slots added, removed or changed since the last frame (maybe repeated): what
    /// culling re-tests when the camera kept still.
    pub dirty_slots: Vec<u32>,
    /// The mesh and texture stores' removal counts at the last sync.
    seen_removals: (u64, u64),
}

impl Default for Instances {
    fn default() -> Self {
        Self {
            records: Vec::new(),
            cull: Vec::new(),
            blended: 0,
            classes: HashMap::default(),
            slots: EntityHashMap::default(),
            free: Vec::new(),
            data: GpuArray::new("instances"),
            materials: MaterialTable::default(),
            poses: Default::default(),
            transparent_membership_changed: false,
            transparent_moved: false,
            opaque_membership_changed: false,
            opaque_moved: false,
            invalid: Vec::new(),
            dirty_slots: Vec::new(),
            seen_removals: (0, 0),
        }
    }
}

impl Instances {
    /// Drawable entities.
    pub fn count(&self) -> usize {
        self.slots.len()
    }

    /// Bytes this store holds on the CPU and on the GPU.
    pub fn memory(&self) -> (u64, u64) {
        let records = self.records.capacity() * std::mem::size_of::<Option<InstanceRecord>>()
            + self.cull.capacity() * std::mem::size_of::<CullEntry>();
        // An entity → slot entry, with hashbrown's control byte.
        let map = self.slots.capacity() * (std::mem::size_of::<(Entity, u32)>() + 1);
        let free = self.free.capacity() * 4;
        let (data_cpu, data_gpu) = self.data.memory();
        let (material_cpu, material_gpu) = self.materials.gpu.memory();
        let (pose_cpu, pose_gpu) = self.poses.gpu.memory();
        (
            (records + map + free) as u64 + data_cpu + material_cpu + pose_cpu,
            data_gpu + material_gpu + pose_gpu,
        )
    }

    /// Forgets the changes of the last frame; called once a frame has used them. A
    /// failed frame keeps them, so the next frame still reacts.
    pub fn clear_changes(&mut self) {
        self.transparent_membership_changed = false;
        self.transparent_moved = false;
        self.opaque_membership_changed = false;
        self.opaque_moved = false;
        self.dirty_slots.clear();
    }

    /// World-space vertex positions of the deformed instance in `slot` (its joint
    /// matrices and morph weights as uploaded), or `None` when it is not deformed.
    pub fn deformed_positions(
        &self,
        slot: u32,
        mesh: &lucent_scene::Mesh,
    ) -> Option<Vec<glam::Vec3>> {
        let record = self.record(slot)?;
        let range = record.pose?;
        let poses = self.poses.gpu.as_slice();
        let at = range.offset as usize;
        let joints: Vec<glam::Mat4> = (0..range.joints as usize)
            .map(|j| {
                let c = &poses[at + 4 * j..at + 4 * j + 4];
                glam::Mat4::from_cols(c[0].into(), c[1].into(), c[2].into(), c[3].into())
            })
            .collect();
        let base = at + 4 * range.joints as usize;
        let weights: Vec<f32> = (0..range.targets as usize)
            .map(|k| poses[base + k / 4][k % 4])
            .collect();
        let model = glam::Mat4::from_cols_array_2d(&self.data.as_slice().get(slot as usize)?.model);
        let skin = record.key.skinned.then_some(joints.as_slice());
        Some(lucent_scene::deform::deform_points(
            mesh, skin, &weights, &model,
        ))
    }

    /// The record of `slot` (which the queue systems only take from live records).
    pub fn record(&self, slot: u32) -> Option<&InstanceRecord> {
        self.records.get(slot as usize).and_then(Option::as_ref)
    }

    fn remove(&mut self, entity: Entity) {
        let Some(slot) = self.slots.remove(&entity) else {
            return;
        };
        if let Some(record) = self.records[slot as usize].take() {
            self.materials.release(record.material_slot);
            if let Some(pose) = record.pose {
                self.poses.release(pose);
            }
            self.note_change(&record, true);
            self.blended -= record.blended as usize;
        }
        self.cull[slot as usize].kind = SlotKind::Free;
        self.free.push(slot);
        self.dirty_slots.push(slot);
    }

    fn note_change(&mut self, record: &InstanceRecord, membership: bool) {
        if record.blended {
            if membership {
                self.transparent_membership_changed = true;
            } else {
                self.transparent_moved = true;
            }
        } else if membership {
            self.opaque_membership_changed = true;
        } else {
            self.opaque_moved = true;
        }
    }

    fn upsert(
        &mut self,
        record: InstanceRecord,
        transform: &GlobalTransform,
        material: &Material,
        pose: Option<(&[glam::Mat4], &[f32])>,
    ) {
        let material_slot = self.materials.acquire(MaterialData::new(material));
        let old_pose = self
            .slots
            .get(&record.entity)
            .and_then(|&slot| self.records[slot as usize].as_ref())
            .and_then(|r| r.pose);
        let pose = match pose {
            Some((matrices, weights)) => Some(self.poses.write(old_pose, matrices, weights)),
            None => {
                if let Some(old) = old_pose {
                    self.poses.release(old);
                }
                None
            }
        };
        let record = InstanceRecord {
            material_slot,
            pose,
            ..record
        };
        let slot = match self.slots.get(&record.entity) {
            Some(&slot) => slot,
            None => {
                let slot = self.free.pop().unwrap_or(self.records.len() as u32);
                if slot as usize == self.records.len() {
                    self.records.push(None);
                    self.cull.push(CullEntry {
                        bounds: record.bounds,
                        kind: SlotKind::Free,
                        class: 0,
                        layers: 0,
                    });
                }
                self.slots.insert(record.entity, slot);
                slot
            }
        };
        let next = self.classes.len() as u32;
        let class = *self
            .classes
            .entry((record.key, record.mesh, record.texture, record.two_sided))
            .or_insert(next);
        self.cull[slot as usize] = CullEntry {
            class,
            layers: record.layers,
            bounds: record.bounds,
            kind: if record.blended {
                SlotKind::Blended
            } else {
                SlotKind::Opaque
            },
        };
        self.blended += record.blended as usize;
        self.dirty_slots.push(slot);
        match self.records[slot as usize].replace(record) {
            Some(old) => {
                self.blended -= old.blended as usize;
                self.materials.release(old.material_slot);
                let membership = old.blended != record.blended
                    || old.key != record.key
                    || old.mesh != record.mesh
                    || old.texture != record.texture
                    || old.shadowing != record.shadowing
                    || old.layers != record.layers;
                self.note_change(&old, membership);
                self.note_change(&record, membership);
            }
            None => self.note_change(&record, true),
        }
        let fields = pose.map_or([0; 3], |p| p.shader_fields());
        let data = InstanceData::new(transform, material_slot, fields);
        self.data.set(slot, data, data);
    }
}

/// Brings the instance store up to date with the entities added, changed or removed
/// since the last frame; every other entity costs nothing here.
///
/// An entity that cannot be drawn (its mesh or a texture is not in the store, its mesh
/// lacks what its material reads, or its transform or material fails `validate`) is
/// left out and listed in `FrameStats::skipped` (printed once on stderr), by `Name`
/// when it has one, every frame until it is fixed; under `RenderOptions::strict` it
/// fails the frame instead. The other entities are brought up to date either way.
#[allow(clippy::type_complexity, clippy::too_many_arguments)]
pub(crate) fn sync_instances(
    meshes: Option<Res<Meshes>>,
    textures: Option<Res<Textures>>,
    options: Option<Res<crate::options::RenderOptions>>,
    mut stats: ResMut<crate::stats::FrameStats>,
    mut reported: ResMut<crate::stats::Reported>,
    drawables: Query<(
        Entity,
        &MeshHandle,
        &Transform,
        &GlobalTransform,
        &Material,
        Option<&WorldBounds>,
        (
            Option<&SkinnedMesh>,
            Option<&SkinPose>,
            Option<&MorphWeights>,
            Option<&InheritedVisibility>,
            Option<&Name>,
            Option<&lucent_scene::Shadowing>,
            Option<&lucent_scene::RenderLayers>,
        ),
    )>,
    changed: Query<
        Entity,
        (
            With<MeshHandle>,
            With<Transform>,
            With<Material>,
            Or<(
                Changed<MeshHandle>,
                Changed<GlobalTransform>,
                Changed<Material>,
                Changed<WorldBounds>,
                Changed<SkinnedMesh>,
                Changed<SkinPose>,
                Changed<MorphWeights>,
                Changed<InheritedVisibility>,
                Changed<lucent_scene::Shadowing>,
                Changed<lucent_scene::RenderLayers>,
            )>,
        ),
    >,
    mut removals: Removals,
    mut instances: ResMut<Instances>,
) -> Result<(), RenderError> {
    let instances = &mut *instances;
    let removed: Vec<Entity> = removals
        .meshes
        .read()
        .chain(removals.transforms.read())
        .chain(removals.materials.read())
        .collect();
    for entity in removed {
        if !drawables.contains(entity) {
            instances.remove(entity);
        }
    }
    // An entity that lost its skin or weights is still drawable, undeformed.
    let mut pending = std::mem::take(&mut instances.invalid);
    pending.extend(
        removals
            .skins
            .read()
            .chain(removals.weights.read())
            .chain(removals.shadowing.read())
            .chain(removals.layers.read()),
    );
    // Meshes or textures removed from their stores (unchecked): the entities still
    // drawing them are checked again (and left out, or fail a strict frame).
    let removals_now = (
        meshes.as_deref().map_or(0, Meshes::removals),
        textures.as_deref().map_or(0, Textures::removals),
    );
    if removals_now != instances.seen_removals {
        instances.seen_removals = removals_now;
        pending.extend(instances.records.iter().flatten().filter_map(|r| {
            let mesh_gone = meshes.as_deref().is_none_or(|m| m.get(r.mesh).is_none());
            let texture_gone = r
                .texture
                .handles()
                .any(|h| textures.as_deref().is_none_or(|t| t.get(h).is_none()));
            (mesh_gone || texture_gone).then_some(r.entity)
        }));
    }
    let mut first_error = None;
    let strict = options.is_some_and(|o| o.strict);
    // Each entity once, whether it changed, waits from an earlier frame, or both.
    let mut due: Vec<Entity> = changed.iter().chain(pending).collect();
    due.sort_unstable();
    due.dedup();
    for entity in due {
        let Ok((
            entity,
            &mesh,
            transform,
            global,
            material,
            bounds,
            (skin, pose, weights, visibility, name, shadowing, layers),
        )) = drawables.get(entity)
        else {
            continue;
        };
        let label = || lucent_scene::entity_label(entity, name);
        // Hidden: out of the store (not drawn, sorted or uploaded) until shown again.
        if visibility.is_some_and(|v| !v.0) {
            instances.remove(entity);
            continue;
        }
        // `SkinPose` outlives a removed `SkinnedMesh`: it counts only with the skin.
        let pose = pose.filter(|_| skin.is_some());
        let data = meshes.as_deref().and_then(|m| m.get(mesh));
        let problem = super::drawable::why_not_drawable(
            label,
            mesh,
            data,
            textures.as_deref(),
            transform,
            global,
            material,
            (skin, pose, weights),
        );
        let (Some(data), None) = (data, &problem) else {
            // Not drawable: forget any earlier record and ask again next frame.
            instances.remove(entity);
            // (Each entity comes through once a frame, so no duplicate is pushed.)
            instances.invalid.push(entity);
            match problem {
                Some(problem) if strict => {
                    first_error.get_or_insert(problem);
                }
                Some(problem) => reported.skip(&mut stats, label(), problem.reason()),
                None => {}
            }
            continue;
        };

        let deform = (skin, pose, weights);
        let (mut record, pose_data) =
            record_of(entity, mesh, data, global, material, bounds, deform);
        record.shadowing = shadowing.copied().unwrap_or_default();
        record.layers = layers.copied().unwrap_or_default().0;
        record.key = record.key.with_shadows(record.shadowing.receives_shadows);
        instances.upsert(record, global, material, pose_data);
    }
    first_error.map_or(Ok(()), Err)
}

/// An instance's joint matrices and morph weights.
type PoseData<'a> = (&'a [glam::Mat4], &'a [f32]);

/// The record of a drawable entity and, when it is skinned or morphed, its joint
/// matrices and morph weights.
fn record_of<'a>(
    entity: Entity,
    mesh: MeshHandle,
    data: &lucent_scene::Mesh,
    global: &GlobalTransform,
    material: &Material,
    bounds: Option<&WorldBounds>,
    (skin, pose, weights): Deform<'a>,
) -> (InstanceRecord, Option<PoseData<'a>>) {
    let bounds = match bounds {
        Some(b) => b.0,
        None => lucent_scene::deform::deformed_bounds(data, &global.0, pose, weights),
    };
    let skinned = skin.is_some() && data.skin().is_some();
    let morphed = weights.is_some() && !data.morph_targets().is_empty();
    let pose_data = (skinned || morphed).then(|| {
        let matrices = match (skinned, pose) {
            (true, Some(p)) => p.matrices.as_slice(),
            _ => &[],
        };
        let w = match (morphed, weights) {
            (true, Some(w)) => w.0.as_slice(),
            _ => &[],
        };
        (matrices, w)
    });
    let blended = material.is_blended();
    let alpha = Alpha::of(material.alpha_mode);
    let faces = match (blended, material.two_sided) {
        (false, false) => Faces::Front,
        (false, true) => Faces::Both,
        (true, _) => Faces::Front,
    };
    let record = InstanceRecord {
        entity,
        mesh,
        key: PipelineKey::for_material(material, LightKinds::NONE, alpha, faces)
            .with_deform(skinned, morphed),
        texture: super::textures::TextureSet::of(material),
        blended,
        two_sided: material.two_sided,
        bounds,
        shadowing: lucent_scene::Shadowing::BOTH,
        layers: lucent_scene::RenderLayers::default().0,
        material_slot: 0,
        pose: None,
        frame: (!skinned && !morphed)
            .then(|| super::clusters::InstanceFrame::of(&global.0))
            .flatten(),
    };
    (record, pose_data)
}

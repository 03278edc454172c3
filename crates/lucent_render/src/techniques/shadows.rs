//! Shadow maps (SPEC §9): for every view of every light with shadows (the layers
//! `view/shadows.rs` fitted), the casters whose world box meets the view's frustum are
//! drawn, depth only, into the view's layer before the opaque pass: both faces, or only
//! those turned from the light for a closed, undeformed caster other than `Mask`.
//!
//! Only what changed is drawn again: a layer is re-rendered when its view moved (a
//! cascade refitted to the camera, a light that moved), when the array was made anew,
//! or when an instance that changed this frame — moved, added, removed, restyled — is
//! a caster inside the view or was one of the casters it holds; every other layer is
//! reused as it is (`FrameStats::shadow_maps_reused`). So a static scene under an
//! orbiting camera renders no spot or point map after its first frame, and no work at
//! all runs while no light has shadows.
//!
//! Opaque and `Mask` casters draw their depth. While a translucent caster (`Blend`,
//! `Premultiplied`, `Multiply`) casts, each drawn layer also gets two more passes: the
//! translucent casters' nearest depth, and their transmittance multiplied into a
//! colour layer cleared to white, depth tested against the opaque casters' depth (so
//! only those in front of every opaque caster count; the product needs no sort).

use super::Technique;
use crate::assets::Instances;
use crate::error::{RenderError, missing};
use crate::gpu::array::GpuArray;
use crate::gpu::data::FrameUniform;
use crate::phase::items::DrawItem;
use crate::phase::record::{PassContext, PassTargets};
use crate::pipeline::{DrawVariant, PipelineKey};
use crate::queue::draw_preparer::DrawPreparer;
use crate::queue::frustum::Frustum;
use crate::schedule::{TechniqueSet, frame_ok, timed};
use crate::view::frame::PreparedView;
use crate::view::shadows::ShadowInputs;
use bevy_ecs::prelude::*;
use lucent_scene::MeshHandle;
use lucent_scene::shadow_views::ShadowLayoutKind;
use rustc_hash::FxHashMap as HashMap;

/// Shadows in the frame: their resource and systems.
pub(crate) const TECHNIQUE: Technique = Technique {
    install: |world| world.insert_resource(ShadowPasses::default()),
    per_view: |world, stash| stash.exchange_default::<ShadowPasses>(world),
    add_systems,
    after_readback: |_, _| Ok(()),
    forget: |world| {
        if let Some(mut passes) = world.get_resource_mut::<ShadowPasses>() {
            passes.forget();
        }
    },
};

fn add_systems(schedule: &mut Schedule) {
    schedule.add_systems(
        (
            (timed!(prepare_shadow_draws), timed!(shadow_pass))
                .chain()
                .run_if(active),
            release_shadows.run_if(frame_ok).run_if(not(active)),
        )
            .in_set(TechniqueSet::Prepare),
    );
}

/// Whether a light has shadows this frame.
fn active(inputs: Option<Res<ShadowInputs>>) -> bool {
    inputs.is_some_and(|i| !i.lights.is_empty())
}

/// What a layer holds.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Signature {
    /// The view's world-to-clip matrix, bit for bit.
    world: [u32; 16],
    resolution: u32,
    generation: u64,
}

/// One layer of the map array: what it holds, the casters drawn into it, and the
/// frame uniform its pass draws with.
struct Layer {
    signature: Option<Signature>,
    /// Slots drawn into it, ascending.
    casters: Vec<u32>,
    uniform: wgpu::Buffer,
    group: wgpu::BindGroup,
}

/// One layer to draw this frame.
struct Planned {
    layer: usize,
    resolution: u32,
    /// Opaque and mask casters, their depth.
    items: Vec<DrawItem>,
    /// Translucent casters: their depth, and their transmittance.
    translucent_depth: Vec<DrawItem>,
    transmit: Vec<DrawItem>,
    /// Where its entries start in the shadow draw list.
    base: u32,
    timed_as: &'static str,
}

/// The shadow technique's state between frames.
#[derive(Resource)]
pub(crate) struct ShadowPasses {
    layers: Vec<Layer>,
    list: GpuArray<u32>,
    /// Group 1 over the instance store's buffers and `list`, with the buffers it was
    /// made over (remade when one is replaced).
    instance_group: Option<(wgpu::BindGroup, [wgpu::Buffer; 4])>,
    plan: Vec<Planned>,
}

impl Default for ShadowPasses {
    fn default() -> Self {
        Self {
            layers: Vec::new(),
            list: GpuArray::new("shadow draw list"),
            instance_group: None,
            plan: Vec::new(),
        }
    }
}

impl ShadowPasses {
    /// Every layer is drawn again next frame (a failed frame left them unknown).
    fn forget(&mut self) {
        for layer in &mut self.layers {
            layer.signature = None;
        }
        self.plan.clear();
    }
}

/// What makes casters share a draw: the transmittance pipeline of a translucent one,
/// the depth pipeline, the mesh, the textures (mask and translucent casters).
type Group = (
    Option<PipelineKey>,
    PipelineKey,
    MeshHandle,
    Option<crate::assets::TextureSet>,
);

/// The pass name each kind of map is timed under (`FrameStats::gpu_us`).
fn timed_as(kind: ShadowLayoutKind) -> &'static str {
    match kind {
        ShadowLayoutKind::Cascades => "shadow_directional",
        ShadowLayoutKind::Perspective => "shadow_spot",
        ShadowLayoutKind::Cube => "shadow_point",
    }
}

/// Decides which layers to draw, culls and groups their casters, and makes their
/// streams, pipelines, draw list and uniforms ready.
pub(crate) fn prepare_shadow_draws(
    inputs: Res<ShadowInputs>,
    instances: Res<Instances>,
    view: Res<PreparedView>,
    mut passes: ResMut<ShadowPasses>,
    mut preparer: DrawPreparer,
) -> Result<(), RenderError> {
    let device = preparer.device();
    let eye = view.get()?.camera;
    let maps = inputs
        .maps
        .as_ref()
        .ok_or_else(|| missing("the shadow maps"))?;
    let passes = &mut *passes;
    passes.plan.clear();
    let mut list: Vec<u32> = Vec::new();
    let mut dirty = instances.dirty_slots.clone();
    dirty.sort_unstable();
    dirty.dedup();
    // `Add` transmits everything: it casts nothing.
    let casts = |slot: u32| {
        instances
            .record(slot)
            .filter(|r| r.shadowing.casts_shadows && r.key.alpha != crate::pipeline::Alpha::Add)
    };
    let (mut rendered, mut reused, mut drawn, mut culled) = (0, 0, 0, 0);
    let mut uniform_bytes = 0;
    for light in &inputs.lights {
        for (view_index, world) in light.world.iter().enumerate() {
            let index = light.first_layer as usize + view_index;
            while passes.layers.len() <= index {
                passes.layers.push(new_layer(&device, &preparer));
            }
            let signature = Signature {
                world: world.to_cols_array().map(f32::to_bits),
                resolution: light.settings.resolution,
                generation: maps.generation,
            };
            let frustum = Frustum::from_view_projection(world);
            let layer = &mut passes.layers[index];
            let stale = layer.signature != Some(signature)
                || dirty.iter().any(|&slot| {
                    layer.casters.binary_search(&slot).is_ok()
                        || casts(slot).is_some_and(|r| frustum.intersects(&r.bounds))
                });
            if !stale {
                reused += 1;
                continue;
            }
            rendered += 1;
            // Every caster inside the view, grouped into instanced draws.
            let mut groups: HashMap<Group, Vec<u32>> = HashMap::default();
            let mut inside = Vec::new();
            for (slot, entry) in instances.cull.iter().enumerate() {
                let Some(record) = casts(slot as u32) else {
                    continue;
                };
                if !frustum.intersects(&entry.bounds) {
                    culled += 1;
                    continue;
                }
                inside.push(slot as u32);
                let mut key = record.key.in_variant(DrawVariant::Shadow);
                // A closed, undeformed caster draws only its faces turned away from the
                // light into the depth maps (its transmittance takes every face): every
                // ray into it also leaves it, so no receiver outside it can tell, and
                // half the fragments are spared.
                if key.alpha == crate::pipeline::Alpha::Opaque
                    && !key.deformed()
                    && preparer.mesh(record.mesh).is_some_and(|m| m.is_closed())
                {
                    key.faces = crate::pipeline::Faces::Back;
                }
                // Only mask and translucent casters read their textures: opaque ones of
                // one mesh share a draw whatever their textures.
                let texture = if key.textured || record.blended {
                    Some(record.texture)
                } else {
                    None
                };
                // Translucent casters group by their transmittance pipeline too (a
                // Blend and a Multiply caster of one mesh draw apart).
                let transmit = record
                    .blended
                    .then(|| record.key.in_variant(DrawVariant::ShadowTransmit));
                let group = (transmit, key, record.mesh, texture);
                groups.entry(group).or_default().push(slot as u32);
            }
            drawn += inside.len();
            let base = list.len() as u32;
            let (mut items, mut translucent_depth, mut transmit) =
                (Vec::new(), Vec::new(), Vec::new());
            let mut sorted: Vec<_> = groups.into_iter().collect();
            sorted.sort_unstable_by_key(|g| g.0);
            for ((transmit_key, key, mesh, _), slots) in sorted {
                let record = instances
                    .record(slots[0])
                    .ok_or_else(|| missing("a caster's record"))?;
                let texture = record.texture;
                preparer.prepare(record, key, mesh, texture, true)?;
                let start = list.len() as u32 - base;
                list.extend_from_slice(&slots);
                let count = slots.len();
                if let Some(transmit_key) = transmit_key {
                    preparer.prepare(record, transmit_key, mesh, texture, true)?;
                    DrawItem::push_run(
                        &mut translucent_depth,
                        key,
                        mesh,
                        texture,
                        start,
                        count,
                        true,
                    );
                    DrawItem::push_run(
                        &mut transmit,
                        transmit_key,
                        mesh,
                        texture,
                        start,
                        count,
                        true,
                    );
                } else {
                    DrawItem::push_run(&mut items, key, mesh, texture, start, count, true);
                }
            }
            let layer = &mut passes.layers[index];
            layer.casters = inside;
            layer.signature = Some(signature);
            let uniform = FrameUniform::shadow_pass(&light.relative[view_index], &eye);
            device
                .1
                .write_buffer(&layer.uniform, 0, bytemuck::bytes_of(&uniform));
            uniform_bytes += std::mem::size_of::<FrameUniform>() as u64;
            passes.plan.push(Planned {
                layer: index,
                resolution: light.settings.resolution,
                items,
                translucent_depth,
                transmit,
                base,
                timed_as: timed_as(light.layout.kind),
            });
        }
    }
    let stats = &mut preparer.stats;
    stats.shadow_maps_rendered = rendered;
    stats.shadow_maps_reused = reused;
    stats.shadow_casters_drawn = drawn;
    stats.shadow_casters_culled = culled;
    stats.bytes_uploaded += uniform_bytes;
    if passes.plan.is_empty() {
        return Ok(());
    }
    passes.list.replace(&list);
    let flush = passes.list.flush(&device.0, &device.1);
    preparer.stats.bytes_uploaded += flush.bytes;
    let buffers = [
        instances.data.buffer(),
        instances.materials.gpu.buffer(),
        passes.list.buffer(),
        instances.poses.gpu.buffer(),
    ];
    let [Some(a), Some(b), Some(c), Some(d)] = buffers else {
        return Err(missing("an instance buffer"));
    };
    let current = [a.clone(), b.clone(), c.clone(), d.clone()];
    if passes
        .instance_group
        .as_ref()
        .is_none_or(|(_, made_over)| *made_over != current)
    {
        let group = preparer.instance_group(&current);
        passes.instance_group = Some((group, current));
    }
    Ok(())
}

/// A layer's frame uniform and its bind group (the shadow pass's group 0).
fn new_layer(device: &(wgpu::Device, wgpu::Queue), preparer: &DrawPreparer) -> Layer {
    let uniform = device.0.create_buffer(&wgpu::BufferDescriptor {
        label: Some("shadow pass uniform"),
        size: std::mem::size_of::<FrameUniform>() as u64,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let group = preparer.shadow_frame_group(&uniform);
    Layer {
        signature: None,
        casters: Vec::new(),
        uniform,
        group,
    }
}

/// Records the planned layers: each cleared to the far plane (0, reversed-Z), its
/// casters drawn into its corner of `resolution` texels.
pub(crate) fn shadow_pass(
    inputs: Res<ShadowInputs>,
    passes: Res<ShadowPasses>,
    mut context: PassContext,
) -> Result<(), RenderError> {
    if passes.plan.is_empty() {
        return Ok(());
    }
    let maps = inputs
        .maps
        .as_ref()
        .ok_or_else(|| missing("the shadow maps"))?;
    let (instance_group, _) = passes
        .instance_group
        .as_ref()
        .ok_or_else(|| missing("the shadow instance group"))?;
    let (mut recorder, encoder) = context.recorder()?;
    for planned in &passes.plan {
        let layer = &passes.layers[planned.layer];
        fn view(
            array: &crate::view::shadows::LayerArray,
            layer: usize,
        ) -> Result<&wgpu::TextureView, RenderError> {
            array
                .layers
                .get(layer)
                .ok_or_else(|| missing("a shadow map layer"))
        }
        let depth_target = |view, load| wgpu::RenderPassDepthStencilAttachment {
            view,
            depth_ops: Some(wgpu::Operations {
                load,
                store: wgpu::StoreOp::Store,
            }),
            stencil_ops: None,
        };
        let side = planned.resolution as f32;
        let groups = (&layer.group, instance_group);
        // Depth of the opaque (and mask) casters, cleared to the far plane (0).
        let mut passes_here = vec![(
            depth_target(view(&maps.depth, planned.layer)?, wgpu::LoadOp::Clear(0.0)),
            None,
            &planned.items,
            DrawVariant::Shadow,
        )];
        if maps.translucent {
            // The nearest translucent caster's depth; then their transmittance, white
            // where none is in front of the opaque casters.
            passes_here.push((
                depth_target(
                    view(&maps.translucent_depth, planned.layer)?,
                    wgpu::LoadOp::Clear(0.0),
                ),
                None,
                &planned.translucent_depth,
                DrawVariant::Shadow,
            ));
            passes_here.push((
                depth_target(view(&maps.depth, planned.layer)?, wgpu::LoadOp::Load),
                Some(view(&maps.transmittance, planned.layer)?),
                &planned.transmit,
                DrawVariant::ShadowTransmit,
            ));
        }
        for (depth, color, items, variant) in passes_here {
            let color = color.map(|view| wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::WHITE),
                    store: wgpu::StoreOp::Store,
                },
            });
            let color = [color];
            let targets = PassTargets {
                color: if color[0].is_some() { &color } else { &[] },
                depth: Some(depth),
                occlusion: None,
            };
            let mut pass =
                recorder.begin_pass_reserving(encoder, "shadow map", planned.timed_as, targets, 8);
            pass.set_viewport(0.0, 0.0, side, side, 0.0, 1.0);
            recorder.draw_with(&mut pass, "shadow", items, (planned.base, variant), groups)?;
        }
    }
    Ok(())
}

/// No light has shadows: what the passes held is freed.
fn release_shadows(mut passes: ResMut<ShadowPasses>) {
    if !passes.layers.is_empty() || passes.instance_group.is_some() {
        *passes = ShadowPasses::default();
    }
}

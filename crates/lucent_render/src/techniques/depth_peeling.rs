//! Depth peeling (`TransparencyMode::DepthPeeling { layers: K }`, Everitt 2001): its
//! targets, bind groups and occlusion query ([`DepthPeeling`]), the prepare system that
//! makes them and its pipeline variants ready, and its pass.
//!
//! - K depth passes (layer k: the nearest fragment in front of the opaque surface and
//!   behind layer k − 1, into depth target k, reading the opaque depth and target
//!   k − 1 in group 4), a count pass (layer K + 1 under an occlusion query: whether the
//!   K layers missed any), then K colour passes from the farthest layer to the nearest,
//!   each blending exactly the fragments at its layer's depth (depth `Equal`) into the
//!   colour target with their own blend equations — each step stored in the 8-bit
//!   target, as SPEC §4's per-draw blending is.
//! - Every pass is timed under `transparent` (the timings add up), and every pass's
//!   draws count in `FrameStats` (`draws`, `instances`, `triangles`): the transparent
//!   draws are submitted 2K + 1 times.
//! - The colour passes find their layer with depth `Equal`, so they rely on the depth
//!   and colour pipelines of a draw placing its vertices bit-identically (the same
//!   vertex code and stage constants). WGSL's `@invariant` would guarantee it, but
//!   declaring it changed lavapipe's Gouraud lighting at a singular configuration (the
//!   light at the eye, `tests/hardening.rs`), so it is not declared: the equality holds
//!   on lavapipe and llvmpipe (every peeling test) and is not proven for other drivers.
//! - A transparent fragment exactly on the far plane (depth 0, the value empty layers
//!   hold) is blended once per empty layer.
//!
//! Nothing here exists until a camera asks for the mode; the targets follow the frame's
//! size and are freed when the mode is left.

use super::Technique;
use crate::assets::Instances;
use crate::error::{RenderError, missing};
use crate::gpu::formats::DEPTH_FORMAT;
use crate::gpu::readback::read_mapped;
use crate::gpu::texture::{Attachment, depth_attachment};
use crate::gpu::{GpuContext, RenderDevice};
use crate::phase::items::TransparentPhase;
use crate::phase::record::{PassContext, PassTargets};
use crate::pipeline::{DrawVariant, Pipelines};
use crate::schedule::{RenderSet, TechniqueSet, frame_ok, timed};
use crate::stats::FrameStats;
use crate::view::frame::PreparedView;
use crate::view::target::Target;
use bevy_ecs::prelude::*;
use lucent_scene::TransparencyMode;

/// Depth peeling in the frame: its resource, systems and read-back hook.
pub(crate) const TECHNIQUE: Technique = Technique {
    install: |world| world.insert_resource(DepthPeeling::default()),
    per_view: |world, stash| stash.exchange_default::<DepthPeeling>(world),
    add_systems,
    after_readback,
    forget: |_| {},
};

fn add_systems(schedule: &mut Schedule) {
    schedule.add_systems(
        (
            timed!(prepare_depth_peeling).run_if(active),
            release_depth_peeling.run_if(frame_ok).run_if(not(active)),
        )
            .in_set(TechniqueSet::Prepare),
    );
    schedule.add_systems(
        timed!(depth_peeling_pass)
            .run_if(active)
            .in_set(RenderSet::Transparent),
    );
}

/// Run condition: the camera asks for depth peeling.
fn active(view: Res<PreparedView>) -> bool {
    matches!(
        view.transparency(),
        Some(TransparencyMode::DepthPeeling { .. })
    )
}

/// The occlusion query of the count pass and the buffers it is read back through (by
/// `Renderer::read_image`, which waits for the frame anyway).
struct OverflowQuery {
    set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    readback: wgpu::Buffer,
    /// The last submitted frame wrote the query and copied it into `readback`.
    pending: bool,
}

impl OverflowQuery {
    fn new(device: &wgpu::Device) -> Self {
        let buffer = |label, usage| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: 8,
                usage,
                mapped_at_creation: false,
            })
        };
        Self {
            set: device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("peel overflow"),
                ty: wgpu::QueryType::Occlusion,
                count: 1,
            }),
            resolve: buffer(
                "peel overflow resolve",
                wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
            ),
            readback: buffer(
                "peel overflow readback",
                wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            ),
            pending: false,
        }
    }

    /// Waits for the frame that wrote the query and returns whether any sample passed
    /// (its value is nonzero iff one did; Vulkan's imprecise and GL's conservative
    /// queries give no exact count); `None` when no frame wrote it since the last read.
    fn read(&mut self, device: &wgpu::Device) -> Result<Option<bool>, RenderError> {
        if !std::mem::take(&mut self.pending) {
            return Ok(None);
        }
        read_mapped(device, &self.readback, |bytes| {
            bytes.get(..8).map(|b| b.iter().any(|&byte| byte != 0))
        })
    }
}

/// The targets for one frame size and layer count.
struct PeelTargets {
    /// K + 1 depth targets.
    layers: Vec<Attachment>,
    /// Group 4 of layer k's depth pass (k = 0..=K): the opaque depth and layer k − 1
    /// (the opaque depth again for k = 0, unread).
    groups: Vec<wgpu::BindGroup>,
    /// The frame target's id and the layer count they were made for.
    key: (u64, u32),
}

/// What depth peeling keeps between frames.
#[derive(Resource, Default)]
pub(crate) struct DepthPeeling {
    targets: Option<PeelTargets>,
    overflow: Option<OverflowQuery>,
}

/// Makes the layer targets, their bind groups, the occlusion query and the draws'
/// peeling pipelines ready (nothing new while the size, layer count and draws stay).
pub(crate) fn prepare_depth_peeling(
    device: Res<RenderDevice>,
    target: Res<Target>,
    view: Res<PreparedView>,
    phase: Res<TransparentPhase>,
    mut pipelines: ResMut<Pipelines>,
    mut peeling: ResMut<DepthPeeling>,
    mut stats: ResMut<FrameStats>,
) -> Result<(), RenderError> {
    let Some(TransparencyMode::DepthPeeling { layers }) = view.transparency() else {
        return Err(missing("the depth peeling mode"));
    };
    if phase.0.is_empty() {
        return Ok(());
    }
    let gpu = &device.0;
    // The variants change only with the phase, which a change of mode, format or draws
    // rebuilds.
    if phase.is_changed() {
        for item in &phase.0 {
            for variant in [
                DrawVariant::PeelDepth { first: true },
                DrawVariant::PeelDepth { first: false },
                DrawVariant::PeelColor,
            ] {
                if pipelines
                    .0
                    .ensure(&gpu.device, item.key.in_variant(variant))
                {
                    stats.pipelines_created += 1;
                }
            }
        }
    }
    let target = target.0.as_ref().ok_or_else(|| missing("target"))?;
    let key = (target.id, layers);
    if peeling.targets.as_ref().is_none_or(|p| p.key != key) {
        let size = (target.width, target.height);
        let layer_targets: Vec<Attachment> = (0..=layers)
            .map(|k| {
                Attachment::sampled(&gpu.device, &format!("peel layer {k}"), size, DEPTH_FORMAT)
            })
            .collect();
        let groups = (0..=layers as usize)
            .map(|k| {
                let previous = match k {
                    0 => &target.depth_view,
                    _ => &layer_targets[k - 1].view,
                };
                gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("peel"),
                    layout: &pipelines.0.layouts.peel,
                    entries: &[
                        wgpu::BindGroupEntry {
                            binding: 0,
                            resource: wgpu::BindingResource::TextureView(&target.depth_view),
                        },
                        wgpu::BindGroupEntry {
                            binding: 1,
                            resource: wgpu::BindingResource::TextureView(previous),
                        },
                    ],
                })
            })
            .collect();
        peeling.targets = Some(PeelTargets {
            layers: layer_targets,
            groups,
            key,
        });
    }
    if peeling.overflow.is_none() {
        peeling.overflow = Some(OverflowQuery::new(&gpu.device));
    }
    Ok(())
}

/// Frees the targets and query once the camera uses another mode.
fn release_depth_peeling(mut peeling: ResMut<DepthPeeling>) {
    if peeling.targets.is_some() || peeling.overflow.is_some() {
        *peeling = DepthPeeling::default();
    }
}

/// Depth peeling's passes (see the module docs).
pub(crate) fn depth_peeling_pass(
    view: Res<PreparedView>,
    phase: Res<TransparentPhase>,
    instances: Res<Instances>,
    mut peeling: ResMut<DepthPeeling>,
    mut context: PassContext,
) -> Result<(), RenderError> {
    if context.skip_empty(&phase, instances.blended) {
        return Ok(());
    }
    let Some(TransparencyMode::DepthPeeling { layers }) = view.transparency() else {
        return Err(missing("the depth peeling mode"));
    };
    let layers = layers as usize;
    let items = &phase.0;
    let base = context.list.transparent_base();
    let (mut recorder, encoder) = context.recorder()?;
    let peeling = &mut *peeling;
    let peel = peeling
        .targets
        .as_ref()
        .ok_or_else(|| missing("peel targets"))?;
    let overflow = peeling
        .overflow
        .as_mut()
        .ok_or_else(|| missing("peel query"))?;
    for k in 0..=layers {
        let count = k == layers;
        let label = if count {
            "transparent: peel count"
        } else {
            "transparent: peel depth"
        };
        let targets = PassTargets {
            color: &[],
            depth: Some(depth_attachment(
                &peel.layers[k].view,
                wgpu::LoadOp::Clear(0.0),
            )),
            occlusion: count.then_some(&overflow.set),
        };
        let mut pass = recorder.begin_pass(encoder, label, "transparent", targets);
        pass.set_bind_group(4, &peel.groups[k], &[]);
        if count {
            pass.begin_occlusion_query(0);
        }
        let variant = DrawVariant::PeelDepth { first: k == 0 };
        recorder.draw(&mut pass, label, items, base, variant)?;
        if count {
            pass.end_occlusion_query();
        }
    }
    encoder.resolve_query_set(&overflow.set, 0..1, &overflow.resolve, 0);
    encoder.copy_buffer_to_buffer(&overflow.resolve, 0, &overflow.readback, 0, 8);
    overflow.pending = true;
    let label = "transparent: peel colour";
    for k in (0..layers).rev() {
        let target = recorder.target;
        let color = [Some(target.color_attachment(wgpu::LoadOp::Load))];
        let targets = PassTargets {
            color: &color,
            depth: Some(depth_attachment(&peel.layers[k].view, wgpu::LoadOp::Load)),
            occlusion: None,
        };
        let mut pass = recorder.begin_pass(encoder, label, "transparent", targets);
        recorder.draw(&mut pass, label, items, base, DrawVariant::PeelColor)?;
    }
    Ok(())
}

/// After a read-back: whether the last frame's layers missed a fragment, into
/// `FrameStats::peel_overflow`.
fn after_readback(world: &mut World, gpu: &GpuContext) -> Result<(), RenderError> {
    let overflow = match world
        .get_resource_mut::<DepthPeeling>()
        .and_then(|mut peeling| peeling.overflow.as_mut().map(|q| q.read(&gpu.device)))
    {
        Some(result) => result?,
        None => None,
    };
    if let (Some(dropped), Some(mut stats)) = (overflow, world.get_resource_mut::<FrameStats>()) {
        stats.peel_overflow = Some(dropped);
    }
    Ok(())
}

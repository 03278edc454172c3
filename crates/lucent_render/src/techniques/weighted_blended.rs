//! Weighted blended order-independent transparency (`TransparencyMode::WeightedBlended`,
//! McGuire & Bavoil 2013): its targets and composite pipelines ([`WeightedBlended`]),
//! the prepare system that makes them and its pipeline variants ready, and its pass.
//!
//! An accumulation pass (depth tested against the opaque depth, not written) into an
//! `Rgba16Float` target (`Σ w·c̃`, `Σ w·α`) and two `R16Float` ones (`Σ w·α·v`,
//! `Π (1 − α)`), a full-screen composite over the colour target (`shaders/oit.wgsl`),
//! then the `Add` and `Multiply` draws as they come (they commute; see
//! `Alpha::is_order_dependent`). Every pass is timed under `transparent`.
//!
//! Limits: the accumulation is in half floats, so about 20 layers of weight near the
//! maximum (fragments close to the near plane) overflow (the composite then leaves the
//! pixel's opaque colour, never an infinite or NaN one); beyond about 32 × the near
//! distance the weight is at its floor and the mode is a plain average.
//!
//! Nothing here exists until a camera asks for the mode; the targets follow the frame's
//! size and are freed when the mode is left.

use super::Technique;
use crate::assets::Instances;
use crate::error::{RenderError, missing};
use crate::gpu::RenderDevice;
use crate::gpu::formats::{ACCUM_FORMAT, REVEALAGE_FORMAT};
use crate::gpu::fullscreen::fullscreen_pipeline;
use crate::gpu::shaders::OIT_WGSL;
use crate::gpu::texture::{Attachment, color_attachment};
use crate::phase::items::{DrawItem, TransparentPhase};
use crate::phase::record::{MainLoad, PassContext, PassTargets};
use crate::pipeline::layouts::{layout, texture};
use crate::pipeline::{DrawVariant, Pipelines};
use crate::schedule::{RenderSet, TechniqueSet, frame_ok, timed};
use crate::stats::FrameStats;
use crate::view::frame::PreparedView;
use crate::view::target::Target;
use bevy_ecs::prelude::*;
use lucent_scene::TransparencyMode;
use std::collections::HashMap;

/// Weighted blending in the frame: its resource and systems.
pub(crate) const TECHNIQUE: Technique = Technique {
    install: |world| world.insert_resource(WeightedBlended::default()),
    per_view: |world, stash| stash.exchange_default::<WeightedBlended>(world),
    add_systems,
    after_readback: |_, _| Ok(()),
    forget: |_| {},
};

fn add_systems(schedule: &mut Schedule) {
    schedule.add_systems(
        (
            timed!(prepare_weighted_blended).run_if(active),
            release_weighted_blended
                .run_if(frame_ok)
                .run_if(not(active)),
        )
            .in_set(TechniqueSet::Prepare),
    );
    schedule.add_systems(
        timed!(weighted_blended_pass)
            .run_if(active)
            .in_set(RenderSet::Transparent),
    );
}

/// Run condition: the camera asks for weighted blending.
fn active(view: Res<PreparedView>) -> bool {
    view.transparency() == Some(TransparencyMode::WeightedBlended)
}

/// The accumulation targets and the composite's bind group for one frame size.
struct WeightedTargets {
    accum: Attachment,
    alpha_accum: Attachment,
    revealage: Attachment,
    group: wgpu::BindGroup,
    /// The frame target's id they were made for.
    key: u64,
}

/// What weighted blending keeps between frames.
#[derive(Resource, Default)]
pub(crate) struct WeightedBlended {
    targets: Option<WeightedTargets>,
    composite_layout: Option<wgpu::BindGroupLayout>,
    /// The composite pipelines (colour, then alpha) per colour format.
    composites: HashMap<wgpu::TextureFormat, [wgpu::RenderPipeline; 2]>,
    /// The transparent draws split into the accumulated ones (`Blend`,
    /// `Premultiplied`) and the rest (`Add`, `Multiply`), remade when the phase changes.
    accumulated: Vec<DrawItem>,
    rest: Vec<DrawItem>,
}

impl WeightedBlended {
    fn composite_layout(&mut self, device: &wgpu::Device) -> &wgpu::BindGroupLayout {
        self.composite_layout.get_or_insert_with(|| {
            let entries = [texture(0, false), texture(1, false), texture(2, false)];
            layout(device, "oit composite", &entries)
        })
    }

    fn ensure_composite(&mut self, device: &wgpu::Device, format: wgpu::TextureFormat) {
        if self.composites.contains_key(&format) {
            return;
        }
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("oit.wgsl"),
            source: wgpu::ShaderSource::Wgsl(OIT_WGSL.into()),
        });
        let group = self.composite_layout(device);
        let component = |src_factor, dst_factor| wgpu::BlendComponent {
            src_factor,
            dst_factor,
            operation: wgpu::BlendOperation::Add,
        };
        use wgpu::BlendFactor::{One, OneMinusSrcAlpha, Zero};
        let build = |entry: &str, blend: wgpu::BlendState, write_mask| {
            let target = wgpu::ColorTargetState {
                format,
                blend: Some(blend),
                write_mask,
            };
            fullscreen_pipeline(device, &module, &[group], entry, target)
        };
        let pipeline = [
            build(
                "fs_composite_color",
                wgpu::BlendState {
                    color: component(One, OneMinusSrcAlpha),
                    alpha: component(Zero, OneMinusSrcAlpha),
                },
                wgpu::ColorWrites::ALL,
            ),
            build(
                "fs_composite_alpha",
                wgpu::BlendState {
                    color: component(Zero, One),
                    alpha: component(One, One),
                },
                wgpu::ColorWrites::ALPHA,
            ),
        ];
        self.composites.insert(format, pipeline);
    }

    /// The accumulation targets and composite bind group for a `size` frame.
    fn make_targets(
        &mut self,
        device: &wgpu::Device,
        size: (u32, u32),
        key: u64,
    ) -> WeightedTargets {
        let accum = Attachment::sampled(device, "oit accumulation", size, ACCUM_FORMAT);
        let alpha_accum =
            Attachment::sampled(device, "oit alpha accumulation", size, REVEALAGE_FORMAT);
        let revealage = Attachment::sampled(device, "oit revealage", size, REVEALAGE_FORMAT);
        let entry = |binding, view| wgpu::BindGroupEntry {
            binding,
            resource: wgpu::BindingResource::TextureView(view),
        };
        let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("oit composite"),
            layout: self.composite_layout(device),
            entries: &[
                entry(0, &accum.view),
                entry(1, &alpha_accum.view),
                entry(2, &revealage.view),
            ],
        });
        WeightedTargets {
            accum,
            alpha_accum,
            revealage,
            group,
            key,
        }
    }
}

/// Makes the targets, the composite pipelines and the draws' pipelines ready: the
/// accumulation variant of `Blend` and `Premultiplied` draws, the ordinary one of `Add`
/// and `Multiply` (nothing new while the size, format and draws stay).
pub(crate) fn prepare_weighted_blended(
    device: Res<RenderDevice>,
    target: Res<Target>,
    phase: Res<TransparentPhase>,
    mut pipelines: ResMut<Pipelines>,
    mut weighted: ResMut<WeightedBlended>,
    mut stats: ResMut<FrameStats>,
) -> Result<(), RenderError> {
    if phase.0.is_empty() {
        return Ok(());
    }
    let gpu = &device.0;
    let weighted = &mut *weighted;
    // The split and the variants change only with the phase, which a change of mode,
    // format or draws rebuilds.
    if phase.is_changed() {
        (weighted.accumulated, weighted.rest) = phase
            .0
            .iter()
            .cloned()
            .partition(|i| i.key.alpha.is_order_dependent());
        let accumulated = weighted
            .accumulated
            .iter()
            .map(|i| (i, DrawVariant::WeightedAccum));
        let rest = weighted.rest.iter().map(|i| (i, DrawVariant::Main));
        for (item, variant) in accumulated.chain(rest) {
            if pipelines
                .0
                .ensure(&gpu.device, item.key.in_variant(variant))
            {
                stats.pipelines_created += 1;
            }
        }
    }
    let target = target.0.as_ref().ok_or_else(|| missing("target"))?;
    weighted.ensure_composite(&gpu.device, target.format);
    if weighted.targets.as_ref().is_none_or(|w| w.key != target.id) {
        let targets = weighted.make_targets(&gpu.device, (target.width, target.height), target.id);
        weighted.targets = Some(targets);
    }
    Ok(())
}

/// Frees the targets and the split draw lists once the camera uses another mode (the
/// composite pipelines stay).
fn release_weighted_blended(mut weighted: ResMut<WeightedBlended>) {
    if weighted.targets.is_some() || !weighted.accumulated.is_empty() || !weighted.rest.is_empty() {
        weighted.targets = None;
        weighted.accumulated = Vec::new();
        weighted.rest = Vec::new();
    }
}

/// Weighted blending's passes: accumulation, composite, then the `Add` and `Multiply`
/// draws.
pub(crate) fn weighted_blended_pass(
    phase: Res<TransparentPhase>,
    instances: Res<Instances>,
    weighted: Res<WeightedBlended>,
    mut context: PassContext,
) -> Result<(), RenderError> {
    if context.skip_empty(&phase, instances.blended) {
        return Ok(());
    }
    let base = context.list.transparent_base();
    if !weighted.accumulated.is_empty() {
        let (mut recorder, encoder) = context.recorder()?;
        let targets = weighted
            .targets
            .as_ref()
            .ok_or_else(|| missing("weighted targets"))?;
        let composite = weighted
            .composites
            .get(&recorder.target.format)
            .ok_or_else(|| missing("the composite pipeline"))?;
        let label = "transparent: weighted accumulation";
        let color = [
            Some(color_attachment(
                &targets.accum.view,
                None,
                wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
            )),
            Some(color_attachment(
                &targets.alpha_accum.view,
                None,
                wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
            )),
            Some(color_attachment(
                &targets.revealage.view,
                None,
                wgpu::LoadOp::Clear(wgpu::Color::WHITE),
            )),
        ];
        let pass_targets = PassTargets {
            color: &color,
            depth: Some(recorder.target.depth_attachment(wgpu::LoadOp::Load)),
            occlusion: None,
        };
        let mut pass = recorder.begin_pass(encoder, label, "transparent", pass_targets);
        recorder.draw(
            &mut pass,
            label,
            &weighted.accumulated,
            base,
            DrawVariant::WeightedAccum,
        )?;
        drop(pass);
        let label = "transparent: weighted composite";
        let color = [Some(recorder.target.color_attachment(wgpu::LoadOp::Load))];
        let pass_targets = PassTargets {
            color: &color,
            depth: None,
            occlusion: None,
        };
        let mut pass = recorder.begin_pass(encoder, label, "transparent", pass_targets);
        pass.set_bind_group(0, &targets.group, &[]);
        for pipeline in composite {
            pass.set_pipeline(pipeline);
            pass.draw(0..3, 0..1);
        }
        drop(pass);
        recorder.stats.passes_run.push(label);
        recorder.stats.draws += composite.len();
    }
    if !weighted.rest.is_empty() {
        context.record_main("transparent", MainLoad::Load, &weighted.rest, base)?;
    }
    Ok(())
}

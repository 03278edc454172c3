//! The transparent passes of the order-independent modes (targets in `oit.rs`).
//!
//! - `DepthPeeling { layers: K }`: K depth passes (layer k: the nearest fragment in
//!   front of the opaque surface and behind layer k − 1, into depth target k), a count
//!   pass (layer K + 1 under an occlusion query: whether the K layers missed any),
//!   then K colour passes from the farthest layer to the nearest, each blending exactly
//!   the fragments at its layer's depth (depth `Equal`) into the colour target with
//!   their own blend equations — each step stored in the 8-bit target, as SPEC §4's
//!   per-draw blending is.
//! - `WeightedBlended`: an accumulation pass (depth tested against the opaque depth,
//!   not written), a full-screen composite over the colour target, then the `Add` and
//!   `Multiply` draws as they come.
//!
//! Every pass is timed under `transparent` (the timings add up), and every pass's draws
//! count in `FrameStats` (`draws`, `instances`, `triangles`): depth peeling submits
//! the transparent draws 2K + 1 times.
//!
//! Depth peeling's colour passes find their layer with depth `Equal`, so they rely on
//! the depth and colour pipelines of a draw placing its vertices bit-identically (the
//! same vertex code and stage constants). WGSL's `@invariant` would guarantee it, but
//! declaring it changed lavapipe's Gouraud lighting at a singular configuration (the
//! light at the eye, `tests/hardening.rs`), so it is not declared: the equality holds
//! on lavapipe and llvmpipe (every peeling test) and is not proven for other drivers.
//!
//! Limits: weighted blending accumulates in half floats, so about 20 layers of weight
//! near the maximum (fragments close to the near plane) overflow (the composite then
//! leaves the pixel's opaque colour, never an infinite or NaN one); beyond
//! about 32 × the near distance the weight is at its floor and the mode is a plain
//! average. A transparent fragment exactly on the far plane (depth 0, the value empty
//! layers hold) is blended once per empty layer when peeling.

use crate::RenderError;
use crate::oit::OitTargets;
use crate::passes::PassResources;
use crate::pipeline::Pass;
use crate::resources::{DrawItem, missing};

fn depth_attachment(
    view: &wgpu::TextureView,
    load: wgpu::LoadOp<f32>,
) -> wgpu::RenderPassDepthStencilAttachment<'_> {
    wgpu::RenderPassDepthStencilAttachment {
        view,
        depth_ops: Some(wgpu::Operations {
            load,
            store: wgpu::StoreOp::Store,
        }),
        stencil_ops: None,
    }
}

fn color_attachment(
    view: &wgpu::TextureView,
    load: wgpu::LoadOp<wgpu::Color>,
) -> Option<wgpu::RenderPassColorAttachment<'_>> {
    Some(wgpu::RenderPassColorAttachment {
        view,
        depth_slice: None,
        resolve_target: None,
        ops: wgpu::Operations {
            load,
            store: wgpu::StoreOp::Store,
        },
    })
}

/// Depth peeling with `layers` layers (see the module docs).
pub(crate) fn peel(
    res: &mut PassResources,
    oit: &mut OitTargets,
    items: &[DrawItem],
    base: u32,
    layers: u32,
) -> Result<(), RenderError> {
    let (mut parts, encoder) = res.parts()?;
    let peel = oit.peel.as_ref().ok_or_else(|| missing("peel targets"))?;
    let overflow = oit.overflow.as_mut().ok_or_else(|| missing("peel query"))?;
    for k in 0..=layers as usize {
        let count = k == layers as usize;
        let label = if count {
            "transparent: peel count"
        } else {
            "transparent: peel depth"
        };
        let writes = parts
            .timer
            .as_mut()
            .and_then(|t| t.pass_writes("transparent"));
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(label),
            color_attachments: &[],
            depth_stencil_attachment: Some(depth_attachment(
                &peel.layers[k].view,
                wgpu::LoadOp::Clear(0.0),
            )),
            timestamp_writes: writes,
            occlusion_query_set: count.then_some(&overflow.set),
            multiview_mask: None,
        });
        pass.set_bind_group(4, &peel.groups[k], &[]);
        if count {
            pass.begin_occlusion_query(0);
        }
        parts.draw(
            &mut pass,
            label,
            items,
            base,
            Pass::PeelDepth { first: k == 0 },
        )?;
        if count {
            pass.end_occlusion_query();
        }
    }
    encoder.resolve_query_set(&overflow.set, 0..1, &overflow.resolve, 0);
    encoder.copy_buffer_to_buffer(&overflow.resolve, 0, &overflow.readback, 0, 8);
    overflow.pending = true;
    for k in (0..layers as usize).rev() {
        let writes = parts
            .timer
            .as_mut()
            .and_then(|t| t.pass_writes("transparent"));
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("transparent: peel colour"),
            color_attachments: &[Some(parts.target.color_attachment(wgpu::LoadOp::Load))],
            depth_stencil_attachment: Some(depth_attachment(
                &peel.layers[k].view,
                wgpu::LoadOp::Load,
            )),
            timestamp_writes: writes,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        parts.draw(
            &mut pass,
            "transparent: peel colour",
            items,
            base,
            Pass::PeelColor,
        )?;
    }
    Ok(())
}

/// Weighted blended OIT (see the module docs): the phase's draws as `prepare_oit` split
/// them.
pub(crate) fn weighted(
    res: &mut PassResources,
    oit: &OitTargets,
    base: u32,
) -> Result<(), RenderError> {
    let (accumulated, rest) = (&oit.split.0, &oit.split.1);
    if !accumulated.is_empty() {
        let (mut parts, encoder) = res.parts()?;
        let weighted = oit
            .weighted
            .as_ref()
            .ok_or_else(|| missing("weighted targets"))?;
        let composite = oit
            .composite(parts.target.format)
            .ok_or_else(|| missing("the composite pipeline"))?;
        let label = "transparent: weighted accumulation";
        let writes = parts
            .timer
            .as_mut()
            .and_then(|t| t.pass_writes("transparent"));
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(label),
            color_attachments: &[
                color_attachment(
                    &weighted.accum.view,
                    wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                ),
                color_attachment(
                    &weighted.alpha_accum.view,
                    wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                ),
                color_attachment(
                    &weighted.revealage.view,
                    wgpu::LoadOp::Clear(wgpu::Color::WHITE),
                ),
            ],
            depth_stencil_attachment: Some(depth_attachment(
                &parts.target.depth_view,
                wgpu::LoadOp::Load,
            )),
            timestamp_writes: writes,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        parts.draw(&mut pass, label, accumulated, base, Pass::WeightedAccum)?;
        drop(pass);
        let writes = parts
            .timer
            .as_mut()
            .and_then(|t| t.pass_writes("transparent"));
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("transparent: weighted composite"),
            color_attachments: &[Some(parts.target.color_attachment(wgpu::LoadOp::Load))],
            depth_stencil_attachment: None,
            timestamp_writes: writes,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_bind_group(0, &weighted.group, &[]);
        for pipeline in composite {
            pass.set_pipeline(pipeline);
            pass.draw(0..3, 0..1);
        }
        drop(pass);
        parts
            .stats
            .passes_run
            .push("transparent: weighted composite");
        parts.stats.draws += composite.len();
    }
    if !rest.is_empty() {
        res.record("transparent", None, rest, base)?;
    }
    Ok(())
}

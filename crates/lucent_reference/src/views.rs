//! SPEC §11 in the reference: a frame of several views is each camera's image, drawn
//! at its rectangle's size as a frame of its own and pasted into the frame's image in
//! the cameras' order; a view that does not clear starts from the pixels earlier views
//! left under its rectangle. The screen-space layer is drawn over the whole afterwards
//! (by the caller).

use crate::ReferenceImage;
use crate::encoding::TargetEncoding;
use crate::error::ExtractError;
use crate::extract::Snapshot;
use bevy_ecs::world::World;
use lucent_scene::{CameraView, OutputEncoding};

/// A frame of `views` at `size`; `draw` makes one view's image from its snapshot (its
/// sampling: pixel centres, four samples, the shadow-map model). Also returns the
/// encoding of the frame's image: the first camera's.
pub(crate) fn compose(
    world: &World,
    views: &[CameraView],
    size: (u32, u32),
    prepare: impl Fn(Snapshot) -> Snapshot,
    draw: impl Fn(Snapshot, u32, u32) -> ReferenceImage,
) -> Result<(ReferenceImage, OutputEncoding), ExtractError> {
    let Some(first) = views.first() else {
        return Err(ExtractError::BadCamera(
            "no camera's viewport lies on the target",
        ));
    };
    let output = world
        .get::<lucent_scene::Camera>(first.entity)
        .map(|c| c.output)
        .unwrap_or_default();
    let clear = world
        .get_resource::<lucent_scene::ClearColor>()
        .copied()
        .unwrap_or_default()
        .0
        .as_dvec4()
        .to_array();
    let (w, h) = size;
    let n = (w * h) as usize;
    let pixel = std::array::from_fn(|k| output.encode(clear[k], k == 3));
    let mut frame = ReferenceImage {
        width: w,
        height: h,
        rgba: image::RgbaImage::from_pixel(w, h, image::Rgba(pixel)),
        linear: vec![clear; n],
        entity: vec![0; n],
        coverage: vec![0; n],
        ambiguous: vec![false; n],
        triangle: vec![0; n],
        shadow: vec![crate::shadow::UNSHADOWED; n],
    };
    for (index, view) in views.iter().enumerate() {
        let r = view.rect;
        let aspect = r.width as f64 / r.height as f64;
        let mut snapshot = prepare(crate::extract::extract_view(world, view.entity, aspect)?);
        // A multisampled view that does not clear clears instead (as the GPU does, and
        // reports, outside strict mode).
        let msaa = world
            .get::<lucent_scene::Camera>(view.entity)
            .is_some_and(|c| c.msaa > 1);
        if !view.clear && !msaa {
            snapshot.background = Some(std::sync::Arc::new(background(
                &frame,
                view,
                snapshot.output,
            )));
        }
        let image = draw(snapshot, r.width, r.height);
        paste(&mut frame, &image, view, index);
    }
    Ok((frame, output))
}

/// The frame's stored pixels under `view`'s rectangle, as a target of `output` reads
/// them back (an sRGB view decodes the bytes).
fn background(frame: &ReferenceImage, view: &CameraView, output: OutputEncoding) -> Vec<[f64; 4]> {
    let r = view.rect;
    let mut out = Vec::with_capacity((r.width * r.height) as usize);
    for y in r.y..r.y + r.height {
        for x in r.x..r.x + r.width {
            out.push(output.decode_pixel(frame.rgba.get_pixel(x, y).0));
        }
    }
    out
}

/// Copies `image` into `frame` at `view`'s rectangle, every per-pixel field with it.
/// Coverage signatures are made distinct per view, so a seam between two views' draws
/// counts as an edge of SPEC §5 only where the pixels' stacks differ.
fn paste(frame: &mut ReferenceImage, image: &ReferenceImage, view: &CameraView, index: usize) {
    let r = view.rect;
    let salt = (index as u64 + 1).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    for y in 0..r.height {
        for x in 0..r.width {
            let from = (y * r.width + x) as usize;
            let to = ((r.y + y) * frame.width + r.x + x) as usize;
            frame
                .rgba
                .put_pixel(r.x + x, r.y + y, *image.rgba.get_pixel(x, y));
            frame.linear[to] = image.linear[from];
            frame.entity[to] = image.entity[from];
            let c = image.coverage[from];
            frame.coverage[to] = if c == 0 { 0 } else { c ^ salt };
            frame.ambiguous[to] = image.ambiguous[from];
            frame.triangle[to] = image.triangle[from];
            frame.shadow[to] = image.shadow[from];
        }
    }
}

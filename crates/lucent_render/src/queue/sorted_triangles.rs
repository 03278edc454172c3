//! `TransparencyMode::SortedTriangles`: every visible transparent triangle of the frame,
//! across entities, back to front by the view depth of its centroid.

use super::draw_preparer::DrawPreparer;
use super::sort::TransparentItem;
use crate::assets::Instances;
use crate::assets::instances::InstanceRecord;
use crate::error::{RenderError, missing};
use crate::phase::items::{DrawItem, DrawList};
use crate::pipeline::{Faces, LightKinds};
use crate::view::frame::FrameView;
use glam::Mat4;

/// One transparent triangle: its centroid's view depth, the index of its instance in
/// `items` (and so in the transparent part of the draw list) and its triangle index.
#[derive(Clone, Copy, Debug)]
struct Triangle {
    depth: f32,
    item: u32,
    index: u32,
}

/// Replaces the transparent draws with per-triangle ones: `items` (the visible blended
/// instances in entity order) become the transparent draw list, and runs of
/// consecutive triangles of one instance become one draw of that instance.
/// Two-sided instances draw with their both-faces pipeline, the rasteriser picking
/// each triangle's side.
pub(crate) fn queue_sorted_triangles(
    items: &[TransparentItem],
    instances: &Instances,
    view: &FrameView,
    lights: LightKinds,
    preparer: &mut DrawPreparer,
    list: &mut DrawList,
    draws: &mut Vec<DrawItem>,
) -> Result<(), RenderError> {
    let mut triangles = Vec::new();
    for (i, item) in items.iter().enumerate() {
        let record = instances
            .record(item.slot)
            .ok_or_else(|| missing("a sorted instance"))?;
        let mesh = preparer
            .mesh(record.mesh)
            .ok_or_else(|| RenderError::MissingMesh {
                entity: format!("{}", record.entity),
                mesh: record.mesh.0,
            })?;
        let model = instances
            .data
            .as_slice()
            .get(item.slot as usize)
            .map(|d| Mat4::from_cols_array_2d(&d.model))
            .ok_or_else(|| missing("an instance's data"))?;
        // A skinned or morphed instance is sorted by its posed triangles.
        let deformed = instances.deformed_positions(item.slot, mesh);
        let positions = mesh.positions();
        for (t, tri) in mesh.indices().chunks_exact(3).enumerate() {
            let [a, b, c] = [tri[0], tri[1], tri[2]].map(|v| match &deformed {
                Some(p) => p[v as usize],
                None => model.transform_point3(positions[v as usize]),
            });
            let centroid = (a + b + c) / 3.0;
            // A one-sided instance's back faces are culled by its pipeline: leaving them
            // out of the order draws nothing less and keeps runs longer.
            if !record.two_sided {
                let camera = &view.camera;
                let toward_eye = if camera.orthographic {
                    -camera.forward
                } else {
                    camera.position - centroid
                };
                if (b - a).cross(c - a).dot(toward_eye) < 0.0 {
                    continue;
                }
            }
            triangles.push(Triangle {
                depth: view.depth(centroid),
                item: i as u32,
                index: t as u32,
            });
        }
    }
    // Stable: equal depths keep entity order, then triangle order.
    radsort::sort_by_key(&mut triangles, |t| -t.depth + 0.0);
    list.transparent.clear();
    list.transparent.extend(items.iter().map(|item| item.slot));
    draws.clear();
    let mut last: Option<(u32, u32)> = None;
    for t in &triangles {
        if let (Some((item, index)), Some(draw)) = (last, draws.last_mut())
            && item == t.item
            && index + 1 == t.index
        {
            if let Some(range) = draw.triangles.as_mut() {
                range.end = t.index + 1;
            }
            last = Some((t.item, t.index));
            continue;
        }
        let record: &InstanceRecord = instances
            .record(items[t.item as usize].slot)
            .ok_or_else(|| missing("a sorted instance"))?;
        let mut key = record.draw_key(lights);
        if record.two_sided {
            key.faces = Faces::Both;
        }
        preparer.prepare(record, key, record.mesh, record.texture, true)?;
        draws.push(DrawItem {
            key,
            mesh: record.mesh,
            texture: record.texture,
            instances: t.item..t.item + 1,
            triangles: Some(t.index..t.index + 1),
            culled: Default::default(),
        });
        last = Some((t.item, t.index));
    }
    Ok(())
}

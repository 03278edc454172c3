//! Cluster back-face culling in the queue: which of an instance's clusters
//! (`assets::clusters`) a draw keeps.
//!
//! A draw rasterising front faces drops the clusters that robustly face away; a draw
//! of back faces (a two-sided blended instance's first) drops those that robustly face
//! the camera; a mirroring transform swaps the two, as the GPU sees its triangles'
//! winding reversed. Everything the GPU would draw is kept, so the image is the one
//! drawing every triangle gives.
//!
//! How the kept triangles become draws is chosen by what draws cost. A software
//! rasteriser (lavapipe) pays about 2 µs per instance per draw and about 20 µs per
//! draw, against about 0.15 µs per triangle (measured on the many-cubes scene,
//! BENCHMARKS.md), so culling must not multiply either:
//! - an opaque group of a mesh with subsets draws each set of kept clusters that occurs
//!   as one instanced draw of that subset (each instance once, a cube's ≤ 27 sets);
//! - an opaque group of a bigger mesh draws per cluster, neighbouring clusters kept by
//!   the same instances as one draw — only when that leaves out at least
//!   `TRIANGLES_PER_DRAW` triangles per extra draw (big meshes), else it draws whole;
//! - a blended draw keeps its instances and order and leaves out only the clusters
//!   none of them keeps ([`cull_runs`]): splitting the back-to-front order would cost
//!   a draw per instance.

use crate::assets::Instances;
use crate::assets::TextureSet;
use crate::assets::clusters::{LocalEye, MeshClusters, Side, WorldEye};
use crate::assets::instances::InstanceRecord;
use crate::error::{RenderError, missing};
use crate::phase::items::{Culled, DrawItem};
use crate::pipeline::{Faces, PipelineKey};
use lucent_scene::MeshHandle;
use std::ops::Range;

/// The side whose clusters a draw of `faces` can leave out for `record` (`None`: keep
/// everything — both faces drawn, a deformed instance or one without a usable frame).
fn dropped(record: &InstanceRecord, faces: Faces, key: &PipelineKey) -> Option<Side> {
    let frame = record.frame.as_ref()?;
    if key.deformed() {
        return None;
    }
    let side = match faces {
        Faces::Front => Side::Back,
        Faces::Back => Side::Front,
        Faces::Both => return None,
    };
    Some(match (side, frame.mirrored) {
        (side, false) => side,
        (Side::Back, true) => Side::Front,
        (_, true) => Side::Back,
    })
}

/// A slot's kept clusters for both kinds of draw, packed: bits 0–15 the clusters a
/// front-face draw keeps, bits 16–31 those a back-face draw keeps (meshes with subsets
/// have at most 8 clusters); `KEEP_ALL` for an instance that keeps everything.
const KEEP_ALL: u32 = u32::MAX;

/// Computes the packed kept clusters of every slot in `slots` (ascending, so the
/// instance records are read in memory order) whose mesh has subsets, into `masks` (by
/// slot; other slots are left as they were). `clusters` gives a mesh's clusters.
pub(crate) fn slot_masks<C: std::ops::Deref<Target = MeshClusters>>(
    slots: impl Iterator<Item = u32>,
    instances: &Instances,
    mut clusters: impl FnMut(MeshHandle) -> Option<C>,
    eye: &WorldEye,
    masks: &mut Vec<u32>,
) {
    masks.resize(instances.records.len(), KEEP_ALL);
    let mut last: Option<(MeshHandle, Option<C>)> = None;
    for slot in slots {
        let Some(record) = instances.record(slot) else {
            continue;
        };
        if last.as_ref().is_none_or(|(mesh, _)| *mesh != record.mesh) {
            last = Some((record.mesh, clusters(record.mesh)));
        }
        let mesh = last.as_ref().and_then(|(_, c)| c.as_deref());
        masks[slot as usize] = match (mesh.filter(|c| c.has_subsets()), &record.frame) {
            (Some(clusters), Some(frame)) => {
                let local = frame.eye(eye).for_mesh(clusters);
                let (mut front, mut back) = (0, 0);
                for (c, cluster) in clusters.clusters.iter().enumerate() {
                    match cluster.side(&local) {
                        Side::Back => back |= 1 << c,
                        Side::Front => front |= 1 << c,
                        Side::Either => {}
                    }
                }
                // A front-face draw keeps what is not back-facing, on screen.
                let (front, back) = if frame.mirrored {
                    (back, front)
                } else {
                    (front, back)
                };
                let all = (1u32 << clusters.clusters.len()) - 1;
                (all & !back) | ((all & !front) << 16)
            }
            _ => KEEP_ALL,
        };
    }
}

/// The clusters a draw rasterising `faces` keeps of a slot's packed `mask` (`all`: every
/// cluster of its mesh).
fn kept_of(mask: u32, faces: Faces, all: u32) -> u32 {
    match (mask, faces) {
        (KEEP_ALL, _) | (_, Faces::Both) => all,
        (mask, Faces::Front) => mask & 0xffff,
        (mask, Faces::Back) => mask >> 16,
    }
}

/// One opaque group's draw, as the queue hands it here.
pub(crate) struct Group<'a> {
    pub key: PipelineKey,
    pub mesh: MeshHandle,
    pub texture: TextureSet,
    /// (view depth, slot), in drawing order.
    pub members: &'a [(f32, u32)],
}

/// Whether a group's draws can be split by cluster.
pub(crate) fn splits(key: &PipelineKey) -> bool {
    key.faces != Faces::Both && !key.deformed()
}

/// Appends one opaque group's draws with its members' back-facing clusters left out
/// (see the module docs for how they are split). `instances` comes with the slots'
/// packed masks ([`slot_masks`]) for meshes with subsets; `buckets` is scratch kept
/// between frames.
#[allow(clippy::too_many_arguments)]
pub(crate) fn push_cluster_draws(
    group: Group<'_>,
    clusters: &MeshClusters,
    eye: &WorldEye,
    instances: (&[u32], &Instances),
    buckets: &mut Vec<Vec<u32>>,
    list: &mut Vec<u32>,
    draws: &mut Vec<DrawItem>,
    batching: bool,
) -> Result<(), RenderError> {
    let (masks, instances) = instances;
    let k = clusters.clusters.len();
    let all = if k >= 32 { u32::MAX } else { (1u32 << k) - 1 };
    let by_mask = clusters.has_subsets();
    let slots = if by_mask { 1 << k } else { k };
    if buckets.len() < slots {
        buckets.resize_with(slots, Vec::new);
    }
    let buckets = &mut buckets[..slots];
    for bucket in buckets.iter_mut() {
        bucket.clear();
    }
    for &(_, slot) in group.members {
        if by_mask {
            let mask = *masks
                .get(slot as usize)
                .ok_or_else(|| missing("a visible instance's clusters"))?;
            buckets[kept_of(mask, group.key.faces, all) as usize].push(slot);
        } else {
            let record = instances
                .record(slot)
                .ok_or_else(|| missing("a visible instance"))?;
            let local = local_eye(record, &group.key, clusters, eye);
            for (c, cluster) in clusters.clusters.iter().enumerate() {
                if local.is_none_or(|(local, drop)| cluster.side(&local) != drop) {
                    buckets[c].push(slot);
                }
            }
        }
    }
    let mut push = |triangles: Option<Range<u32>>, members: &[u32], culled: Culled| {
        let start = list.len() as u32;
        list.extend_from_slice(members);
        let first = draws.len();
        DrawItem::push_run(
            draws,
            group.key,
            group.mesh,
            group.texture,
            start,
            members.len(),
            batching,
        );
        if draws.len() == first {
            // Nothing kept (and no empty draw made): a draw that only carries the count.
            draws.push(DrawItem::whole(group.key, group.mesh, group.texture));
        }
        for draw in &mut draws[first..] {
            draw.triangles = triangles.clone();
        }
        draws[first].culled = culled;
    };
    if by_mask {
        for (mask, members) in buckets.iter().enumerate() {
            if members.is_empty() {
                continue;
            }
            let mask = mask as u32;
            let culled = left_out(clusters, mask, members.len());
            let triangles = if mask == all {
                None
            } else {
                clusters.subset(mask)
            };
            // Nothing of them faces the camera: only the count is kept.
            let members = if mask == 0 { &[][..] } else { members };
            push(triangles, members, culled);
        }
        return Ok(());
    }
    let members = group.members.len();
    let mut runs = Vec::new();
    let mut c = 0;
    while c < k {
        let mut end = c + 1;
        while end < k && buckets[end] == buckets[c] {
            end += 1;
        }
        let triangles =
            clusters.clusters[c].triangles.start..clusters.clusters[end - 1].triangles.end;
        let culled = Culled::of(end - c, triangles.len() as u32, members - buckets[c].len());
        runs.push((c, triangles, culled));
        c = end;
    }
    // Worth its draws only if it leaves out enough triangles.
    let draws_made = runs
        .iter()
        .filter(|(c, ..)| !buckets[*c].is_empty())
        .count();
    let culled: u64 = runs.iter().map(|(.., culled)| culled.triangles).sum();
    if culled < TRIANGLES_PER_DRAW * draws_made.saturating_sub(1) as u64 {
        let all: Vec<u32> = group.members.iter().map(|&(_, slot)| slot).collect();
        push(None, &all, Culled::default());
        return Ok(());
    }
    for (c, triangles, culled) in runs {
        let whole = c == 0 && triangles.end == clusters.clusters[k - 1].triangles.end;
        push((!whole).then_some(triangles), &buckets[c], culled);
    }
    Ok(())
}

/// Triangles one more draw must leave out to be worth it (a draw costs about as much
/// as this many triangles on a software rasteriser; see the module docs).
const TRIANGLES_PER_DRAW: u64 = 128;

/// What `count` instances keeping only the clusters of `mask` leave out.
fn left_out(clusters: &MeshClusters, mask: u32, count: usize) -> Culled {
    let mut culled = Culled::default();
    for (c, cluster) in clusters.clusters.iter().enumerate() {
        if mask & (1 << c) == 0 {
            culled += Culled::of(1, cluster.len(), count);
        }
    }
    culled
}

/// Narrows each blended draw of a mesh with subsets to the clusters at least one of
/// its instances keeps (its instances and their order unchanged); `list` is the
/// transparent draw list the draws' instance ranges index, `masks` the slots' packed
/// kept clusters ([`slot_masks`]), `clusters` a mesh's clusters once its stream was
/// prepared.
pub(crate) fn cull_runs<C: std::ops::Deref<Target = MeshClusters>>(
    draws: &mut [DrawItem],
    list: &[u32],
    masks: &[u32],
    clusters: impl Fn(MeshHandle) -> Option<C>,
) -> Result<(), RenderError> {
    for draw in draws.iter_mut() {
        if draw.triangles.is_some() || !splits(&draw.key) {
            continue;
        }
        let Some(clusters) = clusters(draw.mesh).filter(|c| c.has_subsets()) else {
            continue;
        };
        let all = (1u32 << clusters.clusters.len()) - 1;
        let mut kept = 0;
        for i in draw.instances.clone() {
            let slot = list[i as usize] as usize;
            let mask = *masks
                .get(slot)
                .ok_or_else(|| missing("a sorted instance's clusters"))?;
            kept |= kept_of(mask, draw.key.faces, all);
            if kept == all {
                break;
            }
        }
        if kept != all {
            draw.culled = left_out(&clusters, kept, draw.instances.len());
            // (Nothing kept: an empty range, not recorded.)
            draw.triangles = clusters.subset(kept);
        }
    }
    Ok(())
}

/// The instance's eye in its mesh space and the side a draw with `key` drops, or
/// `None` when it keeps every cluster.
fn local_eye(
    record: &InstanceRecord,
    key: &PipelineKey,
    clusters: &MeshClusters,
    eye: &WorldEye,
) -> Option<(LocalEye, Side)> {
    let drop = dropped(record, key.faces, key)?;
    Some((record.frame.as_ref()?.eye(eye).for_mesh(clusters), drop))
}

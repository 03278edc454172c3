//! [`FrameStats`]: what a frame did and what it skipped — the proof that a static scene
//! uploads nothing, that culled entities cost nothing and that instancing batches.

use bevy_ecs::resource::Resource;
use serde::Serialize;
use serde::ser::SerializeMap;

/// Named durations in microseconds, in the order they were measured (serialised as a
/// JSON object in that order).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Timings(pub Vec<(&'static str, f64)>);

impl Timings {
    /// The duration recorded under `name`, if any.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.0.iter().find(|(n, _)| *n == name).map(|&(_, us)| us)
    }

    /// The sum of all durations.
    pub fn total(&self) -> f64 {
        self.0.iter().map(|&(_, us)| us).sum()
    }

    /// Adds `us` to `name`'s entry (creating it).
    pub fn add(&mut self, name: &'static str, us: f64) {
        match self.0.iter_mut().find(|(n, _)| *n == name) {
            Some(entry) => entry.1 += us,
            None => self.0.push((name, us)),
        }
    }
}

impl Serialize for Timings {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.0.len()))?;
        for (name, us) in &self.0 {
            // Tenths of a microsecond: finer is noise.
            map.serialize_entry(name, &((us * 10.0).round() / 10.0))?;
        }
        map.end()
    }
}

/// Memory the renderer holds for a world's entities (see [`crate::Renderer::memory`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct MemoryStats {
    /// Drawable entities in the instance store.
    pub entities: usize,
    /// CPU bytes: instance records, the entity → slot map, the CPU mirrors of the
    /// instance, material and draw-list buffers, the sort and draw lists.
    pub cpu_bytes: u64,
    /// GPU bytes of the instance, material and draw-list buffers (meshes, textures and
    /// targets are shared, not per entity, and not counted).
    pub gpu_bytes: u64,
}

impl MemoryStats {
    /// CPU bytes per drawable entity.
    pub fn cpu_per_entity(&self) -> f64 {
        self.cpu_bytes as f64 / self.entities.max(1) as f64
    }

    /// GPU bytes per drawable entity.
    pub fn gpu_per_entity(&self) -> f64 {
        self.gpu_bytes as f64 / self.entities.max(1) as f64
    }
}

/// The GPU copies of a world's meshes and textures (see [`crate::Renderer::asset_memory`]):
/// what unloading assets must bring back down.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct AssetMemory {
    /// Meshes with a stream on the GPU.
    pub meshes: usize,
    /// Bytes of their vertex, index and deformation buffers.
    pub mesh_bytes: u64,
    /// Textures on the GPU.
    pub textures: usize,
    /// Bytes of their texels, every mipmap level.
    pub texture_bytes: u64,
}

/// What the last frame did, filled by the render systems every frame. The field names
/// are also the JSON keys of `lucent render --stats`.
#[derive(Resource, Clone, Debug, Default, PartialEq, Serialize)]
pub struct FrameStats {
    /// Frames rendered into this world before this one (0 for the first).
    pub frame: u64,
    /// Draw calls, both phases (a two-sided transparent entity draws twice: back
    /// faces, then front faces; under `SortedTriangles`, one draw per run of
    /// consecutive triangles of one instance).
    pub draws: usize,
    /// Instances drawn, both phases (two-sided transparent instances count twice; under
    /// `SortedTriangles`, once per run).
    pub instances: usize,
    /// Triangles of the camera's draws: each draw's triangles (its range, or the whole
    /// mesh) times its instances, counted before cluster back-face culling — what
    /// drawing every drawn entity whole submits (entities left out as hidden,
    /// `entities_occluded`, are not drawn and not counted). `draws`, `instances`, `triangles`
    /// and the two fields after it count the camera's passes; shadow maps count in
    /// `shadow_casters_drawn`.
    pub triangles: u64,
    /// Of `triangles`, those that reached the rasteriser: the rest were in clusters
    /// that face away from the camera (see [`crate::RenderOptions::cull_backface_clusters`]).
    pub triangles_submitted: u64,
    /// Clusters (runs of triangles with a narrow normal cone) left out because every
    /// triangle in them faces away from the camera, summed over instances.
    pub clusters_culled_backface: usize,
    /// Pipelines built this frame (lazily, on first use of a key).
    pub pipelines_created: usize,
    /// Pipelines in the cache after this frame.
    pub pipelines_cached: usize,
    /// Bytes written to GPU buffers and textures this frame (uniforms, lights,
    /// instances, materials, the draw list, meshes, textures). 0 for a frame in which
    /// nothing changed.
    pub bytes_uploaded: u64,
    /// Drawable entities inside the view frustum.
    pub entities_visible: usize,
    /// Drawable entities outside it: neither drawn nor sorted.
    pub entities_culled: usize,
    /// Visible entities not drawn because opaque geometry already drawn hides them
    /// (see [`crate::RenderOptions::cull_occluded`]).
    pub entities_occluded: usize,
    /// Instances whose box culling tested this frame: every one when the camera, the
    /// light kinds or the options changed, only those added, removed or changed while
    /// the camera keeps still, none in a frame where nothing changed.
    pub cull_tests: usize,
    /// Whether the transparent phase was sorted this frame (false when the camera and
    /// every transparent entity kept still, or when nothing visible is transparent).
    pub transparent_sorted: bool,
    /// Passes recorded this frame, in order.
    pub passes_run: Vec<&'static str>,
    /// Passes not recorded, each as `"name: reason"`.
    pub passes_skipped: Vec<String>,
    /// Depth peeling: whether any transparent fragment lay behind the last peeled layer
    /// (and was dropped), from the count pass's occlusion query. GL's query is
    /// conservative (it may say yes when nothing was dropped); Vulkan's is exact about
    /// zero. Read by `Renderer::read_image`; `None` for other modes and for frames not
    /// read back.
    pub peel_overflow: Option<bool>,
    /// CPU time of each render system this frame, µs, by system name.
    pub cpu_us: Timings,
    /// GPU time of each pass, µs, from timestamp queries; `None` where the adapter has
    /// none. Timestamps are read when the frame's GPU work is known to be complete, so
    /// this is the frame numbered [`FrameStats::gpu_frame`], usually the previous one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gpu_us: Option<Timings>,
    /// The frame `gpu_us` belongs to.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gpu_frame: Option<u64>,
    /// Pipeline changes between consecutive draws (the first bind counts once).
    pub pipeline_switches: usize,
    /// Lights in the frame's light buffer.
    pub lights: usize,
    /// Mesh vertex streams uploaded this frame.
    pub mesh_uploads: usize,
    /// Shadow maps (layers: a spot map, a cube face, a cascade) drawn this frame.
    pub shadow_maps_rendered: usize,
    /// Shadow maps kept from an earlier frame: nothing in them changed.
    pub shadow_maps_reused: usize,
    /// Casters drawn into this frame's shadow maps (summed over the maps).
    pub shadow_casters_drawn: usize,
    /// Casters left out of this frame's shadow maps: outside the map's view.
    pub shadow_casters_culled: usize,
    /// Glyph bitmaps uploaded into the screen-space layer's atlas this frame (SPEC §10:
    /// each glyph once, while the atlas holds it).
    pub ui_glyphs_uploaded: usize,
    /// Quads the screen-space layer drew (rectangles and glyphs).
    pub ui_quads: usize,
    /// Bytes of the layer's vertices uploaded this frame: only the quads that changed
    /// (240 bytes each).
    pub ui_vertex_bytes_uploaded: u64,
    /// Entities (and the Ambient resource) left out of this frame because a component
    /// breaks its rule — a non-finite transform, a bad material, an unknown mesh or
    /// texture, an invalid light — each with the reason; the rest of the frame is drawn.
    /// Listed every frame until fixed (printed once on stderr). Empty under
    /// [`crate::RenderOptions::strict`], where the first such problem fails the frame.
    pub skipped: Vec<Skipped>,
    /// In a frame of several views (SPEC §11: more than one camera, or a camera with a
    /// `CameraViewport` that is not the whole target, cleared): each camera's own
    /// statistics, in drawing order; the fields above are then their sums (lists
    /// joined, the skipped entities once each; `frame`, `gpu_us` and `gpu_frame` are the
    /// first view's, whose passes alone are timed; the screen-space layer counts in the
    /// last view). Empty in a frame one camera draws over the whole target.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub views: Vec<ViewStats>,
}

/// One camera's share of a frame of several views (see [`FrameStats::views`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ViewStats {
    /// The camera's entity.
    #[serde(skip)]
    pub entity: bevy_ecs::entity::Entity,
    /// The camera, as [`FrameStats::skipped`] names entities.
    pub camera: String,
    /// Its rectangle on the target: x, y (top-left corner), width, height in pixels.
    pub rect: [u32; 4],
    /// What its pass of the frame did (its own `views` empty).
    pub stats: FrameStats,
}

impl FrameStats {
    /// Adds `other`'s counts to these, joins its lists (its skipped entities once
    /// each) and keeps the larger light count; `frame`, the GPU times and `views` are
    /// left as they are.
    pub(crate) fn add(&mut self, other: &FrameStats) {
        self.draws += other.draws;
        self.instances += other.instances;
        self.triangles += other.triangles;
        self.triangles_submitted += other.triangles_submitted;
        self.clusters_culled_backface += other.clusters_culled_backface;
        self.pipelines_created += other.pipelines_created;
        self.pipelines_cached = self.pipelines_cached.max(other.pipelines_cached);
        self.bytes_uploaded += other.bytes_uploaded;
        self.entities_visible += other.entities_visible;
        self.entities_culled += other.entities_culled;
        self.entities_occluded += other.entities_occluded;
        self.cull_tests += other.cull_tests;
        self.transparent_sorted |= other.transparent_sorted;
        self.passes_run.extend_from_slice(&other.passes_run);
        self.passes_skipped.extend_from_slice(&other.passes_skipped);
        self.peel_overflow = match (self.peel_overflow, other.peel_overflow) {
            (Some(a), Some(b)) => Some(a || b),
            (a, b) => a.or(b),
        };
        for &(name, us) in &other.cpu_us.0 {
            self.cpu_us.add(name, us);
        }
        self.pipeline_switches += other.pipeline_switches;
        self.lights = self.lights.max(other.lights);
        self.mesh_uploads += other.mesh_uploads;
        self.shadow_maps_rendered += other.shadow_maps_rendered;
        self.shadow_maps_reused += other.shadow_maps_reused;
        self.shadow_casters_drawn += other.shadow_casters_drawn;
        self.shadow_casters_culled += other.shadow_casters_culled;
        self.ui_glyphs_uploaded += other.ui_glyphs_uploaded;
        self.ui_quads += other.ui_quads;
        self.ui_vertex_bytes_uploaded += other.ui_vertex_bytes_uploaded;
        for skipped in &other.skipped {
            if !self.skipped.contains(skipped) {
                self.skipped.push(skipped.clone());
            }
        }
    }
}

/// One entity a frame left out (see [`FrameStats::skipped`]).
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Skipped {
    /// The entity, by its `Name` when it has one (`` `ball` (9v0) ``), else as bevy_ecs
    /// prints it; or "the Ambient resource".
    pub entity: String,
    /// What is wrong with it.
    pub reason: String,
}

/// The problems already printed on stderr, so each is printed once while it lasts: a
/// problem not seen again in a frame is forgotten at the next (so one that comes back
/// after a fix is printed anew, and despawned entities leave nothing behind).
#[derive(Resource, Default)]
pub(crate) struct Reported {
    /// Printed, as who → reason.
    told: std::collections::HashMap<String, String>,
    /// Seen since the frame began.
    seen: std::collections::HashSet<String>,
}

impl Reported {
    /// Leaves `who` out of this frame for `reason`: listed in `stats`, printed once.
    pub fn skip(&mut self, stats: &mut FrameStats, who: String, reason: String) {
        if self.told.get(&who) != Some(&reason) {
            eprintln!("lucent: not drawing {who}: {reason} (drawing the rest)");
            self.told.insert(who.clone(), reason.clone());
        }
        self.seen.insert(who.clone());
        stats.skipped.push(Skipped {
            entity: who,
            reason,
        });
    }

    /// A new frame: forgets the problems the last frame did not see.
    pub fn begin_frame(&mut self) {
        if self.told.is_empty() {
            return;
        }
        let seen = &self.seen;
        self.told.retain(|who, _| seen.contains(who));
        self.seen.clear();
    }
}

//! `lucent bench scale`: the many-entity benchmark, and the scene it draws.
//!
//! The scene is the one of `shared/anchors/bevy_many` (Bevy 0.20), built through the
//! public API so Lucent is measured as a user would use it: N cubes of size 0.5 on a
//! `side³` grid (`side = ⌈∛N⌉`) of spacing 1 centred on the origin, one shared mesh,
//! four colours picked by a hash of the index, exactly `⌊N·F⌋` of them `Blend` with
//! alpha 0.5 spread evenly, one directional and one point light, and a 60° camera
//! orbiting the grid by 0.5° per frame (so the transparent order changes every frame);
//! with `--shadows`, both lights cast shadows with the default settings (the anchor's
//! `--shadows 1`).

use bevy_ecs::world::World;
use glam::{Vec3, Vec4};
use lucent::render::{FrameStats, MemoryStats, RenderError, Renderer};
use lucent::scene::{
    Ambient, Camera, ClearColor, DirectionalLight, Material, Meshes, PointLight, Projection,
    Shading, ShadowSettings, Transform, primitives,
};
use std::time::Instant;

/// Camera orbit step per frame, degrees (as the Bevy anchor).
pub const ORBIT_DEGREES: f32 = 0.5;

/// The anchor's hash for picking a colour per entity.
fn hash_u32(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb_352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846c_a68b);
    x ^= x >> 16;
    x
}

/// The benchmark scene: its size and where its camera is at a given frame.
#[derive(Clone, Copy, Debug)]
pub struct ScaleScene {
    /// Cubes in the scene.
    pub entities: u32,
    /// Share of the cubes that are `Blend` (alpha 0.5).
    pub transparent_fraction: f32,
    /// Both lights cast shadows (`ShadowSettings::default()`; the anchor's `--shadows 1`).
    pub shadows: bool,
    side: u32,
}

impl ScaleScene {
    /// `entities` cubes, `transparent_fraction` of them blended.
    pub fn new(entities: u32, transparent_fraction: f32) -> Self {
        let side = ((entities as f64).cbrt().ceil() as u32).max(1);
        Self {
            entities,
            transparent_fraction: transparent_fraction.clamp(0.0, 1.0),
            shadows: false,
            side,
        }
    }

    /// This scene with both lights casting shadows, or not.
    pub fn with_shadows(self, shadows: bool) -> Self {
        Self { shadows, ..self }
    }

    /// The camera at `frame`: on a circle of radius `1.6·side + 3` at height `side/2`,
    /// starting at 0.3 rad and advancing [`ORBIT_DEGREES`] per frame, looking at the
    /// origin.
    pub fn camera(&self, frame: u32) -> Camera {
        let side = self.side as f32;
        let radius = side * 1.6 + 3.0;
        let angle = 0.3 + (frame as f32 * ORBIT_DEGREES).to_radians();
        Camera {
            projection: Projection::Perspective {
                fov_y_degrees: 60.0,
                near: 0.1,
                far: 1000.0,
            },
            position: Vec3::new(radius * angle.cos(), side * 0.5, radius * angle.sin()),
            target: Vec3::ZERO,
            up: Vec3::Y,
            ..Camera::default()
        }
    }

    /// A world holding the scene at frame 0.
    pub fn world(&self) -> World {
        let mut world = World::new();
        world.insert_resource(ClearColor(Vec4::new(0.0, 0.0, 0.0, 1.0)));
        world.insert_resource(Ambient(Vec3::splat(0.1)));
        let mut meshes = Meshes::default();
        let cube = meshes.add(primitives::cube(0.5).expect("0.5 is a valid cube size"));
        world.insert_resource(meshes);
        let palette = [
            Vec3::new(0.9, 0.2, 0.2),
            Vec3::new(0.2, 0.8, 0.3),
            Vec3::new(0.2, 0.4, 0.9),
            Vec3::new(0.9, 0.8, 0.2),
        ];
        let side = self.side;
        let half = (side as f32 - 1.0) * 0.5;
        let f = self.transparent_fraction as f64;
        let batch: Vec<_> = (0..self.entities)
            .map(|i| {
                let (x, y, z) = (i % side, (i / side) % side, i / (side * side));
                let blended = ((i as f64 + 1.0) * f).floor() > (i as f64 * f).floor();
                let color = palette[(hash_u32(i) % 4) as usize];
                let material =
                    Material::colored(color, Shading::Phong).with_specular(Vec3::splat(0.3), 16.0);
                let material = if blended {
                    material.blended(0.5)
                } else {
                    material
                };
                let position = Vec3::new(x as f32 - half, y as f32 - half, z as f32 - half);
                (cube, Transform::from_translation(position), material)
            })
            .collect();
        world.spawn_batch(batch);
        let shadows = self.shadows.then(ShadowSettings::default);
        world.spawn(DirectionalLight {
            shadows,
            direction: -Vec3::new(1.0, 2.0, 1.5),
            intensity: Vec3::splat(0.6),
        });
        world.spawn(PointLight {
            shadows,
            ..PointLight::new(Vec3::new(0.0, half + 2.0, 0.0), Vec3::splat(0.6))
        });
        world.spawn(self.camera(0));
        world
    }

    /// Moves the world's camera to `frame`'s position.
    pub fn set_frame(&self, world: &mut World, frame: u32) {
        let camera = self.camera(frame);
        let mut query = world.query::<&mut Camera>();
        for mut c in query.iter_mut(world) {
            *c = camera;
        }
    }

    /// The same camera turned to look away from the grid: every cube culled, a
    /// clear-only frame — the cost of a frame at this size with nothing drawn.
    pub fn look_away(&self, world: &mut World) {
        let mut query = world.query::<&mut Camera>();
        for mut c in query.iter_mut(world) {
            let away = c.position + (c.position - c.target);
            c.target = away;
        }
    }
}

/// One measured configuration.
#[derive(Clone, Debug)]
pub struct ScaleResult {
    /// Cubes.
    pub entities: u32,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Wall time per frame, ms: median and 95th percentile (nearest rank).
    pub median_ms: f64,
    /// 95th percentile of the wall time per frame, ms.
    pub p95_ms: f64,
    /// Median wall time of a clear-only frame at the same size (camera turned away).
    pub empty_ms: f64,
    /// Median of Lucent's CPU time per frame, µs: every render system except
    /// `submit`, whose time is the driver's (lavapipe runs the GPU work inside
    /// `vkQueueSubmit`).
    pub cpu_us: f64,
    /// Median time of the `submit` system and occlusion culling's readback (waiting for
    /// the GPU), µs.
    pub submit_us: f64,
    /// Median CPU time per system, µs, in schedule order.
    pub cpu_by_system: Vec<(&'static str, f64)>,
    /// Median GPU time per frame (every timed pass), µs, where timestamps exist.
    pub gpu_us: Option<f64>,
    /// Whether cluster back-face culling (`RenderOptions::cull_backface_clusters`) and
    /// occlusion culling (`RenderOptions::cull_occluded`) were on.
    pub culling: (bool, bool),
    /// Entities left out as hidden per frame (median).
    pub occluded: usize,
    /// Draw calls per frame (median).
    pub draws: usize,
    /// Triangles of the visible cubes per frame, and those submitted to the rasteriser
    /// (medians).
    pub triangles: (u64, u64),
    /// Bytes uploaded per frame (median).
    pub bytes_per_frame: u64,
    /// The renderer's memory for this world.
    pub memory: MemoryStats,
    /// The statistics of the last measured frame.
    pub last: FrameStats,
}

/// The median (upper middle for even counts), NaN when empty; sorts `values`.
pub(crate) fn median(values: &mut [f64]) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    values.sort_by(f64::total_cmp);
    values[values.len() / 2]
}

/// What [`time_frames`] measured: medians over the timed frames and the last image.
pub struct Timed {
    /// GPU time per frame from timestamp queries when at least half the frames had
    /// them, else the wall time of submit-and-wait, ms.
    pub frame_ms: f64,
    /// Whether `frame_ms` is GPU time.
    pub gpu_timed: bool,
    /// Wall time of submit-and-wait per frame, ms.
    pub wall_ms: f64,
    /// CPU time of the frame's systems (submit excluded), µs.
    pub cpu_us: f64,
    /// Triangles drawn in the last frame.
    pub triangles: u64,
    /// The last frame.
    pub image: image::RgbaImage,
}

/// Renders `world` `warmup` times untimed, then `frames` times timed (one frame in
/// flight, so each wall time is one submit-and-wait), and reads the last image back.
pub fn time_frames(
    renderer: &mut Renderer,
    world: &mut World,
    width: u32,
    height: u32,
    warmup: u32,
    frames: u32,
) -> Result<Timed, RenderError> {
    time_frames_with(
        renderer,
        world,
        (width, height),
        (warmup, frames),
        |_, _| {},
    )
}

/// [`time_frames`] with `before(renderer, world)` run before every frame.
pub fn time_frames_with(
    renderer: &mut Renderer,
    world: &mut World,
    (width, height): (u32, u32),
    (warmup, frames): (u32, u32),
    mut before: impl FnMut(&mut Renderer, &mut World),
) -> Result<Timed, RenderError> {
    renderer.set_frames_in_flight(1);
    let (mut wall, mut gpu, mut cpu) = (Vec::new(), Vec::new(), Vec::new());
    let mut triangles = 0;
    for frame in 0..warmup + frames {
        before(renderer, world);
        let start = Instant::now();
        renderer.render_frame(world, width, height)?;
        let elapsed = start.elapsed().as_secs_f64() * 1e3;
        if frame < warmup {
            continue;
        }
        let stats = Renderer::stats(world);
        triangles = stats.triangles;
        wall.push(elapsed);
        if let Some(g) = &stats.gpu_us {
            gpu.push(g.total() / 1e3);
        }
        cpu.push(lucent_cpu_us(&stats));
    }
    let image = renderer.read_image(world)?;
    let gpu_timed = gpu.len() * 2 >= frames as usize;
    let wall_ms = median(&mut wall);
    Ok(Timed {
        frame_ms: if gpu_timed { median(&mut gpu) } else { wall_ms },
        gpu_timed,
        wall_ms,
        cpu_us: median(&mut cpu),
        triangles,
        image,
    })
}

/// The systems whose time is the GPU's, not Lucent's: `submit` (lavapipe draws inside
/// `vkQueueSubmit`) and occlusion culling's mid-frame wait.
pub const GPU_WAITS: [&str; 2] = ["submit", "occlusion_readback"];

/// Lucent's own CPU time in a frame, µs: every render system but [`GPU_WAITS`]. (Wall
/// time: the occlusion test spreads over the machine's cores when it has many boxes.)
pub fn lucent_cpu_us(stats: &FrameStats) -> f64 {
    let waits: f64 = GPU_WAITS.iter().filter_map(|n| stats.cpu_us.get(n)).sum();
    stats.cpu_us.total() - waits
}

fn percentile(values: &mut [f64], p: f64) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    values.sort_by(f64::total_cmp);
    let rank = (p / 100.0 * values.len() as f64).ceil() as usize;
    values[rank.clamp(1, values.len()) - 1]
}

/// Renders `scene` for `warmup + frames` frames at `width × height` (the camera
/// orbiting), timing each `render_frame` call (which returns once the frame is
/// submitted and the one before it has finished: frames are pipelined, as an app's
/// are), then `frames / 2` clear-only frames for the baseline. `progress` is called
/// after every frame.
pub fn measure(
    renderer: &mut Renderer,
    scene: &ScaleScene,
    width: u32,
    height: u32,
    warmup: u32,
    frames: u32,
    mut progress: impl FnMut(),
) -> Result<ScaleResult, RenderError> {
    let mut world = scene.world();
    let mut wall = Vec::new();
    let mut cpu = Vec::new();
    let mut submit = Vec::new();
    let mut gpu = Vec::new();
    let mut draws = Vec::new();
    let mut bytes = Vec::new();
    let mut triangles = (Vec::new(), Vec::new());
    let mut occluded = Vec::new();
    let mut systems: Vec<(&'static str, Vec<f64>)> = Vec::new();
    let mut last = FrameStats::default();
    for frame in 0..warmup + frames {
        scene.set_frame(&mut world, frame);
        let start = Instant::now();
        renderer.render_frame(&mut world, width, height)?;
        let elapsed = start.elapsed().as_secs_f64() * 1e3;
        progress();
        if frame < warmup {
            continue;
        }
        let stats = Renderer::stats(&world);
        wall.push(elapsed);
        let submit_us = stats.cpu_us.total() - lucent_cpu_us(&stats);
        cpu.push(lucent_cpu_us(&stats));
        submit.push(submit_us);
        if let Some(g) = &stats.gpu_us {
            gpu.push(g.total());
        }
        draws.push(stats.draws as f64);
        bytes.push(stats.bytes_uploaded as f64);
        triangles.0.push(stats.triangles as f64);
        occluded.push(stats.entities_occluded as f64);
        triangles.1.push(stats.triangles_submitted as f64);
        for &(name, us) in &stats.cpu_us.0 {
            match systems.iter_mut().find(|(n, _)| *n == name) {
                Some((_, v)) => v.push(us),
                None => systems.push((name, vec![us])),
            }
        }
        last = stats;
    }
    renderer.wait_idle()?;
    let memory = Renderer::memory(&world);
    // The baseline: the same frame size with nothing in view.
    scene.look_away(&mut world);
    let mut empty = Vec::new();
    for _ in 0..(frames / 2).max(3) {
        let start = Instant::now();
        renderer.render_frame(&mut world, width, height)?;
        empty.push(start.elapsed().as_secs_f64() * 1e3);
        progress();
    }
    renderer.wait_idle()?;
    Ok(ScaleResult {
        entities: scene.entities,
        width,
        height,
        median_ms: median(&mut wall.clone()),
        p95_ms: percentile(&mut wall, 95.0),
        empty_ms: median(&mut empty),
        cpu_us: median(&mut cpu),
        submit_us: median(&mut submit),
        cpu_by_system: systems
            .into_iter()
            .map(|(name, mut v)| (name, median(&mut v)))
            .collect(),
        gpu_us: (!gpu.is_empty()).then(|| median(&mut gpu)),
        culling: (
            renderer.options().cull_backface_clusters,
            renderer.options().cull_occluded,
        ),
        occluded: median(&mut occluded) as usize,
        draws: median(&mut draws) as usize,
        triangles: (
            median(&mut triangles.0) as u64,
            median(&mut triangles.1) as u64,
        ),
        bytes_per_frame: median(&mut bytes) as u64,
        memory,
        last,
    })
}

/// The table header of [`ScaleResult::row`].
pub const TABLE_HEADER: &str = "| N | size | culling | wall ms/frame (median) | p95 | clear-only frame ms | Lucent CPU µs/frame | submit + readback µs | GPU µs (timestamps) | draws | occluded | triangles/frame | submitted | bytes uploaded/frame | CPU B/entity | GPU B/entity |\n|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|";

/// How a row names its culling: `clusters+occlusion`, `clusters`, `occlusion` or `off`.
pub fn culling_name(clusters: bool, occlusion: bool) -> &'static str {
    match (clusters, occlusion) {
        (true, true) => "clusters+occlusion",
        (true, false) => "clusters",
        (false, true) => "occlusion",
        (false, false) => "off",
    }
}

impl ScaleResult {
    /// The values of one row, formatted for a table (`csv = false`) or a CSV line.
    fn fields(&self, csv: bool) -> Vec<String> {
        let (size, gpu) = if csv {
            (
                format!("{},{}", self.width, self.height),
                self.gpu_us.map_or(String::new(), |g| format!("{g:.1}")),
            )
        } else {
            (
                format!("{}×{}", self.width, self.height),
                self.gpu_us.map_or("—".to_owned(), |g| format!("{g:.0}")),
            )
        };
        vec![
            self.entities.to_string(),
            size,
            culling_name(self.culling.0, self.culling.1).to_owned(),
            format!("{:.3}", self.median_ms),
            format!("{:.3}", self.p95_ms),
            format!("{:.3}", self.empty_ms),
            format!("{:.1}", self.cpu_us),
            format!("{:.1}", self.submit_us),
            gpu,
            self.draws.to_string(),
            self.occluded.to_string(),
            self.triangles.0.to_string(),
            self.triangles.1.to_string(),
            self.bytes_per_frame.to_string(),
            format!("{:.1}", self.memory.cpu_per_entity()),
            format!("{:.1}", self.memory.gpu_per_entity()),
        ]
    }

    /// One Markdown table row.
    pub fn row(&self) -> String {
        format!("| {} |", self.fields(false).join(" | "))
    }

    /// The CSV header of [`ScaleResult::csv`].
    pub const CSV_HEADER: &'static str = "entities,width,height,culling,median_ms,p95_ms,empty_ms,cpu_us,submit_us,gpu_us,draws,occluded,triangles,triangles_submitted,bytes_per_frame,cpu_bytes_per_entity,gpu_bytes_per_entity,cpu_us_by_system";

    /// One CSV line; the per-system times as `name=µs` pairs separated by `;`.
    pub fn csv(&self) -> String {
        let systems: Vec<String> = self
            .cpu_by_system
            .iter()
            .map(|(n, us)| format!("{n}={us:.1}"))
            .collect();
        format!("{},{}", self.fields(true).join(","), systems.join(";"))
    }
}

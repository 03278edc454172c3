//! What a game does every frame besides drawing (`lucent bench gameplay`): ray casts
//! into the many-cubes scene, and entity churn — spawning and despawning cubes every
//! frame while many stay alive.

use crate::scale::{ScaleScene, median};
use bevy_ecs::entity::Entity;
use bevy_ecs::query::With;
use bevy_ecs::system::SystemState;
use bevy_ecs::world::World;
use glam::{Vec2, Vec3};
use lucent::render::{RenderError, Renderer};
use lucent::scene::{MeshHandle, RayCast, RayCastSettings, WorldBounds};
use std::time::Instant;

/// Ray casts into the scene of `lucent bench scale`.
#[derive(Clone, Debug)]
pub struct RayCastResult {
    /// Cubes in the scene.
    pub entities: u32,
    /// Rays cast (through pixels of a 320×180 view, in a fixed pseudo-random order).
    pub rays: u32,
    /// Rays that hit a cube.
    pub hits: u32,
    /// Building the bounding-volume hierarchy over every world box, µs.
    pub build_us: f64,
    /// Median time of one `RayCast::nearest` (broad and narrow phase), µs.
    pub nearest_us: f64,
    /// The same median over the rays that hit, µs.
    pub hit_us: f64,
    /// After 1% of the cubes moved: the first cast of the next system run (which finds
    /// the moved boxes), µs.
    pub refresh_us: f64,
    /// After 1% of the cubes moved: median time of one `nearest` (the moved boxes are
    /// tested beside the tree), µs.
    pub moved_us: f64,
    /// Median time of one brute-force nearest box (every world box tested), µs: what
    /// the hierarchy saves.
    pub brute_us: f64,
}

impl RayCastResult {
    /// Column names of [`RayCastResult::row`].
    pub const HEADER: &'static str = "| entities | rays | hits | build µs | nearest µs (median) | on hits µs | 1% moved: first cast µs | 1% moved: nearest µs | all boxes µs (median) |\n|---:|---:|---:|---:|---:|---:|---:|---:|---:|";

    /// One table row.
    pub fn row(&self) -> String {
        format!(
            "| {} | {} | {} | {:.0} | {:.2} | {:.2} | {:.0} | {:.2} | {:.1} |",
            self.entities,
            self.rays,
            self.hits,
            self.build_us,
            self.nearest_us,
            self.hit_us,
            self.refresh_us,
            self.moved_us,
            self.brute_us
        )
    }
}

/// Casts `rays` rays from the camera of a scene of `entities` cubes, each checked
/// against a brute-force scan of the boxes (a mismatch in the entity first entered is
/// an error: the hierarchy must find what the scan finds).
pub fn measure_ray_casts(entities: u32, rays: u32) -> Result<RayCastResult, String> {
    let scene = ScaleScene::new(entities, 0.5);
    let mut world = scene.world();
    lucent::scene::pose_world(&mut world);
    let camera = scene.camera(0);
    let boxes: Vec<(Entity, lucent::scene::Aabb)> = world
        .query::<(Entity, &WorldBounds)>()
        .iter(&world)
        .map(|(e, b)| (e, b.0))
        .collect();
    let mut state = SystemState::<RayCast>::new(&mut world);
    let mut caster = state
        .get_mut(&mut world)
        .map_err(|e| format!("ray cast parameter: {e}"))?;
    let settings = RayCastSettings::default();
    let size = (320u32, 180u32);
    let first = camera
        .ray_from_screen(Vec2::new(160.5, 90.5), size)
        .ok_or("no ray through the centre")?;
    // The first cast builds the hierarchy.
    let start = Instant::now();
    caster.cast_bounds(&first, &settings);
    let build_us = start.elapsed().as_secs_f64() * 1e6;
    let mut seed = 12_345u32;
    let rays: Vec<(u32, u32, lucent::scene::Ray)> = (0..rays)
        .map(|_| {
            seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            let (x, y) = (seed % size.0, (seed >> 12) % size.1);
            camera
                .ray_from_screen(Vec2::new(x as f32 + 0.5, y as f32 + 0.5), size)
                .map(|ray| (x, y, ray))
                .ok_or("no ray")
        })
        .collect::<Result<_, _>>()?;
    let (mut nearest, mut on_hits, mut brute) = (Vec::new(), Vec::new(), Vec::new());
    let mut hits = 0;
    for (x, y, ray) in &rays {
        let start = Instant::now();
        let hit = caster.nearest(ray, &settings);
        let took = start.elapsed().as_secs_f64() * 1e6;
        nearest.push(took);
        let start = Instant::now();
        let scanned = boxes
            .iter()
            .filter_map(|(e, b)| b.ray_distance(ray).map(|t| (t, *e)))
            .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        brute.push(start.elapsed().as_secs_f64() * 1e6);
        // Cubes are convex and axis-aligned: the box entered first is the cube hit.
        if hit.map(|h| h.entity) != scanned.map(|s| s.1) {
            return Err(format!(
                "pixel ({x}, {y}): the ray cast found {hit:?}, the scan {scanned:?}"
            ));
        }
        if hit.is_some() {
            hits += 1;
            on_hits.push(took);
        }
    }
    // 1% of the cubes move; the next run of the system finds them.
    let moved: Vec<Entity> = boxes.iter().step_by(100).map(|(e, _)| *e).collect();
    for &entity in &moved {
        if let Some(mut t) = world.get_mut::<lucent::scene::Transform>(entity) {
            t.translation.y += 0.25;
        }
    }
    lucent::scene::pose_world(&mut world);
    let mut caster = state
        .get_mut(&mut world)
        .map_err(|e| format!("ray cast parameter: {e}"))?;
    let start = Instant::now();
    caster.cast_bounds(&first, &settings);
    let refresh_us = start.elapsed().as_secs_f64() * 1e6;
    let mut after = Vec::new();
    for (_, _, ray) in &rays {
        let start = Instant::now();
        caster.nearest(ray, &settings);
        after.push(start.elapsed().as_secs_f64() * 1e6);
    }
    Ok(RayCastResult {
        entities,
        rays: rays.len() as u32,
        hits,
        build_us,
        nearest_us: median(&mut nearest),
        hit_us: median(&mut on_hits),
        refresh_us,
        moved_us: median(&mut after),
        brute_us: median(&mut brute),
    })
}

/// Churn: cubes spawned and despawned every frame while others stay.
#[derive(Clone, Debug)]
pub struct ChurnResult {
    /// Cubes alive at every frame.
    pub alive: u32,
    /// Cubes despawned and as many spawned per frame.
    pub churn: u32,
    /// Frames measured.
    pub frames: u32,
    /// Whether the camera orbited (as in `bench scale`) instead of keeping still.
    pub orbit: bool,
    /// Median CPU time of the renderer's systems per frame (submit excluded), µs.
    pub cpu_us: f64,
    /// Median wall time of the spawns and despawns themselves, µs.
    pub spawn_us: f64,
    /// The three systems that cost most, median µs each.
    pub top: Vec<(String, f64)>,
}

impl ChurnResult {
    /// Column names of [`ChurnResult::row`].
    pub const HEADER: &'static str = "| alive | spawned + despawned per frame | frames | camera | Lucent CPU µs/frame (median) | spawn+despawn µs | top systems µs |\n|---:|---:|---:|---|---:|---:|---|";

    /// One table row.
    pub fn row(&self) -> String {
        let top: Vec<String> = self
            .top
            .iter()
            .map(|(n, us)| format!("{n} {us:.0}"))
            .collect();
        format!(
            "| {} | {} + {} | {} | {} | {:.0} | {:.0} | {} |",
            self.alive,
            self.churn,
            self.churn,
            self.frames,
            if self.orbit { "orbiting" } else { "still" },
            self.cpu_us,
            self.spawn_us,
            top.join(", ")
        )
    }
}

/// Renders the scene of `alive` cubes at 320×180 for `warmup + frames` frames; before
/// each, despawns the `churn` oldest cubes and spawns `churn` new ones (new positions
/// beside the grid, half blended, as the scene's own); with `orbit` the camera moves
/// every frame as in `bench scale`.
#[allow(clippy::too_many_arguments)]
pub fn measure_churn(
    renderer: &mut Renderer,
    alive: u32,
    churn: u32,
    warmup: u32,
    frames: u32,
    orbit: bool,
    mut progress: impl FnMut(),
) -> Result<ChurnResult, RenderError> {
    let scene = ScaleScene::new(alive, 0.5);
    let mut world = scene.world();
    let template: Vec<(MeshHandle, lucent::scene::Material)> = world
        .query_filtered::<(&MeshHandle, &lucent::scene::Material), With<MeshHandle>>()
        .iter(&world)
        .take(2)
        .map(|(m, mat)| (*m, *mat))
        .collect();
    let mut queue: std::collections::VecDeque<Entity> = world
        .query_filtered::<Entity, With<MeshHandle>>()
        .iter(&world)
        .collect();
    let (mut cpu, mut spawn) = (Vec::new(), Vec::new());
    let mut by_system: std::collections::BTreeMap<String, Vec<f64>> = Default::default();
    let mut next = 0u32;
    for frame in 0..warmup + frames {
        let start = Instant::now();
        if frame > 0 {
            churn_once(&mut world, &mut queue, &template, churn, &mut next);
        }
        let spawned = start.elapsed().as_secs_f64() * 1e6;
        if orbit {
            scene.set_frame(&mut world, frame);
        }
        renderer.render_frame(&mut world, 320, 180)?;
        progress();
        if frame < warmup {
            continue;
        }
        let stats = Renderer::stats(&world);
        spawn.push(spawned);
        cpu.push(crate::scale::lucent_cpu_us(&stats));
        for (name, us) in stats.cpu_us.0.iter() {
            by_system.entry(name.to_string()).or_default().push(*us);
        }
    }
    let mut top: Vec<(String, f64)> = by_system
        .into_iter()
        .filter(|(name, _)| !crate::scale::GPU_WAITS.contains(&name.as_str()))
        .map(|(name, mut v)| (name, median(&mut v)))
        .collect();
    top.sort_by(|a, b| b.1.total_cmp(&a.1));
    top.truncate(12);
    Ok(ChurnResult {
        alive,
        churn,
        frames,
        orbit,
        cpu_us: median(&mut cpu),
        spawn_us: median(&mut spawn),
        top,
    })
}

/// Despawns the `churn` oldest cubes and spawns as many new ones.
fn churn_once(
    world: &mut World,
    queue: &mut std::collections::VecDeque<Entity>,
    template: &[(MeshHandle, lucent::scene::Material)],
    churn: u32,
    next: &mut u32,
) {
    for _ in 0..churn {
        if let Some(old) = queue.pop_front() {
            world.despawn(old);
        }
    }
    let batch: Vec<_> = (0..churn)
        .map(|_| {
            *next += 1;
            let (mesh, material) = template[(*next % template.len() as u32) as usize];
            let at = Vec3::new(
                (*next % 97) as f32 * 0.3 - 15.0,
                ((*next / 97) % 13) as f32 * 0.3,
                -30.0,
            );
            (
                mesh,
                material,
                lucent::scene::Transform::from_translation(at),
            )
        })
        .collect();
    queue.extend(world.spawn_batch(batch));
}

/// Resident memory of this process, bytes (Linux `/proc/self/statm`; `None` elsewhere).
pub fn resident_bytes() -> Option<u64> {
    let statm = std::fs::read_to_string("/proc/self/statm").ok()?;
    let pages: u64 = statm.split_whitespace().nth(1)?.parse().ok()?;
    Some(pages * 4096)
}

/// What reloading a file many times leaves behind.
#[derive(Clone, Debug)]
pub struct ReloadResult {
    /// After which reload each sample was taken.
    pub after: Vec<u32>,
    /// Resident memory then, MiB.
    pub rss_mib: Vec<f64>,
    /// The renderer's GPU copies of meshes and textures then, bytes.
    pub gpu_asset_bytes: Vec<u64>,
    /// Meshes and textures in the stores then.
    pub stored: Vec<(usize, usize)>,
}

/// Reloads `path` `reloads` times in `lucent view`'s way (despawn, load, remove the
/// unused assets), drawing a 64×48 frame after each, and samples memory after the
/// 1st, 10th, 100th, 1000th and last reload.
pub fn measure_reloads(
    renderer: &mut Renderer,
    path: &std::path::Path,
    reloads: u32,
) -> Result<ReloadResult, String> {
    let mut app = crate::viewer::viewer(path)?;
    let mut result = ReloadResult {
        after: Vec::new(),
        rss_mib: Vec::new(),
        gpu_asset_bytes: Vec::new(),
        stored: Vec::new(),
    };
    for reload in 1..=reloads {
        crate::viewer::reload(app.world_mut(), path)?;
        let world = app.world_mut();
        renderer
            .render_frame(world, 64, 48)
            .map_err(|e| e.to_string())?;
        if reload == 1 || reload == reloads || [10, 100, 1000].contains(&reload) {
            let assets = Renderer::asset_memory(world);
            result.after.push(reload);
            result
                .rss_mib
                .push(resident_bytes().unwrap_or(0) as f64 / (1 << 20) as f64);
            result
                .gpu_asset_bytes
                .push(assets.mesh_bytes + assets.texture_bytes);
            result.stored.push((
                world.resource::<lucent::scene::Meshes>().len(),
                world.resource::<lucent::scene::Textures>().len(),
            ));
        }
    }
    Ok(result)
}

//! `lucent bench shadows`: shadow maps against the exact answer (SPEC §9). Each scene is
//! drawn for every map setting (resolution × filter × cascades); the reference renders
//! the same scene with the same settings, so its band is the setting's. Measured: GPU
//! time per frame and the shadow passes' share of it, the share of pixels outside the
//! band the GPU shadows where the exact answer is lit (acne) and lights where it is
//! shadowed (leaks), the mean error in 1/255 over every pixel, and for the cube on the
//! floor the gap between the cube and its shadow in pixels.

use bevy_ecs::world::World;
use glam::Vec3;
use lucent::render::{RenderError, Renderer};
use lucent::scene::{
    AlphaMode, DirectionalLight, Material, Meshes, PointLight, SceneFile, Shading, ShadowFilter,
    ShadowSettings, SpotLight, Texture, Textures, Transform,
};

/// The image every cell is drawn at.
pub const SIZE: (u32, u32) = (256, 192);

/// A benchmark scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShadowScene {
    /// A ball over a floor under a directional light (cascades).
    BallDirectional,
    /// The same under a spot light (one perspective map).
    BallSpot,
    /// The same under a point light (six faces).
    BallPoint,
    /// A cube resting on the floor, light 30° above the horizon: the contact gap.
    Contact,
    /// The floor and cube under light 2° above the horizon.
    Grazing2,
    /// The floor and cube under light 45° above the horizon.
    Grazing45,
    /// The floor and cube under light 88° above the horizon.
    Grazing88,
    /// A 5 × 5 grid of cubes seen from afar (cascades at work).
    Grid,
    /// A window frame (a `Mask` quad with four panes cut out) casting onto a floor.
    Window,
    /// A red `Multiply` pane and a 50 % `Blend` pane casting onto a floor.
    Glass,
    /// Two 50 % `Blend` panes stacked over a floor: the lower pane, a receiver between
    /// two translucent casters, is the case SPEC §9's transmittance map gets wrong (it
    /// tints the lower pane by both panes, the exact answer by the upper one only).
    StackedGlass,
}

impl ShadowScene {
    /// Every scene, the four of `--quick` (one per kind of map, and the contact case)
    /// first.
    pub const ALL: [ShadowScene; 11] = [
        ShadowScene::BallDirectional,
        ShadowScene::BallSpot,
        ShadowScene::BallPoint,
        ShadowScene::Contact,
        ShadowScene::Grazing2,
        ShadowScene::Grazing45,
        ShadowScene::Grazing88,
        ShadowScene::Grid,
        ShadowScene::Window,
        ShadowScene::Glass,
        ShadowScene::StackedGlass,
    ];

    /// Every scene; `quick` keeps the first four of [`ShadowScene::ALL`].
    pub fn all(quick: bool) -> &'static [ShadowScene] {
        if quick { &Self::ALL[..4] } else { &Self::ALL }
    }

    /// The scene's name in tables.
    pub fn name(self) -> &'static str {
        match self {
            ShadowScene::BallDirectional => "ball/directional",
            ShadowScene::BallSpot => "ball/spot",
            ShadowScene::BallPoint => "ball/point",
            ShadowScene::Contact => "cube contact",
            ShadowScene::Grazing2 => "grazing 2°",
            ShadowScene::Grazing45 => "grazing 45°",
            ShadowScene::Grazing88 => "grazing 88°",
            ShadowScene::Grid => "cube grid",
            ShadowScene::Window => "window frame",
            ShadowScene::Glass => "glass panes",
            ShadowScene::StackedGlass => "stacked glass",
        }
    }

    /// Whether the scene's light is directional (so `cascades` matters).
    pub fn directional(self) -> bool {
        !matches!(
            self,
            ShadowScene::BallSpot | ShadowScene::BallPoint | ShadowScene::Window
        )
    }

    /// The scene with its light's shadows set to `settings`.
    pub fn world(self, settings: ShadowSettings) -> Result<World, String> {
        let floor = "(name: \"floor\", mesh: Plane(size: 12.0), material: (ambient: (1.0, 1.0, 1.0), diffuse: (1.0, 1.0, 1.0), specular: (0.0, 0.0, 0.0)))";
        let ball = "(name: \"ball\", mesh: Sphere(radius: 0.5, sectors: 48, stacks: 24), transform: (translation: (0.0, 1.2, 0.0)), material: (ambient: (1.0, 0.5, 0.5), diffuse: (1.0, 0.5, 0.5), specular: (0.3, 0.3, 0.3), shininess: 16.0))";
        let cube = "(name: \"cube\", mesh: Cube(size: 1.0), transform: (translation: (0.0, 0.5, 0.0)), material: (ambient: (0.5, 0.5, 1.0), diffuse: (0.5, 0.5, 1.0), specular: (0.0, 0.0, 0.0)))";
        let camera = "camera: (projection: Perspective(fov_y_degrees: 45.0), position: (0.5, 4.0, 5.0), target: (0.0, 0.3, 0.0))";
        let grazing = |elevation: f64| {
            let (s, c) = elevation.to_radians().sin_cos();
            format!(
                "Directional(direction: ({}, {}, 0.0), intensity: ({i}, {i}, {i}))",
                -c,
                -s,
                i = 0.6 / s
            )
        };
        let (light, entities) = match self {
            ShadowScene::BallDirectional => (
                "Directional(direction: (-0.3, -1.0, -0.2), intensity: (0.8, 0.8, 0.8))".into(),
                vec![floor, ball],
            ),
            ShadowScene::BallSpot => (
                "Spot(position: (1.0, 4.0, 1.0), direction: (-0.25, -1.0, -0.25), cutoff_degrees: 35.0, intensity: (0.9, 0.9, 0.9))".into(),
                vec![floor, ball],
            ),
            ShadowScene::BallPoint => (
                "Point(position: (0.8, 3.5, 0.6), intensity: (0.9, 0.9, 0.9))".into(),
                vec![floor, ball],
            ),
            ShadowScene::Contact => (grazing(30.0), vec![floor, cube]),
            ShadowScene::Grazing2 => (grazing(2.0), vec![floor, cube]),
            ShadowScene::Grazing45 => (grazing(45.0), vec![floor, cube]),
            ShadowScene::Grazing88 => (grazing(88.0), vec![floor, cube]),
            ShadowScene::Grid => (
                "Directional(direction: (-0.5, -1.0, -0.35), intensity: (0.8, 0.8, 0.8))".into(),
                vec![floor],
            ),
            ShadowScene::Window => (
                "Spot(position: (0.3, 4.0, 0.4), direction: (0.0, -1.0, 0.0), cutoff_degrees: 40.0, intensity: (0.9, 0.9, 0.9))".into(),
                vec![floor],
            ),
            ShadowScene::Glass | ShadowScene::StackedGlass => (
                "Directional(direction: (-0.2, -1.0, -0.3), intensity: (0.8, 0.8, 0.8))".into(),
                vec![floor],
            ),
        };
        let ron = format!(
            "Scene(ambient: (0.1, 0.1, 0.1), {camera}, lights: [{light}], entities: [{}])",
            entities.join(", ")
        );
        let scene = SceneFile::parse(&ron, self.name()).map_err(|e| e.to_string())?;
        let mut world = lucent::world_from(&scene);
        match self {
            ShadowScene::Grid => grid(&mut world)?,
            ShadowScene::Window => window(&mut world)?,
            ShadowScene::Glass => glass(&mut world)?,
            ShadowScene::StackedGlass => stacked(&mut world)?,
            _ => {}
        }
        set_settings(&mut world, settings);
        Ok(world)
    }
}

/// Gives every light of `world` `settings`.
fn set_settings(world: &mut World, settings: ShadowSettings) {
    for mut l in world.query::<&mut PointLight>().iter_mut(world) {
        l.shadows = Some(settings);
    }
    for mut l in world.query::<&mut SpotLight>().iter_mut(world) {
        l.shadows = Some(settings);
    }
    for mut l in world.query::<&mut DirectionalLight>().iter_mut(world) {
        l.shadows = Some(settings);
    }
}

fn mesh(
    world: &mut World,
    mesh: Result<lucent::scene::Mesh, lucent::scene::MeshError>,
) -> Result<lucent::scene::MeshHandle, String> {
    let mesh = mesh.map_err(|e| e.to_string())?;
    Ok(world.resource_mut::<Meshes>().add(mesh))
}

fn grid(world: &mut World) -> Result<(), String> {
    let cube = mesh(world, lucent::scene::primitives::cube(0.5))?;
    let material = Material::colored(Vec3::new(0.3, 0.6, 0.9), Shading::Phong);
    for i in 0..25 {
        let (x, z) = ((i % 5) as f32 - 2.0, (i / 5) as f32 - 2.0);
        world.spawn((
            cube,
            material,
            Transform::from_translation(Vec3::new(x * 1.1, 0.25 + 0.2 * (i % 3) as f32, z * 1.1)),
        ));
    }
    Ok(())
}

fn window(world: &mut World) -> Result<(), String> {
    // 16 × 16 texels: a 2-texel frame and cross, four panes cut out (alpha 0).
    let rgba: Vec<u8> = (0..256)
        .flat_map(|i| {
            let (x, y) = (i % 16, i / 16);
            let bar = |v: u32| !(2..14).contains(&v) || (7..9).contains(&v);
            [120, 80, 40, if bar(x) || bar(y) { 255 } else { 0 }]
        })
        .collect();
    let texture = Texture::new("window", 16, 16, rgba)
        .map_err(|e| e.to_string())?
        .with_sampler(lucent::scene::Sampler {
            mag_filter: lucent::scene::Filter::Nearest,
            min_filter: lucent::scene::Filter::Nearest,
            mipmap_filter: None,
            ..Default::default()
        });
    if !world.contains_resource::<Textures>() {
        world.insert_resource(Textures::default());
    }
    let board = world.resource_mut::<Textures>().add(texture);
    let quad = mesh(world, lucent::scene::primitives::plane(1.6))?;
    world.spawn((
        quad,
        Material {
            diffuse_texture: Some(board),
            alpha_mode: AlphaMode::Mask(0.5),
            two_sided: true,
            ..Material::colored(Vec3::ONE, Shading::Phong)
        },
        Transform::from_translation(Vec3::new(0.0, 1.5, 0.0)),
    ));
    Ok(())
}

fn glass(world: &mut World) -> Result<(), String> {
    let pane = mesh(world, lucent::scene::primitives::plane(1.0))?;
    world.spawn((
        pane,
        Material {
            alpha_mode: AlphaMode::Multiply,
            two_sided: true,
            ..Material::colored(Vec3::new(1.0, 0.2, 0.2), Shading::Phong)
        },
        Transform::from_translation(Vec3::new(-0.7, 1.2, 0.0)),
    ));
    world.spawn((
        pane,
        Material {
            two_sided: true,
            ..Material::colored(Vec3::new(0.3, 0.5, 0.9), Shading::Phong).blended(0.5)
        },
        Transform::from_translation(Vec3::new(0.7, 1.0, 0.2)),
    ));
    Ok(())
}

fn stacked(world: &mut World) -> Result<(), String> {
    let pane = mesh(world, lucent::scene::primitives::plane(1.4))?;
    for (y, color) in [
        (1.6, Vec3::new(0.9, 0.9, 0.3)),
        (0.8, Vec3::new(0.3, 0.9, 0.9)),
    ] {
        world.spawn((
            pane,
            Material {
                two_sided: true,
                ..Material::colored(color, Shading::Phong).blended(0.5)
            },
            Transform::from_translation(Vec3::new(0.0, y, 0.0)),
        ));
    }
    Ok(())
}

/// One measured setting of one scene (every frame draws its shadow maps).
#[derive(Clone, Debug)]
pub struct ShadowCell {
    /// The scene.
    pub scene: ShadowScene,
    /// The map setting.
    pub settings: ShadowSettings,
    /// GPU (or wall) time per frame, ms, and whether it is GPU time.
    pub frame_ms: f64,
    /// Whether `frame_ms` comes from GPU timestamps.
    pub gpu_timed: bool,
    /// The shadow passes' GPU time in the last timed frame, ms (0 without timestamps).
    pub shadow_ms: f64,
    /// Share of the pixels outside the band where the GPU shadows and the exact answer
    /// lights (by more than 8/255 darker).
    pub acne: f64,
    /// Share of the pixels outside the band where the GPU lights and the exact answer
    /// shadows (by more than 8/255 brighter).
    pub leaks: f64,
    /// Share of the pixels in the band.
    pub band: f64,
    /// Mean per-channel error against the exact answer over every pixel, 1/255.
    pub mean_error: f64,
    /// The contact case: the farthest (Chebyshev, pixels) floor pixel from the cube
    /// that the exact answer shadows and the GPU lights, within 4 pixels of it.
    pub contact_gap: Option<u32>,
}

/// Renders `scene` with `settings` on the GPU (`warmup` + `frames`, timed) and on the
/// reference, and compares them.
pub fn measure(
    renderer: &mut Renderer,
    scene: ShadowScene,
    settings: ShadowSettings,
    (warmup, frames): (u32, u32),
) -> Result<ShadowCell, RenderError> {
    let (w, h) = SIZE;
    let invalid = |reason: String| RenderError::InvalidComponent {
        entity: scene.name().to_owned(),
        reason,
    };
    let mut world = scene.world(settings).map_err(invalid)?;
    // Every frame draws its maps (a static scene would reuse them after the first).
    let timed = crate::scale::time_frames_with(
        renderer,
        &mut world,
        (w, h),
        (warmup, frames),
        |r, world| r.redraw_shadow_maps(world),
    )?;
    let shadow_ms = Renderer::stats(&world).gpu_us.map_or(0.0, |t| {
        t.0.iter()
            .filter(|(name, _)| name.starts_with("shadow"))
            .fold(0.0, |sum, (_, us)| sum + us / 1e3)
    });
    let reference = lucent::reference::render(&scene.world(settings).map_err(invalid)?, w, h)
        .map_err(|e| invalid(e.to_string()))?;
    let band = reference.shadow_band();
    let edges = reference.edge_mask();
    let (mut acne, mut leaks, mut error, mut off) = (0usize, 0usize, 0.0f64, 0usize);
    for (i, p) in timed.image.pixels().enumerate() {
        let e = reference.rgba.as_raw()[4 * i..4 * i + 3].to_vec();
        let diff: Vec<i32> = (0..3).map(|c| p.0[c] as i32 - e[c] as i32).collect();
        error += diff.iter().map(|d| d.abs() as f64).sum::<f64>() / 3.0;
        if band[i] || edges[i] {
            continue;
        }
        off += 1;
        let sum: i32 = diff.iter().sum();
        if diff.iter().any(|d| d.abs() > 8) {
            if sum < 0 {
                acne += 1;
            } else {
                leaks += 1;
            }
        }
    }
    let pixels = (w * h) as f64;
    let contact_gap = (scene == ShadowScene::Contact).then(|| gap(&reference, &timed.image));
    Ok(ShadowCell {
        scene,
        settings,
        frame_ms: timed.frame_ms,
        gpu_timed: timed.gpu_timed,
        shadow_ms,
        acne: acne as f64 / off.max(1) as f64,
        leaks: leaks as f64 / off.max(1) as f64,
        band: band.iter().filter(|b| **b).count() as f64 / pixels,
        mean_error: error / pixels,
        contact_gap,
    })
}

/// The farthest floor pixel (draw 1) within 4 pixels of the cube (draw 2) that the
/// exact answer shadows (red < 0.3) and the GPU lights (red > 128/255).
fn gap(reference: &lucent::reference::ReferenceImage, image: &image::RgbaImage) -> u32 {
    let (w, h) = (reference.width as i64, reference.height as i64);
    let mut farthest = 0;
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) as usize;
            let dark = reference.entity[i] == 1 && reference.linear[i][0] < 0.3;
            if !dark || image.get_pixel(x as u32, y as u32).0[0] <= 128 {
                continue;
            }
            let distance = (1..=4).find(|&r| {
                (-r..=r).any(|dy| {
                    (-r..=r).any(|dx| {
                        let (nx, ny) = (x + dx, y + dy);
                        nx >= 0
                            && ny >= 0
                            && nx < w
                            && ny < h
                            && reference.entity[(ny * w + nx) as usize] == 2
                    })
                })
            });
            if let Some(d) = distance {
                farthest = farthest.max(d as u32);
            }
        }
    }
    farthest
}

/// The filter's name in tables.
pub fn filter_name(filter: ShadowFilter) -> String {
    match filter {
        ShadowFilter::Hard => "hard".into(),
        ShadowFilter::Pcf(k) => format!("pcf{k}"),
    }
}

/// The table header of [`ShadowCell::row`].
pub const TABLE_HEADER: &str = "| scene | resolution | filter | cascades | frame ms | shadow ms | acne % | leaks % | band % | mean err (1/255) | contact gap px |\n|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|";

/// The CSV header of [`ShadowCell::csv`].
pub const CSV_HEADER: &str = "scene,resolution,filter,cascades,frame_ms,gpu_timed,shadow_ms,acne,leaks,band,mean_error_255,contact_gap_px";

impl ShadowCell {
    fn fields(&self) -> Vec<String> {
        vec![
            self.scene.name().to_owned(),
            self.settings.resolution.to_string(),
            filter_name(self.settings.filter),
            if self.scene.directional() {
                self.settings.cascades.to_string()
            } else {
                "–".into()
            },
            format!("{:.3}", self.frame_ms),
            format!("{:.3}", self.shadow_ms),
            format!("{:.3}", 100.0 * self.acne),
            format!("{:.3}", 100.0 * self.leaks),
            format!("{:.1}", 100.0 * self.band),
            format!("{:.3}", self.mean_error),
            self.contact_gap.map_or("–".into(), |g| g.to_string()),
        ]
    }

    /// One Markdown table row.
    pub fn row(&self) -> String {
        format!("| {} |", self.fields().join(" | "))
    }

    /// One CSV line (`gpu_timed` included).
    pub fn csv(&self) -> String {
        let mut f = self.fields();
        f.insert(5, self.gpu_timed.to_string());
        f.join(",")
    }
}

/// Error against frame time (log–log), one dot per cell, one colour per scene, written
/// as a PNG to `path`.
pub fn plot(cells: &[ShadowCell], path: &std::path::Path) -> Result<(), String> {
    use plotters::prelude::*;
    let scenes: Vec<ShadowScene> = {
        let mut s: Vec<ShadowScene> = cells.iter().map(|c| c.scene).collect();
        s.dedup();
        s
    };
    let gpu_timed = cells.iter().all(|c| c.gpu_timed);
    crate::accuracy::plot::panels_png(
        path,
        (900, 600),
        "lucent bench shadows: mean error against frame time",
        1,
        |_, panel| {
            let positive = |v: f64| v.max(1e-3);
            let mut chart = crate::accuracy::plot::time_error_chart(
                panel,
                "every scene and setting",
                cells
                    .iter()
                    .map(|c| (positive(c.frame_ms), positive(c.mean_error))),
                [0.8, 1.25, 0.7, 1.4],
                gpu_timed,
                "mean error, 1/255",
            )?;
            for (k, scene) in scenes.iter().enumerate() {
                let color = Palette99::pick(k);
                let points: Vec<(f64, f64)> = cells
                    .iter()
                    .filter(|c| c.scene == *scene)
                    .map(|c| (positive(c.frame_ms), positive(c.mean_error)))
                    .collect();
                let style = color.filled();
                chart
                    .draw_series(points.iter().map(|&p| Circle::new(p, 4, style)))?
                    .label(scene.name())
                    .legend(move |(x, y)| Circle::new((x + 8, y), 4, style));
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .label_font(("sans-serif", 13))
                .draw()?;
            Ok(())
        },
    )
}

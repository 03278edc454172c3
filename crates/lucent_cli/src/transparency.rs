//! `lucent bench transparency`: run time against error for the transparency modes.
//!
//! Every scene is drawn in every [`TransparencyMode`]; each cell's frame time is measured
//! as in `lucent bench accuracy` ([`crate::scale::time_frames`]) and its image compared
//! with the exact answer, the reference renderer's per-fragment depth-sorted composite
//! ([`lucent::reference::render_exact`]).

use crate::scale::{ScaleScene, Timed, time_frames};
use bevy_ecs::world::World;
use glam::{Quat, Vec3, Vec4};
use lucent::render::{RenderError, Renderer};
use lucent::scene::{
    Ambient, Camera, ClearColor, Material, Mesh, Meshes, Projection, SceneFile, Shading, Transform,
    TransparencyMode, primitives,
};

/// The transparency modes measured, in table order.
pub const MODES: [TransparencyMode; 6] = [
    TransparencyMode::SortedBackToFront,
    TransparencyMode::Unsorted,
    TransparencyMode::SortedTriangles,
    TransparencyMode::DepthPeeling { layers: 2 },
    TransparencyMode::DepthPeeling { layers: 6 },
    TransparencyMode::WeightedBlended,
];

/// The RON name of a mode (`DepthPeeling(layers: 4)` shortened to `DepthPeeling(4)`).
pub fn mode_name(mode: TransparencyMode) -> String {
    match mode {
        TransparencyMode::SortedBackToFront => "SortedBackToFront".into(),
        TransparencyMode::Unsorted => "Unsorted".into(),
        TransparencyMode::SortedTriangles => "SortedTriangles".into(),
        TransparencyMode::DepthPeeling { layers } => format!("DepthPeeling({layers})"),
        TransparencyMode::WeightedBlended => "WeightedBlended".into(),
    }
}

/// The scenes of the benchmark.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TransparencyScene {
    /// Twelve overlapping, non-intersecting quads at distinct depths, spawned front to
    /// back (so submission order is wrong).
    Panes,
    /// Intersecting planes: an X of two quads and a star of four through the origin.
    Crossed,
    /// A two-sided wavy sheet (concave; no two triangles intersect) seen nearly along
    /// its folds.
    Concave,
    /// `examples/glass.ron`: a two-sided glass sphere and a tinted cube.
    Glass,
    /// A field of blended cubes (the scale benchmark's grid, every cube blended, seen
    /// from the far side of its orbit).
    Field,
}

impl TransparencyScene {
    /// Every scene.
    pub const ALL: [TransparencyScene; 5] = [
        TransparencyScene::Panes,
        TransparencyScene::Crossed,
        TransparencyScene::Concave,
        TransparencyScene::Glass,
        TransparencyScene::Field,
    ];

    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            TransparencyScene::Panes => "panes",
            TransparencyScene::Crossed => "crossed",
            TransparencyScene::Concave => "concave",
            TransparencyScene::Glass => "glass",
            TransparencyScene::Field => "field",
        }
    }

    /// The scene's world in `mode`; `field` entities for [`TransparencyScene::Field`].
    pub fn world(self, mode: TransparencyMode, field: u32) -> Result<World, String> {
        let mut world = match self {
            TransparencyScene::Panes => panes(),
            TransparencyScene::Crossed => crossed(),
            TransparencyScene::Concave => concave(),
            TransparencyScene::Glass => {
                let text = include_str!("glass.ron");
                let scene =
                    SceneFile::parse(text, "examples/glass.ron").map_err(|e| e.to_string())?;
                let mut world = World::new();
                scene.spawn(&mut world);
                world
            }
            TransparencyScene::Field => {
                // The camera half an orbit round, where spawn order is not back to front.
                let scene = ScaleScene::new(field, 1.0);
                let mut world = scene.world();
                scene.set_frame(&mut world, 360);
                world
            }
        };
        for mut camera in world.query::<&mut Camera>().iter_mut(&mut world) {
            camera.transparency = mode;
        }
        Ok(world)
    }
}

/// An unlit-looking blended material: ambient 1 under `Ambient(1)`, no diffuse.
fn glassy(color: Vec3, alpha: f32, two_sided: bool) -> Material {
    Material {
        ambient: color,
        diffuse: Vec3::ZERO,
        two_sided,
        ..Material::default()
    }
    .blended(alpha)
}

fn base_world(camera: Camera) -> World {
    let mut world = World::new();
    world.insert_resource(Meshes::default());
    world.insert_resource(Ambient(Vec3::ONE));
    world.insert_resource(ClearColor(Vec4::new(0.05, 0.05, 0.1, 1.0)));
    world.spawn(camera);
    world
}

fn ortho(height: f32, position: Vec3) -> Camera {
    Camera {
        projection: Projection::Orthographic {
            height,
            near: 0.1,
            far: 50.0,
        },
        position,
        ..Camera::default()
    }
}

fn color(i: u32) -> Vec3 {
    let h = i.wrapping_mul(2_654_435_761);
    Vec3::new(
        (h & 0xff) as f32 / 255.0,
        ((h >> 8) & 0xff) as f32 / 255.0,
        ((h >> 16) & 0xff) as f32 / 255.0,
    )
}

fn panes() -> World {
    let mut world = base_world(ortho(4.0, Vec3::new(0.0, 0.0, 10.0)));
    let quad = world
        .resource_mut::<Meshes>()
        .add(primitives::quad(1.6, 1.6).expect("a valid quad"));
    for i in 0..12u32 {
        let angle = i as f32 * 0.52;
        // Front to back in spawn order: z falls with i.
        let at = Vec3::new(0.6 * angle.cos(), 0.6 * angle.sin(), 2.0 - 0.3 * i as f32);
        world.spawn((
            quad,
            glassy(color(i), 0.45, false),
            Transform::from_translation(at),
        ));
    }
    world
}

fn crossed() -> World {
    let mut world = base_world(ortho(3.0, Vec3::new(0.0, 0.8, 6.0)));
    let quad = world
        .resource_mut::<Meshes>()
        .add(primitives::quad(1.2, 1.2).expect("a valid quad"));
    let x = Vec3::new(-0.8, 0.0, 0.0);
    for (i, degrees) in [30.0f32, -30.0].into_iter().enumerate() {
        world.spawn((
            quad,
            glassy(color(i as u32 + 20), 0.5, true),
            Transform::from_translation(x)
                .with_rotation(Quat::from_rotation_y(degrees.to_radians())),
        ));
    }
    for i in 0..4u32 {
        world.spawn((
            quad,
            glassy(color(i + 40), 0.5, true),
            Transform::from_translation(-x)
                .with_rotation(Quat::from_rotation_y((45.0 * i as f32).to_radians())),
        ));
    }
    world
}

fn concave() -> World {
    // Seen nearly along its folds, so they overlap on screen.
    let mut world = base_world(Camera {
        position: Vec3::new(3.2, 0.6, 1.0),
        ..Camera::default()
    });
    // A 2 × 2 sheet of 24 × 24 cells, z = 0.35 sin(3x): folds that overlap on screen.
    let n = 24u32;
    let mut positions = Vec::new();
    let mut colors = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            let (u, v) = (i as f32 / n as f32, j as f32 / n as f32);
            let x = 2.0 * u - 1.0;
            positions.push(Vec3::new(x, 2.0 * v - 1.0, 0.35 * (3.0 * x).sin()));
            colors.push(Vec3::new(u, 0.4, 1.0 - u));
        }
    }
    let mut indices = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let a = j * (n + 1) + i;
            indices.extend([a, a + 1, a + n + 2, a, a + n + 2, a + n + 1]);
        }
    }
    let sheet = Mesh::with_computed_normals("wavy sheet", positions, indices)
        .and_then(|m| m.with_colors(colors))
        .expect("a valid sheet");
    let sheet = world.resource_mut::<Meshes>().add(sheet);
    world.spawn((
        sheet,
        Material {
            ambient: Vec3::ONE,
            diffuse: Vec3::ZERO,
            two_sided: true,
            shading: Shading::Gouraud,
            ..Material::default()
        }
        .blended(0.5),
        Transform::IDENTITY,
    ));
    world
}

/// One measured cell.
pub struct TransparencyCell {
    /// The scene.
    pub scene: TransparencyScene,
    /// The mode.
    pub mode: TransparencyMode,
    /// Image side, pixels.
    pub size: u32,
    /// The timing and the image.
    pub timed: Timed,
    /// Mean over pixels of the largest channel difference from the exact answer, 1/255.
    pub mean_error: f64,
    /// Largest channel difference from the exact answer, 1/255.
    pub max_error: u8,
    /// Share of pixels within 2/255 of the exact answer.
    pub within_2: f64,
    /// Depth peeling: whether the last frame dropped fragments behind its last layer
    /// (`FrameStats::peel_overflow`); `None` for the other modes.
    pub peel_overflow: Option<bool>,
}

/// Renders `scene` in `mode` at `size²` (`warmup` + `frames` frames) and compares the
/// last image with `exact`.
pub fn measure(
    renderer: &mut Renderer,
    scene: TransparencyScene,
    mode: TransparencyMode,
    field: u32,
    size: u32,
    (warmup, frames): (u32, u32),
    exact: &image::RgbaImage,
) -> Result<TransparencyCell, RenderError> {
    let mut world = scene
        .world(mode, field)
        .map_err(|reason| RenderError::InvalidComponent {
            entity: scene.name().into(),
            reason,
        })?;
    let timed = time_frames(renderer, &mut world, size, size, warmup, frames)?;
    let peel_overflow = Renderer::stats(&world).peel_overflow;
    let diffs = crate::diff::pixel_differences(exact, &timed.image);
    let n = diffs.len().max(1) as f64;
    Ok(TransparencyCell {
        scene,
        mode,
        size,
        mean_error: diffs.iter().map(|&d| d as f64).sum::<f64>() / n,
        max_error: diffs.iter().copied().max().unwrap_or(0),
        within_2: diffs.iter().filter(|&&d| d <= 2).count() as f64 / n,
        peel_overflow,
        timed,
    })
}

/// The table header of [`TransparencyCell::row`].
pub const TABLE_HEADER: &str = "| scene | mode | size | triangles | frame ms | timed by | CPU µs | mean err (1/255) | max err (1/255) | layers dropped | within 2/255 |\n|---|---|---:|---:|---:|---|---:|---:|---:|---|---:|";

/// The CSV header of [`TransparencyCell::csv`].
pub const CSV_HEADER: &str = "scene,mode,size,triangles,frame_ms,timed_by,wall_ms,cpu_us,mean_error_255,max_error_255,peel_overflow,within_2";

impl TransparencyCell {
    /// `yes`/`no` for depth peeling (whether layers were dropped), `-` otherwise.
    fn dropped(&self) -> &'static str {
        match self.peel_overflow {
            Some(true) => "yes",
            Some(false) => "no",
            None => "-",
        }
    }

    fn timed_by(&self) -> &'static str {
        if self.timed.gpu_timed { "gpu" } else { "wall" }
    }

    /// One Markdown table row.
    pub fn row(&self) -> String {
        format!(
            "| {} | {} | {}² | {} | {:.4} | {} | {:.0} | {:.3} | {} | {} | {:.2} % |",
            self.scene.name(),
            mode_name(self.mode),
            self.size,
            self.timed.triangles,
            self.timed.frame_ms,
            self.timed_by(),
            self.timed.cpu_us,
            self.mean_error,
            self.max_error,
            self.dropped(),
            100.0 * self.within_2
        )
    }

    /// One CSV line.
    pub fn csv(&self) -> String {
        format!(
            "{},{},{},{},{:.4},{},{:.4},{:.0},{:.4},{},{},{:.6}",
            self.scene.name(),
            mode_name(self.mode),
            self.size,
            self.timed.triangles,
            self.timed.frame_ms,
            self.timed_by(),
            self.timed.wall_ms,
            self.timed.cpu_us,
            self.mean_error,
            self.max_error,
            self.dropped(),
            self.within_2
        )
    }
}

/// Draws error against frame time, one panel per scene and one labelled point per mode
/// (both axes logarithmic; errors below 0.01/255 are drawn at 0.01), into the PNG at
/// `path` (written whole or not at all).
pub fn plot(cells: &[TransparencyCell], title: &str, path: &std::path::Path) -> Result<(), String> {
    use crate::accuracy::plot::{panels_png, time_error_chart};
    use plotters::prelude::*;
    let palette = [
        RGBColor(200, 30, 30),
        RGBColor(120, 120, 120),
        RGBColor(30, 90, 200),
        RGBColor(0, 150, 60),
        RGBColor(0, 110, 40),
        RGBColor(170, 60, 190),
    ];
    let scenes = TransparencyScene::ALL;
    panels_png(path, (1800, 520), title, scenes.len(), |k, panel| {
        let scene = scenes[k];
        let mine: Vec<&TransparencyCell> = cells.iter().filter(|c| c.scene == scene).collect();
        if mine.is_empty() {
            return Ok(());
        }
        let point = |c: &TransparencyCell| (c.timed.frame_ms.max(1e-3), c.mean_error.max(1e-2));
        let mut chart = time_error_chart(
            panel,
            scene.name(),
            mine.iter().map(|c| point(c)),
            [0.8, 1.6, 0.5, 2.0],
            mine[0].timed.gpu_timed,
            "mean error vs exact, 1/255",
        )?;
        for c in &mine {
            let k = MODES.iter().position(|&m| m == c.mode).unwrap_or(0);
            let color = palette[k % palette.len()];
            // The point, its label beside it (offset in pixels).
            chart.draw_series(std::iter::once(
                EmptyElement::at(point(c))
                    + Circle::new((0, 0), 5, color.filled())
                    + Text::new(
                        mode_name(c.mode),
                        (8, -7),
                        ("sans-serif", 12).into_font().color(&color),
                    ),
            ))?;
        }
        Ok(())
    })
}

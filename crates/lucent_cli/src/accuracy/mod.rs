//! `lucent bench accuracy`: run time against error for the three shading models.
//!
//! Three scenes have an exact answer per pixel, computed here without any renderer: the
//! lighting equation of SPEC §2 (evaluated in `f64` by `lucent::reference::lighting`)
//! at the exact surface point and normal that the pixel centre's ray hits.
//!
//! - [`ExactScene::Sphere`]: the unit sphere, orthographic camera, a directional and a
//!   point light. Hit `P = (x, y, √(1 − x² − y²))`, normal `P`.
//! - [`ExactScene::Ellipsoid`]: the unit sphere scaled `(1.5, 1, 0.6)` and rotated, under
//!   a point light. The ray is solved in the sphere's own space; the normal is the
//!   implicit surface's gradient, `(M⁻¹)ᵀ P'`.
//! - [`ExactScene::SpotPlane`]: a 20 × 20 plane seen in perspective under a spot light;
//!   the ray through the pixel centre meets `y = 0`, normal `+Y`.
//!
//! A tessellation `t` is a sphere of `t` sectors and `t / 2` stacks, or a plane grid of
//! `t × t` cells. Error is measured over covered pixels only, the same pixels for every
//! cell of a scene and image size: for the sphere and ellipsoid, rays passing the centre
//! (in the sphere's own space) within `0.95 · cos(max(2π / t₀, π / (t₀/2)))` for the
//! coarsest tessellation `t₀` of the sweep — inside every swept mesh's silhouette, so
//! the error is shading, not coverage —; for the plane, `|x|, |z| ≤ 9.5`.

use bevy_ecs::world::World;
use glam::{DMat4, DVec3, DVec4, Vec3, Vec4};
use image::RgbaImage;
use lucent::reference::extract::{Snapshot, extract};
use lucent::reference::lighting::shade;
use lucent::render::{RenderError, Renderer};
use lucent::scene::{
    Ambient, Attenuation, Camera, ClearColor, DirectionalLight, Material, Meshes, PointLight,
    Projection, Shading, SpotLight, Transform, primitives,
};

pub(crate) mod plot;
pub use plot::plot;

/// A scene with an exact colour per pixel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExactScene {
    /// Unit sphere, orthographic, directional and point light.
    Sphere,
    /// Scaled and rotated sphere, orthographic, point light.
    Ellipsoid,
    /// Large plane in perspective under a spot light.
    SpotPlane,
}

/// Height of the orthographic view of the sphere and ellipsoid, world units.
const ORTHO_HEIGHT: f32 = 3.4;
/// Covered pixels: inside this share of the silhouette radius.
const R_MAX: f64 = 0.95;
/// Covered pixels of the plane: `|x|, |z|` up to this (the plane reaches 10).
const PLANE_COVERED: f64 = 9.5;

impl ExactScene {
    /// All scenes, in table order.
    pub const ALL: [ExactScene; 3] = [
        ExactScene::Sphere,
        ExactScene::Ellipsoid,
        ExactScene::SpotPlane,
    ];

    /// The name in tables and file names.
    pub fn name(self) -> &'static str {
        match self {
            ExactScene::Sphere => "sphere",
            ExactScene::Ellipsoid => "ellipsoid",
            ExactScene::SpotPlane => "spot-plane",
        }
    }

    fn transform(self) -> Transform {
        match self {
            ExactScene::Ellipsoid => Transform::IDENTITY
                .with_rotation(Transform::from_euler_degrees(Vec3::new(30.0, 40.0, 0.0)))
                .with_scale(Vec3::new(1.5, 1.0, 0.6)),
            _ => Transform::IDENTITY,
        }
    }

    /// The scene at tessellation `t`, every material shaded with `shading`.
    pub fn world(self, t: u32, shading: Shading) -> Result<World, lucent::scene::MeshError> {
        let mut world = World::new();
        world.insert_resource(ClearColor(Vec4::new(0.0, 0.0, 0.0, 1.0)));
        let mut meshes = Meshes::default();
        let orthographic = Camera {
            projection: Projection::Orthographic {
                height: ORTHO_HEIGHT,
                near: 0.1,
                far: 20.0,
            },
            position: Vec3::new(0.0, 0.0, 5.0),
            ..Camera::default()
        };
        let (mesh, material, camera) = match self {
            ExactScene::Sphere | ExactScene::Ellipsoid => (
                primitives::sphere(1.0, t.max(3), (t / 2).max(2))?,
                Material::colored(Vec3::new(0.8, 0.5, 0.3), shading)
                    .with_specular(Vec3::splat(0.5), 20.0),
                orthographic,
            ),
            ExactScene::SpotPlane => (
                primitives::grid(20.0, t.max(1))?,
                Material::colored(Vec3::splat(0.8), shading).with_specular(Vec3::splat(0.3), 10.0),
                Camera {
                    projection: Projection::Perspective {
                        fov_y_degrees: 45.0,
                        near: 0.1,
                        far: 100.0,
                    },
                    position: Vec3::new(0.0, 5.0, 9.0),
                    ..Camera::default()
                },
            ),
        };
        let handle = meshes.add(mesh);
        world.insert_resource(meshes);
        world.spawn((handle, self.transform(), material));
        world.spawn(camera);
        match self {
            ExactScene::Sphere => {
                world.insert_resource(Ambient(Vec3::splat(0.1)));
                world.spawn(DirectionalLight {
                    shadows: None,
                    direction: Vec3::new(-1.0, -1.0, -2.0),
                    intensity: Vec3::splat(0.7),
                });
                world.spawn(PointLight::new(Vec3::new(2.0, 2.0, 3.0), Vec3::splat(0.5)));
            }
            ExactScene::Ellipsoid => {
                world.insert_resource(Ambient(Vec3::splat(0.1)));
                world.spawn(PointLight::new(Vec3::new(2.0, 1.5, 3.0), Vec3::ONE));
            }
            ExactScene::SpotPlane => {
                world.insert_resource(Ambient(Vec3::splat(0.05)));
                world.spawn(SpotLight {
                    shadows: None,
                    position: Vec3::new(1.0, 4.0, 0.0),
                    direction: Vec3::new(-0.2, -1.0, 0.1),
                    cutoff_degrees: 60.0,
                    exponent: 12.0,
                    intensity: Vec3::splat(1.5),
                    attenuation: Attenuation {
                        constant: 1.0,
                        linear: 0.0,
                        quadratic: 0.02,
                        range: None,
                    },
                    inner_cutoff_degrees: None,
                });
            }
        }
        Ok(world)
    }

    /// The exact surface point and normal seen through the centre of pixel `(px, py)`
    /// of a `size × size` image, or `None` outside the covered area.
    fn hit(
        self,
        snapshot: &Snapshot,
        t: u32,
        px: u32,
        py: u32,
        size: u32,
    ) -> Option<(DVec3, DVec3)> {
        let ndc_x = (px as f64 + 0.5) / size as f64 * 2.0 - 1.0;
        let ndc_y = 1.0 - (py as f64 + 0.5) / size as f64 * 2.0;
        let inverse = snapshot.view.view_projection.inverse();
        let unproject = |z: f64| {
            let p: DVec4 = inverse * DVec4::new(ndc_x, ndc_y, z, 1.0);
            p.truncate() / p.w
        };
        // Reversed-Z: depth 1 is the near plane, 0 the far one.
        let (near, far) = (unproject(1.0), unproject(0.0));
        let direction = far - near;
        match self {
            ExactScene::Sphere | ExactScene::Ellipsoid => {
                let model: DMat4 = self.transform().matrix().as_dmat4();
                let to_object = model.inverse();
                let o = to_object.transform_point3(near);
                let d = to_object.transform_vector3(direction);
                // |o + t d|² = 1; the closest approach to the centre decides coverage.
                let (a, b, c) = (d.dot(d), 2.0 * o.dot(d), o.dot(o) - 1.0);
                let closest2 = c + 1.0 - b * b / (4.0 * a);
                // Inside the inscribed mesh's silhouette: its vertices are 2π/t apart
                // in longitude and π/stacks in latitude.
                let stacks = (t / 2).max(2) as f64;
                let step = (2.0 * std::f64::consts::PI / t.max(3) as f64)
                    .max(std::f64::consts::PI / stacks);
                let radius = R_MAX * step.cos().max(0.0);
                if closest2 > radius * radius {
                    return None;
                }
                let t = (-b - (b * b - 4.0 * a * c).sqrt()) / (2.0 * a);
                let on_sphere = o + t * d;
                let point = model.transform_point3(on_sphere);
                let normal_matrix = glam::DMat3::from_mat4(model).inverse().transpose();
                Some((point, normal_matrix * on_sphere))
            }
            ExactScene::SpotPlane => {
                if direction.y.abs() < 1e-12 {
                    return None;
                }
                let t = -near.y / direction.y;
                let point = near + t * direction;
                (t > 0.0 && point.x.abs() <= PLANE_COVERED && point.z.abs() <= PLANE_COVERED)
                    .then_some((point, DVec3::Y))
            }
        }
    }

    /// The exact, unclamped colour of every covered pixel of a `size × size` image of
    /// the scene, with "covered" as for tessellation `t` (the answer itself does not
    /// depend on it). The sweep takes the coarsest `t` of each curve, so every cell of
    /// a scene and size is measured over the same pixels.
    pub fn exact(self, world: &World, t: u32, size: u32) -> Result<Vec<Option<DVec3>>, String> {
        let snapshot = extract(world, 1.0).map_err(|e| e.to_string())?;
        let material = &snapshot
            .draws
            .first()
            .ok_or("the scene has no entity")?
            .material;
        let mut out = Vec::with_capacity((size * size) as usize);
        for py in 0..size {
            for px in 0..size {
                out.push(self.hit(&snapshot, t, px, py, size).map(|(p, n)| {
                    shade(
                        p,
                        n,
                        material,
                        snapshot.ambient,
                        &snapshot.lights,
                        &snapshot.view,
                    )
                }));
            }
        }
        Ok(out)
    }
}

/// Error of an 8-bit image against the exact colours, over covered pixels.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ExactError {
    /// Covered pixels.
    pub covered: usize,
    /// Mean over covered pixels of the largest channel error, in 1/255 units.
    pub mean: f64,
    /// Largest channel error of any covered pixel, in 1/255 units.
    pub max: f64,
    /// PSNR over the covered pixels' RGB, dB (infinite when exact).
    pub psnr: f64,
    /// FLIP error of the image against the exact image, averaged over the covered
    /// pixels (FLIP looks at neighbourhoods; uncovered pixels are copied from the image,
    /// so they add no error of their own).
    pub flip_mean: f32,
}

/// Measures `image` against `exact` (from [`ExactScene::exact`], same size).
pub fn exact_error(image: &RgbaImage, exact: &[Option<DVec3>]) -> ExactError {
    let mut expected = image.clone();
    let (mut sum, mut max, mut squares, mut covered) = (0.0, 0.0f64, 0.0, 0usize);
    for ((pixel, want), expected_pixel) in image.pixels().zip(exact).zip(expected.pixels_mut()) {
        let Some(want) = want else { continue };
        covered += 1;
        let target = want.to_array().map(|c| 255.0 * c.clamp(0.0, 1.0));
        let mut worst = 0.0f64;
        for (c, &want) in target.iter().enumerate() {
            let e = pixel.0[c] as f64 - want;
            worst = worst.max(e.abs());
            squares += e * e;
            expected_pixel.0[c] = want.round() as u8;
        }
        sum += worst;
        max = max.max(worst);
    }
    let mse = squares / (3 * covered.max(1)) as f64;
    let flip = crate::diff::flip_map(&expected, image);
    let flip_covered: f32 = flip
        .iter()
        .zip(exact)
        .filter(|(_, want)| want.is_some())
        .map(|(e, _)| e)
        .sum();
    if covered == 0 {
        // Nothing to measure: never counts as meeting a target.
        return ExactError {
            covered,
            mean: f64::NAN,
            max: f64::NAN,
            psnr: f64::NAN,
            flip_mean: f32::NAN,
        };
    }
    ExactError {
        covered,
        mean: sum / covered as f64,
        max,
        psnr: if mse == 0.0 {
            f64::INFINITY
        } else {
            10.0 * (255.0 * 255.0 / mse).log10()
        },
        flip_mean: flip_covered / covered as f32,
    }
}

/// One cell of the sweep.
#[derive(Clone, Debug)]
pub struct AccuracyCell {
    /// The scene.
    pub scene: ExactScene,
    /// The shading model.
    pub shading: Shading,
    /// Sphere sectors or grid cells per side.
    pub tessellation: u32,
    /// Image side, pixels (square images).
    pub size: u32,
    /// Triangles drawn per frame (from the frame statistics).
    pub triangles: usize,
    /// Median frame time, ms: GPU time from timestamp queries where the adapter has
    /// them ([`AccuracyCell::gpu_timed`]), else wall time of submit-and-wait.
    pub frame_ms: f64,
    /// Whether `frame_ms` comes from GPU timestamps.
    pub gpu_timed: bool,
    /// Median wall time of `render_frame` with one frame in flight (submit and wait), ms.
    pub wall_ms: f64,
    /// Median of Lucent's CPU time per frame (render systems except `submit`), µs.
    pub cpu_us: f64,
    /// Error against the exact answer.
    pub error: ExactError,
}

/// One configuration of the sweep.
#[derive(Clone, Copy, Debug)]
pub struct CellSpec {
    /// The scene.
    pub scene: ExactScene,
    /// The shading model of its material.
    pub shading: Shading,
    /// Sphere sectors or grid cells per side.
    pub tessellation: u32,
    /// Image side, pixels.
    pub size: u32,
}

/// Renders `spec`: `warmup` frames, then `frames` timed ones, then the image is read
/// back and measured against `exact` (from [`ExactScene::exact`]).
pub fn measure_cell(
    renderer: &mut Renderer,
    spec: CellSpec,
    warmup: u32,
    frames: u32,
    exact: &[Option<DVec3>],
) -> Result<AccuracyCell, RenderError> {
    let CellSpec {
        scene,
        shading,
        tessellation: t,
        size,
    } = spec;
    let mut world = scene
        .world(t, shading)
        .map_err(|e| RenderError::InvalidComponent {
            entity: scene.name().into(),
            reason: e.to_string(),
        })?;
    let timed = crate::scale::time_frames(renderer, &mut world, size, size, warmup, frames)?;
    Ok(AccuracyCell {
        scene,
        shading,
        tessellation: t,
        size,
        triangles: timed.triangles as usize,
        frame_ms: timed.frame_ms,
        gpu_timed: timed.gpu_timed,
        wall_ms: timed.wall_ms,
        cpu_us: timed.cpu_us,
        error: exact_error(&timed.image, exact),
    })
}

/// The table header of [`AccuracyCell::row`].
pub const TABLE_HEADER: &str = "| scene | shading | tessellation | size | triangles | frame ms | timed by | CPU µs | mean err (1/255) | max err (1/255) | PSNR dB | FLIP mean |\n|---|---|---:|---:|---:|---:|---|---:|---:|---:|---:|---:|";

/// The CSV header of [`AccuracyCell::csv`].
pub const CSV_HEADER: &str = "scene,shading,tessellation,size,triangles,frame_ms,timed_by,wall_ms,cpu_us,covered_pixels,mean_error_255,max_error_255,psnr_db,flip_mean";

impl AccuracyCell {
    fn timed_by(&self) -> &'static str {
        if self.gpu_timed { "gpu" } else { "wall" }
    }

    /// The values of one row, formatted for a table (`csv = false`) or a CSV line.
    fn fields(&self, csv: bool) -> Vec<String> {
        let size = if csv {
            self.size.to_string()
        } else {
            format!("{}²", self.size)
        };
        let mut fields = vec![
            self.scene.name().to_owned(),
            self.shading.name().to_owned(),
            self.tessellation.to_string(),
            size,
            self.triangles.to_string(),
            format!("{:.4}", self.frame_ms),
            self.timed_by().to_owned(),
        ];
        if csv {
            fields.push(format!("{:.4}", self.wall_ms));
        }
        fields.push(format!("{:.0}", self.cpu_us));
        if csv {
            fields.push(self.error.covered.to_string());
        }
        fields.extend([
            format!("{:.3}", self.error.mean),
            format!("{:.2}", self.error.max),
            format!("{:.1}", self.error.psnr),
            format!("{:.4}", self.error.flip_mean),
        ]);
        fields
    }

    /// One Markdown table row.
    pub fn row(&self) -> String {
        format!("| {} |", self.fields(false).join(" | "))
    }

    /// One CSV line.
    pub fn csv(&self) -> String {
        self.fields(true).join(",")
    }
}

/// For each scene and image size, the cheapest cell (least frame time) whose mean
/// error is at most `target` (1/255 units), as a sentence; or why there is none.
pub fn conclusions(cells: &[AccuracyCell], targets: &[f64]) -> Vec<String> {
    let mut out = Vec::new();
    let mut keys: Vec<(ExactScene, u32)> = Vec::new();
    for key in cells.iter().map(|c| (c.scene, c.size)) {
        if !keys.contains(&key) {
            keys.push(key);
        }
    }
    for (scene, size) in keys {
        for &target in targets {
            let best = cells
                .iter()
                .filter(|c| c.scene == scene && c.size == size && c.error.mean <= target)
                .min_by(|a, b| a.frame_ms.total_cmp(&b.frame_ms));
            out.push(match best {
                Some(c) => format!(
                    "{} at {size}²: the cheapest configuration with mean error ≤ {target}/255 is {} shading at tessellation {} ({:.3} ms {}, mean {:.3}/255, max {:.2}/255).",
                    scene.name(),
                    c.shading.name(),
                    c.tessellation,
                    c.frame_ms,
                    if c.gpu_timed { "GPU" } else { "wall" },
                    c.error.mean,
                    c.error.max,
                ),
                None => format!(
                    "{} at {size}²: no configuration in the sweep reaches mean error ≤ {target}/255.",
                    scene.name()
                ),
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_answers_hit_the_surfaces() {
        // The sphere's centre pixel sees the pole facing the camera; the plane's
        // covered pixels lie on y = 0 inside the covered square.
        let world = ExactScene::Sphere.world(16, Shading::Phong).unwrap();
        let snapshot = extract(&world, 1.0).unwrap();
        let (p, n) = ExactScene::Sphere.hit(&snapshot, 256, 32, 32, 65).unwrap();
        assert!((p - DVec3::Z).length() < 1e-9 && (n - DVec3::Z).length() < 1e-9);
        assert!(ExactScene::Sphere.hit(&snapshot, 256, 0, 0, 65).is_none());
        let world = ExactScene::Ellipsoid.world(16, Shading::Phong).unwrap();
        let snapshot = extract(&world, 1.0).unwrap();
        let model = ExactScene::Ellipsoid.transform().matrix().as_dmat4();
        for (px, py) in [(32, 32), (25, 40), (40, 28)] {
            let (p, n) = ExactScene::Ellipsoid
                .hit(&snapshot, 256, px, py, 65)
                .unwrap();
            // On the surface: back in the sphere's space it has length 1, and the
            // normal is perpendicular to the surface's tangents there.
            let q = model.inverse().transform_point3(p);
            assert!((q.length() - 1.0).abs() < 1e-9, "{q}");
            let tangent = model.transform_vector3(q.any_orthonormal_vector());
            assert!(n.normalize().dot(tangent.normalize()).abs() < 1e-9);
        }
        let world = ExactScene::SpotPlane.world(4, Shading::Phong).unwrap();
        let snapshot = extract(&world, 1.0).unwrap();
        let (p, n) = ExactScene::SpotPlane.hit(&snapshot, 4, 32, 40, 65).unwrap();
        assert!(p.y.abs() < 1e-9 && n == DVec3::Y);
    }

    #[test]
    fn error_is_zero_for_the_exact_image_and_counts_channel_steps() {
        let exact = vec![Some(DVec3::new(0.5, 0.25, 1.5)), None];
        let mut image = RgbaImage::new(2, 1);
        image.get_pixel_mut(0, 0).0 = [128, 64, 255, 255];
        image.get_pixel_mut(1, 0).0 = [9, 9, 9, 255];
        let e = exact_error(&image, &exact);
        assert_eq!(e.covered, 1);
        // |128 − 127.5| = 0.5, |64 − 63.75| = 0.25, |255 − 255| = 0.
        assert!((e.max - 0.5).abs() < 1e-12 && (e.mean - 0.5).abs() < 1e-12);
        image.get_pixel_mut(0, 0).0 = [131, 64, 255, 255];
        assert!((exact_error(&image, &exact).max - 3.5).abs() < 1e-12);
    }
}

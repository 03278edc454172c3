//! Numerical stress: degenerate geometry, extreme materials, lights and cameras, and
//! the transparent order under jitter. Every case either renders like the reference
//! (SPEC §5; the reference guards every NaN source, so a NaN on the GPU shows as a
//! mismatch) or is a clear error (GPU, every backend).

use crate::support::accuracy::{check_against_reference_with, check_all_shadings};
use crate::support::{backends, gpu, world};
use bevy_ecs::prelude::*;
use lucent_render::{RenderError, Renderer};
use lucent_scene::{Mesh, MeshError, SceneError, SceneFile};

const W: u32 = 96;
const H: u32 = 72;

fn parse(text: &str) -> SceneFile {
    SceneFile::parse(text, "stress scene").unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn degenerate_triangles_and_normals_render_like_the_reference() {
    // A quad of two good triangles, a zero-area triangle (two equal corners), a
    // collinear one, a duplicated vertex, a zero-length normal and a long non-unit one.
    let scene = r#"Scene(ambient: (0.2, 0.2, 0.2),
        camera: (position: (0.0, 0.0, 4.0)),
        lights: [Point(position: (1.0, 2.0, 3.0), intensity: (1.0, 1.0, 1.0))],
        entities: [(mesh: Triangles(
            positions: [(-1.0, -1.0, 0.0), (1.0, -1.0, 0.0), (1.0, 1.0, 0.0), (-1.0, 1.0, 0.0),
                        (0.5, 0.5, 0.0), (0.5, 0.5, 0.0), (-0.5, -0.5, 0.0), (0.0, 0.0, 0.0), (0.5, 0.5, 0.0),
                        (-1.0, -1.0, 0.0)],
            normals: [(0.0, 0.0, 1.0), (0.0, 0.0, 0.0), (0.0, 0.0, 7.0), (0.3, 0.0, 1.0),
                      (0.0, 0.0, 1.0), (0.0, 0.0, 1.0), (0.0, 0.0, 1.0), (0.0, 0.0, 1.0), (0.0, 0.0, 1.0),
                      (0.0, 0.0, 1.0)],
            indices: [0, 1, 2, 9, 2, 3, 4, 5, 1, 6, 7, 8]),
            material: (diffuse: (0.8, 0.6, 0.4), specular: (0.5, 0.5, 0.5), shininess: 16.0, two_sided: true))])"#;
    check_all_shadings("degenerate-geometry", &parse(scene), W, H);
}

#[test]
fn a_mesh_without_triangles_is_a_clear_error() {
    assert!(matches!(
        Mesh::new("empty", vec![], vec![], vec![]),
        Err(MeshError::Empty { .. })
    ));
    let text = r#"Scene(entities: [(name: "nothing", mesh: Triangles(positions: []))])"#;
    match SceneFile::parse(text, "empty.ron") {
        Err(error @ SceneError::Mesh { .. }) => {
            let message = error.to_string();
            assert!(
                message.contains("nothing") && message.contains("no triangles"),
                "{message}"
            )
        }
        other => panic!("expected a mesh error, got {other:?}"),
    }
}

#[test]
fn a_million_triangles_in_one_mesh() {
    // 1000 sectors × 501 stacks: 2·1000·501 − 2·1000 = 1 000 000 triangles.
    let scene = r#"Scene(ambient: (0.1, 0.1, 0.1),
        camera: (position: (0.0, 0.0, 3.0)),
        lights: [Directional(direction: (-1.0, -1.0, -1.0), intensity: (1.0, 1.0, 1.0))],
        entities: [(mesh: Sphere(radius: 1.0, sectors: 1000, stacks: 501),
            material: (diffuse: (0.7, 0.7, 0.7), specular: (0.4, 0.4, 0.4), shininess: 30.0))])"#;
    // SPEC §5 on every backend (the harness panics otherwise). The triangles are smaller
    // than a pixel at any size this test can afford, so most pixel centres lie within
    // 1/64 px of some edge (56 % at 64²): the edge cap is lifted for this scene.
    check_against_reference_with("million-triangles", || world(scene), 64, 64, 0.7);
    for backend in backends() {
        let mut w = world(scene);
        let mut renderer = crate::support::strict(gpu(backend));
        renderer.render(&mut w, 16, 16).unwrap();
        assert_eq!(Renderer::stats(&w).triangles, 1_000_000);
    }
}

#[test]
fn extreme_shininess_and_intensity() {
    for (case, material, intensity) in [
        (
            "shininess-0",
            "specular: (0.5, 0.5, 0.5), shininess: 0.0",
            0.8,
        ),
        (
            "shininess-1e-3",
            "specular: (0.5, 0.5, 0.5), shininess: 0.001",
            0.8,
        ),
        (
            "shininess-1e4",
            "specular: (1.0, 1.0, 1.0), shininess: 10000.0",
            0.8,
        ),
        (
            "intensity-0",
            "specular: (0.5, 0.5, 0.5), shininess: 20.0",
            0.0,
        ),
        (
            "intensity-1e6",
            "specular: (0.5, 0.5, 0.5), shininess: 20.0",
            1e6,
        ),
    ] {
        let scene = format!(
            r#"Scene(ambient: (0.1, 0.1, 0.1),
            camera: (position: (0.0, 0.0, 4.0)),
            lights: [Point(position: (1.5, 1.5, 3.0), intensity: ({intensity}, {intensity}, {intensity}))],
            entities: [(mesh: Sphere(radius: 1.0, sectors: 48, stacks: 24),
                material: (diffuse: (0.6, 0.4, 0.3), {material}))])"#
        );
        check_all_shadings(case, &parse(&scene), W, H);
    }
}

#[test]
fn a_light_on_the_surface_and_a_light_inside_a_closed_mesh() {
    // On the surface: the light sits exactly on a vertex of the plane (d = 0 there),
    // grazing it everywhere else (ŝ·m̂ = 0 exactly). Unattenuated: with an inverse-square
    // law the exact 0 · ∞ near the light is ill-conditioned, and the f32 rounding of
    // the interpolated camera-relative position (~1e-7) grows as 1/d³ into visible
    // light within ~0.05 of it — in any f32 renderer.
    // A fan of four triangles around the vertex (0, 0, 0) where the light sits.
    let on_surface = r#"Scene(ambient: (0.1, 0.1, 0.1),
        camera: (position: (0.0, 3.0, 3.0)),
        lights: [Point(position: (0.0, 0.0, 0.0), intensity: (1.0, 1.0, 1.0))],
        entities: [(mesh: Triangles(
            positions: [(0.0, 0.0, 0.0), (2.0, 0.0, 2.0), (2.0, 0.0, -2.0), (-2.0, 0.0, -2.0), (-2.0, 0.0, 2.0)],
            normals: [(0.0, 1.0, 0.0), (0.0, 1.0, 0.0), (0.0, 1.0, 0.0), (0.0, 1.0, 0.0), (0.0, 1.0, 0.0)],
            indices: [0, 1, 2, 0, 2, 3, 0, 3, 4, 0, 4, 1]),
            material: (diffuse: (0.8, 0.8, 0.8), specular: (0.5, 0.5, 0.5), shininess: 8.0))])"#;
    // Odd sizes: a pixel centre sits on the image's centre line.
    check_all_shadings("light-on-surface", &parse(on_surface), W + 1, H + 1);
    // Inside a closed cube, seen from outside: the outside is unlit, ambient only.
    let inside = r#"Scene(ambient: (0.2, 0.2, 0.2),
        camera: (position: (2.0, 2.0, 3.0)),
        lights: [Point(position: (0.1, 0.0, 0.0), intensity: (1.0, 1.0, 1.0))],
        entities: [(mesh: Cube(size: 1.0), material: (diffuse: (0.8, 0.3, 0.3), specular: (0.5, 0.5, 0.5), shininess: 8.0))])"#;
    check_all_shadings("light-inside-mesh", &parse(inside), W, H);
}

#[test]
fn a_camera_inside_an_object() {
    // Inside a two-sided sphere, looking at its lit inner wall.
    let scene = r#"Scene(ambient: (0.1, 0.1, 0.1),
        camera: (position: (0.0, 0.0, 0.2), target: (0.0, 0.0, -1.0)),
        lights: [Point(position: (0.3, 0.3, 0.0), intensity: (1.0, 1.0, 1.0))],
        entities: [(mesh: Sphere(radius: 2.0, sectors: 48, stacks: 24),
            material: (diffuse: (0.5, 0.7, 0.9), specular: (0.3, 0.3, 0.3), shininess: 10.0, two_sided: true))])"#;
    check_all_shadings("camera-inside", &parse(scene), W, H);
}

#[test]
fn up_parallel_to_the_view_is_a_clear_error_not_a_nan_matrix() {
    let text = r#"Scene(camera: (position: (0.0, 5.0, 0.0), target: (0.0, 0.0, 0.0), up: (0.0, 1.0, 0.0)),
        entities: [(mesh: Cube(size: 1.0))])"#;
    // The scene file rejects it when loading...
    assert!(SceneFile::parse(text, "up.ron").is_err());
    // ...and a camera made through the API is rejected by both renderers.
    let mut w = world("Scene(entities: [(mesh: Cube(size: 1.0))])");
    let mut q = w.query::<&mut lucent_scene::Camera>();
    for mut camera in q.iter_mut(&mut w) {
        camera.position = glam::Vec3::new(0.0, 5.0, 0.0);
        camera.target = glam::Vec3::ZERO;
        camera.up = glam::Vec3::Y;
    }
    for backend in backends() {
        match crate::support::strict(gpu(backend)).render(&mut w, 16, 16) {
            Err(RenderError::BadCamera { reason }) => {
                assert!(reason.contains("parallel"), "{reason}")
            }
            other => panic!("{}: expected BadCamera, got {other:?}", backend.name()),
        }
    }
    assert!(lucent_reference::render(&w, 16, 16).is_err());
}

#[test]
fn jittered_equal_depths_never_reorder_between_frames() {
    // Eight blended quads at the same depth, side by side and overlapping. Each frame
    // every quad and the camera move by the same random amount along the view axis:
    // new depths, re-sorted, still exactly tied (all values stay exact f32 multiples of
    // 1/64). The image must never change: ties keep their entity order.
    let scene = r#"Scene(ambient: (1.0, 1.0, 1.0),
        camera: (projection: Orthographic(height: 4.0, near: 0.1, far: 20.0), position: (0.0, 0.0, 5.0)),
        entities: [
            (mesh: Quad(width: 1.5, height: 1.5), transform: (translation: (-1.4, 0.0, 0.0)), material: (ambient: (1.0, 0.0, 0.0), alpha: 0.5, alpha_mode: Blend)),
            (mesh: Quad(width: 1.5, height: 1.5), transform: (translation: (-1.0, 0.0, 0.0)), material: (ambient: (0.0, 1.0, 0.0), alpha: 0.5, alpha_mode: Blend)),
            (mesh: Quad(width: 1.5, height: 1.5), transform: (translation: (-0.6, 0.0, 0.0)), material: (ambient: (0.0, 0.0, 1.0), alpha: 0.5, alpha_mode: Blend)),
            (mesh: Quad(width: 1.5, height: 1.5), transform: (translation: (-0.2, 0.0, 0.0)), material: (ambient: (1.0, 1.0, 0.0), alpha: 0.5, alpha_mode: Blend)),
            (mesh: Quad(width: 1.5, height: 1.5), transform: (translation: (0.2, 0.0, 0.0)), material: (ambient: (0.0, 1.0, 1.0), alpha: 0.5, alpha_mode: Blend)),
            (mesh: Quad(width: 1.5, height: 1.5), transform: (translation: (0.6, 0.0, 0.0)), material: (ambient: (1.0, 0.0, 1.0), alpha: 0.5, alpha_mode: Blend)),
            (mesh: Quad(width: 1.5, height: 1.5), transform: (translation: (1.0, 0.0, 0.0)), material: (ambient: (1.0, 1.0, 1.0), alpha: 0.5, alpha_mode: Blend)),
            (mesh: Quad(width: 1.5, height: 1.5), transform: (translation: (1.4, 0.0, 0.0)), material: (ambient: (0.5, 0.5, 0.5), alpha: 0.5, alpha_mode: Blend)),
        ])"#;
    for backend in backends() {
        let mut w = world(scene);
        let mut renderer = crate::support::strict(gpu(backend));
        let first = renderer.render(&mut w, 64, 32).unwrap();
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let entities: Vec<Entity> = w
            .query_filtered::<Entity, With<lucent_scene::Material>>()
            .iter(&w)
            .collect();
        for frame in 0..20 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            // Never 0: a write of an equal value is not a move (GlobalTransform only
            // changes when its value does), and every frame here must move.
            let dz = ((state % 64) as f32 + 0.5) / 64.0 - 0.5;
            for &e in &entities {
                w.get_mut::<lucent_scene::Transform>(e)
                    .unwrap()
                    .translation
                    .z += dz;
            }
            let mut q = w.query::<&mut lucent_scene::Camera>();
            for mut camera in q.iter_mut(&mut w) {
                camera.position.z += dz;
                camera.target.z += dz;
            }
            let image = renderer.render(&mut w, 64, 32).unwrap();
            assert!(
                Renderer::stats(&w).transparent_sorted,
                "{}: marked moved, so re-sorted",
                backend.name()
            );
            assert_eq!(
                image,
                first,
                "{}: frame {frame} reordered ties",
                backend.name()
            );
        }
    }
}

/// Two overlapping quads at distance 100 under a near 1e-4 / far 1e6 camera, the
/// green one `gap` nearer and drawn last (opaque instances in spawn order, red first):
/// if the depth test cannot tell them apart, the strict test rejects green and red
/// shows. Returns the share of green pixels.
fn nearer_wins(backend: lucent_render::BackendChoice, gap: f32) -> f64 {
    let scene = format!(
        r#"Scene(ambient: (1.0, 1.0, 1.0),
        camera: (projection: Perspective(fov_y_degrees: 2.0, near: 0.0001, far: 1000000.0), position: (0.0, 0.0, 0.0), target: (0.0, 0.0, -1.0)),
        entities: [
            (name: "red, farther", mesh: Quad(width: 10.0, height: 10.0), transform: (translation: (0.0, 0.0, -100.0)), material: (ambient: (1.0, 0.0, 0.0))),
            (name: "green, nearer", mesh: Quad(width: 10.0, height: 10.0), transform: (translation: (0.0, 0.0, {z})), material: (ambient: (0.0, 1.0, 0.0))),
        ])"#,
        z = -100.0 + gap
    );
    let mut w = world(&scene);
    let mut renderer = crate::support::strict(gpu(backend));
    renderer.set_options(lucent_render::RenderOptions {
        opaque_front_to_back: false,
        strict: true,
        ..Default::default()
    });
    let image = renderer.render(&mut w, 32, 32).unwrap();
    let green = image.pixels().filter(|p| p.0[..3] == [0, 255, 0]).count();
    green as f64 / (32.0 * 32.0)
}

#[test]
fn near_1e_minus_4_far_1e6_keeps_surfaces_1e_minus_3_apart_in_order() {
    // With a standard [0, 1] depth range the two depths differ by ~1e-11 near 1, far
    // below f32's resolution there; reversed-Z puts them near 1e-6, where f32 resolves
    // ~1e-13. That holds where the depth written is the shader's z/w: Vulkan. wgpu's GL
    // backend rewrites every vertex shader to `gl_Position.z = 2z − w` (mapping [0, 1]
    // to GL's [−1, 1]) in f32, which at w = 100 keeps only ~8e-6 of z: there the two
    // surfaces need to be several units apart at this distance, whatever the depth
    // convention. So GL is held to a 10-unit gap and the 1e-3 gap is reported.
    for backend in backends() {
        match backend {
            lucent_render::BackendChoice::Gl => {
                let fine = nearer_wins(backend, 1e-3);
                eprintln!(
                    "gl: 1e-3 apart at distance 100: nearer surface on {:.1}% of pixels",
                    fine * 100.0
                );
                assert_eq!(nearer_wins(backend, 10.0), 1.0, "gl: 10 units apart");
            }
            _ => assert_eq!(
                nearer_wins(backend, 1e-3),
                1.0,
                "{}: the nearer surface must win everywhere",
                backend.name()
            ),
        }
    }
    let scene = r#"Scene(ambient: (1.0, 1.0, 1.0),
        camera: (projection: Perspective(fov_y_degrees: 2.0, near: 0.0001, far: 1000000.0), position: (0.0, 0.0, 0.0), target: (0.0, 0.0, -1.0)),
        entities: [
            (mesh: Quad(width: 10.0, height: 10.0), transform: (translation: (0.0, 0.0, -100.0)), material: (ambient: (1.0, 0.0, 0.0))),
            (mesh: Quad(width: 10.0, height: 10.0), transform: (translation: (0.0, 0.0, -99.999)), material: (ambient: (0.0, 1.0, 0.0))),
        ])"#;
    // Why reversed-Z: the two depths in f32 under each convention.
    let depth = |projection: glam::Mat4, z: f32| {
        let clip = projection * glam::Vec4::new(0.0, 0.0, z, 1.0);
        clip.z / clip.w
    };
    let fov = 2f32.to_radians();
    let standard = glam::Mat4::perspective_rh(fov, 1.0, 1e-4, 1e6);
    let reversed = glam::Mat4::perspective_rh(fov, 1.0, 1e6, 1e-4);
    assert_eq!(
        depth(standard, -100.0),
        depth(standard, -99.999),
        "standard: tied in f32"
    );
    assert!(
        depth(reversed, -99.999) > depth(reversed, -100.0),
        "reversed: nearer is greater"
    );
    let reference = lucent_reference::render(&world(scene), 32, 32).unwrap();
    assert!(
        reference.rgba.pixels().all(|p| p.0[..3] == [0, 255, 0]),
        "reference"
    );
}

#[test]
fn a_scene_a_million_units_from_the_origin_looks_like_the_same_scene_at_the_origin() {
    // The showcase (cube and spheres, a point and a directional light) moved by 1e6 on
    // every axis, camera and point light with it. Every coordinate stays an exact f32
    // (1e6 + multiples of 1/16); the two images must agree within SPEC §5.
    let at = |offset: f32| {
        format!(
            r#"Scene(ambient: (0.1, 0.1, 0.1),
            camera: (position: ({x}, {y0}, {z10}), target: ({x}, {y}, {z})),
            lights: [Point(position: ({x2}, {y3}, {z4}), intensity: (1.0, 1.0, 1.0)),
                     Directional(direction: (-1.0, -0.5, -1.0), intensity: (0.4, 0.4, 0.4))],
            entities: [
                (mesh: Cube(size: 1.5), transform: (translation: ({xm2}, {y}, {z}), rotation_degrees: (20.0, 30.0, 0.0)),
                 material: (diffuse: (0.8, 0.3, 0.3), specular: (0.5, 0.5, 0.5), shininess: 16.0, shading: Flat)),
                (mesh: Sphere(radius: 1.0, sectors: 32, stacks: 16), transform: (translation: ({x}, {y}, {z})),
                 material: (diffuse: (0.3, 0.8, 0.3), specular: (0.5, 0.5, 0.5), shininess: 32.0, shading: Gouraud)),
                (mesh: Sphere(radius: 1.0, sectors: 32, stacks: 16), transform: (translation: ({x2}, {y}, {z})),
                 material: (diffuse: (0.3, 0.3, 0.8), specular: (0.5, 0.5, 0.5), shininess: 32.0, shading: Phong)),
            ])"#,
            x = offset,
            y = offset,
            z = offset,
            y0 = offset + 0.5,
            z10 = offset + 8.0,
            x2 = offset + 2.5,
            y3 = offset + 3.0,
            z4 = offset + 4.0,
            xm2 = offset - 2.5,
        )
    };
    let (near, far) = (at(0.0), at(1e6));
    let expected = lucent_reference::render(&world(&near), 160, 120).unwrap();
    let edges = expected.edge_mask();
    for backend in backends() {
        let image = |text: &str| {
            let mut w = world(text);
            let image = crate::support::strict(gpu(backend))
                .render(&mut w, 160, 120)
                .unwrap();
            assert_eq!(Renderer::non_finite_cpu_values(&w), 0, "{}", backend.name());
            image
        };
        let (origin, moved) = (image(&near), image(&far));
        let diff = lucent_cli::diff::compare(&origin, &moved).unwrap();
        let off_edge = lucent_cli::diff::pixel_differences(&origin, &moved)
            .iter()
            .zip(&edges)
            .filter(|&(&d, &edge)| d > 8 && !edge)
            .count();
        eprintln!(
            "{}: 1e6 from the origin vs at the origin: {diff}; > 8/255 off edges: {off_edge}",
            backend.name()
        );
        // Camera-relative rendering makes it exact, not merely within SPEC §5: the
        // relative positions are the same f32 values in both scenes.
        assert!(
            origin == moved && off_edge == 0,
            "{}: {diff}",
            backend.name()
        );
    }
}

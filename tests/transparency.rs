//! Transparency (SPEC §4): blending, the back-to-front phase, its stable order, the
//! `Unsorted` fudge, and two-sided glass — on every required backend, with expected
//! values worked by hand or composited directly in the test. The other blend functions,
//! the exact per-fragment answer and `SortedTriangles` are in `transparency_modes`.

use crate::support::accuracy::check_against_reference;
use crate::support::{backends, channel_distance, gpu, render_each, rgb, world};
use bevy_ecs::world::World;
use glam::{Vec3, Vec4};
use lucent_render::Renderer;
use lucent_scene::{
    Ambient, Camera, ClearColor, Material, Meshes, Projection, Shading, Transform, primitives,
};

/// 8-bit blend of one layer: `round(255 · (α·src + (1 − α)·dst))` with `dst` already
/// 8-bit, as an `Rgba8Unorm` target stores it.
fn blend(dst: [u8; 3], src: [f64; 3], alpha: f64) -> [u8; 3] {
    std::array::from_fn(|c| {
        (255.0 * (alpha * src[c] + (1.0 - alpha) * dst[c] as f64 / 255.0)).round() as u8
    })
}

/// Camera on +Z looking at the origin, orthographic 4 units tall, ambient 1, no lights:
/// every surface shows exactly its `ambient` colour (I = I_a ρ_a).
pub(crate) fn quads_scene(quads: &str, transparency: &str) -> String {
    format!(
        r#"Scene(ambient: (1.0, 1.0, 1.0),
        camera: (projection: Orthographic(height: 4.0, near: 0.1, far: 20.0), position: (0.0, 0.0, 5.0),
                 transparency: {transparency}),
        entities: [{quads}])"#
    )
}

pub(crate) fn quad(z: f32, x: f32, color: (f32, f32, f32), alpha: Option<f32>) -> String {
    let blend = match alpha {
        Some(a) => format!("alpha: {a}, alpha_mode: Blend,"),
        None => String::new(),
    };
    format!(
        "(mesh: Quad(width: 2.0, height: 2.0), transform: (translation: ({x}, 0.0, {z})),
          material: (ambient: {color:?}, diffuse: (0.0, 0.0, 0.0), {blend})),"
    )
}

#[test]
fn lecture_worked_example_green_under_quarter_red() {
    // Opaque green (0, 1, 0, 1) under red (1, 0, 0) with α = 0.25 in front:
    // 0.25·(1, 0, 0, 0.25) + 0.75·(0, 1, 0, 1) = (0.25, 0.75, 0, 0.8125) → (64, 191, 0, 207).
    let scene = quads_scene(
        &(quad(0.0, 0.0, (0.0, 1.0, 0.0), None) + &quad(1.0, 0.0, (1.0, 0.0, 0.0), Some(0.25))),
        "SortedBackToFront",
    );
    for (backend, image) in render_each(&scene, 32, 32) {
        let p = image.get_pixel(16, 16).0;
        assert!(
            channel_distance([p[0], p[1], p[2]], [64, 191, 0]) <= 1,
            "{backend}: {p:?}"
        );
        assert!(p[3].abs_diff(207) <= 1, "{backend}: alpha {}", p[3]);
    }
}

#[test]
fn wrong_insertion_order_still_composites_correctly_but_unsorted_does_not() {
    // Front red quad (z = 1) is inserted before the back blue one (z = 0), both α = ½,
    // over the opaque black clear colour.
    let quads =
        quad(1.0, 0.0, (1.0, 0.0, 0.0), Some(0.5)) + &quad(0.0, 0.0, (0.0, 0.0, 1.0), Some(0.5));
    let black = [0, 0, 0];
    let blue_then_red = blend(blend(black, [0.0, 0.0, 1.0], 0.5), [1.0, 0.0, 0.0], 0.5);
    let red_then_blue = blend(blend(black, [1.0, 0.0, 0.0], 0.5), [0.0, 0.0, 1.0], 0.5);
    assert_eq!(blue_then_red, [128, 0, 64]);
    assert_eq!(red_then_blue, [64, 0, 128]);
    for (backend, image) in render_each(&quads_scene(&quads, "SortedBackToFront"), 32, 32) {
        let got = rgb(&image, 16, 16);
        assert!(
            channel_distance(got, blue_then_red) <= 1,
            "sorted on {backend}: {got:?}"
        );
    }
    for (backend, image) in render_each(&quads_scene(&quads, "Unsorted"), 32, 32) {
        let got = rgb(&image, 16, 16);
        assert!(
            channel_distance(got, red_then_blue) <= 1,
            "unsorted on {backend}: {got:?}"
        );
    }
}

#[test]
fn opaque_in_front_hides_transparent_and_transparent_in_front_blends_over_opaque() {
    // Left half: opaque white quad at z = 1 in front of a transparent red one at z = 0.
    // Right half: transparent red at z = 1 in front of opaque white at z = 0.
    let quads = quad(1.0, -1.0, (1.0, 1.0, 1.0), None)
        + &quad(0.0, -1.0, (1.0, 0.0, 0.0), Some(0.5))
        + &quad(1.0, 1.0, (1.0, 0.0, 0.0), Some(0.5))
        + &quad(0.0, 1.0, (1.0, 1.0, 1.0), None);
    let red_over_white = blend([255, 255, 255], [1.0, 0.0, 0.0], 0.5);
    for (backend, image) in render_each(&quads_scene(&quads, "SortedBackToFront"), 64, 32) {
        // Pixel x = 24 lies in the left pair (x ∈ [−2, 0] ↔ pixels 16..32), x = 40 in the right.
        assert_eq!(
            rgb(&image, 24, 16),
            [255, 255, 255],
            "{backend}: opaque must hide"
        );
        let got = rgb(&image, 40, 16);
        assert!(
            channel_distance(got, red_over_white) <= 1,
            "{backend}: {got:?}"
        );
    }
}

/// A tiny deterministic generator for the random scenes.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f32 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
    fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.next()
    }
}

struct RandomQuad {
    center: Vec3,
    half: (f32, f32),
    color: Vec3,
    alpha: f32,
}

/// 200 camera-facing quads at distinct depths in random insertion order over an opaque
/// grey background, seen by an orthographic camera 4 units tall.
fn random_quads() -> (Vec<RandomQuad>, impl Fn() -> World) {
    let mut rng = Lcg(0x5eed);
    let mut depths: Vec<f32> = (0..200).map(|i| -4.0 + i as f32 * 0.04).collect();
    // Random insertion order: shuffle the depths.
    for i in (1..depths.len()).rev() {
        let j = (rng.next() * (i + 1) as f32) as usize % (i + 1);
        depths.swap(i, j);
    }
    let quads: Vec<RandomQuad> = depths
        .into_iter()
        .map(|z| RandomQuad {
            center: Vec3::new(rng.range(-1.6, 1.6), rng.range(-1.6, 1.6), z),
            half: (rng.range(0.1, 0.8), rng.range(0.1, 0.8)),
            color: Vec3::new(rng.next(), rng.next(), rng.next()),
            alpha: rng.range(0.1, 0.9),
        })
        .collect();
    let spec: Vec<(Vec3, (f32, f32), Vec3, f32)> = quads
        .iter()
        .map(|q| (q.center, q.half, q.color, q.alpha))
        .collect();
    let make = move || {
        let mut world = World::new();
        world.insert_resource(Ambient(Vec3::ONE));
        world.insert_resource(ClearColor(Vec4::new(0.0, 0.0, 0.0, 1.0)));
        world.spawn(Camera {
            projection: Projection::Orthographic {
                height: 4.0,
                near: 0.1,
                far: 20.0,
            },
            position: Vec3::new(0.0, 0.0, 5.0),
            ..Camera::default()
        });
        let mut meshes = Meshes::default();
        let background = meshes.add(primitives::quad(8.0, 8.0).expect("valid quad"));
        let handles: Vec<_> = spec
            .iter()
            .map(|(_, half, _, _)| {
                meshes.add(primitives::quad(2.0 * half.0, 2.0 * half.1).expect("valid quad"))
            })
            .collect();
        world.insert_resource(meshes);
        world.spawn((
            background,
            Transform::from_translation(Vec3::new(0.0, 0.0, -5.0)),
            Material::colored(Vec3::splat(0.5), Shading::Flat),
        ));
        for ((center, _, color, alpha), handle) in spec.iter().zip(handles) {
            let material = Material {
                ambient: *color,
                diffuse: Vec3::ZERO,
                ..Material::default()
            };
            world.spawn((
                handle,
                Transform::from_translation(*center),
                material.blended(*alpha),
            ));
        }
        world
    };
    (quads, make)
}

#[test]
fn two_hundred_random_quads_match_the_reference_and_a_direct_composite() {
    let (quads, make) = random_quads();
    let (n, height) = (128u32, 4.0f32);
    // The reference against a back-to-front composite computed right here.
    let reference = lucent_reference::render(&make(), n, n).unwrap_or_else(|e| panic!("{e}"));
    let mut back_to_front: Vec<&RandomQuad> = quads.iter().collect();
    back_to_front.sort_by(|a, b| a.center.z.total_cmp(&b.center.z));
    let mut mismatches = 0;
    for py in 0..n {
        for px in 0..n {
            let x = -height / 2.0 + (px as f32 + 0.5) * height / n as f32;
            let y = height / 2.0 - (py as f32 + 0.5) * height / n as f32;
            let mut c = [128u8; 3]; // the opaque background: round(255 · 0.5)
            for q in &back_to_front {
                if (x - q.center.x).abs() < q.half.0 && (y - q.center.y).abs() < q.half.1 {
                    c = blend(c, q.color.as_dvec3().to_array(), q.alpha as f64);
                }
            }
            let got = rgb(&reference.rgba, px, py);
            mismatches += usize::from(got != c);
        }
    }
    // Exact: no pixel centre of this scene lies on a quad edge (where the reference's
    // top-left rule and the test's strict inequality could disagree).
    assert_eq!(
        mismatches, 0,
        "reference vs direct composite: pixels differ"
    );
    // Every GPU against the reference, SPEC §5, drawn larger: at 128² the 200 quads'
    // edges touch 88 % of the pixels (56 % at 384²).
    check_against_reference("random-quads", make, 8 * n, 8 * n);
}

#[test]
fn equal_depth_order_is_stable_over_frames_and_reverses_with_the_camera() {
    let colors = [
        (1.0, 0.0, 0.0),
        (0.0, 1.0, 0.0),
        (0.0, 0.0, 1.0),
        (1.0, 1.0, 0.0),
        (0.0, 1.0, 1.0),
    ];
    let equal: String = colors
        .iter()
        .map(|&c| quad(0.0, 0.0, c, Some(0.5)))
        .collect();
    // Ties break by entity, drawn in spawn order: the last spawned ends on top.
    let mut expected = [0u8; 3];
    for c in colors {
        expected = blend(expected, [c.0 as f64, c.1 as f64, c.2 as f64], 0.5);
    }
    for backend in backends() {
        let mut w = world(&quads_scene(&equal, "SortedBackToFront"));
        let mut renderer = crate::support::strict(gpu(backend));
        let first = renderer
            .render(&mut w, 32, 32)
            .unwrap_or_else(|e| panic!("{e}"));
        assert!(
            Renderer::stats(&w).transparent_sorted,
            "the first frame sorts"
        );
        let got = rgb(&first, 16, 16);
        assert!(
            channel_distance(got, expected) <= 1,
            "{}: {got:?} vs {expected:?}",
            backend.name()
        );
        for frame in 1..10 {
            let again = renderer
                .render(&mut w, 32, 32)
                .unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(again, first, "{}: frame {frame} differs", backend.name());
            assert!(
                !Renderer::stats(&w).transparent_sorted,
                "nothing moved: no sort in frame {frame}"
            );
        }
    }

    // Two-sided quads at z = −1 (red) and z = +1 (blue): from +Z red is farther, from −Z
    // blue is. The camera moves between two frames of the same world.
    let pair = r#"Scene(ambient: (1.0, 1.0, 1.0),
        camera: (projection: Orthographic(height: 4.0, near: 0.1, far: 20.0), position: (0.0, 0.0, 5.0)),
        entities: [
          (mesh: Quad(width: 2.0, height: 2.0), transform: (translation: (0.0, 0.0, -1.0)),
           material: (ambient: (1.0, 0.0, 0.0), diffuse: (0.0, 0.0, 0.0), alpha: 0.5, alpha_mode: Blend, two_sided: true)),
          (mesh: Quad(width: 2.0, height: 2.0), transform: (translation: (0.0, 0.0, 1.0)),
           material: (ambient: (0.0, 0.0, 1.0), diffuse: (0.0, 0.0, 0.0), alpha: 0.5, alpha_mode: Blend, two_sided: true)),
        ])"#;
    let red_then_blue = blend(blend([0, 0, 0], [1.0, 0.0, 0.0], 0.5), [0.0, 0.0, 1.0], 0.5);
    let blue_then_red = blend(blend([0, 0, 0], [0.0, 0.0, 1.0], 0.5), [1.0, 0.0, 0.0], 0.5);
    for backend in backends() {
        let mut w = world(pair);
        let mut renderer = crate::support::strict(gpu(backend));
        let front = renderer
            .render(&mut w, 32, 32)
            .unwrap_or_else(|e| panic!("{e}"));
        let got = rgb(&front, 16, 16);
        assert!(
            channel_distance(got, red_then_blue) <= 1,
            "{} from +Z: {got:?}",
            backend.name()
        );
        let mut cameras = w.query::<&mut Camera>();
        for mut camera in cameras.iter_mut(&mut w) {
            camera.position = Vec3::new(0.0, 0.0, -5.0);
        }
        let back = renderer
            .render(&mut w, 32, 32)
            .unwrap_or_else(|e| panic!("{e}"));
        assert!(
            Renderer::stats(&w).transparent_sorted,
            "the camera moved: sort again"
        );
        let got = rgb(&back, 16, 16);
        assert!(
            channel_distance(got, blue_then_red) <= 1,
            "{} from −Z: {got:?}",
            backend.name()
        );
    }
}

#[test]
fn moving_one_transparent_entity_re_sorts() {
    let quads =
        quad(0.0, 0.0, (1.0, 0.0, 0.0), Some(0.5)) + &quad(1.0, 0.0, (0.0, 0.0, 1.0), Some(0.5));
    let backend = backends()[0];
    let mut w = world(&quads_scene(&quads, "SortedBackToFront"));
    let mut renderer = crate::support::strict(gpu(backend));
    renderer
        .render(&mut w, 16, 16)
        .unwrap_or_else(|e| panic!("{e}"));
    renderer
        .render(&mut w, 16, 16)
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(!Renderer::stats(&w).transparent_sorted);
    // Move the red quad in front of the blue one.
    let mut transforms = w.query::<(&mut Transform, &Material)>();
    for (mut t, m) in transforms.iter_mut(&mut w) {
        if m.ambient.x == 1.0 {
            t.translation.z = 2.0;
        }
    }
    let image = renderer
        .render(&mut w, 16, 16)
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(Renderer::stats(&w).transparent_sorted);
    let want = blend(blend([0, 0, 0], [0.0, 0.0, 1.0], 0.5), [1.0, 0.0, 0.0], 0.5);
    let got = rgb(&image, 8, 8);
    assert!(channel_distance(got, want) <= 1, "{got:?} vs {want:?}");
}

#[test]
fn two_sided_glass_sphere_draws_back_faces_first() {
    // Ambient only: both faces show ρ_a = (0.2, 0.6, 1.0) at α = 0.4 over dark red.
    // Through the middle a ray passes the back face, then the front face.
    let glass = |two_sided: bool| {
        format!(
            r#"Scene(ambient: (1.0, 1.0, 1.0), clear_color: (0.5, 0.0, 0.0, 1.0),
            camera: (projection: Orthographic(height: 3.0, near: 0.1, far: 20.0), position: (0.0, 0.0, 5.0)),
            entities: [(mesh: Sphere(radius: 1.0, sectors: 32, stacks: 16),
                material: (ambient: (0.2, 0.6, 1.0), diffuse: (0.0, 0.0, 0.0), alpha: 0.4,
                           alpha_mode: Blend, two_sided: {two_sided}))])"#
        )
    };
    let bg = [128, 0, 0];
    let one_layer = blend(bg, [0.2, 0.6, 1.0], 0.4);
    let two_layers = blend(one_layer, [0.2, 0.6, 1.0], 0.4);
    for (backend, image) in render_each(&glass(true), 48, 48) {
        let got = rgb(&image, 24, 24);
        assert!(
            channel_distance(got, two_layers) <= 1,
            "{backend}: {got:?} vs {two_layers:?}"
        );
    }
    for (backend, image) in render_each(&glass(false), 48, 48) {
        let got = rgb(&image, 24, 24);
        assert!(
            channel_distance(got, one_layer) <= 1,
            "{backend}: one-sided {got:?}"
        );
    }
}

#[test]
fn lit_transparent_scene_matches_the_reference_in_every_shading_model() {
    // A lit two-sided glass sphere and a one-sided transparent cube over an opaque
    // floor, under two lights.
    let text = r#"Scene(ambient: (0.1, 0.1, 0.1), clear_color: (0.1, 0.1, 0.15, 1.0),
        camera: (projection: Perspective(fov_y_degrees: 45.0), position: (0.0, 2.0, 6.0)),
        lights: [Point(position: (2.0, 4.0, 3.0), intensity: (0.9, 0.9, 0.9)),
                 Directional(direction: (-1.0, -1.0, -1.0), intensity: (0.3, 0.3, 0.3))],
        entities: [
          (mesh: Plane(size: 8.0), transform: (translation: (0.0, -1.0, 0.0)),
           material: (ambient: (0.6, 0.6, 0.6), diffuse: (0.6, 0.6, 0.6))),
          (mesh: Sphere(radius: 1.0, sectors: 32, stacks: 16), transform: (translation: (-0.8, 0.0, 0.0)),
           material: (ambient: (0.2, 0.5, 0.9), diffuse: (0.2, 0.5, 0.9), specular: (1.0, 1.0, 1.0), shininess: 40.0,
                      alpha: 0.35, alpha_mode: Blend, two_sided: true)),
          (mesh: Cube(size: 1.2), transform: (translation: (1.0, 0.0, -0.5), rotation_degrees: (10.0, 30.0, 0.0)),
           material: (ambient: (0.9, 0.4, 0.2), diffuse: (0.9, 0.4, 0.2), specular: (0.5, 0.5, 0.5), shininess: 10.0,
                      alpha: 0.6, alpha_mode: Blend)),
        ])"#;
    for shading in Shading::ALL {
        let mut scene =
            lucent_scene::SceneFile::parse(text, "glass").unwrap_or_else(|e| panic!("{e}"));
        scene.override_shading(shading);
        let make = || {
            let mut w = World::new();
            scene.spawn(&mut w);
            w
        };
        check_against_reference(&format!("glass-{}", shading.name()), make, 160, 120);
    }
}

//! glTF models drawn: every Khronos sample (`tests/data/gltf-samples/`, a byte-for-byte
//! copy of the shared `../shared/gltf-samples/`, so a clone is self-contained) imports and
//! renders on every backend with something specific checked, several match the
//! reference (SPEC §5), renders repeat byte for byte, and scene files place models.

use crate::support::accuracy::{check_against_reference, check_image};
use crate::support::{backends, channel_distance, gpu, output_dir, rgb};
use bevy_ecs::world::World;
use glam::Vec3;
use lucent::gltf::ImportOptions;
use lucent_render::Renderer;
use lucent_scene::{Camera, Material, Projection, propagate_transforms};
use std::path::PathBuf;

fn sample(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("data/gltf-samples")
        .join(name)
}

/// The world `lucent render MODEL` draws (framed, lit, sRGB output).
fn model(name: &str) -> World {
    model_with(name, &ImportOptions::default())
}

#[test]
fn a_model_without_camera_is_framed_and_without_light_is_lit() {
    // Box.gltf has neither camera nor light; Cameras.gltf has cameras but no light.
    for (name, framed, lit) in [("Box.gltf", true, true), ("Cameras.gltf", false, true)] {
        let mut world = World::new();
        let report = lucent::gltf_world::model_world(
            &sample(name),
            &ImportOptions::default(),
            &Default::default(),
            &mut world,
        )
        .unwrap();
        assert_eq!(
            (report.framed, report.default_light),
            (framed, lit),
            "{name}"
        );
        assert_eq!(world.query::<&Camera>().iter(&world).count(), 1, "{name}");
        let lights = world
            .query::<&lucent_scene::DirectionalLight>()
            .iter(&world)
            .count();
        assert_eq!(lights, 1, "{name}: the default light");
    }
}

fn model_with(name: &str, options: &ImportOptions) -> World {
    let mut world = World::new();
    lucent::gltf_world::model_world(&sample(name), options, &Default::default(), &mut world)
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    world
}

const SAMPLES: [&str; 9] = [
    "Box.gltf",
    "BoxAnimated.gltf",
    "BoxTextured.gltf",
    "BoxVertexColors.gltf",
    "Cameras.gltf",
    "SimpleMeshes.gltf",
    "SimpleSparseAccessor.gltf",
    "Triangle.gltf",
    "TriangleWithoutIndices.gltf",
];

#[test]
fn every_sample_imports_with_exactly_its_warnings() {
    for name in SAMPLES {
        let mut world = World::new();
        let report = lucent::gltf_world::model_world(
            &sample(name),
            &ImportOptions::default(),
            &Default::default(),
            &mut world,
        )
        .unwrap_or_else(|e| panic!("{name}: {e}"));
        let expected: &[&str] = match name {
            "Cameras.gltf" => &[
                "camera 0: aspectRatio ignored (Lucent uses the image's aspect)",
                "camera 1: xmag ignored (Lucent uses the image's aspect)",
            ],
            _ => &[],
        };
        assert_eq!(report.warnings, expected, "{name}");
    }
}

#[test]
fn every_sample_renders_on_every_backend_identically_twice() {
    for name in SAMPLES {
        for backend in backends() {
            let gpu = gpu(backend);
            let render = || {
                let mut world = model(name);
                crate::support::strict(gpu.clone())
                    .render(&mut world, 96, 72)
                    .unwrap_or_else(|e| panic!("{name} on {}: {e}", gpu.adapter))
            };
            let first = render();
            assert!(
                first.pixels().any(|p| p.0 != first.get_pixel(0, 0).0),
                "{name} on {}: the image is uniform (nothing drawn)",
                gpu.adapter
            );
            // And what it drew is what the reference draws (SimpleSparseAccessor's
            // sparse positions included), not merely something.
            let rule = lucent_reference::LodRule::for_adapter(&gpu.adapter.name);
            let expected = lucent_reference::render_with(&model(name), 96, 72, rule)
                .unwrap_or_else(|e| panic!("{name}: reference: {e}"));
            let label = format!("gltf-sample-{name}-{}", backend.name());
            check_image(
                &label,
                &gpu.adapter.name,
                &expected,
                &expected.edge_mask(),
                &first,
            );
            assert_eq!(
                first.as_raw(),
                render().as_raw(),
                "{name} on {}: two renders differ",
                gpu.adapter
            );
        }
    }
}

#[test]
fn textured_vertex_coloured_and_instanced_samples_match_the_reference() {
    // BoxTextured: an sRGB base-colour texture with mipmaps (the sampler is
    // LINEAR_MIPMAP_LINEAR) on a Cook-Torrance box; 64×48 minifies the 256×256 image.
    for (name, width, height) in [
        ("BoxTextured.gltf", 160, 120),
        ("BoxTextured.gltf", 64, 48),
        ("BoxVertexColors.gltf", 160, 120),
        ("SimpleMeshes.gltf", 160, 120),
        ("Cameras.gltf", 160, 120),
        ("Box.gltf", 160, 120),
    ] {
        let case = format!("gltf-{}-{width}", name.trim_end_matches(".gltf"));
        check_against_reference(&case, || model(name), width, height);
    }
    // Every shading model and reflection model override, on the textured box.
    for shading in lucent_scene::Shading::ALL {
        for lighting in [
            lucent_scene::LightingModel::Phong,
            lucent_scene::LightingModel::BlinnPhong,
        ] {
            let options = ImportOptions {
                shading: Some(shading),
                lighting: Some(lighting),
                ..ImportOptions::default()
            };
            let case = format!("gltf-BoxTextured-{shading:?}-{lighting:?}");
            check_against_reference(&case, || model_with("BoxTextured.gltf", &options), 96, 72);
        }
    }
}

/// The pixel the world point `p` projects to under the world's camera, for an image
/// of `width × height` (pixel centres at +½, y down).
fn pixel_of(world: &mut World, p: Vec3, width: u32, height: u32) -> (u32, u32) {
    let camera = *world.query::<&Camera>().single(world).unwrap();
    let clip = camera.view(width as f32 / height as f32).view_projection * p.extend(1.0);
    let ndc = clip.truncate() / clip.w;
    (
        ((ndc.x + 1.0) * 0.5 * width as f32) as u32,
        ((1.0 - ndc.y) * 0.5 * height as f32) as u32,
    )
}

#[test]
fn an_unlit_override_shows_each_samples_base_colour() {
    // With every material unlit, a pixel shows ρ_d (times the texture and vertex
    // colour), sRGB-encoded: the colour the file dictates, at a point read off its
    // POSITION data. Box.gltf's material has baseColorFactor (0.8, 0, 0): sRGB-encoded
    // 0.8 → 231, so (231, 0, 0) at the box's centre. The triangles have no material:
    // glTF's default base colour 1 → 255 at the centroid (⅓, ⅓, 0) of their
    // (0,0,0), (1,0,0), (0,1,0) (SimpleMeshes' second copy sits at x + 1).
    let red = (255.0 * lucent_scene::linear_to_srgb(0.8)).round() as u8;
    let centroid = Vec3::new(1.0 / 3.0, 1.0 / 3.0, 0.0);
    for (name, point, want) in [
        ("Box.gltf", Vec3::ZERO, [red, 0, 0]),
        ("Triangle.gltf", centroid, [255; 3]),
        ("TriangleWithoutIndices.gltf", centroid, [255; 3]),
        ("SimpleMeshes.gltf", centroid + Vec3::X, [255; 3]),
    ] {
        for backend in backends() {
            let mut world = model(name);
            for mut m in world.query::<&mut Material>().iter_mut(&mut world) {
                m.unlit = true;
            }
            let (x, y) = pixel_of(&mut world, point, 96, 72);
            let image = crate::support::strict(gpu(backend))
                .render(&mut world, 96, 72)
                .unwrap();
            let got = rgb(&image, x, y);
            assert!(
                channel_distance(got, want) <= 1,
                "{} {name}: pixel ({x}, {y}) of {point} is {got:?}, expected {want:?}",
                backend.name()
            );
        }
    }
}

#[test]
fn cameras_sample_renders_through_its_first_camera() {
    // Cameras.gltf: the first camera is perspective (yfov 0.7 rad); the world has that
    // camera only (no framing camera was added).
    let mut world = model("Cameras.gltf");
    let cameras: Vec<Camera> = world.query::<&Camera>().iter(&world).copied().collect();
    assert_eq!(cameras.len(), 1);
    match cameras[0].projection {
        Projection::Perspective { fov_y_degrees, .. } => {
            assert!((fov_y_degrees - 0.7f32.to_degrees()).abs() < 1e-4)
        }
        other => panic!("expected the perspective camera, got {other:?}"),
    }
}

#[test]
fn a_scene_file_places_a_model_as_a_subtree() {
    // Two copies of Cameras.gltf's quad under entities at x = ±1.5, the right one
    // turned 30° about Y and its copy scaled by ½ under a child; the scene's own camera
    // stays the only one (the model's cameras are not spawned).
    let dir = output_dir("gltf-in-scene");
    let samples = sample("");
    std::fs::copy(samples.join("Cameras.gltf"), dir.join("Cameras.gltf")).unwrap();
    let text = r#"Scene(ambient: (0.4, 0.4, 0.4),
        camera: (position: (0.0, 0.5, 6.0)),
        lights: [Directional(direction: (-0.3, -0.5, -1.0), intensity: (0.8, 0.8, 0.8))],
        entities: [
          (name: "left", transform: (translation: (-1.5, -0.5, 0.0)), mesh: Gltf("Cameras.gltf")),
          (name: "right", transform: (translation: (1.5, -0.5, 0.0), rotation_degrees: (0.0, 30.0, 0.0)),
           children: [(mesh: Gltf("Cameras.gltf"), transform: (scale: (0.5, 0.5, 0.5)))]),
        ])"#;
    std::fs::write(dir.join("scene.ron"), text).unwrap();
    let scene = lucent::load_scene(Some(&dir.join("scene.ron"))).unwrap_or_else(|e| panic!("{e}"));
    let make = || lucent::world_from(&scene);
    let mut world = make();
    assert_eq!(world.query::<&Camera>().iter(&world).count(), 1);
    let mut schedule = bevy_ecs::schedule::Schedule::default();
    schedule.add_systems(propagate_transforms);
    schedule.run(&mut world);
    let drawn = world
        .query::<(&lucent_scene::MeshHandle, &lucent_scene::GlobalTransform)>()
        .iter(&world)
        .count();
    assert_eq!(drawn, 2, "one quad per placed model");
    check_against_reference("gltf-in-scene", make, 160, 120);
    // Without an importer the same file is an error naming the field.
    let e = lucent_scene::SceneFile::load(&dir.join("scene.ron")).unwrap_err();
    assert!(e.to_string().contains("entities[0] `left`.mesh"), "{e}");
}

#[test]
fn the_vendored_samples_match_their_checksum_list_and_the_shared_originals() {
    let listed = crate::support::check_vendored("gltf-samples");
    assert!(listed >= SAMPLES.len(), "{listed} files");
}

fn box_animated_at(time: f32) -> World {
    let pose = lucent::gltf_world::Pose {
        animation: None,
        time,
    };
    let mut world = World::new();
    lucent::gltf_world::model_world(
        &sample("BoxAnimated.gltf"),
        &ImportOptions::default(),
        &pose,
        &mut world,
    )
    .unwrap();
    world
}

#[test]
fn box_animated_poses_match_the_reference_and_the_gpu_frame_animates() {
    // Before, during and after each channel's keys, and past the end (it loops).
    for t in [0.0, 0.625, 1.875, 3.0, 5.0] {
        check_against_reference(
            &format!("gltf-BoxAnimated-{t}"),
            || box_animated_at(t),
            96,
            72,
        );
    }
    // The GPU frame poses by itself: a world rendered at 0 s whose player then seeks to
    // 1.875 s draws what the reference draws of a world posed at 1.875 s (framed the
    // same way: the camera of the 1.875 s world is copied).
    let mut want = box_animated_at(1.875);
    let camera = *want.query::<&Camera>().single(&want).unwrap();
    let expected = lucent_reference::render(&want, 96, 72).unwrap();
    for backend in backends() {
        let mut world = box_animated_at(0.0);
        for mut c in world.query::<&mut Camera>().iter_mut(&mut world) {
            *c = camera;
        }
        let mut renderer = crate::support::strict(gpu(backend));
        renderer.render(&mut world, 96, 72).unwrap();
        for mut player in world
            .query::<&mut lucent_scene::AnimationPlayer>()
            .iter_mut(&mut world)
        {
            player.seek(1.875);
        }
        let image = renderer.render(&mut world, 96, 72).unwrap();
        let label = format!("box-animated-seeked-{}", backend.name());
        let adapter = &renderer.gpu().adapter.name;
        check_image(&label, adapter, &expected, &expected.edge_mask(), &image);
        // A player nobody touches poses nothing: the next frame uploads no byte.
        renderer.render(&mut world, 96, 72).unwrap();
        let stats = Renderer::stats(&world);
        assert_eq!(stats.bytes_uploaded, 0, "{}: {stats:?}", backend.name());
    }
}

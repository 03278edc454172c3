//! Hardening: bad components made through the API are clear errors naming the entity
//! (never NaN pixels), a frame's wgpu validation errors reach the caller, every example
//! parses and the images in `docs/` are what the code renders now (GPU, every backend).

use crate::support::accuracy::check_against_reference;
use crate::support::{backends, gpu, parse_backends, world};
use bevy_ecs::prelude::*;
use lucent_render::resources::RenderDevice;
use lucent_render::{RenderError, RenderSet, Renderer};
use lucent_scene::{Lighting, Material, MeshHandle, SceneFile, Transform};
use std::path::{Path, PathBuf};

const SHOWCASE: &str = lucent_scene::showcase::SHOWCASE_RON;

/// Spawns a cube of the showcase's mesh store with `transform` and `material`.
fn spawn_bad(w: &mut World, transform: Transform, material: Material) -> Entity {
    let mesh = *w.query::<&MeshHandle>().iter(w).next().unwrap();
    w.spawn((mesh, transform, material)).id()
}

/// `result` is `InvalidComponent` naming `name`.
fn assert_invalid<T: std::fmt::Debug>(
    result: Result<T, RenderError>,
    name: &str,
    case: &str,
    backend: lucent_render::BackendChoice,
) {
    match result {
        Err(RenderError::InvalidComponent { entity, reason }) => {
            assert_eq!(entity, name, "{case}");
            eprintln!("{case}: {reason}");
        }
        other => panic!(
            "{} {case}: expected an error, got {other:?}",
            backend.name()
        ),
    }
}

#[test]
fn bad_components_made_through_the_api_are_errors_naming_the_entity() {
    let good = Material::default();
    let cases: Vec<(&str, Transform, Material)> = vec![
        (
            "zero scale",
            Transform::IDENTITY.with_scale(glam::Vec3::new(1.0, 0.0, 1.0)),
            good,
        ),
        (
            "NaN translation",
            Transform::from_translation(glam::Vec3::new(f32::NAN, 0.0, 0.0)),
            good,
        ),
        (
            "Cook-Torrance roughness 0",
            Transform::IDENTITY,
            Material {
                lighting: Lighting::CookTorrance {
                    roughness: 0.0,
                    metallic: 0.0,
                },
                ..good
            },
        ),
        (
            "negative shininess",
            Transform::IDENTITY,
            good.with_specular(glam::Vec3::ONE, -1.0),
        ),
        ("alpha 1.5", Transform::IDENTITY, good.blended(1.5)),
        (
            "scale 1e-16 (non-zero, but its inverse overflows f32)",
            Transform::IDENTITY.with_scale(glam::Vec3::splat(1e-16)),
            good,
        ),
        (
            "non-unit rotation",
            Transform::IDENTITY.with_rotation(glam::Quat::from_xyzw(0.0, 0.0, 0.0, 2.0)),
            good,
        ),
        (
            "diffuse above 1",
            Transform::IDENTITY,
            Material {
                diffuse: glam::Vec3::splat(2.0),
                ..good
            },
        ),
        (
            "negative emissive",
            Transform::IDENTITY,
            Material {
                emissive: glam::Vec3::new(0.0, -1.0, 0.0),
                ..good
            },
        ),
        (
            "mask cutoff 2",
            Transform::IDENTITY,
            Material {
                alpha_mode: lucent_scene::AlphaMode::Mask(2.0),
                ..good
            },
        ),
    ];
    for backend in backends() {
        for (case, transform, material) in &cases {
            let mut w = world(SHOWCASE);
            let bad = spawn_bad(&mut w, *transform, *material);
            let mut renderer = crate::support::strict(gpu(backend));
            let name = format!("{bad}");
            for _ in 0..2 {
                // Reported every frame until fixed, not once.
                let result = renderer.render(&mut w, 32, 24);
                assert_invalid(result, &name, case, backend);
            }
            match lucent_reference::render(&w, 32, 24) {
                Err(lucent_reference::ExtractError::InvalidComponent { entity, .. }) => {
                    assert_eq!(entity, name, "reference, {case}")
                }
                other => panic!("reference {case}: expected an error, got {other:?}"),
            }
            // Fixed: the next frame draws, and the entity with it.
            *w.get_mut::<Transform>(bad).unwrap() = Transform::IDENTITY;
            *w.get_mut::<Material>(bad).unwrap() = Material::default();
            renderer
                .render(&mut w, 32, 24)
                .unwrap_or_else(|e| panic!("{case}, fixed: {e}"));
            // The showcase's floor, cube and two spheres, and the fixed entity.
            assert_eq!(Renderer::stats(&w).instances, 5, "{case}");
        }
    }
}

#[test]
fn bad_lights_and_ambient_made_through_the_api_are_errors() {
    use lucent_scene::{Ambient, Attenuation, DirectionalLight, PointLight, SpotLight};
    type Spawn = Box<dyn Fn(&mut World) -> Option<Entity>>;
    let cases: Vec<(&str, Spawn)> = vec![
        (
            "NaN point intensity",
            Box::new(|w| {
                Some(
                    w.spawn(PointLight::new(
                        glam::Vec3::ONE,
                        glam::Vec3::splat(f32::NAN),
                    ))
                    .id(),
                )
            }),
        ),
        (
            "zero attenuation",
            Box::new(|w| {
                let mut light = PointLight::new(glam::Vec3::ONE, glam::Vec3::ONE);
                light.attenuation = Attenuation {
                    constant: 0.0,
                    linear: 0.0,
                    quadratic: 0.0,
                    range: None,
                };
                Some(w.spawn(light).id())
            }),
        ),
        (
            "zero directional direction",
            Box::new(|w| {
                Some(
                    w.spawn(DirectionalLight {
                        shadows: None,
                        direction: glam::Vec3::ZERO,
                        intensity: glam::Vec3::ONE,
                    })
                    .id(),
                )
            }),
        ),
        (
            "spot cutoff 120°",
            Box::new(|w| {
                Some(
                    w.spawn(SpotLight {
                        shadows: None,
                        position: glam::Vec3::ONE,
                        direction: -glam::Vec3::Y,
                        cutoff_degrees: 120.0,
                        exponent: 1.0,
                        intensity: glam::Vec3::ONE,
                        attenuation: Attenuation::NONE,
                        inner_cutoff_degrees: None,
                    })
                    .id(),
                )
            }),
        ),
        (
            "spot inner cone wider than the outer one",
            Box::new(|w| {
                Some(
                    w.spawn(SpotLight {
                        shadows: None,
                        position: glam::Vec3::ONE,
                        direction: -glam::Vec3::Y,
                        cutoff_degrees: 30.0,
                        exponent: 0.0,
                        intensity: glam::Vec3::ONE,
                        attenuation: Attenuation::inverse_square(None),
                        inner_cutoff_degrees: Some(40.0),
                    })
                    .id(),
                )
            }),
        ),
        (
            "negative light range",
            Box::new(|w| {
                let mut light = PointLight::new(glam::Vec3::ONE, glam::Vec3::ONE);
                light.attenuation = Attenuation::inverse_square(Some(-1.0));
                Some(w.spawn(light).id())
            }),
        ),
        (
            "negative ambient",
            Box::new(|w| {
                w.insert_resource(Ambient(glam::Vec3::splat(-1.0)));
                None
            }),
        ),
    ];
    for backend in backends() {
        for (case, spawn) in &cases {
            let mut w = world(SHOWCASE);
            let bad = spawn(&mut w);
            let name = bad.map_or("the Ambient resource".to_owned(), |e| format!("{e}"));
            let result = crate::support::strict(gpu(backend)).render(&mut w, 32, 24);
            assert_invalid(result, &name, case, backend);
            assert!(
                matches!(
                    lucent_reference::render(&w, 32, 24),
                    Err(lucent_reference::ExtractError::InvalidComponent { .. })
                ),
                "reference, {case}"
            );
        }
    }
}

/// A bad size is the error whatever the camera, in both renderers: the size is checked
/// before the camera is read (so the error does not depend on the order of the
/// prepare systems).
#[test]
fn a_bad_size_is_reported_before_a_missing_or_extra_camera() {
    for backend in backends() {
        let mut renderer = crate::support::strict(gpu(backend));
        let too_big = renderer.gpu().device.limits().max_texture_dimension_2d + 1;
        let mut no_camera = World::new();
        let mut two_cameras = world(SHOWCASE);
        two_cameras.spawn(lucent_scene::Camera::default());
        for (w, what) in [
            (&mut no_camera, "no camera"),
            (&mut two_cameras, "two cameras"),
        ] {
            for (width, height) in [(0, 24), (32, 0), (too_big, 24)] {
                match renderer.render(w, width, height) {
                    Err(RenderError::BadSize { .. }) => {}
                    other => panic!(
                        "{} {what} {width}×{height}: expected BadSize, got {other:?}",
                        backend.name()
                    ),
                }
            }
            assert!(matches!(
                lucent_reference::render(w, 0, 24),
                Err(lucent_reference::ExtractError::BadSize { .. })
            ));
        }
    }
}

#[test]
fn an_unknown_mesh_is_the_same_error_opaque_or_blended() {
    for backend in backends() {
        for material in [Material::default(), Material::default().blended(0.5)] {
            let mut w = world(SHOWCASE);
            w.spawn((MeshHandle(99), Transform::IDENTITY, material));
            let mut renderer = crate::support::strict(gpu(backend));
            match renderer.render(&mut w, 32, 24) {
                Err(RenderError::MissingMesh { mesh: 99, .. }) => {}
                other => panic!(
                    "{} blended={}: expected MissingMesh, got {other:?}",
                    backend.name(),
                    material.is_blended()
                ),
            }
            assert!(matches!(
                lucent_reference::render(&w, 32, 24),
                Err(lucent_reference::ExtractError::MissingMesh(99))
            ));
        }
    }
}

/// A system that makes an invalid buffer (MAP_READ may only go with COPY_DST).
fn invalid_buffer(device: Res<RenderDevice>) {
    let _ = device.0.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("deliberately invalid, in a frame"),
        size: 16,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::STORAGE,
        mapped_at_creation: false,
    });
}

#[test]
fn a_validation_error_during_a_frame_fails_that_frame() {
    for backend in backends() {
        // A device of its own: the deliberate error must not reach other tests' frames.
        let gpu = lucent_render::GpuContext::new(backend).unwrap_or_else(|e| panic!("{e}"));
        let mut renderer = crate::support::strict(gpu);
        let mut w = world(SHOWCASE);
        renderer.attach(&mut w);
        w.schedule_scope(lucent_render::RenderFrame, |_, schedule| {
            schedule.add_systems(invalid_buffer.in_set(RenderSet::Queue));
        });
        match renderer.render(&mut w, 32, 24) {
            Err(RenderError::Validation(message)) => assert!(
                message.contains("deliberately invalid, in a frame"),
                "{}: {message}",
                backend.name()
            ),
            other => panic!(
                "{}: expected a validation error, got {other:?}",
                backend.name()
            ),
        }
    }
}

#[test]
#[should_panic(expected = "names no backend")]
fn an_empty_backend_list_fails_instead_of_testing_nothing() {
    parse_backends(" , ");
}

#[test]
fn named_backends_parse() {
    assert_eq!(parse_backends("gl").len(), 1);
    assert_eq!(parse_backends("vulkan, gl").len(), 2);
}

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples")
}

#[test]
fn every_example_scene_parses() {
    let mut parsed = 0;
    for entry in std::fs::read_dir(examples()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "ron") {
            let scene = SceneFile::load(&path).unwrap_or_else(|e| panic!("{e}"));
            assert!(!scene.entities.is_empty(), "{}", path.display());
            parsed += 1;
        }
    }
    assert!(parsed >= 3, "examples/*.ron: found {parsed}");
}

/// A regression pin, not an accuracy test: the images in `docs/` are what the code
/// renders today (they were made by the program, so they say nothing about
/// correctness — `every_docs_scene_matches_the_reference` does). It fails when a change
/// alters them, so the README never shows a stale picture.
#[test]
fn regression_pin_the_images_in_docs_are_what_the_code_renders_now() {
    for name in ["showcase", "glass", "lights", "shadows"] {
        let docs = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs");
        let expected = image::open(docs.join(format!("{name}.png")))
            .unwrap_or_else(|e| panic!("docs/{name}.png: {e}"))
            .to_rgba8();
        let scene = SceneFile::load(&examples().join(format!("{name}.ron")))
            .unwrap_or_else(|e| panic!("{e}"));
        for backend in backends() {
            let mut w = World::new();
            scene.spawn(&mut w);
            let actual = crate::support::strict(gpu(backend))
                .render(&mut w, expected.width(), expected.height())
                .unwrap_or_else(|e| panic!("{name}: {e}"));
            let diff = lucent_cli::diff::compare(&expected, &actual).unwrap();
            eprintln!("docs/{name}.png vs {}: {diff}", backend.name());
            assert!(
                diff.within_2 >= 0.999,
                "docs/{name}.png is stale against {}: {diff} (regenerate it with `lucent render examples/{name}.ron --out docs/{name}.png`)",
                backend.name()
            );
        }
    }
    // The glTF screenshots: `lucent render tests/data/gltf-samples/BoxTextured.gltf
    // --out docs/gltf.png --width 640 --height 480` and `lucent render
    // tests/data/gltf-materials/NormalTangentMirrorTest/NormalTangentMirrorTest.gltf
    // --shading phong --out docs/normal-map-after.png --width 640 --height 480`
    // (`normal-map-before.png` is the same command before normal maps existed, kept as
    // history).
    let docs = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs");
    for (png, model) in [
        ("gltf.png", "data/gltf-samples/BoxTextured.gltf"),
        (
            "normal-map-after.png",
            "data/gltf-materials/NormalTangentMirrorTest/NormalTangentMirrorTest.gltf",
        ),
    ] {
        let expected = image::open(docs.join(png))
            .unwrap_or_else(|e| panic!("docs/{png}: {e}"))
            .to_rgba8();
        let model = Path::new(env!("CARGO_MANIFEST_DIR")).join(model);
        let options = lucent::gltf::ImportOptions {
            shading: Some(lucent_scene::Shading::Phong),
            ..Default::default()
        };
        for backend in backends() {
            let mut w = World::new();
            lucent::gltf_world::model_world(&model, &options, &Default::default(), &mut w)
                .unwrap_or_else(|e| panic!("{e}"));
            let actual = crate::support::strict(gpu(backend))
                .render(&mut w, expected.width(), expected.height())
                .unwrap_or_else(|e| panic!("{png}: {e}"));
            let diff = lucent_cli::diff::compare(&expected, &actual).unwrap();
            assert!(
                diff.within_2 >= 0.999,
                "docs/{png} is stale against {}: {diff}",
                backend.name()
            );
        }
    }
}

/// Each scene whose picture `docs/` shows is also held to SPEC §5 against the reference
/// (the glTF one, BoxTextured, in `gltf.rs`).
#[test]
fn every_docs_scene_matches_the_reference() {
    for name in ["showcase", "glass", "lights", "shadows"] {
        let scene = SceneFile::load(&examples().join(format!("{name}.ron")))
            .unwrap_or_else(|e| panic!("{e}"));
        let make = || {
            let mut w = World::new();
            scene.spawn(&mut w);
            w
        };
        check_against_reference(&format!("docs-{name}"), make, 200, 150);
    }
}

#[test]
fn cook_torrance_with_light_and_view_nearly_equal_stays_finite() {
    // The light sits at the eye: ĥ = v̂ = ŝ, where rounding can put ĥ·v̂ above 1 and
    // an unclamped Schlick term takes pow of a negative base. Minimum roughness makes
    // the highlight as sharp as it gets.
    let scene = r#"Scene(ambient: (0.1, 0.1, 0.1),
        camera: (position: (0.0, 0.0, 4.0)),
        lights: [Point(position: (0.0, 0.0, 4.0), intensity: (1.0, 1.0, 1.0))],
        entities: [(mesh: Sphere(radius: 1.0, sectors: 64, stacks: 32),
            material: (diffuse: (0.6, 0.3, 0.2), specular: (0.9, 0.9, 0.9),
                       lighting: CookTorrance(roughness: 0.01, metallic: 0.5)))])"#;
    for shading in ["Phong", "Gouraud", "Flat"] {
        let text = scene.replace(
            "metallic: 0.5)",
            &format!("metallic: 0.5), shading: {shading}"),
        );
        check_against_reference(
            &format!("cook-torrance-light-at-eye-{shading}"),
            || world(&text),
            96,
            96,
        );
    }
}

//! Scale: instancing, change-driven uploads, culling and what `FrameStats` proves about
//! them (GPU, every backend). The scenes are `lucent_cli::scale::ScaleScene`, the scene of
//! `lucent bench scale` and of the Bevy anchor.

use crate::support::accuracy::{
    check_against_reference, check_against_reference_with, check_image_with,
};
use crate::support::{backends, gpu, world};
use bevy_ecs::prelude::*;
use lucent_cli::scale::ScaleScene;
use lucent_render::{Alpha, FrameStats, RenderOptions, Renderer};
use lucent_scene::{Material, MeshHandle, Meshes, Shading, Transform};

/// Size of one entity's record in the instance buffer (`InstanceData` in WGSL: model
/// matrix 64 B, normal matrix 48 B, material slot and padding 16 B).
const INSTANCE_BYTES: u64 = 128;

/// The scale scene of `entities` cubes (`fraction` blended), its world and a renderer.
fn setup(
    backend: lucent_render::BackendChoice,
    entities: u32,
    fraction: f32,
) -> (ScaleScene, World, Renderer) {
    let scene = ScaleScene::new(entities, fraction);
    let world = scene.world();
    (scene, world, crate::support::strict(gpu(backend)))
}

fn frame(renderer: &mut Renderer, world: &mut World, width: u32, height: u32) -> FrameStats {
    renderer
        .render_frame(world, width, height)
        .unwrap_or_else(|e| panic!("{}: {e}", renderer.gpu().adapter));
    Renderer::stats(world)
}

#[test]
fn no_blended_entity_means_no_transparent_pass_sort_or_blend_pipeline() {
    for backend in backends() {
        let (scene, mut w, mut renderer) = setup(backend, 1000, 0.0);
        for f in 0..3 {
            scene.set_frame(&mut w, f);
            let stats = frame(&mut renderer, &mut w, 64, 36);
            // The camera moves every frame: occlusion culling tests the first opaque
            // phase (and may draw a second).
            assert!(
                stats.passes_run[..2] == ["opaque", "occlusion"]
                    && stats.passes_run[2..]
                        .iter()
                        .all(|p| *p == "opaque: revealed"),
                "{}: {stats:?}",
                backend.name()
            );
            assert_eq!(stats.passes_skipped, ["transparent: nothing blended"]);
            assert!(!stats.transparent_sorted);
        }
        let keys = Renderer::pipeline_keys(&w);
        assert!(!keys.is_empty());
        assert!(
            keys.iter().all(|k| k.alpha == Alpha::Opaque),
            "{}: {keys:?}",
            backend.name()
        );
    }
}

#[test]
fn a_static_scene_uploads_nothing_and_builds_nothing_from_the_second_frame() {
    for backend in backends() {
        let (_, mut w, mut renderer) = setup(backend, 1000, 0.5);
        let first = frame(&mut renderer, &mut w, 64, 36);
        assert!(first.bytes_uploaded >= 1000 * INSTANCE_BYTES, "{first:?}");
        assert!(first.pipelines_created > 0);
        assert!(first.transparent_sorted);
        for _ in 0..4 {
            let stats = frame(&mut renderer, &mut w, 64, 36);
            assert_eq!(stats.bytes_uploaded, 0, "{}: {stats:?}", backend.name());
            assert_eq!(stats.pipelines_created, 0);
            assert!(!stats.transparent_sorted, "nothing moved: no sort");
            assert_eq!(stats.draws, first.draws);
            assert_eq!(stats.instances, first.instances);
            assert_eq!(stats.passes_run, ["opaque", "transparent"]);
        }
    }
}

/// An entity of `scene` that is blended (or not) and in view.
fn pick(w: &mut World, blended: bool) -> Entity {
    let mut query = w.query::<(Entity, &Material, &Transform)>();
    query
        .iter(w)
        .filter(|(_, m, _)| m.is_blended() == blended)
        .min_by(|a, b| {
            // Near the grid's centre, so it stays in view after a small move.
            a.2.translation
                .length()
                .total_cmp(&b.2.translation.length())
        })
        .map(|(e, ..)| e)
        .expect("the scene has such an entity")
}

#[test]
fn moving_one_of_ten_thousand_uploads_only_that_entity() {
    for backend in backends() {
        let (_, mut w, mut renderer) = setup(backend, 10_000, 0.5);
        // What one move uploads to the instance store; occlusion culling would also
        // re-test (and rewrite the draw list), as anything that moves may reveal.
        renderer.set_options(RenderOptions {
            cull_occluded: false,
            ..renderer.options()
        });
        frame(&mut renderer, &mut w, 64, 36);
        frame(&mut renderer, &mut w, 64, 36);

        let opaque = pick(&mut w, false);
        w.get_mut::<Transform>(opaque).unwrap().translation.x += 0.25;
        let stats = frame(&mut renderer, &mut w, 64, 36);
        // With cluster culling the opaque groups are queued again (the cube's kept
        // faces follow it): the draw list's changed span is uploaded too.
        let opaque_list = 4 * 5_000;
        assert!(
            stats.bytes_uploaded >= INSTANCE_BYTES
                && stats.bytes_uploaded <= INSTANCE_BYTES + opaque_list,
            "{}: an opaque move uploads its instance and at most the opaque list: {stats:?}",
            backend.name()
        );
        assert!(!stats.transparent_sorted);
        // Without it, the instance alone.
        renderer.set_options(RenderOptions {
            cull_backface_clusters: false,
            ..renderer.options()
        });
        frame(&mut renderer, &mut w, 64, 36);
        w.get_mut::<Transform>(opaque).unwrap().translation.x += 0.25;
        let stats = frame(&mut renderer, &mut w, 64, 36);
        assert_eq!(
            stats.bytes_uploaded,
            INSTANCE_BYTES,
            "{}: an opaque move uploads its instance only: {stats:?}",
            backend.name()
        );

        let blended = pick(&mut w, true);
        w.get_mut::<Transform>(blended).unwrap().translation.x += 0.25;
        let stats = frame(&mut renderer, &mut w, 64, 36);
        let transparent_list = 4 * 5_000;
        assert!(stats.transparent_sorted);
        assert!(
            stats.bytes_uploaded >= INSTANCE_BYTES
                && stats.bytes_uploaded <= INSTANCE_BYTES + transparent_list,
            "{}: a blended move uploads its instance and at most the sorted list: {stats:?}",
            backend.name()
        );
        let still = frame(&mut renderer, &mut w, 64, 36);
        assert_eq!(still.bytes_uploaded, 0);
    }
}

#[test]
fn a_camera_looking_away_draws_nothing_and_clears() {
    for backend in backends() {
        let scene = ScaleScene::new(1000, 0.5);
        let mut w = scene.world();
        scene.look_away(&mut w);
        let mut renderer = crate::support::strict(gpu(backend));
        let stats = frame(&mut renderer, &mut w, 64, 36);
        assert_eq!(stats.draws, 0, "{}: {stats:?}", backend.name());
        assert_eq!(stats.instances, 0);
        assert_eq!(stats.entities_visible, 0);
        assert_eq!(stats.entities_culled, 1000);
        assert!(!stats.transparent_sorted, "culled entities are not sorted");
        assert_eq!(stats.passes_run, ["opaque"]);
        assert_eq!(
            stats.passes_skipped,
            ["transparent: nothing blended in view"]
        );
        let image = renderer.read_image(&mut w).unwrap();
        assert!(
            image.pixels().all(|p| p.0 == [0, 0, 0, 255]),
            "{}: only the clear colour",
            backend.name()
        );
    }
}

#[test]
fn culling_keeps_everything_that_shows() {
    // Two cameras that cut the grid: one just outside it, one inside it (so boxes
    // straddle the near plane and the side planes). The culled images must still equal
    // the reference, which culls nothing.
    let scene = ScaleScene::new(1000, 0.5);
    for (case, position, target) in [
        (
            "outside",
            glam::Vec3::new(0.3, 0.2, 6.5),
            glam::Vec3::new(2.0, -1.0, 0.0),
        ),
        (
            "inside",
            glam::Vec3::new(0.3, 0.2, 1.6),
            glam::Vec3::new(2.0, -1.0, -3.0),
        ),
    ] {
        let make = || {
            let mut w = scene.world();
            let mut query = w.query::<&mut lucent_scene::Camera>();
            for mut camera in query.iter_mut(&mut w) {
                camera.position = position;
                camera.target = target;
            }
            w
        };
        let mut probe = make();
        let mut renderer = crate::support::strict(gpu(backends()[0]));
        let stats = frame(&mut renderer, &mut probe, 96, 54);
        assert!(
            stats.entities_culled > 300 && stats.entities_visible > 50,
            "{case}: the view must cut the grid: {stats:?}"
        );
        check_against_reference(&format!("scale-culled-{case}"), make, 576, 324);
    }
}

#[test]
fn a_failed_frame_loses_no_scene_change() {
    for backend in backends() {
        let (_, mut w, mut renderer) = setup(backend, 100, 0.5);
        frame(&mut renderer, &mut w, 64, 36);
        let before = Renderer::stats(&w).instances;
        // One good and one broken entity in the same frame: the frame fails...
        let (mesh, material) = w
            .query::<(&MeshHandle, &Material)>()
            .iter(&w)
            .map(|(m, mat)| (*m, *mat))
            .next()
            .unwrap();
        w.spawn((mesh, Transform::IDENTITY, material));
        let broken = w
            .spawn((MeshHandle(999), Transform::IDENTITY, Material::default()))
            .id();
        assert!(renderer.render_frame(&mut w, 64, 36).is_err());
        assert!(
            renderer.read_image(&mut w).is_err(),
            "no image to read after a failed frame"
        );
        // ...and once the broken one is gone, the good one is drawn, camera unmoved.
        w.despawn(broken);
        let stats = frame(&mut renderer, &mut w, 64, 36);
        assert_eq!(stats.instances, before + 1, "{}: {stats:?}", backend.name());
    }
}

#[test]
fn ten_thousand_blended_cubes_instanced_equal_one_draw_per_entity() {
    let scene = ScaleScene::new(10_000, 1.0);
    for backend in backends() {
        let mut batched = scene.world();
        let mut renderer = crate::support::strict(gpu(backend));
        let image = renderer.render(&mut batched, 96, 54).unwrap();
        let stats = Renderer::stats(&batched);
        assert!(stats.transparent_sorted);
        // One mesh, one pipeline: the whole back-to-front order is one instanced draw.
        assert_eq!(stats.draws, 1, "{}: {stats:?}", backend.name());
        assert_eq!(stats.instances, stats.entities_visible);

        let mut single = scene.world();
        let mut renderer = crate::support::strict(gpu(backend));
        renderer.set_options(RenderOptions {
            batching: false,
            strict: true,
            ..RenderOptions::default()
        });
        let reference_image = renderer.render(&mut single, 96, 54).unwrap();
        let single_stats = Renderer::stats(&single);
        assert_eq!(single_stats.draws, stats.entities_visible);
        let differing = image
            .pixels()
            .zip(reference_image.pixels())
            .filter(|(a, b)| a != b)
            .count();
        assert_eq!(
            differing,
            0,
            "{}: instanced and per-entity draws must give the same image",
            backend.name()
        );
    }
    // The 10 000-cube order against the reference, drawn where a cube spans about three
    // pixels (at 96 × 54 it spans 0.6 and nearly every pixel was exempt): SPEC §5 in full
    // (measured 99.904 % within 2/255, no pixel past 8/255 off the edges). Up to ~40
    // blended faces stack per pixel, so some face's edge passes near almost every pixel
    // (99 % of the covered ones, at any size): the edge cap is lifted, the rest holds.
    let (w, h) = (480, 270);
    let expected = lucent_reference::render(&scene.world(), w, h).unwrap();
    let edges = expected.edge_mask();
    for backend in backends() {
        let mut world = scene.world();
        let actual = crate::support::strict(gpu(backend))
            .render(&mut world, w, h)
            .unwrap();
        let label = format!("scale-10k-blended-{}", backend.name());
        let adapter = &gpu(backend).adapter.name;
        check_image_with(&label, adapter, &expected, &edges, &actual, 0.995);
    }
    // And at a depth where SPEC §5 holds in full. Not within the harness's edge cap:
    // every pixel of the grid looks through about ten blended cube faces, and some
    // face's edge passes within a pixel of nearly every pixel (98 % of the covered ones
    // at 256 × 144, and as much at any size, since the faces scale with the image), so
    // the mask is allowed to cover it; what is off it (2 %) holds SPEC §5 in full.
    check_against_reference_with(
        "scale-1k-blended",
        || ScaleScene::new(1000, 1.0).world(),
        256,
        144,
        0.99,
    );
}

#[test]
fn adding_a_new_shading_model_at_run_time_creates_exactly_one_pipeline() {
    for backend in backends() {
        let (_, mut w, mut renderer) = setup(backend, 100, 0.0);
        frame(&mut renderer, &mut w, 64, 36);
        frame(&mut renderer, &mut w, 64, 36);
        let mesh = *w.query::<&MeshHandle>().iter(&w).next().unwrap();
        w.spawn((
            mesh,
            Transform::IDENTITY,
            Material::colored(glam::Vec3::new(0.5, 0.5, 0.5), Shading::Gouraud),
        ));
        let stats = frame(&mut renderer, &mut w, 64, 36);
        assert_eq!(stats.pipelines_created, 1, "{}: {stats:?}", backend.name());
        let stats = frame(&mut renderer, &mut w, 64, 36);
        assert_eq!(stats.pipelines_created, 0);
    }
}

#[test]
fn removed_entities_free_their_slots() {
    for backend in backends() {
        let (_, mut w, mut renderer) = setup(backend, 200, 0.5);
        let first = frame(&mut renderer, &mut w, 64, 36);
        assert_eq!(Renderer::memory(&w).entities, 200);
        let victims: Vec<Entity> = w
            .query_filtered::<Entity, With<MeshHandle>>()
            .iter(&w)
            .step_by(3)
            .collect();
        assert!(victims.len() == 67);
        for &e in &victims {
            w.despawn(e);
        }
        let stats = frame(&mut renderer, &mut w, 64, 36);
        assert_eq!(Renderer::memory(&w).entities, 133, "{}", backend.name());
        assert_eq!(stats.entities_visible + stats.entities_culled, 133);
        // Every third entity alternates blended and opaque: both kinds were removed.
        assert!(stats.transparent_sorted, "blended members left: re-sorted");
        // Freed slots are reused: 67 new entities take no new instance memory.
        let before = Renderer::memory(&w);
        let (mesh, material) = w
            .query::<(&MeshHandle, &Material)>()
            .iter(&w)
            .map(|(m, mat)| (*m, *mat))
            .next()
            .unwrap();
        for i in 0..67 {
            w.spawn((
                mesh,
                Transform::from_translation(glam::Vec3::new(i as f32 * 0.1, 0.0, 0.0)),
                material,
            ));
        }
        frame(&mut renderer, &mut w, 64, 36);
        let after = Renderer::memory(&w);
        assert_eq!(after.entities, 200);
        // (Same mesh, an existing material: no new material slot either.)
        assert_eq!(after.gpu_bytes, before.gpu_bytes, "{}", backend.name());
        assert!(first.instances > 0);
    }
}

#[test]
fn scene_file_primitives_share_one_mesh_and_instance() {
    let mut ron = String::from(
        "Scene(camera: (position: (0.0, 30.0, 60.0), target: (0.0, 0.0, 0.0)), lights: [Directional(direction: (0.0, -1.0, -1.0), intensity: (1.0, 1.0, 1.0))], entities: [",
    );
    for i in 0..10_000 {
        let (x, z) = ((i % 100) as f32 - 50.0, (i / 100) as f32 - 50.0);
        ron.push_str(&format!(
            "(mesh: Cube(size: 0.5), transform: (translation: ({x}, 0.0, {z}))),"
        ));
    }
    ron.push_str("])");
    let mut w = world(&ron);
    assert_eq!(
        w.resource::<Meshes>().len(),
        1,
        "10 000 identical cubes, one mesh"
    );
    for backend in backends() {
        let mut renderer = crate::support::strict(gpu(backend));
        // Cluster culling would draw each set of kept faces apart (tested in
        // `culling.rs`): here, the sharing alone.
        renderer.set_options(RenderOptions {
            cull_backface_clusters: false,
            ..renderer.options()
        });
        let stats = frame(&mut renderer, &mut w, 64, 36);
        assert_eq!(stats.draws, 1, "{}: {stats:?}", backend.name());
        assert_eq!(stats.instances, stats.entities_visible);
        // The second backend renders the same world with a device of its own: every
        // entity is uploaded again.
        assert!(stats.entities_visible > 1000);
        assert!(
            stats.bytes_uploaded >= stats.entities_visible as u64 * INSTANCE_BYTES,
            "{}: {stats:?}",
            backend.name()
        );
    }
}

#[test]
fn a_material_without_specular_uses_a_pipeline_without_the_specular_term() {
    let scene = |specular: &str, lighting: &str| {
        format!(
            r#"Scene(lights: [Directional(direction: (0.0, -1.0, -1.0), intensity: (1.0, 1.0, 1.0))],
            entities: [(mesh: Cube(size: 1.0), material: (specular: {specular}, shininess: 8.0, lighting: {lighting}))])"#
        )
    };
    for backend in backends() {
        for (specular, lighting, expected) in [
            ("(0.0, 0.0, 0.0)", "Phong", false),
            ("(0.0, 0.0, 0.0)", "BlinnPhong", false),
            ("(0.5, 0.5, 0.5)", "Phong", true),
            // Cook-Torrance's Fresnel term is non-zero even for ρ_sp = 0.
            (
                "(0.0, 0.0, 0.0)",
                "CookTorrance(roughness: 0.5, metallic: 0.0)",
                true,
            ),
        ] {
            let mut w = crate::support::world(&scene(specular, lighting));
            let mut renderer = crate::support::strict(gpu(backend));
            frame(&mut renderer, &mut w, 32, 24);
            let keys = Renderer::pipeline_keys(&w);
            assert_eq!(keys.len(), 1);
            assert_eq!(
                keys[0].specular,
                expected,
                "{} {lighting} {specular}",
                backend.name()
            );
        }
    }
}

//! Cluster back-face culling (`RenderOptions::cull_backface_clusters`): every image
//! equals the one drawing every triangle, byte for byte, on every backend — the
//! many-cubes scene at several orbit angles, every transparency mode, MSAA, shadows,
//! mirrored, two-sided, orthographic and skinned instances, instances that move — and
//! the triangles it keeps from the rasteriser are the ones counted by hand.

use crate::support::{assert_identical, backends, gpu, set_cameras};
use bevy_ecs::prelude::*;
use glam::{Quat, Vec3, Vec4};
use image::RgbaImage;
use lucent_cli::scale::ScaleScene;
use lucent_render::{FrameStats, RenderOptions, Renderer};
use lucent_scene::{
    Ambient, Camera, ClearColor, DirectionalLight, Material, Meshes, PointLight, Projection,
    Shading, ShadowSettings, Transform, TransparencyMode, primitives,
};

/// Renders `world` with cluster culling on, then off (same renderer: the options
/// change re-queues everything); returns both frames' images and statistics.
fn on_and_off(
    renderer: &mut Renderer,
    world: &mut World,
    size: (u32, u32),
) -> [(RgbaImage, FrameStats); 2] {
    [true, false].map(|on| {
        renderer.set_options(RenderOptions {
            cull_backface_clusters: on,
            // Occlusion culling has tests of its own (`occlusion.rs`).
            cull_occluded: false,
            ..renderer.options()
        });
        let image = renderer
            .render(world, size.0, size.1)
            .unwrap_or_else(|e| panic!("{}: {e}", renderer.gpu().adapter));
        (image, Renderer::stats(world))
    })
}

#[test]
fn the_many_cubes_are_the_same_at_every_angle_with_half_the_triangles() {
    for (backend, fraction) in backends().into_iter().flat_map(|b| [(b, 0.0), (b, 0.5)]) {
        let scene = ScaleScene::new(4096, fraction);
        let mut world = scene.world();
        let mut renderer = crate::support::strict(gpu(backend));
        for frame in [0, 90, 250, 400, 620] {
            scene.set_frame(&mut world, frame);
            let [(on, culled), (off, whole)] = on_and_off(&mut renderer, &mut world, (192, 108));
            assert_identical(
                &format!("orbit frame {frame}"),
                &renderer.gpu().adapter,
                &on,
                &off,
            );
            assert_eq!(
                culled.triangles, whole.triangles,
                "the same entities are drawn"
            );
            assert_eq!(whole.triangles_submitted, whole.triangles);
            assert_eq!(whole.clusters_culled_backface, 0);
            // Three of a cube's six faces face away from any eye outside it; the
            // altitude rule keeps those that are small or nearly edge-on on screen
            // (at this size, faces seen within about 13° of their plane). Blended
            // cubes, one draw back to front, keep what any of them keeps.
            let kept = culled.triangles_submitted as f64 / culled.triangles as f64;
            let most = if fraction == 0.0 { 0.7 } else { 0.85 };
            assert!(
                (0.5..most).contains(&kept),
                "frame {frame}: {kept:.3} of the triangles submitted ({culled:?})"
            );
            assert_eq!(
                culled.triangles - culled.triangles_submitted,
                2 * culled.clusters_culled_backface as u64,
                "a cube's cluster is one face: two triangles"
            );
        }
    }
}

#[test]
fn every_transparency_mode_msaa_and_shadows_are_unchanged() {
    let modes = [
        TransparencyMode::SortedBackToFront,
        TransparencyMode::Unsorted,
        TransparencyMode::SortedTriangles,
        TransparencyMode::DepthPeeling { layers: 4 },
        TransparencyMode::WeightedBlended,
    ];
    for backend in backends() {
        let scene = ScaleScene::new(512, 0.5).with_shadows(true);
        let mut world = scene.world();
        scene.set_frame(&mut world, 30);
        let mut renderer = crate::support::strict(gpu(backend));
        for mode in modes {
            // Multisampling works with the sorting modes only.
            let samples: &[u32] = if mode.is_order_independent() {
                &[1]
            } else {
                &[1, 4]
            };
            for &msaa in samples {
                set_cameras(&mut world, |c| {
                    c.transparency = mode;
                    c.msaa = msaa;
                });
                let [(on, culled), (off, _)] = on_and_off(&mut renderer, &mut world, (128, 96));
                assert_identical(
                    &format!("{mode:?}, msaa {msaa}"),
                    &renderer.gpu().adapter,
                    &on,
                    &off,
                );
                assert!(culled.clusters_culled_backface > 0, "{mode:?}: {culled:?}");
            }
        }
    }
}

fn two_sided(material: Material) -> Material {
    Material {
        two_sided: true,
        ..material
    }
}

/// One cube of edge 1 at the origin under one light, seen by `camera`.
fn one_cube(material: Material, camera: Camera) -> World {
    let mut world = World::new();
    world.insert_resource(ClearColor(Vec4::new(0.1, 0.1, 0.1, 1.0)));
    world.insert_resource(Ambient(Vec3::splat(0.2)));
    let mut meshes = Meshes::default();
    let cube = meshes.add(primitives::cube(1.0).unwrap());
    world.insert_resource(meshes);
    world.spawn((cube, Transform::default(), material));
    world.spawn(DirectionalLight {
        shadows: None,
        direction: Vec3::new(-1.0, -2.0, -1.5),
        intensity: Vec3::ONE,
    });
    world.spawn(camera);
    world
}

#[test]
fn a_cube_submits_the_faces_that_face_the_eye() {
    let corner = Camera {
        position: Vec3::new(3.0, 2.5, 2.0),
        target: Vec3::ZERO,
        ..Camera::default()
    };
    let head_on = Camera {
        position: Vec3::new(0.0, 0.0, 4.0),
        ..corner
    };
    let opaque = Material::colored(Vec3::new(0.8, 0.3, 0.2), Shading::Phong);
    // (camera, material, triangles submitted, clusters culled), counted by hand: the
    // face with outward normal n (its plane n · p = 1/2) faces the eye e iff
    // n · e > 1/2. From the corner (3, 2.5, 2) that is +x, +y and +z; from (0, 0, 4)
    // only +z — the eye lies between the planes of the four side faces, behind each.
    // A two-sided blended cube draws its back faces, then its front faces: each
    // draw leaves out the other three faces.
    let cases = [
        (corner, opaque, 6, 3),
        (head_on, opaque, 2, 5),
        (corner, opaque.blended(0.5), 6, 3),
        (head_on, opaque.blended(0.5), 2, 5),
        (corner, two_sided(opaque.blended(0.5)), 12, 6),
        (corner, two_sided(opaque), 12, 0),
    ];
    for backend in backends() {
        let mut renderer = crate::support::strict(gpu(backend));
        for (i, (camera, material, submitted, clusters)) in cases.into_iter().enumerate() {
            let mut world = one_cube(material, camera);
            let [(on, culled), (off, whole)] = on_and_off(&mut renderer, &mut world, (96, 96));
            assert_identical(&format!("case {i}"), &renderer.gpu().adapter, &on, &off);
            let twice = if material.two_sided && material.is_blended() {
                2
            } else {
                1
            };
            assert_eq!(whole.triangles, 12 * twice, "case {i}");
            assert_eq!(culled.triangles, 12 * twice, "case {i}");
            assert_eq!(
                (culled.triangles_submitted, culled.clusters_culled_backface),
                (submitted, clusters),
                "case {i}: {culled:?}"
            );
        }
    }
}

/// Spheres (many clusters: per-cluster draws for opaque ones, whole blended draws) and
/// cubes, mirrored, stretched, rotated, two-sided and blended, under shadows.
fn mixed_world() -> World {
    let mut world = World::new();
    world.insert_resource(ClearColor(Vec4::new(0.05, 0.05, 0.1, 1.0)));
    world.insert_resource(Ambient(Vec3::splat(0.15)));
    let mut meshes = Meshes::default();
    let cube = meshes.add(primitives::cube(1.0).unwrap());
    let sphere = meshes.add(primitives::sphere(0.6, 32, 16).unwrap());
    world.insert_resource(meshes);
    let base = Material::colored(Vec3::new(0.7, 0.6, 0.3), Shading::Phong)
        .with_specular(Vec3::splat(0.4), 24.0);
    let materials = [
        base,
        base.blended(0.6),
        two_sided(base.blended(0.5)),
        two_sided(base),
        Material::colored(Vec3::new(0.3, 0.7, 0.4), Shading::Flat),
        Material::colored(Vec3::new(0.3, 0.5, 0.8), Shading::Gouraud).blended(0.7),
    ];
    for i in 0..24 {
        let mesh = if i % 3 == 0 { sphere } else { cube };
        // Independent of the material's and mesh's indices, so every material is seen
        // mirrored too.
        let scale = match (i / 6) % 4 {
            0 => Vec3::ONE,
            1 => Vec3::new(-1.0, 1.0, 1.0),
            2 => Vec3::new(1.6, 0.5, 0.9),
            _ => Vec3::new(0.7, -0.7, -0.7),
        };
        let transform = Transform {
            translation: Vec3::new((i % 6) as f32 * 1.7 - 4.2, (i / 6) as f32 * 1.5 - 2.2, 0.0),
            rotation: Quat::from_euler(glam::EulerRot::XYZ, i as f32 * 0.7, i as f32 * 0.3, 0.2),
            scale,
        };
        world.spawn((mesh, transform, materials[i % materials.len()]));
    }
    world.spawn(DirectionalLight {
        shadows: Some(ShadowSettings::default()),
        direction: Vec3::new(-0.5, -1.0, -0.8),
        intensity: Vec3::splat(0.8),
    });
    world.spawn(PointLight::new(Vec3::new(0.0, 3.0, 4.0), Vec3::splat(0.5)));
    world.spawn(Camera {
        position: Vec3::new(2.0, 1.5, 9.0),
        target: Vec3::ZERO,
        ..Camera::default()
    });
    world
}

#[test]
fn mirrored_stretched_two_sided_and_orthographic_instances_are_unchanged() {
    for backend in backends() {
        let mut renderer = crate::support::strict(gpu(backend));
        let mut world = mixed_world();
        let orthographic = Projection::Orthographic {
            height: 7.0,
            near: 0.1,
            far: 40.0,
        };
        for (case, projection) in [("perspective", None), ("orthographic", Some(orthographic))] {
            if let Some(p) = projection {
                set_cameras(&mut world, |c| c.projection = p);
            }
            for msaa in [1, 4] {
                set_cameras(&mut world, |c| c.msaa = msaa);
                let [(on, culled), (off, _)] = on_and_off(&mut renderer, &mut world, (160, 120));
                assert_identical(
                    &format!("{case}, msaa {msaa}"),
                    &renderer.gpu().adapter,
                    &on,
                    &off,
                );
                // Most triangles are the spheres', half of them two-sided opaque
                // (nothing to leave out); clusters near a silhouette stay undecided.
                assert!(
                    culled.triangles_submitted < culled.triangles
                        && culled.clusters_culled_backface >= 20,
                    "{case}: {culled:?}"
                );
            }
        }
    }
}

#[test]
fn moving_instances_take_their_kept_clusters_along() {
    for backend in backends() {
        let mut renderer = crate::support::strict(gpu(backend));
        let mut culled_world = mixed_world();
        let mut whole_world = mixed_world();
        renderer.set_options(RenderOptions {
            cull_backface_clusters: true,
            ..renderer.options()
        });
        let mut whole_renderer = crate::support::strict(gpu(backend));
        whole_renderer.set_options(RenderOptions {
            cull_backface_clusters: false,
            ..whole_renderer.options()
        });
        // The camera keeps still; the instances turn a quarter turn per frame, so
        // their back faces come round to the front.
        for frame in 0..4 {
            for world in [&mut culled_world, &mut whole_world] {
                let mut query = world.query::<&mut Transform>();
                for mut t in query.iter_mut(world) {
                    t.rotation = Quat::from_rotation_y(std::f32::consts::FRAC_PI_2) * t.rotation;
                }
            }
            let on = renderer.render(&mut culled_world, 128, 96).unwrap();
            let culled = Renderer::stats(&culled_world);
            let off = whole_renderer.render(&mut whole_world, 128, 96).unwrap();
            assert_identical(
                &format!("frame {frame}"),
                &renderer.gpu().adapter,
                &on,
                &off,
            );
            assert!(
                culled.clusters_culled_backface > 0,
                "frame {frame}: {culled:?}"
            );
        }
    }
}

#[test]
fn a_big_mesh_draws_only_its_runs_of_front_facing_clusters() {
    for backend in backends() {
        let mut renderer = crate::support::strict(gpu(backend));
        let mut world = World::new();
        world.insert_resource(Ambient(Vec3::splat(0.2)));
        let mut meshes = Meshes::default();
        // 512 sectors × 64 stacks: 64 512 triangles, far more clusters than a subset
        // table holds, in rings long enough (each splits into about two runs of kept
        // clusters) that the runs are worth their draws.
        let sphere = meshes.add(primitives::sphere(1.0, 512, 64).unwrap());
        world.insert_resource(meshes);
        let material = Material::colored(Vec3::new(0.8, 0.5, 0.3), Shading::Phong);
        world.spawn((sphere, Transform::default(), material));
        world.spawn(PointLight::new(Vec3::new(2.0, 3.0, 4.0), Vec3::ONE));
        world.spawn(Camera {
            position: Vec3::new(0.5, 0.8, 3.5),
            target: Vec3::ZERO,
            ..Camera::default()
        });
        // Large enough that the thin triangles (1/512 of a turn wide) are over a pixel
        // tall on screen where they face the eye, so the altitude rule decides most.
        let [(on, culled), (off, whole)] = on_and_off(&mut renderer, &mut world, (512, 512));
        assert_identical("a big sphere", &renderer.gpu().adapter, &on, &off);
        assert_eq!(whole.draws, 1);
        // Per run of kept clusters: several draws, and much of the far half left out
        // (65 % submitted on both backends here).
        assert!(culled.draws > 1, "{culled:?}");
        assert!(
            culled.triangles_submitted * 10 < culled.triangles * 8,
            "{culled:?}"
        );
    }
}

#[test]
fn skinned_instances_are_drawn_whole() {
    for backend in backends() {
        let mut renderer = crate::support::strict(gpu(backend));
        let (mut world, _) = crate::deform::bent_strip(Shading::Phong, 0.8, 8);
        let [(on, culled), (off, whole)] = on_and_off(&mut renderer, &mut world, (96, 96));
        assert_identical("skinned strip", &renderer.gpu().adapter, &on, &off);
        assert!(whole.triangles > 0);
        assert_eq!(culled.triangles, whole.triangles);
        assert_eq!(culled.triangles_submitted, culled.triangles, "{culled:?}");
        assert_eq!(culled.clusters_culled_backface, 0);
    }
}

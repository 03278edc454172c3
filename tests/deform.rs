//! Skinning and morph targets (lucent_scene::deform): vertex positions worked out by
//! hand, both GPU backends against the reference, posed bounds, bad input and change
//! detection.

use crate::support::accuracy::{check_against_reference, check_image};
use crate::support::{backends, gpu};
use bevy_ecs::prelude::*;
use glam::{DVec3, Mat4, Quat, Vec3};
use lucent_render::{RenderError, Renderer};
use lucent_scene::deform::DeformError;
use lucent_scene::{
    Ambient, Camera, ChildOf, Material, Mesh, MeshHandle, Meshes, MorphWeights, PointLight,
    Shading, SkinnedMesh, Transform, WorldBounds,
};
use std::sync::Arc;

/// A strip in the z = 0 plane along x from 0 to 2, `columns` vertices per row, rows at
/// y = ±0.25, facing +z; joint weights blend linearly from joint 0 (x ≤ 0) to joint 1
/// (x ≥ 2) through (½, ½) at x = 1.
fn strip(columns: u32) -> Mesh {
    let mut positions = Vec::new();
    let mut joints = Vec::new();
    let mut weights = Vec::new();
    for c in 0..columns {
        let x = 2.0 * c as f32 / (columns - 1) as f32;
        for y in [-0.25, 0.25] {
            positions.push(Vec3::new(x, y, 0.0));
            joints.push([0, 1, 0, 0]);
            weights.push([1.0 - x / 2.0, x / 2.0, 0.0, 0.0]);
        }
    }
    let mut indices = Vec::new();
    for c in 0..columns - 1 {
        let (a, b, d, e) = (2 * c, 2 * c + 1, 2 * c + 2, 2 * c + 3);
        indices.extend([a, d, e, a, e, b]);
    }
    let normals = vec![Vec3::Z; positions.len()];
    Mesh::new("strip", positions, normals, indices)
        .unwrap()
        .with_skin(joints, weights)
        .unwrap()
}

fn lit_world(camera: Vec3) -> World {
    let mut w = World::new();
    w.insert_resource(Ambient(Vec3::splat(0.15)));
    w.spawn(PointLight::new(Vec3::new(1.0, 1.5, 3.0), Vec3::ONE));
    w.spawn(Camera {
        position: camera,
        target: Vec3::new(1.0, 0.4, 0.0),
        ..Camera::default()
    });
    w
}

/// Two joints: joint 0 at the origin, joint 1 its child at x = 1 turned `bend` about z.
/// The strip's entity itself is placed far away: a skinned mesh ignores its own
/// transform (glTF), so that must not show.
pub(crate) fn bent_strip(shading: Shading, bend: f32, columns: u32) -> (World, Entity) {
    let mut w = lit_world(Vec3::new(1.0, 0.4, 4.0));
    let mut meshes = Meshes::default();
    let mesh = meshes.add(strip(columns));
    w.insert_resource(meshes);
    let root = w.spawn(Transform::IDENTITY).id();
    let elbow = w
        .spawn((
            Transform::from_translation(Vec3::X).with_rotation(Quat::from_rotation_z(bend)),
            ChildOf(root),
        ))
        .id();
    let material =
        Material::colored(Vec3::new(0.8, 0.5, 0.3), shading).with_specular(Vec3::splat(0.3), 16.0);
    let strip = w
        .spawn((
            mesh,
            Material {
                two_sided: true,
                ..material
            },
            Transform::from_translation(Vec3::new(50.0, 0.0, 0.0)),
            SkinnedMesh {
                joints: vec![root, elbow],
                inverse_bind_matrices: Arc::from([
                    Mat4::IDENTITY,
                    Mat4::from_translation(-Vec3::X),
                ]),
            },
        ))
        .id();
    (w, strip)
}

fn reference_positions(world: &World) -> Vec<DVec3> {
    let snapshot = lucent_reference::extract::extract(world, 1.0).unwrap();
    snapshot.draws[0].positions.clone()
}

#[test]
fn two_joints_bend_a_strip_to_the_hand_computed_positions() {
    let (mut world, strip) = bent_strip(Shading::Phong, std::f32::consts::FRAC_PI_2, 3);
    // Joint 1's matrix is T(1,0,0)·Rz(90°)·T(−1,0,0): (x, y) → (1 − y, x − 1).
    // x = 0 (joint 0 only) stays; x = 2 (joint 1 only) goes to (1 − y, 1); x = 1 is
    // half of each: ½(1, y) + ½(1 − y, 0) = (1 − y/2, y/2).
    let expected = [
        (0.0, -0.25),
        (0.0, 0.25),
        (1.125, -0.125),
        (0.875, 0.125),
        (1.25, 1.0),
        (0.75, 1.0),
    ];
    let got = reference_positions(&world);
    for (p, (x, y)) in got.iter().zip(expected) {
        assert!(
            (p.x - x).abs() < 1e-6 && (p.y - y).abs() < 1e-6 && p.z.abs() < 1e-6,
            "{p} vs ({x}, {y}, 0)"
        );
    }
    // The posed bounds: the union of each joint's vertices under its matrix, worked out
    // by hand — joint 0: x ∈ [0, 1], y ∈ [−¼, ¼]; joint 1 moves x ∈ [1, 2] to
    // x ∈ [¾, 1¼], y ∈ [0, 1]. They hold every posed vertex.
    lucent_scene::pose_world(&mut world);
    let mut schedule = Schedule::default();
    schedule.add_systems(lucent_scene::update_world_bounds);
    schedule.run(&mut world);
    let bounds = world.get::<WorldBounds>(strip).unwrap().0;
    assert!(
        (bounds.min - Vec3::new(0.0, -0.25, 0.0))
            .abs()
            .max_element()
            < 1e-6,
        "{bounds:?}"
    );
    assert!(
        (bounds.max - Vec3::new(1.25, 1.0, 0.0)).abs().max_element() < 1e-6,
        "{bounds:?}"
    );
    for p in &got {
        let p = p.as_vec3();
        assert!(p.cmpge(bounds.min - 1e-6).all() && p.cmple(bounds.max + 1e-6).all());
    }
}

#[test]
fn a_skinned_strip_matches_the_reference_in_every_shading_on_every_backend() {
    for shading in Shading::ALL {
        for bend in [0.0, 0.7, -1.2] {
            check_against_reference(
                &format!("skinned-strip-{}-{bend}", shading.name()),
                || bent_strip(shading, bend, 9).0,
                96,
                80,
            );
        }
    }
}

/// A unit quad in z = 0 whose single morph target moves vertex 2 (the (1, 1) corner)
/// by (0, 0.5, 0.25) and turns its normal.
fn morph_quad() -> Mesh {
    let positions = vec![
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(1.0, 1.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
    ];
    let mut offsets = vec![Vec3::ZERO; 4];
    offsets[2] = Vec3::new(0.0, 0.5, 0.25);
    let mut normal_offsets = vec![Vec3::ZERO; 4];
    normal_offsets[2] = Vec3::new(0.0, -0.5, 0.0);
    Mesh::new("quad", positions, vec![Vec3::Z; 4], vec![0, 1, 2, 0, 2, 3])
        .unwrap()
        .with_morph_targets(vec![(offsets, Some(normal_offsets))])
        .unwrap()
}

pub(crate) fn morphed(shading: Shading, weight: f32) -> (World, Entity) {
    let mut w = lit_world(Vec3::new(0.6, 0.6, 3.0));
    let mut meshes = Meshes::default();
    let mesh = meshes.add(morph_quad());
    w.insert_resource(meshes);
    let e = w
        .spawn((
            mesh,
            Material::colored(Vec3::new(0.3, 0.6, 0.8), shading),
            Transform::from_translation(Vec3::new(0.2, -0.3, 0.0)),
            MorphWeights(vec![weight]),
        ))
        .id();
    (w, e)
}

#[test]
fn a_morph_target_moves_one_vertex_by_its_weighted_offset() {
    let (mut world, e) = morphed(Shading::Phong, 0.5);
    let got = reference_positions(&world);
    // Placed by the entity's transform (no skin): (0.2, −0.3, 0) + p + ½ Δp.
    let want = [
        (0.2, -0.3, 0.0),
        (1.2, -0.3, 0.0),
        (1.2, 0.95, 0.125),
        (0.2, 0.7, 0.0),
    ];
    for (p, (x, y, z)) in got.iter().zip(want) {
        assert!((*p - DVec3::new(x, y, z)).abs().max_element() < 1e-6, "{p}");
    }
    let normals = &lucent_reference::extract::extract(&world, 1.0)
        .unwrap()
        .draws[0]
        .normals;
    assert!(
        (normals[2] - DVec3::new(0.0, -0.25, 1.0))
            .abs()
            .max_element()
            < 1e-6
    );
    lucent_scene::pose_world(&mut world);
    let mut schedule = Schedule::default();
    schedule.add_systems(lucent_scene::update_world_bounds);
    schedule.run(&mut world);
    // The box grows by the weighted offset box: y up to 0.7 + 0.25, z up to 0.125.
    let b = world.get::<WorldBounds>(e).unwrap().0;
    assert!(
        (b.max - Vec3::new(1.2, 0.95, 0.125)).abs().max_element() < 1e-6,
        "{b:?}"
    );
    assert!(
        (b.min - Vec3::new(0.2, -0.3, 0.0)).abs().max_element() < 1e-6,
        "{b:?}"
    );
}

#[test]
fn a_morphed_quad_matches_the_reference_in_every_shading_on_every_backend() {
    for shading in Shading::ALL {
        for weight in [0.0, 0.5, 1.0, -0.6] {
            check_against_reference(
                &format!("morph-quad-{}-{weight}", shading.name()),
                || morphed(shading, weight).0,
                80,
                80,
            );
        }
    }
}

#[test]
fn many_skinned_strips_share_one_instanced_draw_and_each_follows_its_skeleton() {
    // Eight strips sharing one mesh, each bent by its own skeleton.
    let make = || {
        let (mut w, first) = bent_strip(Shading::Gouraud, 0.3, 5);
        let mesh = *w.get::<MeshHandle>(first).unwrap();
        let material = *w.get::<Material>(first).unwrap();
        for i in 1..8 {
            let root = w
                .spawn(Transform::from_translation(Vec3::new(
                    0.0,
                    0.0,
                    -0.4 * i as f32,
                )))
                .id();
            let elbow = w
                .spawn((
                    Transform::from_translation(Vec3::X)
                        .with_rotation(Quat::from_rotation_z(0.3 + 0.15 * i as f32)),
                    ChildOf(root),
                ))
                .id();
            w.spawn((
                mesh,
                material,
                Transform::IDENTITY,
                SkinnedMesh {
                    joints: vec![root, elbow],
                    inverse_bind_matrices: Arc::from([
                        Mat4::IDENTITY,
                        Mat4::from_translation(-Vec3::X),
                    ]),
                },
            ));
        }
        w
    };
    check_against_reference("skinned-strips-instanced", make, 288, 240);
    let mut world = make();
    let mut renderer = crate::support::strict(gpu(backends()[0]));
    renderer.render(&mut world, 96, 80).unwrap();
    let stats = Renderer::stats(&world);
    assert_eq!((stats.draws, stats.instances), (1, 8), "{stats:?}");
}

#[test]
fn a_still_skeleton_uploads_nothing_and_a_moved_joint_uploads_its_skin() {
    for backend in backends() {
        let (mut world, _) = bent_strip(Shading::Phong, 0.5, 5);
        let mut renderer = crate::support::strict(gpu(backend));
        renderer.render(&mut world, 160, 160).unwrap();
        renderer.render(&mut world, 160, 160).unwrap();
        let still = Renderer::stats(&world).bytes_uploaded;
        assert_eq!(still, 0, "{}", backend.name());
        // Turn the elbow: the two joint matrices (128 bytes) and the instance (128
        // bytes) change, and nothing else.
        let mut q = world.query_filtered::<&mut Transform, With<ChildOf>>();
        for mut t in q.iter_mut(&mut world) {
            t.rotation = Quat::from_rotation_z(0.9);
        }
        let moved = renderer.render(&mut world, 160, 160).unwrap();
        let stats = Renderer::stats(&world);
        assert!(
            stats.bytes_uploaded > 0 && stats.bytes_uploaded <= 256,
            "{}: {stats:?}",
            backend.name()
        );
        let expected = lucent_reference::render(&world, 160, 160).unwrap();
        let label = format!("skin-elbow-turned-{}", backend.name());
        let adapter = &renderer.gpu().adapter.name;
        check_image(&label, adapter, &expected, &expected.edge_mask(), &moved);
    }
}

#[test]
fn bad_skins_and_weights_are_typed_errors_in_both_renderers() {
    // Weights that do not sum to 1, or are negative.
    let p = vec![Vec3::ZERO, Vec3::X, Vec3::Y];
    let base = Mesh::new("tri", p, vec![Vec3::Z; 3], vec![0, 1, 2]).unwrap();
    for w in [
        [0.5, 0.2, 0.0, 0.0],
        [1.5, -0.5, 0.0, 0.0],
        [f32::NAN, 1.0, 0.0, 0.0],
    ] {
        let err = base
            .clone()
            .with_skin(vec![[0, 1, 0, 0]; 3], vec![w; 3])
            .unwrap_err();
        assert!(matches!(err, DeformError::Weights { at: 0, .. }), "{err}");
    }
    let err = base
        .clone()
        .with_skin(vec![[0; 4]; 2], vec![[1.0, 0.0, 0.0, 0.0]; 2]);
    assert!(
        matches!(err, Err(DeformError::Count { count: 2, .. })),
        "{err:?}"
    );
    let err = base
        .clone()
        .with_morph_targets(vec![(vec![Vec3::ZERO, Vec3::NAN, Vec3::ZERO], None)]);
    assert!(
        matches!(err, Err(DeformError::NotFinite { at: 1, .. })),
        "{err:?}"
    );

    // A joint index past the skin's joints; a morph weight count that does not match;
    // a NaN weight: each an InvalidComponent naming the entity, in both renderers.
    type Breakage = Box<dyn Fn(&mut World, Entity)>;
    let cases: Vec<(&str, Breakage)> = vec![
        (
            "uses joint index 1 but its skin has 1 joints",
            Box::new(|w: &mut World, e| {
                let mut skin = w.get_mut::<SkinnedMesh>(e).unwrap();
                skin.joints.truncate(1);
                skin.inverse_bind_matrices = Arc::from([Mat4::IDENTITY]);
            }),
        ),
        (
            "2 morph weights for the 1 morph targets",
            Box::new(|w: &mut World, e| {
                w.entity_mut(e).insert(MorphWeights(vec![0.5, 0.5]));
            }),
        ),
    ];
    for (message, break_it) in &cases {
        for backend in backends() {
            let (mut world, e) = if message.contains("morph") {
                morphed(Shading::Flat, 0.5)
            } else {
                bent_strip(Shading::Flat, 0.5, 3)
            };
            break_it(&mut world, e);
            match lucent_reference::render(&world, 96, 96).map(|_| "an image") {
                Err(lucent_reference::ExtractError::InvalidComponent { reason, .. }) => {
                    assert!(reason.contains(message), "{reason}")
                }
                other => panic!("reference: {other:?}"),
            }
            let mut renderer = crate::support::strict(gpu(backend));
            match renderer.render(&mut world, 96, 96).map(|_| "an image") {
                Err(RenderError::InvalidComponent { reason, .. }) => {
                    assert!(reason.contains(message), "{}: {reason}", backend.name())
                }
                other => panic!("{}: {other:?}", backend.name()),
            }
        }
    }
    let (mut world, e) = morphed(Shading::Phong, f32::NAN);
    let err = crate::support::strict(gpu(backends()[0])).render(&mut world, 96, 96);
    assert!(
        matches!(err, Err(RenderError::InvalidComponent { .. })),
        "{err:?}"
    );
    // Fixed, both renderers draw it again, alike.
    world.get_mut::<MorphWeights>(e).unwrap().0[0] = 0.25;
    let expected = lucent_reference::render(&world, 96, 96).unwrap();
    let mut renderer = crate::support::strict(gpu(backends()[0]));
    let image = renderer.render(&mut world, 96, 96).unwrap();
    let adapter = &renderer.gpu().adapter.name;
    check_image(
        "morph-weight-fixed",
        adapter,
        &expected,
        &expected.edge_mask(),
        &image,
    );
}

fn deform_model_at(name: &str, time: f32) -> World {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("data/gltf-deform")
        .join(name);
    let mut world = World::new();
    let pose = lucent::gltf_world::Pose {
        animation: None,
        time,
    };
    lucent::gltf_world::model_world(&path, &Default::default(), &pose, &mut world).unwrap();
    world
}

#[test]
fn imported_skinned_and_morphed_models_match_the_reference_while_they_animate() {
    // The poses differ (so the comparisons below see the animation).
    for name in ["SkinnedStrip.gltf", "MorphQuad.gltf"] {
        let a = lucent_reference::render(&deform_model_at(name, 0.0), 96, 72).unwrap();
        let b = lucent_reference::render(&deform_model_at(name, 0.9), 96, 72).unwrap();
        let diff = lucent_cli::diff::compare(&a.rgba, &b.rgba).unwrap();
        assert!(diff.within_2 < 0.98, "{name}: {diff:?}");
    }
    for t in [0.0, 0.4, 0.9] {
        for name in ["SkinnedStrip.gltf", "MorphQuad.gltf", "Tentacle.gltf"] {
            // The tentacle is thin: drawn small, nearly all of it is edge.
            let scale = if name == "Tentacle.gltf" { 8 } else { 1 };
            check_against_reference(
                &format!("gltf-{name}-{t}"),
                || deform_model_at(name, t),
                96 * scale,
                72 * scale,
            );
        }
    }
}

#[test]
fn a_folded_transparent_skinned_strip_sorts_by_its_posed_triangles() {
    // The elbow turned 150° about y folds the strip's second half back over its first,
    // in front of it towards the camera: per-triangle sorting must use the posed
    // triangles (sorting the rest pose would draw the near half first).
    use lucent_scene::TransparencyMode;
    // Depth peeling and weighted blending draw it through their own passes (the
    // skinned pipelines of the peeling layout): against the reference's model of each.
    for mode in [
        TransparencyMode::SortedTriangles,
        TransparencyMode::DepthPeeling { layers: 3 },
        TransparencyMode::WeightedBlended,
    ] {
        let make = || {
            let (mut w, strip) = bent_strip(Shading::Phong, 0.0, 9);
            let mut q = w.query_filtered::<&mut Transform, With<ChildOf>>();
            for mut t in q.iter_mut(&mut w) {
                t.rotation = Quat::from_rotation_y(-150f32.to_radians());
            }
            let mut material = *w.get::<Material>(strip).unwrap();
            material.alpha_mode = lucent_scene::AlphaMode::Blend;
            material.alpha = 0.5;
            material.diffuse = Vec3::new(0.9, 0.3, 0.2);
            w.entity_mut(strip).insert(material);
            for mut c in w.query::<&mut Camera>().iter_mut(&mut w) {
                c.transparency = mode;
                c.position = Vec3::new(0.8, 0.3, 3.0);
            }
            w
        };
        check_against_reference(&format!("skinned-strip-folded-{mode:?}"), make, 96, 80);
    }
}

#[test]
fn a_despawned_joint_or_a_removed_skin_is_handled_alike_by_both_renderers() {
    for backend in backends() {
        // A despawned joint: both renderers refuse the skinned entity, naming the joint.
        let (mut world, strip) = bent_strip(Shading::Phong, 0.5, 5);
        let mut renderer = crate::support::strict(gpu(backend));
        renderer.render(&mut world, 144, 144).unwrap();
        let elbow = world.get::<SkinnedMesh>(strip).unwrap().joints[1];
        world.despawn(elbow);
        let needle = "does not exist or has no Transform";
        match renderer.render(&mut world, 144, 144) {
            Err(RenderError::InvalidComponent { reason, .. }) => {
                assert!(reason.contains(needle), "{}: {reason}", backend.name())
            }
            other => panic!(
                "{}: {:?}; pose {:?}",
                backend.name(),
                other.map(|_| "an image"),
                world.get::<lucent_scene::SkinPose>(strip)
            ),
        }
        match lucent_reference::render(&world, 144, 144).map(|_| "an image") {
            Err(lucent_reference::ExtractError::InvalidComponent { reason, .. }) => {
                assert!(reason.contains(needle), "{reason}")
            }
            other => panic!("reference: {other:?}"),
        }
        // The skin removed: the strip draws rigid where its own transform puts it, and
        // its bounds follow (a stale skinned box would cull it).
        world.entity_mut(strip).remove::<SkinnedMesh>();
        world.get_mut::<Transform>(strip).unwrap().translation = Vec3::new(0.2, 0.0, 0.0);
        let image = renderer.render(&mut world, 144, 144).unwrap();
        let expected = lucent_reference::render(&world, 144, 144).unwrap();
        let label = format!("skin-removed-{}", backend.name());
        let adapter = &renderer.gpu().adapter.name;
        check_image(&label, adapter, &expected, &expected.edge_mask(), &image);
        let bounds = world.get::<WorldBounds>(strip).unwrap().0;
        assert!(
            (bounds.min - Vec3::new(0.2, -0.25, 0.0))
                .abs()
                .max_element()
                < 1e-6
        );
        assert!((bounds.max - Vec3::new(2.2, 0.25, 0.0)).abs().max_element() < 1e-6);
        // And a skin put back is used again at once.
        let root = world.spawn(Transform::IDENTITY).id();
        let elbow = world
            .spawn((
                Transform::from_translation(Vec3::X).with_rotation(Quat::from_rotation_z(0.5)),
                ChildOf(root),
            ))
            .id();
        world.entity_mut(strip).insert(SkinnedMesh {
            joints: vec![root, elbow],
            inverse_bind_matrices: Arc::from([Mat4::IDENTITY, Mat4::from_translation(-Vec3::X)]),
        });
        let image = renderer.render(&mut world, 144, 144).unwrap();
        let expected = lucent_reference::render(&world, 144, 144).unwrap();
        let label = format!("skin-put-back-{}", backend.name());
        let adapter = &renderer.gpu().adapter.name;
        check_image(&label, adapter, &expected, &expected.edge_mask(), &image);
    }
}

//! Skins and morph targets: the two models of `tests/data/gltf-deform` (see its
//! `make.py`) against positions and bounds worked out by hand, and malformed skins,
//! weights and weight channels as typed errors.

use crate::support::{buffer_bytes, import, set_buffer};
use bevy_ecs::prelude::*;
use lucent_gltf::{GltfError, ImportOptions, Model, Part};
use lucent_scene::deform::deform_points;
use lucent_scene::glam::{Mat4, Vec3};
use lucent_scene::{AnimationPlayer, MorphWeights, SkinPose, SkinnedMesh, pose_world};
use serde_json::Value;
use std::path::{Path, PathBuf};

fn folder() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/gltf-deform")
}

fn load(name: &str) -> Model {
    Model::load(&folder().join(name), &ImportOptions::default()).unwrap()
}

fn json(name: &str) -> Value {
    serde_json::from_slice(&std::fs::read(folder().join(name)).unwrap()).unwrap()
}

fn bounds(model: &Model) -> (Vec3, Vec3) {
    let b = model.summary().bounds.unwrap();
    (Vec3::from(b.min), Vec3::from(b.max))
}

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).abs().max_element() < 1e-5
}

#[test]
fn the_skinned_strip_imports_its_skin_and_poses_by_hand() {
    let model = load("SkinnedStrip.gltf");
    assert!(model.warnings().is_empty(), "{:?}", model.warnings());
    let skin = &model.skins()[0];
    assert_eq!(skin.joints, vec![1, 2]);
    assert_eq!(
        skin.inverse_bind_matrices[1],
        Mat4::from_translation(-Vec3::X)
    );
    assert_eq!(model.nodes()[0].skin, Some(0));
    let mesh = &model.primitives()[0].mesh;
    assert_eq!(mesh.skin().unwrap().joint_count(), 2);
    // At rest the strip is as stored; at t = 1 the elbow is turned 90° about z, so
    // (x, y) with joint-1 weight u = x/2 goes to (1 − u)(x, y) + u(1 − y, x − 1):
    // x = 2 → (1 − y, 1), x = 1 → (1 − y/2, y/2), x = 0 stays.
    let (min, max) = bounds(&model);
    assert!(close(min, Vec3::new(0.0, -0.25, 0.0)) && close(max, Vec3::new(2.0, 0.25, 0.0)));
    let (min, max) = bounds(&model.posed(0, 1.0).unwrap());
    assert!(close(min, Vec3::new(0.0, -0.25, 0.0)), "{min}");
    assert!(close(max, Vec3::new(1.25, 1.0, 0.0)), "{max}");

    // Spawned: the strip's entity carries the skin, whose joints are the joint nodes'
    // entities; after a seek the pose moves the vertices to the same hand values.
    let mut world = World::new();
    let spawned = model.spawn(&mut world, None);
    let strip = spawned.nodes[0].unwrap();
    let skinned = world.get::<SkinnedMesh>(strip).unwrap();
    assert_eq!(
        skinned.joints,
        vec![spawned.nodes[1].unwrap(), spawned.nodes[2].unwrap()]
    );
    // (Not looping: a looping player at t = 1, its duration, is back at 0.)
    let mut player = world.get_mut::<AnimationPlayer>(spawned.root).unwrap();
    player.looping = false;
    player.seek(1.0);
    pose_world(&mut world);
    let pose = world.get::<SkinPose>(strip).unwrap();
    assert!(pose.problem.is_none());
    let points = deform_points(mesh, Some(&pose.matrices), &[], &Mat4::IDENTITY);
    let expected = [
        (0.0, -0.25),
        (0.0, 0.25),
        (1.125, -0.125),
        (0.875, 0.125),
        (1.25, 1.0),
        (0.75, 1.0),
    ];
    for (p, (x, y)) in points.iter().zip(expected) {
        assert!(close(*p, Vec3::new(x, y, 0.0)), "{p} vs ({x}, {y})");
    }
}

#[test]
fn the_morph_quad_imports_its_target_default_weight_and_weight_channel() {
    let model = load("MorphQuad.gltf");
    assert!(model.warnings().is_empty(), "{:?}", model.warnings());
    assert_eq!(model.nodes()[0].weights, vec![0.25]);
    let mesh = &model.primitives()[0].mesh;
    assert_eq!(mesh.morph_targets().len(), 1);
    assert_eq!(
        mesh.morph_targets()[0].positions()[2],
        Vec3::new(0.0, 0.5, 0.25)
    );
    // Default weight ¼: vertex 2 at (1, 1.125, 0.0625); animated to 1 at t = 1:
    // (1, 1.5, 0.25); midway (t = ½) the weight is ½: (1, 1.25, 0.125).
    let (_, max) = bounds(&model);
    assert!(close(max, Vec3::new(1.0, 1.125, 0.0625)), "{max}");
    let (_, max) = bounds(&model.posed(0, 1.0).unwrap());
    assert!(close(max, Vec3::new(1.0, 1.5, 0.25)), "{max}");
    let mut world = World::new();
    let spawned = model.spawn(&mut world, None);
    let quad = spawned.nodes[0].unwrap();
    assert_eq!(world.get::<MorphWeights>(quad).unwrap().0, vec![0.25]);
    world
        .get_mut::<AnimationPlayer>(spawned.root)
        .unwrap()
        .seek(0.5);
    pose_world(&mut world);
    assert_eq!(world.get::<MorphWeights>(quad).unwrap().0, vec![0.5]);
}

/// Overwrites the f32 at float index `at` of buffer view `view` of buffer 0.
fn poke(json: &mut Value, view: usize, at: usize, value: f32) {
    let mut bytes = buffer_bytes(json, 0);
    let offset = json["bufferViews"][view]["byteOffset"].as_u64().unwrap() as usize + 4 * at;
    bytes[offset..offset + 4].copy_from_slice(&value.to_le_bytes());
    set_buffer(json, 0, &bytes);
}

#[test]
fn malformed_skins_weights_and_weight_channels_are_typed_errors() {
    // A skin with fewer joints than the mesh's joint indices use.
    let mut j = json("SkinnedStrip.gltf");
    j["skins"][0]["joints"] = serde_json::json!([1]);
    let err = import(&j).unwrap_err();
    assert_eq!(err.part(), Some(Part::Skin(0)), "{err}");
    assert!(
        err.to_string()
            .contains("uses joint index 1 but the skin has 1 joints"),
        "{err}"
    );
    // Too few inverse bind matrices.
    let mut j = json("SkinnedStrip.gltf");
    j["accessors"][5]["count"] = Value::from(1);
    let err = import(&j).unwrap_err();
    assert!(
        err.to_string()
            .contains("1 inverse bind matrices for 2 joints"),
        "{err}"
    );
    // A joint outside the imported scene.
    let mut j = json("SkinnedStrip.gltf");
    j["scenes"][0]["nodes"] = serde_json::json!([0]);
    let err = import(&j).unwrap_err();
    assert!(matches!(err, GltfError::Skin { .. }), "{err}");
    assert!(
        err.to_string().contains("not in the imported scene"),
        "{err}"
    );
    // Weights that do not sum to 1 (vertex 0: 0.5 + 0).
    let mut j = json("SkinnedStrip.gltf");
    poke(&mut j, 3, 0, 0.5);
    let err = import(&j).unwrap_err();
    assert_eq!(
        err.part(),
        Some(Part::Primitive {
            mesh: 0,
            primitive: 0
        }),
        "{err}"
    );
    assert!(err.to_string().contains("must sum to 1"), "{err}");
    // A NaN key in a weights channel.
    let mut j = json("MorphQuad.gltf");
    poke(&mut j, 5, 1, f32::NAN);
    let err = import(&j).unwrap_err();
    assert!(matches!(err, GltfError::Animation { .. }), "{err}");
    assert!(err.to_string().contains("not finite"), "{err}");
    // A weight channel whose times do not increase.
    let mut j = json("MorphQuad.gltf");
    poke(&mut j, 4, 1, 0.0);
    let err = import(&j).unwrap_err();
    assert!(err.to_string().contains("increase strictly"), "{err}");
    // Default weights that do not match the targets.
    let mut j = json("MorphQuad.gltf");
    j["meshes"][0]["weights"] = serde_json::json!([0.25, 0.5]);
    let err = import(&j).unwrap_err();
    assert!(
        err.to_string()
            .contains("2 morph weights for 1 morph targets"),
        "{err}"
    );
    // A morph target whose offsets do not cover every vertex.
    let mut j = json("MorphQuad.gltf");
    j["accessors"][3]["count"] = Value::from(3);
    let err = import(&j).unwrap_err();
    assert!(
        err.to_string().contains("3 elements but POSITION has 4"),
        "{err}"
    );
}

#[test]
fn bad_joint_and_weight_attributes_are_typed_errors() {
    // Only one of JOINTS_0 and WEIGHTS_0.
    let mut j = json("SkinnedStrip.gltf");
    j["meshes"][0]["primitives"][0]["attributes"]
        .as_object_mut()
        .unwrap()
        .remove("WEIGHTS_0");
    let err = import(&j).unwrap_err();
    assert!(
        err.to_string()
            .contains("only one of JOINTS_0 and WEIGHTS_0"),
        "{err}"
    );
    // JOINTS_0 as FLOAT.
    let mut j = json("SkinnedStrip.gltf");
    j["meshes"][0]["primitives"][0]["attributes"]["JOINTS_0"] = Value::from(3);
    let err = import(&j).unwrap_err();
    assert_eq!(err.part(), Some(Part::Accessor(3)), "{err}");
    assert!(
        err.to_string()
            .contains("JOINTS_0 must be VEC4 UNSIGNED_BYTE or UNSIGNED_SHORT"),
        "{err}"
    );
    // A node naming a skin that does not exist is refused by validation.
    let mut j = json("SkinnedStrip.gltf");
    j["nodes"][0]["skin"] = Value::from(3);
    assert!(import(&j).is_err());
    // A non-finite inverse bind matrix.
    let mut j = json("SkinnedStrip.gltf");
    poke(&mut j, 5, 16, f32::INFINITY);
    let err = import(&j).unwrap_err();
    assert!(
        err.to_string()
            .contains("inverse bind matrix 1 is not finite"),
        "{err}"
    );
    // Non-increasing weight-channel times: an animation error naming the channel.
    let mut j = json("MorphQuad.gltf");
    poke(&mut j, 4, 1, 0.0);
    let err = import(&j).unwrap_err();
    assert_eq!(
        err.part(),
        Some(Part::Animation {
            animation: 0,
            channel: 0
        }),
        "{err}"
    );
}

//! Animations: BoxAnimated's clip and its posed bounds worked out by hand, a player
//! spawned on the root, and malformed samplers as typed errors.

use crate::support::{Bin, f32s, import, samples};
use bevy_ecs::world::World;
use lucent_gltf::{GltfError, ImportOptions, Model, Part};
use lucent_scene::animation::{Interpolation, Property};
use lucent_scene::glam::Vec3;
use lucent_scene::{AnimationPlayer, GlobalTransform, pose_world};
use serde_json::{Value, json};

fn box_animated() -> Model {
    Model::load(
        &samples().join("BoxAnimated.gltf"),
        &ImportOptions::default(),
    )
    .unwrap()
}

fn bounds_at(model: &Model, t: f32) -> (Vec3, Vec3) {
    let b = model.posed(0, t).unwrap().summary().bounds.unwrap();
    (Vec3::from(b.min), Vec3::from(b.max))
}

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).abs().max_element() < 1e-4
}

#[test]
fn box_animated_has_its_two_channels() {
    // animations[0]: channel 0 rotates node 2 (LINEAR, keys 1.25 and 2.5), channel 1
    // translates node 0 (LINEAR, keys 0, 1.25, 2.5, 3.7083).
    let model = box_animated();
    assert_eq!(model.animations().len(), 1);
    let animation = &model.animations()[0];
    assert_eq!(animation.nodes, vec![2, 0]);
    let channels = &animation.clip.channels;
    assert_eq!(channels.len(), 2);
    assert_eq!(channels[0].keyframes.property(), Property::Rotation);
    assert_eq!(channels[0].keyframes.times(), &[1.25, 2.5]);
    assert_eq!(channels[1].keyframes.property(), Property::Translation);
    assert_eq!(channels[1].keyframes.interpolation(), Interpolation::Linear);
    assert_eq!(channels[1].keyframes.times().len(), 4);
    assert!((animation.clip.duration() - 3.70833).abs() < 1e-4);
    assert_eq!(model.find_animation("0"), Some(0));
    assert_eq!(model.find_animation("walk"), None);
    assert!(!model.warnings().iter().any(|w| w.contains("animation")));
}

#[test]
fn posed_bounds_of_box_animated_by_hand() {
    // Scene roots: node 3 (outer box, ±0.5, static) and node 0 (translated by channel
    // 1) → node 1 → node 2 (inner box ±(0.33504, 0.5, 0.33504), rotated by channel 0).
    let model = box_animated();
    let outer_min = Vec3::splat(-0.5);
    // t = 0.625: y = lerp(0, 2.52, ½) = 1.26, no rotation yet (before its first key the
    // first, identity, holds): the inner box spans y ∈ [0.76, 1.76].
    let (min, max) = bounds_at(&model, 0.625);
    assert!(
        close(min, outer_min) && close(max, Vec3::new(0.5, 1.76, 0.5)),
        "{min} {max}"
    );
    // t = 1.875: y = 2.52 (held between equal keys); the rotation is halfway from
    // identity to 180° about X: 90° about X, so the inner box's y half-extent is its z
    // one, 0.33504: y ∈ [2.18496, 2.85504].
    let (min, max) = bounds_at(&model, 1.875);
    assert!(close(max, Vec3::new(0.5, 2.85504, 0.5)), "{max}");
    assert!(close(min, outer_min), "{min}");
    // t = 3.0: y = 2.52 · (1 − (3 − 2.5)/(3.70833 − 2.5)) = 1.47724; 180° about X
    // leaves the box's extents as they were: y ≤ 1.97724.
    let (_, max) = bounds_at(&model, 3.0);
    assert!(close(max, Vec3::new(0.5, 1.97724, 0.5)), "{max}");
}

#[test]
fn spawn_puts_a_player_of_the_first_animation_on_the_root() {
    let model = box_animated();
    let mut world = World::new();
    let spawned = model.spawn(&mut world, None);
    let player = world
        .get::<AnimationPlayer>(spawned.root)
        .expect("a player on the root")
        .clone();
    assert_eq!(
        player.targets,
        vec![spawned.nodes[2].unwrap(), spawned.nodes[0].unwrap()]
    );
    // Posing at 1.875 puts node 0 at y = 2.52.
    world
        .get_mut::<AnimationPlayer>(spawned.root)
        .unwrap()
        .seek(1.875);
    pose_world(&mut world);
    let node0 = world
        .get::<GlobalTransform>(spawned.nodes[0].unwrap())
        .unwrap();
    assert!((node0.translation().y - 2.52).abs() < 1e-5);
}

/// A file with one triangle on node 0 and one animation of node 0 whose sampler has
/// `times` and `values` (floats) for `path`.
fn animated(path: &str, times: &[f32], values: &[f32], output_type: &str) -> Value {
    let mut bin = Bin::default();
    let positions = bin.view(&f32s(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]), None);
    let input = bin.view(&f32s(times), None);
    let output = bin.view(&f32s(values), None);
    let width = match output_type {
        "VEC4" => 4,
        "VEC3" => 3,
        _ => 1,
    };
    let mut json = json!({
        "asset": { "version": "2.0" },
        "scenes": [{ "nodes": [0] }],
        "nodes": [{ "mesh": 0 }],
        "meshes": [{ "primitives": [{ "attributes": { "POSITION": 0 } }] }],
        "accessors": [
            { "bufferView": positions, "componentType": 5126, "count": 3, "type": "VEC3",
              "min": [0, 0, 0], "max": [1, 1, 0] },
            { "bufferView": input, "componentType": 5126, "count": times.len(), "type": "SCALAR",
              "min": [0], "max": [1] },
            { "bufferView": output, "componentType": 5126, "count": values.len() / width, "type": output_type }
        ],
        "animations": [{
            "channels": [{ "sampler": 0, "target": { "node": 0, "path": path } }],
            "samplers": [{ "input": 1, "output": 2, "interpolation": "LINEAR" }]
        }]
    });
    bin.finish(&mut json);
    json
}

fn animation_error(json: &Value) -> String {
    match import(json) {
        Err(e @ GltfError::Animation { .. }) => {
            assert_eq!(
                e.part(),
                Some(Part::Animation {
                    animation: 0,
                    channel: 0
                })
            );
            e.to_string()
        }
        other => panic!("expected an animation error, got {other:?}"),
    }
}

#[test]
fn malformed_samplers_are_typed_errors_naming_the_channel() {
    let e = animation_error(&animated(
        "translation",
        &[0.0, 1.0, 1.0],
        &[0.0; 9],
        "VEC3",
    ));
    assert!(
        e.contains("animation 0 channel 0") && e.contains("increase"),
        "{e}"
    );
    let e = animation_error(&animated(
        "translation",
        &[0.0, 1.0],
        &[0.0, 0.0, f32::NAN, 0.0, 0.0, 0.0],
        "VEC3",
    ));
    assert!(e.contains("not finite"), "{e}");
    let e = animation_error(&animated("scale", &[0.0, 1.0, 2.0], &[1.0; 6], "VEC3"));
    assert!(e.contains("6 values for 3 keyframes"), "{e}");
    // A rotation channel must have VEC4 output.
    match import(&animated("rotation", &[0.0, 1.0], &[0.0; 6], "VEC3")) {
        Err(e) => assert!(e.to_string().contains("VEC4"), "{e}"),
        Ok(_) => panic!("a VEC3 rotation output imported"),
    }
}

#[test]
fn a_weight_channel_on_a_node_without_morph_targets_is_skipped_with_a_warning() {
    let model = import(&animated("weights", &[0.0, 1.0], &[0.0, 1.0], "SCALAR")).unwrap();
    assert_eq!(model.animations()[0].clip.channels.len(), 0);
    assert!(
        model
            .warnings()
            .iter()
            .any(|w| w.contains("has no morph targets; skipped")),
        "{:?}",
        model.warnings()
    );
}

#[test]
fn a_light_and_a_camera_on_an_animated_node_follow_it() {
    // Node 0 slides from x = 0 to x = 4 over a second and carries a point light and a
    // camera: at 0.5 s both stand at (2, 0, 0), the camera looking down −Z.
    let mut json = animated(
        "translation",
        &[0.0, 1.0],
        &[0., 0., 0., 4., 0., 0.],
        "VEC3",
    );
    json["extensionsUsed"] = json!(["KHR_lights_punctual"]);
    json["extensions"] = json!({ "KHR_lights_punctual": { "lights": [{ "type": "point" }] } });
    json["nodes"][0]["extensions"] = json!({ "KHR_lights_punctual": { "light": 0 } });
    json["nodes"][0]["camera"] = json!(0);
    json["cameras"] =
        json!([{ "type": "perspective", "perspective": { "yfov": 1.0, "znear": 0.1 } }]);
    let model = import(&json).unwrap();
    let mut world = World::new();
    let spawned = model.spawn(&mut world, None);
    let node = spawned.nodes[0].unwrap();
    world
        .get_mut::<AnimationPlayer>(spawned.root)
        .unwrap()
        .seek(0.5);
    pose_world(&mut world);
    let frame = *world.get::<GlobalTransform>(node).unwrap();
    let light = world
        .get::<lucent_scene::PointLight>(node)
        .unwrap()
        .placed(&frame);
    assert!(
        close(light.position, Vec3::new(2.0, 0.0, 0.0)),
        "{}",
        light.position
    );
    let camera = lucent_scene::world_camera(&world, node).unwrap();
    assert!(
        close(camera.position, Vec3::new(2.0, 0.0, 0.0)),
        "{camera:?}"
    );
    assert!(
        close(camera.target, Vec3::new(2.0, 0.0, -1.0)),
        "{camera:?}"
    );
}

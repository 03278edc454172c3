//! Small synthetic files for what the samples do not cover: lights, primitive modes,
//! attribute formats, sparse accessors, materials and samplers, cameras.

use crate::support::{Bin, close, f32s, import};
use bevy_ecs::entity::Entity;
use bevy_ecs::name::Name;
use bevy_ecs::world::World;
use lucent_scene::glam::{Quat, Vec2, Vec3};
use lucent_scene::{
    AddressMode, AlphaMode, ChildOf, Filter, Lighting, Material, MeshHandle, Projection, Textures,
    Transform,
};

use lucent_scene::{Attenuation, DirectionalLight, PointLight, SpotLight};
use serde_json::{Value, json};

#[test]
fn khr_lights_punctual_lights_are_placed_and_scaled() {
    let json = json!({
        "asset": { "version": "2.0" },
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": { "KHR_lights_punctual": { "lights": [
            { "type": "point", "color": [1.0, 0.5, 0.25], "intensity": std::f32::consts::TAU, "range": 10.0 },
            { "type": "spot", "intensity": std::f32::consts::PI,
              "spot": { "innerConeAngle": 0.2, "outerConeAngle": std::f32::consts::FRAC_PI_4 } },
            { "type": "directional", "intensity": 1.0 }
        ] } },
        // No scenes: the roots are the nodes without a parent (0 and 1), in order.
        "nodes": [
            { "translation": [1, 2, 3], "extensions": { "KHR_lights_punctual": { "light": 0 } } },
            // −90° about X: −Z (a light's forward) turns into −Y.
            { "translation": [0, 5, 0], "rotation": [-std::f32::consts::FRAC_1_SQRT_2, 0, 0, std::f32::consts::FRAC_1_SQRT_2],
              "children": [2], "extensions": { "KHR_lights_punctual": { "light": 1 } } },
            { "translation": [0, 0, -2], "extensions": { "KHR_lights_punctual": { "light": 2 } } }
        ]
    });
    let model = import(&json).unwrap();
    assert_eq!(model.roots(), &[0, 1]);
    let s = model.summary();
    assert_eq!((s.entities, s.meshes, s.triangles, s.lights), (3, 0, 0, 3));
    assert_eq!(s.bounds, None);
    // Point: colour · intensity / π = (1, 0.5, 0.25) · 2 at the node's translation.
    let lucent_gltf::Light::Point(point) = model.lights()[0] else {
        panic!()
    };
    assert!(close(point.position, Vec3::new(1.0, 2.0, 3.0)));
    assert!(close(point.intensity, Vec3::new(2.0, 1.0, 0.5)));
    assert_eq!(point.attenuation, Attenuation::inverse_square(Some(10.0)));
    // Spot: outer π/4 → 45°, inner 0.2 rad → 11.459°, pointing down.
    let lucent_gltf::Light::Spot(spot) = model.lights()[1] else {
        panic!()
    };
    assert!(close(spot.position, Vec3::new(0.0, 5.0, 0.0)));
    assert!(close(spot.direction, Vec3::NEG_Y), "{}", spot.direction);
    assert!((spot.cutoff_degrees - 45.0).abs() < 1e-4);
    assert!((spot.inner_cutoff_degrees.unwrap() - 11.459_156).abs() < 1e-4);
    assert_eq!(spot.exponent, 0.0);
    assert!(close(spot.intensity, Vec3::ONE));
    assert_eq!(spot.attenuation, Attenuation::inverse_square(None));
    // Directional under node 1: its direction turns with the parent.
    let lucent_gltf::Light::Directional(sun) = model.lights()[2] else {
        panic!()
    };
    assert!(close(sun.direction, Vec3::NEG_Y));
    assert!(close(
        sun.intensity,
        Vec3::splat(1.0 / std::f32::consts::PI)
    ));
    let mut world = World::new();
    let spawned = model.spawn(&mut world, None);
    assert_eq!(spawned.lights, 3);
    assert_eq!(world.query::<&PointLight>().iter(&world).count(), 1);
    assert_eq!(world.query::<&SpotLight>().iter(&world).count(), 1);
    assert_eq!(world.query::<&DirectionalLight>().iter(&world).count(), 1);
    // Under a parent placed at (10, 0, 0) and turned 180° about Y (two levels up), the
    // spawned lights are placed by it: (1, 2, 3) ↦ (9, 2, −3); −Y stays −Y.
    let mut world = World::new();
    let grandparent = world
        .spawn(Transform::from_translation(Vec3::new(10.0, 0.0, 0.0)))
        .id();
    let parent = world
        .spawn((
            Transform::IDENTITY.with_rotation(Quat::from_rotation_y(std::f32::consts::PI)),
            ChildOf(grandparent),
        ))
        .id();
    model.spawn(&mut world, Some(parent));
    // Each light is in its node's frame: placed by the chain of transforms.
    let frame = |world: &World, entity| {
        lucent_scene::GlobalTransform(lucent_scene::compose_world_matrix(world, entity).unwrap())
    };
    let (entity, point) = world
        .query::<(Entity, &PointLight)>()
        .single(&world)
        .unwrap();
    let point = point.placed(&frame(&world, entity));
    assert!(
        close(point.position, Vec3::new(9.0, 2.0, -3.0)),
        "{}",
        point.position
    );
    let (entity, spot) = world
        .query::<(Entity, &SpotLight)>()
        .single(&world)
        .unwrap();
    let spot = spot.placed(&frame(&world, entity));
    assert!(close(spot.position, Vec3::new(10.0, 5.0, 0.0)) && close(spot.direction, Vec3::NEG_Y));
    // Moving the parent later moves the lights with it (they follow their nodes).
    world.get_mut::<Transform>(grandparent).unwrap().translation = Vec3::new(20.0, 0.0, 0.0);
    let (entity, point) = world
        .query::<(Entity, &PointLight)>()
        .single(&world)
        .unwrap();
    let point = point.placed(&frame(&world, entity));
    assert!(
        close(point.position, Vec3::new(19.0, 2.0, -3.0)),
        "{}",
        point.position
    );
}

fn quad_positions(bin: &mut Bin) -> Value {
    let view = bin.view(
        &f32s(&[0., 0., 0., 1., 0., 0., 0., 1., 0., 1., 1., 0.]),
        None,
    );
    json!({ "bufferView": view, "componentType": 5126, "count": 4, "type": "VEC3",
            "min": [0, 0, 0], "max": [1, 1, 0] })
}

#[test]
fn strips_and_fans_become_lists_lines_are_skipped_and_primitives_become_children() {
    let mut bin = Bin::default();
    let positions = quad_positions(&mut bin);
    let mut json = json!({
        "asset": { "version": "2.0" },
        "scene": 0, "scenes": [{ "nodes": [0] }],
        "nodes": [{ "mesh": 0 }],
        "meshes": [{ "primitives": [
            { "attributes": { "POSITION": 0 }, "mode": 5 },
            { "attributes": { "POSITION": 0 }, "mode": 6 },
            { "attributes": { "POSITION": 0 }, "mode": 1 },
            { "attributes": { "POSITION": 0 }, "mode": 4 }
        ] }],
        "accessors": [positions]
    });
    bin.finish(&mut json);
    let model = import(&json).unwrap();
    assert_eq!(
        model.warnings(),
        &[
            "mesh 0 primitive 2: mode LINES skipped".to_owned(),
            "mesh 0 primitive 3: 4 vertices is not a multiple of 3; the last 1 dropped".to_owned()
        ]
    );
    let s = model.summary();
    // The node plus one child per drawn primitive; strip 2 + fan 2 + list 1 triangles.
    assert_eq!((s.entities, s.meshes, s.triangles), (4, 3, 5));
    let [v0, v1, v2, v3] = [Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(1.0, 1.0, 0.0)];
    let p = model.primitives();
    // Strip triangle i: (i, i+1+i%2, i+2−i%2) → (0,1,2), (1,3,2); un-indexed (no NORMAL).
    assert_eq!(p[0].mesh.positions(), &[v0, v1, v2, v1, v3, v2]);
    // Fan triangle i: (i+1, i+2, 0) → (1,2,0), (2,3,0).
    assert_eq!(p[1].mesh.positions(), &[v1, v2, v0, v2, v3, v0]);
    assert_eq!(p[2].mesh.positions(), &[v0, v1, v2]);
    assert_eq!((p[2].gltf_mesh, p[2].gltf_primitive), (0, 3));
    assert_eq!(p[0].mesh.name(), "test/mesh 0 primitive 0");
    let mut world = World::new();
    let spawned = model.spawn(&mut world, None);
    let node = spawned.entities[0];
    assert!(world.get::<MeshHandle>(node).is_none());
    for (k, &child) in spawned.entities[1..].iter().enumerate() {
        assert_eq!(world.get::<ChildOf>(child).unwrap().parent(), node);
        assert_eq!(world.get::<MeshHandle>(child), Some(&MeshHandle(k as u32)));
        assert_eq!(world.get::<Transform>(child), Some(&Transform::IDENTITY));
        assert_eq!(
            world.get::<Name>(child).unwrap().as_str(),
            format!("node 0 primitive {k}")
        );
    }
}

#[test]
fn normalized_integer_attributes_strides_and_byte_indices() {
    let mut bin = Bin::default();
    // Interleaved POSITION + NORMAL, stride 24.
    let interleaved = f32s(&[
        0., 0., 0., 0., 0., 1., 1., 0., 0., 0., 0., 1., 0., 1., 0., 0., 0., 1.,
    ]);
    let v0 = bin.view(&interleaved, Some(24));
    // COLOR_0: normalized u8 VEC3, padded to a stride of 4.
    let v1 = bin.view(&[255, 0, 128, 0, 0, 255, 0, 0, 51, 102, 204, 0], Some(4));
    // TEXCOORD_0: normalized u16 VEC2.
    let uv: Vec<u8> = [0u16, 0, 65535, 0, 0, 65535]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let v2 = bin.view(&uv, None);
    // Indices: u8.
    let v3 = bin.view(&[0, 1, 2], None);
    let mut json = json!({
        "asset": { "version": "2.0" },
        "scenes": [{ "nodes": [0] }],
        "nodes": [{ "mesh": 0 }],
        "meshes": [{ "primitives": [{ "attributes": { "POSITION": 0, "NORMAL": 1, "COLOR_0": 2, "TEXCOORD_0": 3 }, "indices": 4 }] }],
        "accessors": [
            { "bufferView": v0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0] },
            { "bufferView": v0, "byteOffset": 12, "componentType": 5126, "count": 3, "type": "VEC3" },
            { "bufferView": v1, "componentType": 5121, "normalized": true, "count": 3, "type": "VEC3" },
            { "bufferView": v2, "componentType": 5123, "normalized": true, "count": 3, "type": "VEC2" },
            { "bufferView": v3, "componentType": 5121, "count": 3, "type": "SCALAR" }
        ]
    });
    bin.finish(&mut json);
    let model = import(&json).unwrap();
    let mesh = &model.primitives()[0].mesh;
    assert_eq!(mesh.positions(), &[Vec3::ZERO, Vec3::X, Vec3::Y]);
    assert_eq!(mesh.normals(), &[Vec3::Z; 3]);
    assert_eq!(mesh.indices(), &[0, 1, 2]);
    // c / 255.
    let colors = mesh.colors().unwrap();
    assert!(close(colors[0], Vec3::new(1.0, 0.0, 128.0 / 255.0)));
    assert!(close(colors[2], Vec3::new(0.2, 0.4, 0.8)));
    // c / 65535.
    assert_eq!(mesh.uvs().unwrap(), &[Vec2::ZERO, Vec2::X, Vec2::Y]);
    assert!(model.warnings().is_empty(), "{:?}", model.warnings());
}

#[test]
fn a_sparse_accessor_without_buffer_view_starts_from_zeros() {
    let mut bin = Bin::default();
    let indices = bin.view(&[1, 2], None);
    let values = bin.view(&f32s(&[1., 0., 0., 0., 1., 0.]), None);
    let mut json = json!({
        "asset": { "version": "2.0" },
        "nodes": [{ "mesh": 0 }],
        "meshes": [{ "primitives": [{ "attributes": { "POSITION": 0 } }] }],
        "accessors": [{ "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0],
            "sparse": { "count": 2,
                "indices": { "bufferView": indices, "componentType": 5121 },
                "values": { "bufferView": values } } }]
    });
    bin.finish(&mut json);
    let model = import(&json).unwrap();
    assert_eq!(
        model.primitives()[0].mesh.positions(),
        &[Vec3::ZERO, Vec3::X, Vec3::Y]
    );
}

#[test]
fn material_modes_textures_and_samplers() {
    let mut png = Vec::new();
    image::RgbaImage::from_raw(2, 1, vec![255, 0, 0, 255, 0, 0, 255, 128])
        .unwrap()
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .unwrap();
    let mut bin = Bin::default();
    let positions = quad_positions(&mut bin);
    let uvs = bin.view(&f32s(&[0., 0., 1., 0., 0., 1., 1., 1.]), None);
    let image_view = bin.view(&png, None);
    let primitive = |material: usize| json!({ "attributes": { "POSITION": 0, "TEXCOORD_0": 1 }, "material": material, "indices": 2 });
    let index_view = bin.view(&[0, 1, 2], None);
    let mut json = json!({
        "asset": { "version": "2.0" },
        "extensionsUsed": ["KHR_materials_unlit"],
        "scenes": [{ "nodes": [0] }],
        "nodes": [{ "mesh": 0 }],
        "meshes": [{ "primitives": [primitive(0), primitive(1), primitive(2), primitive(3), primitive(4)] }],
        "accessors": [positions,
            { "bufferView": uvs, "componentType": 5126, "count": 4, "type": "VEC2" },
            { "bufferView": index_view, "componentType": 5121, "count": 3, "type": "SCALAR" }],
        "images": [{ "bufferView": image_view, "mimeType": "image/png", "name": "checker" }],
        "samplers": [{ "magFilter": 9728, "minFilter": 9984, "wrapS": 33071, "wrapT": 33648 }],
        "textures": [{ "source": 0, "sampler": 0 }, { "source": 0 }],
        "materials": [
            { "name": "mask", "alphaMode": "MASK", "alphaCutoff": 0.3, "doubleSided": true,
              "emissiveFactor": [0.1, 0.2, 0.3], "emissiveTexture": { "index": 1 },
              "normalTexture": { "index": 0 } },
            { "name": "blend", "alphaMode": "BLEND",
              "pbrMetallicRoughness": { "baseColorFactor": [1, 1, 1, 0.5], "baseColorTexture": { "index": 0, "texCoord": 1 } } },
            { "name": "flat", "extensions": { "KHR_materials_unlit": {} },
              "pbrMetallicRoughness": { "baseColorTexture": { "index": 1 }, "roughnessFactor": 0.5 } },
            { "pbrMetallicRoughness": { "baseColorTexture": { "index": 0 } } },
            { "pbrMetallicRoughness": { "baseColorTexture": { "index": 1 } } }
        ]
    });
    bin.finish(&mut json);
    let model = import(&json).unwrap();
    let m: Vec<&Material> = model.materials().iter().map(|m| &m.material).collect();
    assert_eq!(m[0].alpha_mode, AlphaMode::Mask(0.3));
    assert!(m[0].two_sided);
    assert_eq!(m[0].emissive, Vec3::new(0.1, 0.2, 0.3));
    // Its emissive texture is glTF texture 1, the model's first (sRGB, like base colour).
    assert_eq!(model.materials()[0].emissive_texture, Some(0));
    assert_eq!(
        model.textures()[0].color_space(),
        lucent_scene::ColorSpace::Srgb
    );
    assert_eq!((m[1].alpha_mode, m[1].alpha), (AlphaMode::Blend, 0.5));
    assert!(m[2].unlit);
    assert_eq!(
        m[2].lighting,
        Lighting::CookTorrance {
            roughness: 0.5,
            metallic: 1.0
        }
    );
    // α = 0.25, f = 2/0.0625 − 2 = 30.
    assert!((m[2].shininess - 30.0).abs() < 1e-4);
    // Texture 1 (image 0, default sampler) first (material 0's emissive texture), then
    // texture 0 (image 0, sampler 0); materials 2 and 4 reuse the first.
    let imported = model.materials();
    assert_eq!(
        [
            imported[1].texture,
            imported[2].texture,
            imported[3].texture,
            imported[4].texture
        ],
        [Some(2), Some(0), Some(2), Some(0)]
    );
    // Material 0's normal texture is texture 0 again, linear: a texture of its own.
    assert_eq!(imported[0].normal_texture, Some(1));
    assert_eq!(
        model.textures()[1].color_space(),
        lucent_scene::ColorSpace::Linear
    );
    assert_eq!(imported[1].material.maps.uv[0].set, 1);
    assert_eq!(model.textures().len(), 3);
    assert_eq!(
        model.textures()[0].sampler(),
        lucent_scene::Sampler::default()
    );
    let s0 = model.textures()[1].sampler();
    assert_eq!(
        (s0.mag_filter, s0.min_filter, s0.mipmap_filter),
        (Filter::Nearest, Filter::Nearest, Some(Filter::Nearest))
    );
    assert_eq!(
        (s0.address_u, s0.address_v),
        (AddressMode::ClampToEdge, AddressMode::MirroredRepeat)
    );
    let texture = &model.textures()[0];
    assert_eq!(
        (texture.width(), texture.height(), texture.levels().len()),
        (2, 1, 2)
    );
    assert_eq!(texture.rgba(), &[255, 0, 0, 255, 0, 0, 255, 128]);
    assert_eq!(texture.name(), "test/checker");
    let warnings = model.warnings();
    assert!(
        warnings.iter().any(|w| w
            == "mesh 0 primitive 1: has no TEXCOORD_1 but material 1 has a diffuse texture (texture 2) on it; drawn without it"),
        "{warnings:?}"
    );
    let s = model.summary();
    assert_eq!((s.entities, s.materials, s.textures), (6, 5, 3));
    let mut world = World::new();
    let spawned = model.spawn(&mut world, None);
    assert_eq!(world.resource::<Textures>().len(), 3);
    let textures: Vec<_> = spawned.entities[1..]
        .iter()
        .map(|&e| {
            world
                .get::<Material>(e)
                .unwrap()
                .diffuse_texture
                .map(|t| t.0)
        })
        .collect();
    // Handles in first-use order: primitive 0 adds its emissive (0) and normal (1)
    // textures, primitive 3 texture 2; primitive 1 cannot carry its TEXCOORD_1 texture.
    assert_eq!(textures, [None, None, Some(0), Some(2), Some(0)]);
}

#[test]
fn frame_camera_fits_the_box_into_the_image_with_its_margin() {
    let bounds = lucent_gltf::Bounds {
        min: [-1.0, -1.0, -1.0],
        max: [1.0, 2.0, 3.0],
    };
    let corners: Vec<Vec3> = (0..8)
        .map(|i| {
            Vec3::new(
                [-1.0, 1.0][i & 1],
                [-1.0, 2.0][(i >> 1) & 1],
                [-1.0, 3.0][(i >> 2) & 1],
            )
        })
        .collect();
    let default_pitch = lucent_gltf::default_pitch_degrees();
    for (yaw, pitch, aspect) in [
        (0.0, default_pitch, 4.0 / 3.0),
        (90.0, 0.0, 2.0),
        (180.0, 45.0, 0.5),
        (-30.0, -60.0, 1.0),
    ] {
        let framing = lucent_gltf::Framing {
            yaw_degrees: yaw,
            pitch_degrees: pitch,
            aspect,
        };
        let camera = lucent_gltf::frame_camera_with(&bounds, &framing);
        camera.validate().unwrap();
        assert_eq!(camera.target, Vec3::new(0.0, 0.5, 1.0));
        // Looking from (cos p sin y, sin p, cos p cos y), worked out here.
        let (y, p) = (yaw.to_radians(), pitch.to_radians());
        let back = Vec3::new(p.cos() * y.sin(), p.sin(), p.cos() * y.cos());
        assert!(
            close((camera.position - camera.target).normalize(), back),
            "{yaw} {pitch}"
        );
        // Every corner inside the central 1/1.1 of the image; one on that limit.
        let view = camera.view(aspect);
        let mut largest = 0.0f32;
        for &c in &corners {
            let clip = view.view_projection * c.extend(1.0);
            assert!(clip.w > 0.0, "{yaw} {pitch}: a corner behind the camera");
            let ndc = clip.truncate() / clip.w;
            assert!(
                (0.0..=1.0).contains(&ndc.z),
                "{yaw} {pitch}: depth {}",
                ndc.z
            );
            largest = largest.max(ndc.x.abs()).max(ndc.y.abs());
        }
        assert!(
            (largest - 1.0 / 1.1).abs() < 1e-4,
            "{yaw} {pitch} {aspect}: {largest}"
        );
        let Projection::Perspective { fov_y_degrees, .. } = camera.projection else {
            panic!()
        };
        assert_eq!(fov_y_degrees, 45.0);
    }
    // A single point still gives a usable camera; a bad framing the default one.
    lucent_gltf::frame_camera(&lucent_gltf::Bounds {
        min: [2.0; 3],
        max: [2.0; 3],
    })
    .validate()
    .unwrap();
    let straight_down = lucent_gltf::Framing {
        pitch_degrees: 90.0,
        ..Default::default()
    };
    assert_eq!(
        lucent_gltf::frame_camera_with(&bounds, &straight_down),
        lucent_scene::Camera::default()
    );
}

#[test]
fn cameras_compose_parent_transforms_and_accept_an_infinite_far_plane() {
    let s = std::f32::consts::FRAC_1_SQRT_2;
    let mut bin = Bin::default();
    let positions = quad_positions(&mut bin);
    let mut json = json!({
        "asset": { "version": "2.0" },
        "scenes": [{ "nodes": [0, 2] }],
        "nodes": [
            { "translation": [0, 0, 5], "children": [1] },
            // +90° about Y: the camera's −Z turns into −X.
            { "rotation": [0, s, 0, s], "camera": 0 },
            { "mesh": 0, "children": [3] },
            { "translation": [0, 0, 10], "camera": 1 }
        ],
        "cameras": [
            { "type": "perspective", "perspective": { "yfov": 1.0, "znear": 0.5 } },
            { "type": "orthographic", "orthographic": { "xmag": 2, "ymag": 3, "znear": 0, "zfar": 50 } }
        ],
        "meshes": [{ "primitives": [{ "attributes": { "POSITION": 0 } }] }],
        "accessors": [positions]
    });
    bin.finish(&mut json);
    let model = import(&json).unwrap();
    let [first, second] = [model.cameras()[0], model.cameras()[1]];
    assert!(close(first.position, Vec3::new(0.0, 0.0, 5.0)));
    assert!(
        close(first.target, Vec3::new(-1.0, 0.0, 5.0)),
        "{}",
        first.target
    );
    assert!(close(first.up, Vec3::Y));
    // No zfar: an infinite far plane.
    assert_eq!(
        first.projection,
        Projection::Perspective {
            fov_y_degrees: 1f32.to_degrees(),
            near: 0.5,
            far: f32::INFINITY
        }
    );
    first.validate().unwrap();
    // Orthographic znear 0 (allowed by glTF, not by Lucent) becomes zfar · 1e-6.
    assert_eq!(
        second.projection,
        Projection::Orthographic {
            height: 6.0,
            near: 50.0 * 1e-6,
            far: 50.0
        }
    );
    assert!(
        model
            .warnings()
            .iter()
            .any(|w| w.contains("camera 1: orthographic znear 0 replaced"))
    );
    let mut world = World::new();
    let spawned = model.spawn(&mut world, None);
    assert_eq!((spawned.cameras, model.summary().cameras), (1, 2));
    // The first in spawn order (pre-order: node 0, 1, 2, 3) is the one spawned.
    // In its node's frame, which places it where the model said.
    assert!(
        world
            .get::<lucent_scene::Camera>(spawned.entities[1])
            .is_some()
    );
    let placed = lucent_scene::world_camera(&world, spawned.entities[1]).unwrap();
    assert!(close(placed.position, first.position) && close(placed.target, first.target));
    assert!(close(placed.up, first.up) && placed.projection == first.projection);
}

#[test]
fn tangents_and_the_second_coordinate_set_are_imported_and_repaired() {
    // Quad corners (0,0), (1,0), (0,1), (1,1); triangles 0 1 2 and 2 1 3.
    let mut bin = Bin::default();
    let positions = quad_positions(&mut bin);
    let normals = bin.view(
        &f32s(&[0., 0., 1., 0., 0., 1., 0., 0., 1., 0., 0., 1.]),
        None,
    );
    let uv0 = bin.view(&f32s(&[0., 1., 1., 1., 0., 0., 1., 0.]), None);
    let uv1 = bin.view(&f32s(&[0.5, 0.5, 0.6, 0.5, 0.5, 0.6, 0.6, 0.6]), None);
    // One zero tangent among good ones, as exporters write on faces without UV area.
    let tangents = bin.view(
        &f32s(&[
            1., 0., 0., 1., 1., 0., 0., 1., 0., 0., 0., 1., 1., 0., 0., 1.,
        ]),
        None,
    );
    let indices = bin.view(&[0, 1, 2, 2, 1, 3], None);
    let accessor = |view: usize, ty: &str| json!({ "bufferView": view, "componentType": 5126, "count": 4, "type": ty });
    let mut json = json!({
        "asset": { "version": "2.0" },
        "scenes": [{ "nodes": [0, 1] }],
        "nodes": [{ "mesh": 0 }, { "mesh": 1 }],
        "meshes": [
            { "primitives": [{ "attributes": { "POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2, "TEXCOORD_1": 3, "TANGENT": 4 }, "indices": 5, "material": 0 }] },
            { "primitives": [{ "attributes": { "POSITION": 0, "TEXCOORD_1": 3 }, "indices": 5 }] }
        ],
        "accessors": [positions, accessor(normals, "VEC3"), accessor(uv0, "VEC2"), accessor(uv1, "VEC2"),
            accessor(tangents, "VEC4"),
            { "bufferView": indices, "componentType": 5121, "count": 6, "type": "SCALAR" }],
        "images": [{ "uri": "data:image/png;base64,iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAIAAACQd1PeAAAADElEQVR4nGNgYPgPAAEDAQAIicLsAAAAAElFTkSuQmCC" }],
        "textures": [{ "source": 0 }],
        "materials": [{ "normalTexture": { "index": 0 } }]
    });
    bin.finish(&mut json);
    let model = import(&json).unwrap();
    let warnings = model.warnings();
    assert!(
        warnings.iter().any(|w| w
            == "mesh 0 primitive 0: TANGENT has 1 zero or non-finite tangents; generated with MikkTSpace instead"),
        "{warnings:?}"
    );
    let primitives = model.primitives();
    let mapped = &primitives[0].mesh;
    // Generated from set 0 (u along +X, v down): +X with w = +1, every vertex.
    for t in mapped.tangents().unwrap() {
        assert!(
            t.abs_diff_eq(lucent_scene::glam::Vec4::new(1.0, 0.0, 0.0, 1.0), 1e-5),
            "{t}"
        );
    }
    assert_eq!(mapped.uvs1().unwrap().len(), mapped.positions().len());
    // Without NORMAL the mesh is de-indexed; set 1 follows the indices like set 0.
    let flat = &primitives[1].mesh;
    let expected: Vec<[f32; 2]> = [0usize, 1, 2, 2, 1, 3]
        .iter()
        .map(|&i| [[0.5, 0.5], [0.6, 0.5], [0.5, 0.6], [0.6, 0.6]][i])
        .collect();
    let got: Vec<[f32; 2]> = flat.uvs1().unwrap().iter().map(|v| v.to_array()).collect();
    assert_eq!(got, expected);
}

//! Surface maps on models and in harder places: our own glTF models (written by
//! `tests/data/gltf-maps/make.py`) import as written and draw the hand values; normal
//! maps under skins, mirroring transforms and on back faces against the reference; and
//! SPEC §5's map-sensitive exemption, which must stay narrow.

use crate::assets::ortho_world;
use crate::materials::{
    BUMPS, SIZE, check_by_hand, nearest, pattern, pixel_uv, quad, texel_at, texel_normal,
    world_with,
};
use crate::support::accuracy::check_against_reference;
use bevy_ecs::world::World;
use glam::{DVec2, DVec3, Vec3, Vec4};
use lucent_scene::{Ambient, DirectionalLight, Lighting, Material, Meshes, TextureSlot};

#[test]
fn only_steep_pixels_of_a_normal_map_are_exempt_as_map_sensitive() {
    // SPEC §5: a pixel is map-sensitive when an 8-bit texel step moves its colour by
    // more than 8/255. A Lambertian quad under a broad light has none (its colour moves
    // by about cos-weighted 2/255); a glossy Cook-Torrance one has them where the
    // highlight is steep, and only there.
    let map = nearest("bumps", 4, 1, BUMPS.concat());
    let mesh = quad(None).with_generated_tangents(0).unwrap();
    // Head-on (ŝ = v̂ = +Z): the nearly flat texel (0.2° off the normal) sits on the flank
    // of a narrow GGX highlight, where a 2/255 step of the normal changes D many times
    // over; the light is dim so the highlight does not saturate.
    let light = DirectionalLight {
        shadows: None,
        direction: Vec3::NEG_Z,
        intensity: Vec3::splat(0.02),
    };
    // The geometry alone marks the quad's diagonal (pixel centres on a triangle edge):
    // count only what the map adds.
    let plain = lucent_reference::render(
        &world_with(&mesh, &[], |_| Material::default(), Some(light), Vec3::ZERO),
        SIZE,
        SIZE,
    )
    .unwrap();
    let added = |image: &lucent_reference::ReferenceImage| {
        (0..image.ambiguous.len())
            .filter(|&i| image.ambiguous[i] && !plain.ambiguous[i])
            .count()
    };
    for (lighting, expect_some) in [
        (Lighting::Phong, false),
        (
            Lighting::CookTorrance {
                roughness: 0.08,
                metallic: 0.0,
            },
            true,
        ),
    ] {
        let material = |h: &[lucent_scene::TextureHandle]| {
            let mut m = Material {
                ambient: Vec3::ZERO,
                diffuse: Vec3::splat(0.5),
                specular: Vec3::splat(0.04),
                lighting,
                ..Material::default()
            };
            m.maps.normal = Some(h[0]);
            m
        };
        let world = world_with(
            &mesh,
            std::slice::from_ref(&map),
            material,
            Some(light),
            Vec3::ZERO,
        );
        let image = lucent_reference::render(&world, SIZE, SIZE).unwrap();
        let sensitive = added(&image);
        if expect_some {
            assert!(
                sensitive > 0 && sensitive < (SIZE * SIZE / 4) as usize,
                "{lighting:?}: {sensitive} sensitive pixels"
            );
        } else {
            assert_eq!(sensitive, 0, "{lighting:?}");
        }
    }
}

/// A model of `tests/data/gltf-maps/` (written by its `make.py`) imported and spawned
/// under the orthographic camera, lit by `light`; `edit` adjusts each material.
fn made_model(name: &str, light: Option<DirectionalLight>, edit: fn(&mut Material)) -> World {
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("data/gltf-maps")
        .join(format!("{name}.gltf"));
    let model = lucent::gltf::Model::load(&path, &Default::default())
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    assert!(
        model.warnings().is_empty(),
        "{name}: {:?}",
        model.warnings()
    );
    let mut world = ortho_world(2.0);
    model.spawn(&mut world, None);
    for mut m in world.query::<&mut Material>().iter_mut(&mut world) {
        edit(&mut m);
    }
    if let Some(light) = light {
        world.spawn(light);
    }
    world.insert_resource(Ambient(Vec3::ZERO));
    lucent_scene::pose_world(&mut world);
    world
}

#[test]
fn our_gltf_models_import_as_written_and_draw_the_hand_values() {
    let s = DVec3::new(1.0, 1.0, 2.0).normalize();
    let light = DirectionalLight {
        shadows: None,
        direction: -s.as_vec3(),
        intensity: Vec3::ONE,
    };
    // Lambert only, so the hand value is ŝ·m (the files' material is Cook-Torrance).
    let lambert = |m: &mut Material| {
        m.lighting = Lighting::Phong;
        m.specular = Vec3::ZERO;
        m.ambient = Vec3::ZERO;
    };
    for (name, tangent, mirrored) in [
        ("NormalQuadTangents", Vec4::new(1.0, 0.0, 0.0, 1.0), false),
        ("NormalQuadGenerated", Vec4::new(1.0, 0.0, 0.0, 1.0), false),
        ("NormalQuadMirrored", Vec4::new(-1.0, 0.0, 0.0, -1.0), true),
    ] {
        let mut world = made_model(name, Some(light), lambert);
        let meshes = world.resource::<Meshes>();
        let mesh = meshes.get(lucent_scene::MeshHandle(0)).unwrap();
        for t in mesh.tangents().expect("tangents") {
            assert!(t.abs_diff_eq(tangent, 1e-5), "{name}: {t}");
        }
        let m = *world.query::<&Material>().single(&world).unwrap();
        assert!(m.maps.normal.is_some(), "{name}");
        let expect: Vec<(u32, u32, [f64; 3])> = (0..4u32)
            .map(|k| {
                let x = if mirrored {
                    SIZE - 1 - (16 * k + 8)
                } else {
                    16 * k + 8
                };
                let n = texel_normal(BUMPS[k as usize], 1.0);
                let t = tangent.truncate().as_dvec3();
                let m = (n.x * t + n.y * DVec3::Y + n.z * DVec3::Z).normalize();
                (x, 40, [s.dot(m).max(0.0); 3])
            })
            .collect();
        let make = || made_model(name, Some(light), lambert);
        check_by_hand(&format!("made-{name}"), make, &expect, 2);
    }
    // TEXCOORD_1 through KHR_texture_transform, and ρ_e = (0.5, 0.25, 0) × strength 2.
    let (_, texel) = pattern();
    let by_hand = |uv: DVec2| {
        let uv = uv * 0.5 + DVec2::splat(0.25);
        let (s, c) = 0.3f64.sin_cos();
        let scaled = DVec2::new(1.5 * uv.x, 0.8 * uv.y);
        DVec2::new(c * scaled.x + s * scaled.y, -s * scaled.x + c * scaled.y)
            + DVec2::new(0.1, -0.2)
    };
    let mut expect = Vec::new();
    for y in (2..SIZE).step_by(5) {
        for x in (2..SIZE).step_by(5) {
            if let Some((tx, ty)) = texel_at(by_hand(pixel_uv(x, y))) {
                // glTF base colour textures are sRGB: decoded per texel (SPEC §6).
                let t = texel(tx, ty).map(lucent_scene::srgb_to_linear);
                expect.push((x, y, [t[0] + 1.0, t[1] + 0.5, t[2]]));
            }
        }
    }
    let keep = |_: &mut Material| {};
    let mut world = made_model("TransformQuad", None, keep);
    let m = *world.query::<&Material>().single(&world).unwrap();
    assert_eq!(m.emissive, Vec3::new(1.0, 0.5, 0.0));
    assert_eq!(m.maps.uv(TextureSlot::Diffuse).set, 1);
    check_by_hand(
        "made-TransformQuad",
        || made_model("TransformQuad", None, keep),
        &expect,
        1,
    );
}

#[test]
fn normal_maps_under_skins_mirroring_transforms_and_on_back_faces_match_the_reference() {
    use glam::{Mat4, Quat};
    let map = nearest("bumps", 4, 1, BUMPS.concat());
    let s = Vec3::new(1.0, 1.0, 2.0).normalize();
    let light = DirectionalLight {
        shadows: None,
        direction: -s,
        intensity: Vec3::ONE,
    };
    let mesh = quad(None).with_generated_tangents(0).unwrap();
    let material = |two_sided: bool| {
        move |h: &[lucent_scene::TextureHandle]| {
            let mut m = Material {
                ambient: Vec3::ZERO,
                diffuse: Vec3::ONE,
                specular: Vec3::splat(0.3),
                shininess: 20.0,
                two_sided,
                ..Material::default()
            };
            m.maps.normal = Some(h[0]);
            m
        }
    };
    // A mirroring instance (det < 0: the tangent's w flips; its winding turns, so the
    // camera sees the two-sided back face, lit with −m: the light comes from behind, or
    // both renderers would draw it black whatever w is) and the quad turned to show its
    // back.
    let behind = DirectionalLight {
        shadows: None,
        direction: -Vec3::new(1.0, 1.0, -2.0).normalize(),
        intensity: Vec3::ONE,
    };
    for (case, transform, light) in [
        (
            "mirrored",
            lucent_scene::Transform::IDENTITY.with_scale(Vec3::new(-1.0, 1.0, 1.0)),
            behind,
        ),
        (
            "back-face",
            lucent_scene::Transform::IDENTITY.with_rotation(Quat::from_rotation_y(2.8)),
            light,
        ),
    ] {
        let make = || {
            let mut w = world_with(
                &mesh,
                std::slice::from_ref(&map),
                material(true),
                Some(light),
                Vec3::ZERO,
            );
            for mut t in w.query::<&mut lucent_scene::Transform>().iter_mut(&mut w) {
                *t = transform;
            }
            w
        };
        // Not vacuous: most of the quad is lit (a case drawn black would match the
        // reference whatever the tangent frame).
        let reference = lucent_reference::render(&make(), SIZE, SIZE).unwrap();
        let lit = reference
            .rgba
            .pixels()
            .filter(|p| p.0[..3].iter().any(|&c| c > 20))
            .count();
        assert!(lit > (SIZE * SIZE / 2) as usize, "{case}: {lit} lit pixels");
        check_against_reference(&format!("normal-map-{case}"), make, SIZE, SIZE);
    }
    // Skinned: the right edge follows a joint turned about Y; the tangents turn with it.
    let skinned = mesh
        .clone()
        .with_skin(
            mesh.positions().iter().map(|_| [0u16, 1, 0, 0]).collect(),
            mesh.positions()
                .iter()
                .map(|p| {
                    if p.x < 0.0 {
                        [1.0, 0.0, 0.0, 0.0]
                    } else {
                        [0.0, 1.0, 0.0, 0.0]
                    }
                })
                .collect(),
        )
        .unwrap();
    let make = || {
        let mut w = world_with(
            &skinned,
            std::slice::from_ref(&map),
            material(false),
            Some(light),
            Vec3::ZERO,
        );
        let root = w.spawn(lucent_scene::Transform::IDENTITY).id();
        let joint = w
            .spawn((
                lucent_scene::Transform::IDENTITY.with_rotation(Quat::from_rotation_y(0.7)),
                lucent_scene::ChildOf(root),
            ))
            .id();
        let quad = w
            .query_filtered::<bevy_ecs::entity::Entity, bevy_ecs::query::With<Material>>()
            .single(&w)
            .unwrap();
        w.entity_mut(quad).insert(lucent_scene::SkinnedMesh {
            joints: vec![root, joint],
            inverse_bind_matrices: std::sync::Arc::from([Mat4::IDENTITY, Mat4::IDENTITY]),
        });
        lucent_scene::pose_world(&mut w);
        w
    };
    check_against_reference("normal-map-skinned", make, SIZE, SIZE);
}

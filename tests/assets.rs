//! SPEC §6 in both renderers: the transform hierarchy, emissive colour and texture,
//! texture and vertex alpha, `Mask` — each against the reference on every backend, and
//! where a pixel can be worked out by hand, against that. Texture sampling is in
//! `sampling`, glTF's lights in `gltf_lights`; the helpers here serve all three.

use crate::support::accuracy::{check_against_reference, check_image};
use crate::support::{backends, channel_distance, render, rgb, to_u8};
use bevy_ecs::world::World;
use glam::{Quat, Vec3};
use lucent_scene::{
    AlphaMode, Ambient, Camera, ChildOf, ClearColor, ColorSpace, Filter, Material, Meshes,
    PointLight, Projection, Sampler, Shading, Texture, Textures, Transform, primitives,
    srgb_to_linear,
};

/// A world with an orthographic camera on +Z seeing `height` units over the image.
pub(crate) fn ortho_world(height: f32) -> World {
    let mut world = World::new();
    world.insert_resource(Meshes::default());
    world.insert_resource(Textures::default());
    world.spawn(Camera {
        projection: Projection::Orthographic {
            height,
            near: 0.1,
            far: 50.0,
        },
        position: Vec3::new(0.0, 0.0, 10.0),
        ..Camera::default()
    });
    world
}

pub(crate) fn unlit(color: Vec3) -> Material {
    Material {
        diffuse: color,
        unlit: true,
        ..Material::default()
    }
}

pub(crate) fn add_quad(world: &mut World, width: f32, height: f32) -> lucent_scene::MeshHandle {
    world
        .resource_mut::<Meshes>()
        .add(primitives::quad(width, height).unwrap())
}

pub(crate) fn add_texture(world: &mut World, texture: Texture) -> lucent_scene::TextureHandle {
    world.resource_mut::<Textures>().add(texture)
}

/// The pixel every backend draws at `(x, y)`, checked against `want` within `tolerance`.
pub(crate) fn assert_pixel(
    world: impl Fn() -> World,
    size: u32,
    x: u32,
    y: u32,
    want: [u8; 3],
    tolerance: u8,
    what: &str,
) {
    for backend in backends() {
        let mut w = world();
        let image = render(backend, &mut w, size, size);
        let got = rgb(&image, x, y);
        assert!(
            channel_distance(got, want) <= tolerance,
            "{}: {what}: pixel ({x}, {y}) is {got:?}, expected {want:?}",
            backend.name()
        );
    }
}

#[test]
fn children_are_placed_by_their_parents_transform() {
    // Parent: translated (1, 0, 0), turned 90° about Z, scaled 2. Child: at (1, 0, 0) in
    // the parent's space, so in the world at (1, 0, 0) + 2 · Rz(90°)(1, 0, 0) = (1, 2, 0).
    // With 8 units over 64 pixels (8 px per unit) the world point (1, 2) is pixel
    // (32 + 8, 32 − 16) = (40, 16); the child is a 0.5-unit quad scaled by 2: 1 unit,
    // 8 pixels wide, so (40, 16) ± 3 px is inside it and (40, 26) is not.
    let make = || {
        let mut w = ortho_world(8.0);
        let quad = add_quad(&mut w, 0.5, 0.5);
        let parent = w
            .spawn(
                Transform::from_translation(Vec3::X)
                    .with_rotation(Quat::from_rotation_z(std::f32::consts::FRAC_PI_2))
                    .with_scale(Vec3::splat(2.0)),
            )
            .id();
        w.spawn((
            quad,
            unlit(Vec3::new(1.0, 0.5, 0.0)),
            Transform::from_translation(Vec3::X),
            ChildOf(parent),
        ));
        w
    };
    for (x, y) in [(40, 16), (37, 13), (42, 19)] {
        assert_pixel(make, 64, x, y, [255, 128, 0], 0, "inside the child");
    }
    assert_pixel(make, 64, 40, 26, [0, 0, 0], 0, "below the child");
}

#[test]
fn a_three_level_lit_hierarchy_matches_the_reference_and_follows_its_root() {
    let make = |root_angle: f32| {
        move || {
            let mut w = World::new();
            let mut meshes = Meshes::default();
            let cube = meshes.add(primitives::cube(1.0).unwrap());
            let sphere = meshes.add(primitives::sphere(0.5, 24, 12).unwrap());
            w.insert_resource(meshes);
            w.insert_resource(Ambient(Vec3::splat(0.2)));
            w.spawn(PointLight::new(Vec3::new(3.0, 4.0, 5.0), Vec3::ONE));
            w.spawn(Camera {
                position: Vec3::new(0.0, 2.0, 7.0),
                ..Camera::default()
            });
            let material = Material::colored(Vec3::new(0.8, 0.6, 0.3), Shading::Phong)
                .with_specular(Vec3::splat(0.4), 24.0);
            let root = w
                .spawn((
                    cube,
                    material,
                    Transform::IDENTITY.with_rotation(Quat::from_rotation_y(root_angle)),
                ))
                .id();
            let arm = w
                .spawn((
                    cube,
                    material,
                    Transform::from_translation(Vec3::new(1.2, 0.5, 0.0))
                        .with_rotation(Quat::from_rotation_z(0.6))
                        .with_scale(Vec3::new(1.0, 0.5, 0.5)),
                    ChildOf(root),
                ))
                .id();
            w.spawn((
                sphere,
                Material {
                    shading: Shading::Gouraud,
                    ..material
                },
                Transform::from_translation(Vec3::new(1.0, 0.0, 0.0))
                    .with_scale(Vec3::new(0.8, 1.6, 1.6)),
                ChildOf(arm),
            ));
            w
        }
    };
    check_against_reference("hierarchy-rest", make(0.0), 160, 120);
    check_against_reference("hierarchy-turned", make(0.7), 160, 120);
    // Turning only the root between frames moves the whole subtree on the GPU as well.
    let expected = lucent_reference::render(&make(0.7)(), 160, 120).unwrap();
    for backend in backends() {
        let mut w = make(0.0)();
        let mut renderer = crate::support::strict(crate::support::gpu(backend));
        renderer.render(&mut w, 160, 120).unwrap();
        // The root of the drawn hierarchy (the light and camera are roots too, and stay).
        let mut roots = w.query_filtered::<&mut Transform, (
            bevy_ecs::query::Without<ChildOf>,
            bevy_ecs::query::With<lucent_scene::MeshHandle>,
        )>();
        for mut t in roots.iter_mut(&mut w) {
            t.rotation = Quat::from_rotation_y(0.7);
        }
        let moved = renderer.render(&mut w, 160, 120).unwrap();
        let label = format!("hierarchy-root-turned-{}", backend.name());
        let adapter = &renderer.gpu().adapter.name;
        check_image(&label, adapter, &expected, &expected.edge_mask(), &moved);
    }
}

#[test]
fn emissive_adds_before_clamping_in_every_shading_model() {
    // No light, no ambient: I = ρ_e exactly; with ρ_a = 1 under I_a = 0.5 it is ρ_e + 0.5,
    // clamped: (0.25, 0.5, 0.75) + 0.5 → (0.75, 1.0, 1.0).
    for shading in Shading::ALL {
        for (ambient, want) in [
            (0.0, to_u8([0.25, 0.5, 0.75])),
            (0.5, to_u8([0.75, 1.0, 1.0])),
        ] {
            let make = move || {
                let mut w = ortho_world(2.0);
                w.insert_resource(Ambient(Vec3::splat(ambient)));
                let quad = add_quad(&mut w, 2.0, 2.0);
                w.spawn((
                    quad,
                    Material {
                        ambient: Vec3::ONE,
                        emissive: Vec3::new(0.25, 0.5, 0.75),
                        shading,
                        ..Material::default()
                    },
                    Transform::IDENTITY,
                ));
                w
            };
            assert_pixel(make, 32, 16, 16, want, 0, &format!("{shading:?} emissive"));
        }
    }
    // Lit and emissive together, against the reference.
    check_against_reference(
        "emissive-lit",
        || {
            let mut w = World::new();
            let mut meshes = Meshes::default();
            let sphere = meshes.add(primitives::sphere(1.0, 32, 16).unwrap());
            w.insert_resource(meshes);
            w.insert_resource(Ambient(Vec3::splat(0.1)));
            w.spawn(PointLight::new(Vec3::new(2.0, 2.0, 4.0), Vec3::ONE));
            w.spawn(Camera::default());
            w.spawn((
                sphere,
                Material {
                    emissive: Vec3::new(0.3, 0.0, 0.1),
                    ..Material::colored(Vec3::new(0.2, 0.5, 0.8), Shading::Phong)
                        .with_specular(Vec3::splat(0.5), 32.0)
                },
                Transform::IDENTITY,
            ));
            w
        },
        120,
        90,
    );
}

/// A 2×1 texture: the left texel `left`, the right texel `right` (RGBA bytes), sampled
/// with nearest filtering so texel values arrive unmixed.
pub(crate) fn two_texels(left: [u8; 4], right: [u8; 4], space: ColorSpace) -> Texture {
    Texture::with_color_space("two", 2, 1, [left, right].concat(), space)
        .unwrap()
        .with_sampler(Sampler {
            mag_filter: Filter::Nearest,
            min_filter: Filter::Nearest,
            mipmap_filter: None,
            ..Sampler::default()
        })
}

#[test]
fn mask_discards_fragments_whose_alpha_is_below_the_cutoff() {
    // Texture alpha 0.2 on the left half, 0.9 on the right; material alpha 0.8: alpha
    // 0.16 and 0.72 against the cutoff 0.5. The left half shows the blue quad behind, the
    // right half the opaque texture colour (not blended). The blue quad also has an
    // emissive texture (with ρ_e = 0, so it adds nothing): its pipeline key sorts after
    // the mask's, so it is drawn later and only the mask's depth writes keep it out of
    // the right half.
    let make = || {
        let mut w = ortho_world(2.0);
        let quad = add_quad(&mut w, 2.0, 2.0);
        let texture = add_texture(
            &mut w,
            two_texels([255, 0, 0, 51], [0, 255, 0, 230], ColorSpace::Linear),
        );
        w.spawn((
            quad,
            Material {
                alpha: 0.8,
                alpha_mode: AlphaMode::Mask(0.5),
                diffuse_texture: Some(texture),
                ..unlit(Vec3::ONE)
            },
            Transform::IDENTITY,
        ));
        let blue = add_texture(
            &mut w,
            two_texels([0, 0, 255, 255], [0, 0, 255, 255], ColorSpace::Linear),
        );
        w.spawn((
            quad,
            Material {
                diffuse_texture: Some(blue),
                emissive_texture: Some(blue),
                ..unlit(Vec3::ONE)
            },
            Transform::from_translation(Vec3::NEG_Z),
        ));
        w
    };
    assert_pixel(make, 32, 8, 16, [0, 0, 255], 0, "masked-out half");
    assert_pixel(make, 32, 24, 16, [0, 255, 0], 0, "kept half");
    check_against_reference("mask", make, 32, 32);
}

#[test]
fn texture_alpha_multiplies_the_blend_alpha() {
    // Material alpha 0.5 × texture alpha 102/255 = 0.2 over a white background:
    // 0.2 · (1, 0, 0) + 0.8 · (1, 1, 1) = (1, 0.8, 0.8).
    let make = || {
        let mut w = ortho_world(2.0);
        w.insert_resource(ClearColor(glam::Vec4::ONE));
        let quad = add_quad(&mut w, 2.0, 2.0);
        let texture = add_texture(
            &mut w,
            two_texels([255, 0, 0, 102], [255, 0, 0, 102], ColorSpace::Linear),
        );
        w.spawn((
            quad,
            Material {
                diffuse_texture: Some(texture),
                ..unlit(Vec3::ONE).blended(0.5)
            },
            Transform::IDENTITY,
        ));
        w
    };
    assert_pixel(make, 16, 8, 8, to_u8([1.0, 0.8, 0.8]), 1, "blended texel");
}

#[test]
fn vertex_alpha_multiplies_the_material_alpha_in_every_shading_model() {
    // A blended quad whose left corners have alpha 0 and right corners alpha 1 over a
    // green background; with Mask(0.5) only its right half is drawn. Against the
    // reference in every shading model (flat takes each triangle's first corner).
    for shading in Shading::ALL {
        for mode in [AlphaMode::Blend, AlphaMode::Mask(0.5)] {
            let make = move || {
                let mut w = ortho_world(3.0);
                w.insert_resource(ClearColor(glam::Vec4::new(0.0, 0.6, 0.0, 1.0)));
                let quad = primitives::quad(2.0, 2.0).unwrap();
                // Corners in `quad`'s order: (−x, −y), (+x, −y), (+x, +y), (−x, +y).
                let quad = quad.with_alphas(vec![0.0, 1.0, 1.0, 0.0]).unwrap();
                let quad = w.resource_mut::<Meshes>().add(quad);
                w.spawn((
                    quad,
                    Material {
                        alpha: 0.9,
                        alpha_mode: mode,
                        shading,
                        ..unlit(Vec3::new(0.9, 0.1, 0.6))
                    },
                    Transform::IDENTITY,
                ));
                w
            };
            check_against_reference(&format!("vertex-alpha-{shading:?}-{mode:?}"), make, 48, 48);
            if shading == Shading::Phong {
                // By hand at the centre row: pixel x of 48 sees u = (x + ½)/32 − ¼ of the
                // quad (which spans pixels 8..40), alpha 0.9·u. At x = 32: u = 0.7656.
                let u = (32.5f64 - 8.0) / 32.0;
                let alpha = 0.9 * u;
                let want = match mode {
                    AlphaMode::Blend => {
                        to_u8([alpha * 0.9, alpha * 0.1 + (1.0 - alpha) * 0.6, alpha * 0.6])
                    }
                    _ => to_u8([0.9, 0.1, 0.6]),
                };
                assert_pixel(make, 48, 32, 24, want, 1, &format!("{mode:?} at u = {u}"));
            }
        }
    }
}

#[test]
fn the_emissive_texture_multiplies_the_emissive_colour() {
    // Emissive (1, 0.5, 0.25) times an sRGB emissive texture whose left texel is
    // (255, 188, 0) and right texel (0, 0, 255), no light and no ambient: the left half
    // shows (1, 0.5 · srgb⁻¹(188/255), 0), the right half (0, 0, 0.25), in every shading
    // model, with a diffuse texture beside it (ambient-only, so it adds nothing).
    let glow = srgb_to_linear(188.0 / 255.0);
    for shading in Shading::ALL {
        let make = move || {
            let mut w = ortho_world(2.0);
            let quad = add_quad(&mut w, 2.0, 2.0);
            let emissive = add_texture(
                &mut w,
                two_texels([255, 188, 0, 255], [0, 0, 255, 255], ColorSpace::Srgb),
            );
            let diffuse = add_texture(
                &mut w,
                two_texels([9, 9, 9, 255], [200, 200, 200, 255], ColorSpace::Linear),
            );
            w.spawn((
                quad,
                Material {
                    emissive: Vec3::new(1.0, 0.5, 0.25),
                    emissive_texture: Some(emissive),
                    diffuse_texture: Some(diffuse),
                    shading,
                    ..Material::default()
                },
                Transform::IDENTITY,
            ));
            w
        };
        let what = format!("{shading:?} emissive texture");
        assert_pixel(make, 32, 8, 16, to_u8([1.0, 0.5 * glow, 0.0]), 1, &what);
        assert_pixel(make, 32, 24, 16, to_u8([0.0, 0.0, 0.25]), 1, &what);
        check_against_reference(&format!("emissive-texture-{shading:?}"), make, 32, 32);
    }
}

//! Surface maps (SPEC §6, `lucent_scene::SurfaceMaps`) in both renderers: normal maps
//! with file, generated and mirrored tangents, metallic-roughness and occlusion
//! textures, UV transforms and the second coordinate set — each worked out by hand at
//! pixels (the formulas written down here, not read from either renderer) and held to
//! the reference (SPEC §5) on every backend; the errors of meshes that lack what a map
//! needs.

use crate::assets::ortho_world;
use crate::support::accuracy::check_against_reference;
use crate::support::{backends, channel_distance, render, rgb, to_u8};
use bevy_ecs::world::World;
use glam::{DVec2, DVec3, Vec2, Vec3, Vec4};
use lucent_render::RenderError;
use lucent_scene::{
    AddressMode, Ambient, ColorSpace, DirectionalLight, Filter, Lighting, Material, Mesh, Meshes,
    Sampler, Shading, Texture, TextureSlot, Textures, UvTransform, primitives,
};

/// Image side: the 2×2 quad fills the 2-unit-high orthographic view.
pub(crate) const SIZE: u32 = 64;

/// A linear texture sampled nearest, without mipmaps, repeating: each pixel reads one
/// texel, unmixed.
pub(crate) fn nearest(name: &str, width: u32, height: u32, rgba: Vec<u8>) -> Texture {
    Texture::with_color_space(name, width, height, rgba, ColorSpace::Linear)
        .unwrap()
        .with_sampler(Sampler {
            address_u: AddressMode::Repeat,
            address_v: AddressMode::Repeat,
            mag_filter: Filter::Nearest,
            min_filter: Filter::Nearest,
            mipmap_filter: None,
        })
}

/// The quad (u along +X, v along −Y) with the given texture coordinates of its four
/// corners replaced by `uv` of each position (`None`: the primitive's).
pub(crate) fn quad(uv: Option<fn(Vec2) -> Vec2>) -> Mesh {
    let mesh = primitives::quad(2.0, 2.0).unwrap();
    match uv {
        None => mesh,
        Some(f) => {
            let uvs = mesh
                .positions()
                .iter()
                .map(|p| f(Vec2::new(p.x, p.y)))
                .collect();
            mesh.with_uvs(uvs).unwrap()
        }
    }
}

/// An orthographic world with `mesh` drawn with `material` (its textures added to the
/// store in order: the closure gets their handles), lit by `light` and `ambient`.
pub(crate) fn world_with(
    mesh: &Mesh,
    textures: &[Texture],
    material: impl Fn(&[lucent_scene::TextureHandle]) -> Material,
    light: Option<DirectionalLight>,
    ambient: Vec3,
) -> World {
    let mut world = ortho_world(2.0);
    let handle = world.resource_mut::<Meshes>().add(mesh.clone());
    let handles: Vec<_> = textures
        .iter()
        .map(|t| world.resource_mut::<Textures>().add(t.clone()))
        .collect();
    world.spawn((
        handle,
        lucent_scene::Transform::IDENTITY,
        material(&handles),
    ));
    if let Some(light) = light {
        world.spawn(light);
    }
    world.insert_resource(Ambient(ambient));
    world
}

/// The quad's texture coordinate at the centre of pixel `(x, y)`.
pub(crate) fn pixel_uv(x: u32, y: u32) -> DVec2 {
    DVec2::new(
        (x as f64 + 0.5) / SIZE as f64,
        (y as f64 + 0.5) / SIZE as f64,
    )
}

/// Every backend's image and the reference's at the pixels `expect` names, each within
/// `tolerance` of the hand value; and the whole image against the reference.
pub(crate) fn check_by_hand(
    case: &str,
    make: impl Fn() -> World,
    expect: &[(u32, u32, [f64; 3])],
    tolerance: u8,
) {
    let reference = lucent_reference::render(&make(), SIZE, SIZE).unwrap();
    let reference = reference.rgba;
    for &(x, y, want) in expect {
        let want = to_u8(want);
        let got = rgb(&reference, x, y);
        assert!(
            channel_distance(got, want) <= 1,
            "{case}: reference pixel ({x}, {y}) is {got:?}, by hand {want:?}"
        );
    }
    for backend in backends() {
        let mut world = make();
        let image = render(backend, &mut world, SIZE, SIZE);
        for &(x, y, want) in expect {
            let want = to_u8(want);
            let got = rgb(&image, x, y);
            assert!(
                channel_distance(got, want) <= tolerance,
                "{case} on {}: pixel ({x}, {y}) is {got:?}, by hand {want:?}",
                backend.name()
            );
        }
    }
    check_against_reference(case, make, SIZE, SIZE);
}

/// Tangent-space normal of a normal-map texel: `(2t − 1) · (scale, scale, 1)`.
pub(crate) fn texel_normal(texel: [u8; 4], scale: f64) -> DVec3 {
    let t = |i: usize| 2.0 * texel[i] as f64 / 255.0 - 1.0;
    DVec3::new(t(0) * scale, t(1) * scale, t(2))
}

/// Four normal-map texels in a row: nearly flat, tilted towards +u, towards +b (up the
/// image), towards −u.
pub(crate) const BUMPS: [[u8; 4]; 4] = [
    [128, 128, 255, 255],
    [218, 128, 218, 255],
    [128, 218, 218, 255],
    [38, 128, 218, 255],
];

#[test]
fn normal_maps_tilt_the_phong_normal_as_worked_by_hand() {
    let map = nearest("bumps", 4, 1, BUMPS.concat());
    // Light from the upper right, in front: ŝ = normalize(1, 1, 2).
    let s = DVec3::new(1.0, 1.0, 2.0).normalize();
    let light = DirectionalLight {
        shadows: None,
        direction: -s.as_vec3(),
        intensity: Vec3::ONE,
    };
    let flat = quad(None);
    let file_tangents = flat
        .clone()
        .with_tangents(vec![Vec4::new(1.0, 0.0, 0.0, 1.0); 4])
        .unwrap();
    let generated = flat.clone().with_generated_tangents(0).unwrap();
    // Mirrored: u runs right to left, so the tangent (the direction of increasing u) is
    // −X while the bitangent stays up the image: w = −1.
    let mirror = quad(Some(|p| Vec2::new((1.0 - p.x) * 0.5, (1.0 - p.y) * 0.5)));
    let mirrored_file = mirror
        .clone()
        .with_tangents(vec![Vec4::new(-1.0, 0.0, 0.0, -1.0); 4])
        .unwrap();
    let mirrored_generated = mirror.clone().with_generated_tangents(0).unwrap();
    for t in mirrored_generated.tangents().unwrap() {
        assert!(t.abs_diff_eq(Vec4::new(-1.0, 0.0, 0.0, -1.0), 1e-5), "{t}");
    }
    for (name, mesh, tangent, mirrored) in [
        ("file", &file_tangents, DVec3::X, false),
        ("generated", &generated, DVec3::X, false),
        ("mirrored-file", &mirrored_file, -DVec3::X, true),
        ("mirrored-generated", &mirrored_generated, -DVec3::X, true),
    ] {
        for scale in [1.0f32, 0.5] {
            let material = |h: &[lucent_scene::TextureHandle]| {
                let mut m = Material {
                    ambient: Vec3::ZERO,
                    diffuse: Vec3::ONE,
                    ..Material::default()
                };
                m.maps.normal = Some(h[0]);
                m.maps.normal_scale = scale;
                m
            };
            let make = || {
                world_with(
                    mesh,
                    std::slice::from_ref(&map),
                    material,
                    Some(light),
                    Vec3::ZERO,
                )
            };
            let mut expect = Vec::new();
            for k in 0..4u32 {
                // The middle of the pixels showing texel k (u = (k + ½)/4).
                let x = if mirrored {
                    SIZE - 1 - (16 * k + 8)
                } else {
                    16 * k + 8
                };
                let n = texel_normal(BUMPS[k as usize], scale as f64);
                // m = n.x t + n.y b + n.z ẑ with b = +Y (up the image) in every case.
                let m = (n.x * tangent + n.y * DVec3::Y + n.z * DVec3::Z).normalize();
                let i = s.dot(m).max(0.0);
                expect.push((x, 40, [i; 3]));
            }
            check_by_hand(&format!("normal-map-{name}-{scale}"), make, &expect, 2);
        }
    }
}

#[test]
fn metallic_roughness_and_occlusion_maps_as_worked_by_hand() {
    // Cook-Torrance lit head-on (ŝ = v̂ = m̂ = +Z): D = 1/(π r⁴), G = 1, F = F₀, so
    // I = t ρ_d (1 − metal) + F₀/(4 π r⁴) with F₀ = 0.04 (1 − metal) + metal · t ρ_d,
    // r = max(0.01, 1 · G) and metal = 1 · B of the map's texel, t the diffuse texel.
    let texels: [[u8; 4]; 4] = [
        [0, 255, 0, 255],
        [0, 255, 255, 255],
        // G = 0: roughness clamped to 0.01 (a narrow, saturated highlight, not NaN).
        [0, 0, 128, 255],
        [0, 170, 64, 255],
    ];
    let map = nearest("metallic-roughness", 4, 1, texels.concat());
    let base = [200u8, 100, 50, 255];
    let diffuse = nearest("base", 1, 1, base.to_vec());
    let rho_d = 0.3;
    let light = DirectionalLight {
        shadows: None,
        direction: Vec3::NEG_Z,
        intensity: Vec3::ONE,
    };
    let mesh = quad(None);
    let material = |h: &[lucent_scene::TextureHandle]| {
        let mut m = Material {
            ambient: Vec3::ZERO,
            diffuse: Vec3::splat(rho_d as f32),
            specular: Vec3::splat(0.04),
            lighting: Lighting::CookTorrance {
                roughness: 1.0,
                metallic: 1.0,
            },
            diffuse_texture: Some(h[1]),
            ..Material::default()
        };
        m.maps.metallic_roughness = Some(h[0]);
        m
    };
    let textures = [map, diffuse];
    let make = || world_with(&mesh, &textures, material, Some(light), Vec3::ZERO);
    let expect: Vec<(u32, u32, [f64; 3])> = (0..4)
        .map(|k| {
            let [_, g, b, _] = texels[k];
            let r = (g as f64 / 255.0).max(0.01);
            let metal = b as f64 / 255.0;
            let channel = |c: usize| {
                let t = base[c] as f64 / 255.0;
                let f0 = 0.04 * (1.0 - metal) + metal * t * rho_d;
                t * rho_d * (1.0 - metal) + f0 / (4.0 * std::f64::consts::PI * r.powi(4))
            };
            (16 * k as u32 + 8, 24, [channel(0), channel(1), channel(2)])
        })
        .collect();
    check_by_hand("metallic-roughness", make, &expect, 2);

    // Occlusion scales the ambient term only: I = I_a ρ_a (1 + strength (R − 1)) plus
    // the diffuse term of a dim head-on light, 0.1 · 0.5, which it must not scale.
    let occlusion = nearest(
        "occlusion",
        4,
        1,
        [255u8, 128, 64, 0]
            .iter()
            .flat_map(|&r| [r, 0, 0, 255])
            .collect(),
    );
    for strength in [1.0f32, 0.5] {
        let material = |h: &[lucent_scene::TextureHandle]| {
            let mut m = Material {
                ambient: Vec3::splat(0.8),
                diffuse: Vec3::splat(0.5),
                ..Material::default()
            };
            m.maps.occlusion = Some(h[0]);
            m.maps.occlusion_strength = strength;
            m
        };
        let dim = DirectionalLight {
            shadows: None,
            direction: Vec3::NEG_Z,
            intensity: Vec3::splat(0.1),
        };
        let make = || {
            world_with(
                &mesh,
                std::slice::from_ref(&occlusion),
                material,
                Some(dim),
                Vec3::ONE,
            )
        };
        let expect: Vec<(u32, u32, [f64; 3])> = [255u8, 128, 64, 0]
            .iter()
            .enumerate()
            .map(|(k, &r)| {
                let i = 0.8 * (1.0 + strength as f64 * (r as f64 / 255.0 - 1.0)) + 0.1 * 0.5;
                (16 * k as u32 + 8, 24, [i; 3])
            })
            .collect();
        check_by_hand(&format!("occlusion-{strength}"), make, &expect, 2);
    }
}

/// A 4×4 texture whose texels all differ: `(40 + 60x, 40 + 60y, 230 − 25(x + y))`.
pub(crate) fn pattern() -> (Texture, impl Fn(u32, u32) -> [f64; 3]) {
    let texel = |x: u32, y: u32| [40 + 60 * x, 40 + 60 * y, 230 - 25 * (x + y)].map(|c| c as u8);
    let rgba = (0..4)
        .flat_map(|y| {
            (0..4).flat_map(move |x| {
                let [r, g, b] = texel(x, y);
                [r, g, b, 255]
            })
        })
        .collect();
    (nearest("pattern", 4, 4, rgba), move |x, y| {
        texel(x, y).map(|c| c as f64 / 255.0)
    })
}

/// The texel of the 4×4 repeating pattern at `uv`, unless `uv` lies within 0.06 texel
/// of a texel edge (where f32 and f64 may pick different texels).
pub(crate) fn texel_at(uv: DVec2) -> Option<(u32, u32)> {
    let (tu, tv) = (4.0 * uv.x, 4.0 * uv.y);
    let clear = |t: f64| (t - t.round()).abs() > 0.06;
    (clear(tu) && clear(tv)).then(|| {
        (
            tu.floor().rem_euclid(4.0) as u32,
            tv.floor().rem_euclid(4.0) as u32,
        )
    })
}

#[test]
fn texture_transforms_on_the_second_coordinate_set_as_worked_by_hand() {
    let (texture, texel) = pattern();
    // Set 0 is a decoy (everything at one corner); set 1 is the quad's UV halved and
    // moved: (u/2 + ¼, v/2 + ¼).
    let uv1 = |uv: DVec2| uv * 0.5 + DVec2::splat(0.25);
    let mesh = quad(Some(|_| Vec2::splat(0.01)));
    let mesh = mesh
        .clone()
        .with_uvs1(
            primitives::quad(2.0, 2.0)
                .unwrap()
                .uvs()
                .unwrap()
                .iter()
                .map(|&uv| uv * 0.5 + Vec2::splat(0.25))
                .collect(),
        )
        .unwrap();
    let transform = UvTransform {
        offset: Vec2::new(0.1, -0.2),
        rotation: 0.3,
        scale: Vec2::new(1.5, 0.8),
        set: 1,
    };
    // uv' = T(offset) R(rotation) S(scale) uv, R(r) = [[cos r, sin r], [−sin r, cos r]].
    let by_hand = |uv: DVec2| {
        let (s, c) = 0.3f64.sin_cos();
        let scaled = DVec2::new(1.5 * uv.x, 0.8 * uv.y);
        DVec2::new(c * scaled.x + s * scaled.y, -s * scaled.x + c * scaled.y)
            + DVec2::new(0.1, -0.2)
    };
    let mut expect = Vec::new();
    for y in (2..SIZE).step_by(5) {
        for x in (2..SIZE).step_by(5) {
            if let Some((tx, ty)) = texel_at(by_hand(uv1(pixel_uv(x, y)))) {
                expect.push((x, y, texel(tx, ty)));
            }
        }
    }
    assert!(expect.len() > 80, "{} pixels checked", expect.len());
    for shading in Shading::ALL {
        // As the diffuse texture of an unlit material (ρ_d = 1): the texel itself.
        let diffuse = |h: &[lucent_scene::TextureHandle]| {
            let mut m = Material {
                diffuse: Vec3::ONE,
                unlit: true,
                shading,
                diffuse_texture: Some(h[0]),
                ..Material::default()
            };
            m.maps.uv[TextureSlot::Diffuse as usize] = transform;
            m
        };
        let make = || {
            world_with(
                &mesh,
                std::slice::from_ref(&texture),
                diffuse,
                None,
                Vec3::ZERO,
            )
        };
        check_by_hand(
            &format!("uv-transform-diffuse-{shading:?}"),
            make,
            &expect,
            1,
        );
        // As the emissive texture (ρ_e = 1, nothing else): the same texels.
        let emissive = |h: &[lucent_scene::TextureHandle]| {
            let mut m = Material {
                diffuse: Vec3::ZERO,
                emissive: Vec3::ONE,
                unlit: true,
                shading,
                emissive_texture: Some(h[0]),
                ..Material::default()
            };
            m.maps.uv[TextureSlot::Emissive as usize] = transform;
            m
        };
        let make = || {
            world_with(
                &mesh,
                std::slice::from_ref(&texture),
                emissive,
                None,
                Vec3::ZERO,
            )
        };
        check_by_hand(
            &format!("uv-transform-emissive-{shading:?}"),
            make,
            &expect,
            1,
        );
    }
}

#[test]
fn a_map_on_a_mesh_without_its_attributes_is_an_error_in_both_renderers() {
    let (texture, _) = pattern();
    let plain = quad(None);
    for (what, material) in [
        ("tangents", {
            let mut m = Material::default();
            m.maps.normal = Some(lucent_scene::TextureHandle(0));
            m
        }),
        ("texture coordinate set 1", {
            let mut m = Material {
                diffuse_texture: Some(lucent_scene::TextureHandle(0)),
                ..Material::default()
            };
            m.maps.uv[0].set = 1;
            m
        }),
    ] {
        let make = || {
            world_with(
                &plain,
                std::slice::from_ref(&texture),
                |_| material,
                None,
                Vec3::ZERO,
            )
        };
        let error = lucent_reference::render(&make(), 8, 8).unwrap_err();
        assert!(
            matches!(error, lucent_reference::ExtractError::MissingAttribute { what: w, .. } if w == what),
            "{error}"
        );
        for backend in backends() {
            let gpu = crate::support::gpu(backend);
            let error = crate::support::strict(gpu)
                .render(&mut make(), 8, 8)
                .unwrap_err();
            assert!(
                matches!(&error, RenderError::MissingAttribute { what: w, .. } if *w == what),
                "{}: {error}",
                backend.name()
            );
            assert!(error.to_string().contains(what), "{error}");
        }
    }
}

//! SPEC §6's textures in both renderers: sRGB textures decoded before filtering and sRGB
//! output, samplers (addressing, filters, mipmaps) against the reference, and the level
//! of detail Mesa's software GPUs actually compute.

use crate::assets::{add_quad, add_texture, assert_pixel, ortho_world, two_texels, unlit};
use crate::support::accuracy::check_against_reference;
use crate::support::{backends, channel_distance, render, rgb, to_u8};
use bevy_ecs::world::World;
use glam::Vec3;
use lucent_scene::{
    AddressMode, Camera, ColorSpace, Filter, Material, Meshes, OutputEncoding, Sampler, Texture,
    Textures, Transform, linear_to_srgb, srgb_to_linear,
};

#[test]
fn srgb_textures_are_decoded_and_srgb_output_encodes_last() {
    // An sRGB texel 188 is linear srgb_to_linear(188/255) = 0.5029 → 128 in a linear
    // target; an sRGB target encodes it back to 188.
    let decoded = srgb_to_linear(188.0 / 255.0);
    for (output, want) in [
        (OutputEncoding::Linear, to_u8([decoded; 3])),
        (OutputEncoding::Srgb, [188; 3]),
    ] {
        let make = move || {
            let mut w = ortho_world(2.0);
            let quad = add_quad(&mut w, 2.0, 2.0);
            let texture = add_texture(
                &mut w,
                two_texels([188, 188, 188, 255], [188, 188, 188, 255], ColorSpace::Srgb),
            );
            for mut camera in w.query::<&mut Camera>().iter_mut(&mut w) {
                camera.output = output;
            }
            w.spawn((
                quad,
                Material {
                    diffuse_texture: Some(texture),
                    ..unlit(Vec3::ONE)
                },
                Transform::IDENTITY,
            ));
            w
        };
        assert_pixel(make, 16, 8, 8, want, 1, &format!("{output:?}"));
    }
    // Linear 0.5 unlit into an sRGB target: 255 · (1.055 · 0.5^(1/2.4) − 0.055) = 187.5
    // → 188 (the GPU's encoder may round the other way: within 1).
    let want = (255.0 * linear_to_srgb(0.5)).round() as u8;
    let make = || {
        let mut w = ortho_world(2.0);
        for mut camera in w.query::<&mut Camera>().iter_mut(&mut w) {
            camera.output = OutputEncoding::Srgb;
        }
        let quad = add_quad(&mut w, 2.0, 2.0);
        w.spawn((quad, unlit(Vec3::splat(0.5)), Transform::IDENTITY));
        w
    };
    assert_pixel(make, 16, 8, 8, [want; 3], 1, "sRGB output of 0.5");
    // Blending in an sRGB target happens on linear values, against the reference.
    check_against_reference(
        "srgb-output-blend",
        || {
            let mut w = ortho_world(3.0);
            for mut camera in w.query::<&mut Camera>().iter_mut(&mut w) {
                camera.output = OutputEncoding::Srgb;
            }
            let quad = add_quad(&mut w, 2.0, 2.0);
            w.spawn((quad, unlit(Vec3::new(0.9, 0.2, 0.1)), Transform::IDENTITY));
            w.spawn((
                quad,
                unlit(Vec3::new(0.1, 0.3, 0.9)).blended(0.4),
                Transform::from_translation(Vec3::new(0.6, 0.5, 1.0)),
            ));
            w
        },
        48,
        48,
    );
}

/// An 8×8-texel checker on a plane receding from the camera: every level of detail
/// from magnified to the last mip level on one image.
fn receding_checker(sampler: Sampler, space: ColorSpace) -> impl Fn() -> World {
    move || {
        let mut w = World::new();
        // A 40×40 plane facing +Y whose texture coordinates run from −1.5 to 2.5, so
        // the addressing mode shows outside [0, 1].
        let (h, lo, hi) = (20.0, -1.5, 2.5);
        let plane = lucent_scene::Mesh::new(
            "receding plane",
            vec![
                Vec3::new(-h, 0.0, h),
                Vec3::new(h, 0.0, h),
                Vec3::new(h, 0.0, -h),
                Vec3::new(-h, 0.0, -h),
            ],
            vec![Vec3::Y; 4],
            vec![0, 1, 2, 0, 2, 3],
        )
        .unwrap()
        .with_uvs(vec![
            glam::Vec2::new(lo, hi),
            glam::Vec2::new(hi, hi),
            glam::Vec2::new(hi, lo),
            glam::Vec2::new(lo, lo),
        ])
        .unwrap();
        let mut meshes = Meshes::default();
        let plane = meshes.add(plane);
        w.insert_resource(meshes);
        let rgba: Vec<u8> = (0..64 * 64)
            .flat_map(|i| {
                let (x, y) = (i % 64, i / 64);
                if (x / 8 + y / 8) % 2 == 0 {
                    [230, 40, 20, 255]
                } else {
                    [20, 60, 200, 255]
                }
            })
            .collect();
        let texture = Texture::with_color_space("checker", 64, 64, rgba, space)
            .unwrap()
            .with_sampler(sampler);
        let mut textures = Textures::default();
        let handle = textures.add(texture);
        w.insert_resource(textures);
        w.spawn(Camera {
            position: Vec3::new(0.0, 1.5, 8.0),
            target: Vec3::new(0.0, 0.0, -10.0),
            ..Camera::default()
        });
        w.spawn((
            plane,
            Material {
                diffuse_texture: Some(handle),
                ..unlit(Vec3::ONE)
            },
            Transform::IDENTITY,
        ));
        w
    }
}

#[test]
fn samplers_and_mipmaps_match_the_reference() {
    let trilinear = Sampler::default();
    let cases = [
        ("trilinear", trilinear, ColorSpace::Linear),
        ("trilinear-srgb", trilinear, ColorSpace::Srgb),
        (
            "nearest-mip-clamp",
            Sampler {
                address_u: AddressMode::ClampToEdge,
                address_v: AddressMode::MirroredRepeat,
                mipmap_filter: Some(Filter::Nearest),
                ..trilinear
            },
            ColorSpace::Linear,
        ),
        ("bilinear-no-mips", Sampler::BILINEAR, ColorSpace::Linear),
    ];
    for (name, sampler, space) in cases {
        check_against_reference(
            &format!("sampler-{name}"),
            receding_checker(sampler, space),
            160,
            120,
        );
    }
}

/// A 64×64 one-texel checker (black and white), drawn unlit into `n × n` pixels with
/// nearest texels and linear mipmaps: level 0 gives 0 or 255, level 1 is all 128, so a
/// black texel's pixel reads `128 · frac(λ)` and shows the GPU's level of detail.
fn lod_probe() -> impl Fn() -> World {
    move || {
        let mut w = ortho_world(2.0);
        let quad = add_quad(&mut w, 2.0, 2.0);
        let rgba: Vec<u8> = (0..64 * 64)
            .flat_map(|i| {
                let v = if (i % 64 + i / 64) % 2 == 0 { 0 } else { 255 };
                [v, v, v, 255]
            })
            .collect();
        let texture = Texture::new("one-texel checker", 64, 64, rgba)
            .unwrap()
            .with_sampler(Sampler {
                mag_filter: Filter::Nearest,
                min_filter: Filter::Nearest,
                mipmap_filter: Some(Filter::Linear),
                ..Sampler::default()
            });
        let texture = add_texture(&mut w, texture);
        w.spawn((
            quad,
            Material {
                diffuse_texture: Some(texture),
                ..unlit(Vec3::ONE)
            },
            Transform::IDENTITY,
        ));
        w
    }
}

#[test]
fn software_gpus_approximate_log2_for_the_level_of_detail() {
    // λ = log2(64/n) runs through (0, 1) for n in 33..63. Each GPU must match the
    // reference under its adapter's rule within 1/255 at every pixel; for Mesa's
    // software GPUs the exact rule is measurably off (by ≥ 3/255 somewhere), which is why
    // the comparison uses theirs.
    for backend in backends() {
        let adapter = crate::support::gpu(backend).adapter.name.clone();
        let rule = lucent_reference::LodRule::for_adapter(&adapter);
        let mut exact_worst = 0u8;
        for n in (34..=62).step_by(4) {
            let mut w = lod_probe()();
            let image = render(backend, &mut w, n, n);
            let expected = lucent_reference::render_with(&lod_probe()(), n, n, rule).unwrap();
            let exact = lucent_reference::render(&lod_probe()(), n, n).unwrap();
            // Pixel centres exactly on a texel edge (u·64 = (x + ½)·64/n an integer) may
            // pick either texel in fixed point; they say nothing about λ.
            let on_edge = |i: u32| ((2 * i + 1) * 32).is_multiple_of(n);
            for (y, x) in (0..n).flat_map(|y| (0..n).map(move |x| (y, x))) {
                if on_edge(x) || on_edge(y) {
                    continue;
                }
                let got = rgb(&image, x, y);
                let want = rgb(&expected.rgba, x, y);
                assert!(
                    channel_distance(got, want) <= 1,
                    "{adapter}, n = {n}: pixel ({x}, {y}) {got:?}, the {rule:?} rule gives {want:?}"
                );
                exact_worst = exact_worst.max(channel_distance(got, rgb(&exact.rgba, x, y)));
            }
        }
        eprintln!(
            "{adapter}: {rule:?} rule within 1/255; exact log2 off by up to {exact_worst}/255"
        );
        if rule == lucent_reference::LodRule::MesaFastLog2 {
            assert!(
                exact_worst >= 3,
                "{adapter}: exact log2 would do ({exact_worst}/255)"
            );
        }
    }
}

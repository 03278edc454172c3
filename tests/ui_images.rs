//! Images in the screen-space layer (SPEC §10, `UiImage`): each pixel shows the texel
//! under its centre, tinted; against the reference over a 3D frame; uploaded once; an
//! unknown texture is an error under strict and left out otherwise (GPU, both
//! backends).

use crate::support::accuracy::check_against_reference;
use crate::support::{backends, gpu, strict, world};
use bevy_ecs::world::World;
use glam::{Vec2, Vec4};
use lucent_render::{RenderError, Renderer};
use lucent_scene::{
    Anchor, ColorSpace, ScreenPosition, Texture, TextureHandle, Textures, UiImage, UiRect,
};

/// A 4 × 2 texture whose texel (x, y) is (60·x + 15, 100·y + 50, 200 − 40·x, 255).
fn ramp(space: ColorSpace) -> Texture {
    let mut rgba = Vec::new();
    for y in 0..2u32 {
        for x in 0..4u32 {
            rgba.extend_from_slice(&[
                (60 * x + 15) as u8,
                (100 * y + 50) as u8,
                (200 - 40 * x) as u8,
                255,
            ]);
        }
    }
    Texture::with_color_space("ramp", 4, 2, rgba, space).unwrap()
}

/// A camera over nothing, cleared to black (linear output).
fn stage() -> World {
    world(
        "Scene(
          camera: (position: (0.0, 0.0, 5.0), target: (0.0, 0.0, 0.0)),
          entities: [],
        )",
    )
}

/// An image rectangle of `size` at (`x`, `y`) from the top-left corner.
fn spawn_image(w: &mut World, texture: TextureHandle, size: Vec2, at: Vec2, color: Vec4) {
    w.spawn((
        UiRect { size, color },
        UiImage(texture),
        ScreenPosition::new(Anchor::TopLeft, at),
    ));
}

#[test]
fn each_pixel_of_an_image_shows_the_texel_under_its_centre() {
    // 4 × 2 texels on 10 × 6 pixels at (3, 2): pixel (i, j) of the rectangle shows
    // texel (⌊(i + ½)·4/10⌋, ⌊(j + ½)·2/6⌋), untinted over black, linear throughout.
    for backend in backends() {
        let mut w = stage();
        let texture = w.resource_mut::<Textures>().add(ramp(ColorSpace::Linear));
        spawn_image(
            &mut w,
            texture,
            Vec2::new(10.0, 6.0),
            Vec2::new(3.0, 2.0),
            Vec4::ONE,
        );
        let mut renderer = strict(gpu(backend));
        let image = renderer.render(&mut w, 24, 12).unwrap();
        for j in 0..6u32 {
            for i in 0..10u32 {
                let tx = ((i as f64 + 0.5) * 4.0 / 10.0).floor() as u32;
                let ty = ((j as f64 + 0.5) * 2.0 / 6.0).floor() as u32;
                let want = [
                    (60 * tx + 15) as u8,
                    (100 * ty + 50) as u8,
                    (200 - 40 * tx) as u8,
                ];
                let got = image.get_pixel(3 + i, 2 + j).0;
                assert_eq!(got[..3], want, "{}: pixel ({i}, {j})", backend.name());
            }
        }
        assert_eq!(
            image.get_pixel(13, 2).0[..3],
            [0, 0, 0],
            "right of the image"
        );
        let first = Renderer::stats(&w);
        // The texture's bytes over what the same frame without the image uploads
        // (the 3D frame's uniforms and the quad); then, with the rectangle moved, its
        // vertices alone: the texture is not sent again.
        let mut plain = stage();
        plain.spawn((
            UiRect {
                size: Vec2::new(10.0, 6.0),
                color: Vec4::ONE,
            },
            ScreenPosition::new(Anchor::TopLeft, Vec2::new(3.0, 2.0)),
        ));
        strict(gpu(backend)).render(&mut plain, 24, 12).unwrap();
        let without = Renderer::stats(&plain).bytes_uploaded;
        // Every level of the texture's mip chain goes up (4×2, 2×1, 1×1: 44 bytes).
        let texels: u64 = ramp(ColorSpace::Linear)
            .levels()
            .iter()
            .map(|l| l.rgba.len() as u64)
            .sum();
        assert_eq!(texels, 44);
        assert_eq!(first.bytes_uploaded, without + texels, "{}", backend.name());
        let mut q = w.query::<&mut ScreenPosition>();
        q.single_mut(&mut w).unwrap().offset.x += 2.0;
        renderer.render(&mut w, 24, 12).unwrap();
        let moved = Renderer::stats(&w);
        assert!(moved.ui_vertex_bytes_uploaded > 0);
        assert_eq!(
            moved.bytes_uploaded,
            moved.ui_vertex_bytes_uploaded,
            "{}",
            backend.name()
        );
        renderer.render(&mut w, 24, 12).unwrap();
        assert_eq!(Renderer::stats(&w).bytes_uploaded, 0, "{}", backend.name());
    }
}

#[test]
fn tinted_translucent_images_over_a_3d_frame_match_the_reference() {
    let make = || {
        let mut w = world(lucent_scene::showcase::SHOWCASE_RON);
        let (srgb, linear) = {
            let mut textures = w.resource_mut::<Textures>();
            (
                textures.add(ramp(ColorSpace::Srgb)),
                textures.add(ramp(ColorSpace::Linear)),
            )
        };
        // Magnified and minified, tinted and half transparent.
        spawn_image(
            &mut w,
            srgb,
            Vec2::new(37.0, 11.5),
            Vec2::new(5.0, 4.0),
            Vec4::new(1.0, 0.8, 0.6, 0.7),
        );
        spawn_image(
            &mut w,
            linear,
            Vec2::new(3.0, 2.0),
            Vec2::new(60.0, 30.0),
            Vec4::ONE,
        );
        spawn_image(
            &mut w,
            linear,
            Vec2::new(48.0, 20.0),
            Vec2::new(70.0, 60.0),
            Vec4::new(1.0, 1.0, 1.0, 0.5),
        );
        w
    };
    for report in check_against_reference("ui-images", make, 128, 96) {
        assert_eq!(report.off_edge_outliers, 0, "{}", report.case);
    }
}

#[test]
fn an_image_of_an_unknown_texture_is_an_error_under_strict_and_left_out_otherwise() {
    for backend in backends() {
        let mut w = stage();
        spawn_image(
            &mut w,
            TextureHandle(77),
            Vec2::new(8.0, 8.0),
            Vec2::ZERO,
            Vec4::ONE,
        );
        let error = strict(gpu(backend)).render(&mut w, 16, 16).unwrap_err();
        assert!(
            matches!(&error, RenderError::InvalidComponent { reason, .. } if reason.contains("texture 77")),
            "{}: {error}",
            backend.name()
        );
        let mut w = stage();
        spawn_image(
            &mut w,
            TextureHandle(77),
            Vec2::new(8.0, 8.0),
            Vec2::ZERO,
            Vec4::ONE,
        );
        let mut renderer = Renderer::new(gpu(backend));
        let image = renderer.render(&mut w, 16, 16).unwrap();
        assert!(
            Renderer::stats(&w)
                .skipped
                .iter()
                .any(|s| s.reason.contains("texture 77"))
        );
        assert_eq!(image.get_pixel(2, 2).0[..3], [0, 0, 0]);
    }
    assert!(
        lucent_reference::render(
            &{
                let mut w = stage();
                spawn_image(
                    &mut w,
                    TextureHandle(77),
                    Vec2::new(8.0, 8.0),
                    Vec2::ZERO,
                    Vec4::ONE,
                );
                w
            },
            16,
            16
        )
        .is_err()
    );
}

//! JPEG and WebP textures (baseline, progressive and grey-scale JPEG; lossy and lossless
//! WebP; `EXT_texture_webp` with and without its fallback): every decoded texel equals
//! what the `image` crate decodes from the same bytes; truncated files and bombs are
//! typed errors naming the image and the file.

use crate::support::b64encode;
use lucent_gltf::{GltfError, ImportOptions, Model};
use serde_json::{Value, json};
use std::path::Path;

fn data(name: &str) -> Vec<u8> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/images")
        .join(name);
    std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// An 8×6 RGB pattern encoded as a baseline JPEG (quality 90).
fn baseline_jpeg() -> Vec<u8> {
    let image = image::RgbImage::from_fn(8, 6, |x, y| {
        image::Rgb([(x * 30) as u8, (y * 40) as u8, 200])
    });
    let mut bytes = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut bytes, 90)
        .encode_image(&image)
        .unwrap();
    bytes
}

/// A 5×4 grey-scale JPEG.
fn grey_jpeg() -> Vec<u8> {
    let image = image::GrayImage::from_fn(5, 4, |x, y| image::Luma([(x * 50 + y * 10) as u8]));
    let mut bytes = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut bytes, 95)
        .encode_image(&image)
        .unwrap();
    bytes
}

/// A 3×2 RGBA lossless WebP.
fn lossless_webp() -> Vec<u8> {
    let image = image::RgbaImage::from_fn(3, 2, |x, y| {
        image::Rgba([x as u8 * 100, y as u8 * 200, 7, 128 + x as u8])
    });
    let mut bytes = Vec::new();
    image::codecs::webp::WebPEncoder::new_lossless(&mut bytes)
        .encode(image.as_raw(), 3, 2, image::ExtendedColorType::Rgba8)
        .unwrap();
    bytes
}

/// A textured triangle whose `images` and `textures` are given; the material samples
/// texture 0.
fn textured(images: Value, textures: Value, used: &[&str], required: &[&str]) -> Value {
    let mut bin: Vec<u8> = Vec::new();
    for f in [
        0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0,
    ] {
        bin.extend(f.to_le_bytes());
    }
    json!({
        "asset": { "version": "2.0" },
        "extensionsUsed": used,
        "extensionsRequired": required,
        "scenes": [{ "nodes": [0] }],
        "nodes": [{ "mesh": 0 }],
        "meshes": [{ "primitives": [{ "attributes": { "POSITION": 0, "TEXCOORD_0": 1 }, "material": 0 }] }],
        "materials": [{ "pbrMetallicRoughness": { "baseColorTexture": { "index": 0 } } }],
        "buffers": [{ "byteLength": bin.len(), "uri": format!("data:application/octet-stream;base64,{}", b64encode(&bin)) }],
        "bufferViews": [{ "buffer": 0, "byteLength": 36 }, { "buffer": 0, "byteOffset": 36, "byteLength": 24 }],
        "accessors": [
            { "bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0] },
            { "bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2" }
        ],
        "images": images,
        "textures": textures
    })
}

fn uri(media: &str, bytes: &[u8]) -> Value {
    json!({ "uri": format!("data:{media};base64,{}", b64encode(bytes)) })
}

fn import(json: &Value) -> Result<Model, GltfError> {
    let bytes = serde_json::to_vec(json).unwrap();
    Model::from_slice(&bytes, "images.gltf", None, &ImportOptions::default())
}

/// The image crate's own decoding of `bytes`, as RGBA8.
fn decoded(bytes: &[u8]) -> Vec<u8> {
    image::load_from_memory(bytes)
        .unwrap()
        .to_rgba8()
        .into_raw()
}

#[test]
fn jpeg_and_webp_textures_hold_the_texels_the_image_crate_decodes() {
    let progressive = data("progressive.jpg");
    assert!(
        progressive.windows(2).any(|w| w == [0xFF, 0xC2]),
        "the vendored JPEG is progressive (SOF2)"
    );
    for (what, media, bytes) in [
        ("baseline JPEG", "image/jpeg", baseline_jpeg()),
        ("grey-scale JPEG", "image/jpeg", grey_jpeg()),
        ("progressive JPEG", "image/jpeg", progressive),
        ("lossy WebP", "image/webp", data("lossy.webp")),
        ("lossless WebP", "image/webp", lossless_webp()),
    ] {
        let model = import(&textured(
            json!([uri(media, &bytes)]),
            json!([{ "source": 0 }]),
            &[],
            &[],
        ))
        .unwrap_or_else(|e| panic!("{what}: {e}"));
        assert!(
            model.warnings().is_empty(),
            "{what}: {:?}",
            model.warnings()
        );
        let texture = &model.textures()[0];
        assert_eq!(texture.rgba(), decoded(&bytes).as_slice(), "{what}");
        if what == "grey-scale JPEG" {
            // Converted: grey in all three channels, opaque.
            assert!(
                texture
                    .rgba()
                    .chunks(4)
                    .all(|t| t[0] == t[1] && t[1] == t[2] && t[3] == 255)
            );
        }
    }
}

#[test]
fn ext_texture_webp_is_preferred_over_its_fallback_and_works_without_one() {
    let png = {
        let mut bytes = Vec::new();
        image::RgbaImage::from_pixel(2, 2, image::Rgba([255, 0, 0, 255]))
            .write_to(
                &mut std::io::Cursor::new(&mut bytes),
                image::ImageFormat::Png,
            )
            .unwrap();
        bytes
    };
    let webp = lossless_webp();
    let with_fallback = textured(
        json!([uri("image/png", &png), uri("image/webp", &webp)]),
        json!([{ "source": 0, "extensions": { "EXT_texture_webp": { "source": 1 } } }]),
        &["EXT_texture_webp"],
        &[],
    );
    let model = import(&with_fallback).unwrap();
    assert_eq!(model.textures()[0].rgba(), decoded(&webp).as_slice());
    assert_eq!(model.extensions_used(), ["EXT_texture_webp"]);
    assert!(model.extensions_unsupported().is_empty());
    // Required, without a fallback `source`.
    let only = textured(
        json!([uri("image/webp", &webp)]),
        json!([{ "extensions": { "EXT_texture_webp": { "source": 0 } } }]),
        &["EXT_texture_webp"],
        &["EXT_texture_webp"],
    );
    let model = import(&only).unwrap();
    assert_eq!(model.textures()[0].rgba(), decoded(&webp).as_slice());
    // A texture with neither is an error naming it.
    let neither = textured(json!([]), json!([{}]), &[], &[]);
    let e = import(&neither).unwrap_err();
    assert!(e.to_string().contains("texture 0 has no image"), "{e}");
}

/// `bytes` with the first SOF marker's height and width set to `side`.
fn jpeg_declaring(mut bytes: Vec<u8>, side: u16) -> Vec<u8> {
    let at = bytes
        .windows(2)
        .position(|w| w[0] == 0xFF && (w[1] == 0xC0 || w[1] == 0xC2))
        .expect("a SOF marker");
    // FF Cn, length (2), precision (1), height (2), width (2).
    bytes[at + 5..at + 7].copy_from_slice(&side.to_be_bytes());
    bytes[at + 7..at + 9].copy_from_slice(&side.to_be_bytes());
    bytes
}

/// A lossless WebP header (RIFF, VP8L) declaring `side × side` pixels and nothing else.
fn webp_declaring(side: u32) -> Vec<u8> {
    let bits: u32 = (side - 1) | ((side - 1) << 14);
    let mut vp8l = vec![0x2F];
    vp8l.extend(bits.to_le_bytes());
    vp8l.extend([0u8; 16]);
    let mut bytes = b"RIFF".to_vec();
    bytes.extend((4 + 8 + vp8l.len() as u32).to_le_bytes());
    bytes.extend(b"WEBPVP8L");
    bytes.extend((vp8l.len() as u32).to_le_bytes());
    bytes.extend(vp8l);
    bytes
}

#[test]
fn truncated_and_oversized_jpeg_and_webp_files_are_errors_naming_image_and_file() {
    let jpeg = baseline_jpeg();
    let webp = lossless_webp();
    for (what, media, bytes, says) in [
        (
            "truncated JPEG",
            "image/jpeg",
            jpeg[..jpeg.len() / 2].to_vec(),
            "cannot decode",
        ),
        (
            "truncated WebP",
            "image/webp",
            webp[..webp.len() - 6].to_vec(),
            "cannot decode",
        ),
        // 60000² would be 14 GiB of RGBA: refused from the header, before decoding.
        (
            "JPEG bomb",
            "image/jpeg",
            jpeg_declaring(jpeg.clone(), 60_000),
            "above the limit",
        ),
        // 16384² = 2²⁸ texels: over the file's texel budget, refused from the header.
        ("WebP bomb", "image/webp", webp_declaring(16_384), "texels"),
    ] {
        let json = textured(
            json!([uri(media, &bytes)]),
            json!([{ "source": 0 }]),
            &[],
            &[],
        );
        let e = import(&json).unwrap_err();
        assert!(
            matches!(e, GltfError::Image { image: 0, .. }),
            "{what}: {e}"
        );
        let text = e.to_string();
        assert!(text.starts_with("images.gltf: image 0"), "{what}: {text}");
        assert!(text.contains(says), "{what}: {text}");
    }
}

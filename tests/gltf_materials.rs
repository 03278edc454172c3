//! The Khronos material samples (`tests/data/gltf-materials/`, a byte-for-byte copy of
//! the shared `gltf-materials/`, one folder per model with its external buffers and
//! images): each imports with the warnings listed here and no others, carries the maps,
//! coordinate sets and transforms its file asks for, and renders against the reference
//! (SPEC §5) on every backend, in each shading model.

use crate::support::accuracy::check_against_reference;
use bevy_ecs::world::World;
use lucent::gltf::ImportOptions;
use lucent_scene::{Material, Shading, TextureSlot};
use std::path::PathBuf;

fn sample(model: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("data/gltf-materials")
        .join(model)
        .join(format!("{model}.gltf"))
}

/// Every model, with the warnings its import must give (exactly these).
const MODELS: [(&str, &[&str]); 8] = [
    ("Box With Spaces", &[]),
    ("BoxTexturedNonPowerOfTwo", &[]),
    ("NormalTangentMirrorTest", &[]),
    ("NormalTangentTest", &[]),
    ("TextureEncodingTest", &[]),
    (
        "TextureTransformMultiTest",
        &["extension KHR_materials_clearcoat is not supported (optional in this file); ignored"],
    ),
    ("TextureTransformTest", &[]),
    ("Unicode❤♻Test", &[]),
];

/// The world `lucent render MODEL` draws, and the import's warnings.
fn model_world(model: &str, shading: Option<Shading>) -> (World, Vec<String>) {
    let mut world = World::new();
    let options = ImportOptions {
        shading,
        ..ImportOptions::default()
    };
    let report =
        lucent::gltf_world::model_world(&sample(model), &options, &Default::default(), &mut world)
            .unwrap_or_else(|e| panic!("{model}: {e}"));
    (world, report.warnings)
}

fn materials(world: &mut World) -> Vec<Material> {
    world.query::<&Material>().iter(world).copied().collect()
}

#[test]
fn the_vendored_material_samples_match_their_checksum_list_and_the_shared_originals() {
    let files = crate::support::check_vendored("gltf-materials");
    assert!(files >= 40, "{files} files");
}

#[test]
fn every_material_sample_imports_with_exactly_its_warnings_and_its_maps() {
    for (model, warnings) in MODELS {
        let (mut world, got) = model_world(model, None);
        assert_eq!(got, warnings, "{model}");
        let m = materials(&mut world);
        assert!(!m.is_empty(), "{model}: nothing drawn");
        let any = |f: &dyn Fn(&Material) -> bool| m.iter().any(f);
        match model {
            // Percent-encoded URIs (`Box%20With%20Spaces.bin`, `Normal%20Map.png`) and
            // the normal and metallic-roughness textures behind them.
            "Box With Spaces" => {
                assert!(any(&|m| m.diffuse_texture.is_some()), "{model}");
                assert!(any(&|m| m.maps.normal.is_some()), "{model}");
                assert!(any(&|m| m.maps.metallic_roughness.is_some()), "{model}");
            }
            "NormalTangentTest" | "NormalTangentMirrorTest" => {
                assert!(any(&|m| m.maps.normal.is_some()), "{model}");
                assert!(any(&|m| m.maps.occlusion.is_some()), "{model}");
                assert!(any(&|m| m.maps.metallic_roughness.is_some()), "{model}");
            }
            // Offset, rotation and scale on the base colour texture.
            "TextureTransformTest" => {
                let t = |m: &Material| *m.maps.uv(TextureSlot::Diffuse);
                assert!(any(&|m| t(m).offset != glam::Vec2::ZERO), "{model}");
                assert!(any(&|m| t(m).rotation != 0.0), "{model}");
                assert!(any(&|m| t(m).scale != glam::Vec2::ONE), "{model}");
            }
            // Transforms on every slot and TEXCOORD_1.
            "TextureTransformMultiTest" => {
                assert!(any(&|m| m.maps.uv.iter().any(|t| t.set == 1)), "{model}");
                assert!(any(&|m| m.maps.normal.is_some()), "{model}");
            }
            // A non-ASCII file name in the URI.
            "Unicode❤♻Test" => assert!(any(&|m| m.diffuse_texture.is_some()), "{model}"),
            _ => {}
        }
    }
}

#[test]
fn every_material_sample_matches_the_reference_in_each_shading_model() {
    for (model, _) in MODELS {
        // The import's own shading (Phong) and the two per-vertex/per-face ones, which
        // ignore the maps but keep the transforms (SPEC §6).
        for shading in [None, Some(Shading::Gouraud), Some(Shading::Flat)] {
            let case = format!("gltf-materials-{model}-{shading:?}");
            check_against_reference(&case, || model_world(model, shading).0, 320, 240);
        }
    }
}

#[test]
fn texture_encoding_test_ignores_gamma_chunks_and_icc_profiles() {
    // TextureEncodingTest's README: each colour comes as a plain PNG, one with a gAMA
    // chunk and one with an ICC profile; a loader must use the stored bytes of all three.
    let dir =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data/gltf-materials/TextureEncodingTest");
    for colour in ["0_136_0", "0_136_255"] {
        let decode = |name: String| {
            let bytes = std::fs::read(dir.join(&name)).unwrap();
            lucent_scene::decode_rgba8(&name, &bytes).unwrap()
        };
        let plain = decode(format!("{colour}.png"));
        assert_eq!(
            decode(format!("{colour}_gamma.png")),
            plain,
            "{colour}: gamma"
        );
        assert_eq!(decode(format!("{colour}_icc.png")), plain, "{colour}: ICC");
        // And the stored bytes are the colour the name says (0, 136, 0|255).
        let want: Vec<u8> = colour.split('_').map(|c| c.parse().unwrap()).collect();
        assert_eq!(&plain.2[..3], &want[..], "{colour}");
    }
}

//! Bad input is a typed error naming the file and the part, never a panic: hand-made
//! broken files (the mutation corpus of every sample is in `mutations`).

use crate::support::*;
use lucent_gltf::{GltfError, ImportOptions, Model, Part};
use serde_json::{Value, json};
use std::time::Instant;

fn err(json: &Value) -> GltfError {
    match import(json) {
        Ok(_) => panic!("expected an error"),
        Err(e) => e,
    }
}

fn triangle() -> Value {
    sample_json("Triangle.gltf")
}

#[test]
fn glb_loads_and_truncated_glb_is_an_error() {
    let bytes = sample_glb("Triangle.gltf");
    let model = Model::from_slice(&bytes, "tri.glb", None, &ImportOptions::default()).unwrap();
    assert_eq!(model.summary().triangles, 1);
    for len in [11, 12, 19, 20, 40, bytes.len() - 1] {
        let e = Model::from_slice(&bytes[..len], "tri.glb", None, &ImportOptions::default())
            .unwrap_err();
        assert!(matches!(e, GltfError::Glb { .. }), "{len}: {e}");
        let text = e.to_string();
        assert!(
            text.starts_with("tri.glb: GLB container: truncated"),
            "{text}"
        );
    }
    // A header declaring less than its own 12 bytes (`gltf::Gltf::from_slice` panics on
    // this one: it subtracts 12 from the declared length unchecked).
    let mut short = bytes.clone();
    short[8..12].copy_from_slice(&4u32.to_le_bytes());
    let e = Model::from_slice(&short, "tri.glb", None, &ImportOptions::default()).unwrap_err();
    assert!(matches!(e, GltfError::Glb { .. }), "{e}");
    // A GLB whose buffer 0 has no BIN chunk.
    let mut json = triangle();
    json["buffers"][0].as_object_mut().unwrap().remove("uri");
    let mut no_bin = glb(&json, &[]);
    no_bin.truncate(no_bin.len() - 8);
    let total = no_bin.len() as u32;
    no_bin[8..12].copy_from_slice(&total.to_le_bytes());
    let e = Model::from_slice(&no_bin, "tri.glb", None, &ImportOptions::default()).unwrap_err();
    assert!(matches!(e, GltfError::Buffer { buffer: 0, .. }), "{e}");
}

#[test]
fn bad_json_is_an_error() {
    let e = Model::from_slice(
        b"{ \"asset\": ",
        "bad.gltf",
        None,
        &ImportOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(e, GltfError::Json { .. }), "{e}");
    assert!(
        e.to_string().starts_with("bad.gltf: invalid glTF JSON"),
        "{e}"
    );
    // Valid JSON, invalid glTF: an index out of range (the gltf crate's validation).
    let mut json = triangle();
    json["meshes"][0]["primitives"][0]["indices"] = json!(9);
    let e = err(&json);
    assert!(matches!(e, GltfError::Validation { .. }), "{e}");
    assert!(e.to_string().contains("indices"), "{e}");
    // POSITION out of range: checked before the gltf crate's validation, whose
    // primitive hook indexes the accessors with it unchecked (`gltf::Gltf::from_slice`
    // panics on this one; the mutation corpus found 44 such inputs without the check).
    let mut json = triangle();
    json["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = json!(99);
    let e = err(&json);
    assert!(matches!(e, GltfError::Validation { .. }), "{e}");
    assert!(e.to_string().contains("POSITION"), "{e}");
}

#[test]
fn external_buffers_resolve_in_the_folder_with_percent_decoding() {
    let dir = temp_dir("external");
    let mut json = triangle();
    let bin = buffer_bytes(&json, 0);
    std::fs::write(dir.join("my data.bin"), &bin).unwrap();
    json["buffers"][0]["uri"] = json!("my%20data.bin");
    std::fs::write(dir.join("ok.gltf"), serde_json::to_vec(&json).unwrap()).unwrap();
    let model = Model::load(&dir.join("ok.gltf"), &ImportOptions::default()).unwrap();
    assert_eq!(model.summary().triangles, 1);
    // Missing file.
    json["buffers"][0]["uri"] = json!("missing.bin");
    let path = dir.join("missing.gltf");
    std::fs::write(&path, serde_json::to_vec(&json).unwrap()).unwrap();
    let e = Model::load(&path, &ImportOptions::default()).unwrap_err();
    assert!(
        matches!(
            e,
            GltfError::MissingFile {
                part: Part::Buffer(0),
                ..
            }
        ),
        "{e}"
    );
    let text = e.to_string();
    assert!(
        text.contains("missing.gltf: buffer 0") && text.contains("missing.bin"),
        "{text}"
    );
    // The same JSON as bytes without a folder: refused.
    let e = import(&json).unwrap_err();
    assert!(
        matches!(
            e,
            GltfError::Uri {
                part: Part::Buffer(0),
                ..
            }
        ),
        "{e}"
    );
    // The file itself missing.
    let e = Model::load(&dir.join("nope.gltf"), &ImportOptions::default()).unwrap_err();
    assert!(matches!(e, GltfError::Io { .. }), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn uris_leaving_the_folder_are_refused_unless_allowed() {
    let dir = temp_dir("outside");
    let model_dir = dir.join("model");
    std::fs::create_dir_all(&model_dir).unwrap();
    let mut json = triangle();
    let bin = buffer_bytes(&json, 0);
    std::fs::write(dir.join("x.bin"), &bin).unwrap();
    let absolute = dir.join("x.bin").canonicalize().unwrap();
    let allow = ImportOptions {
        allow_outside_folder: true,
        ..ImportOptions::default()
    };
    let mut cases = vec![
        ("../x.bin".to_owned(), "`..` leaves"),
        // Percent-encoded, `..` and `/` are decoded before the folder rule applies.
        ("%2E%2E/x.bin".to_owned(), "`..` leaves"),
        ("%2e%2e%2Fx.bin".to_owned(), "`..` leaves"),
        (absolute.display().to_string(), "absolute"),
    ];
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink(dir.join("x.bin"), model_dir.join("link.bin")).unwrap();
        cases.push(("link.bin".to_owned(), "outside the model's folder"));
    }
    for (uri, reason) in cases {
        json["buffers"][0]["uri"] = json!(uri);
        let bytes = serde_json::to_vec(&json).unwrap();
        let e = Model::from_slice(
            &bytes,
            "m.gltf",
            Some(&model_dir),
            &ImportOptions::default(),
        )
        .unwrap_err();
        assert!(
            matches!(
                e,
                GltfError::Uri {
                    part: Part::Buffer(0),
                    ..
                }
            ),
            "{uri}: {e}"
        );
        assert!(e.to_string().contains(reason), "{uri}: {e}");
        let model = Model::from_slice(&bytes, "m.gltf", Some(&model_dir), &allow)
            .unwrap_or_else(|e| panic!("{uri} allowed: {e}"));
        assert_eq!(model.summary().triangles, 1);
    }
    for uri in ["https://example.com/x.bin", "http://example.com/x.bin"] {
        json["buffers"][0]["uri"] = json!(uri);
        let bytes = serde_json::to_vec(&json).unwrap();
        let e = Model::from_slice(&bytes, "m.gltf", Some(&model_dir), &allow).unwrap_err();
        assert!(matches!(e, GltfError::Uri { .. }), "{e}");
        assert!(e.to_string().contains("remote URIs are not fetched"), "{e}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_base64_is_an_error() {
    let mut json = triangle();
    let uri = json["buffers"][0]["uri"].as_str().unwrap().to_owned();
    let comma = uri.find(',').unwrap();
    let broken = format!("{}!{}", &uri[..comma + 5], &uri[comma + 6..]);
    json["buffers"][0]["uri"] = json!(broken);
    let e = err(&json);
    assert!(
        matches!(
            e,
            GltfError::Base64 {
                part: Part::Buffer(0),
                ..
            }
        ),
        "{e}"
    );
    assert!(
        e.to_string().contains("buffer 0: bad base64") && e.to_string().contains("offset 4"),
        "{e}"
    );
}

#[test]
fn byte_ranges_outside_their_container_are_errors() {
    let mut json = triangle();
    json["accessors"][1]["byteOffset"] = json!(12);
    let e = err(&json);
    assert!(
        matches!(
            e,
            GltfError::ByteRange {
                part: Part::Accessor(1),
                start: 12,
                end: 48,
                length: 36,
                ..
            }
        ),
        "{e}"
    );
    assert_eq!(
        e.to_string(),
        "test.gltf: accessor 1: byte range 12..48 exceeds buffer view 1 (36 bytes)"
    );
    let mut json = triangle();
    json["bufferViews"][1]["byteLength"] = json!(100);
    let e = err(&json);
    assert_eq!(
        e.to_string(),
        "test.gltf: buffer view 1: byte range 8..108 exceeds buffer 0 (44 bytes)"
    );
    // Overflowing arithmetic is a range error too.
    let mut json = triangle();
    json["accessors"][1]["count"] = json!(u64::MAX / 2);
    let e = err(&json);
    assert!(
        matches!(
            e,
            GltfError::ByteRange {
                part: Part::Accessor(1),
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn bad_vertex_data_is_an_error() {
    // Index 0 (u16 at byte 0) → 7 with 3 vertices.
    let mut json = triangle();
    let mut bin = buffer_bytes(&json, 0);
    bin[0..2].copy_from_slice(&7u16.to_le_bytes());
    set_buffer(&mut json, 0, &bin);
    let e = err(&json);
    assert!(
        matches!(
            e,
            GltfError::IndexOutOfRange {
                index: 7,
                at: 0,
                vertices: 3,
                accessor: 0,
                ..
            }
        ),
        "{e}"
    );
    assert!(
        e.to_string()
            .contains("mesh 0 primitive 0: accessor 0: index 7"),
        "{e}"
    );
    // Position 0's x (f32 at byte 8) → NaN.
    let mut json = triangle();
    let mut bin = buffer_bytes(&json, 0);
    bin[8..12].copy_from_slice(&f32::NAN.to_le_bytes());
    set_buffer(&mut json, 0, &bin);
    let e = err(&json);
    assert!(
        matches!(
            e,
            GltfError::NonFinitePosition {
                at: 0,
                accessor: 1,
                ..
            }
        ),
        "{e}"
    );
    assert!(
        e.to_string()
            .contains("mesh 0 primitive 0: accessor 1: position 0 is not finite"),
        "{e}"
    );
}

#[test]
fn node_cycles_and_shared_children_are_errors() {
    let mut json = triangle();
    json["nodes"] = json!([{ "mesh": 0, "children": [1] }, { "children": [0] }]);
    let e = err(&json);
    assert!(
        matches!(&e, GltfError::NodeCycle { node: 0, cycle, .. } if cycle == &[0, 1, 0]),
        "{e}"
    );
    assert!(
        e.to_string()
            .contains("node 0: is its own ancestor (cycle 0 → 1 → 0)"),
        "{e}"
    );
    // Its own child.
    json["nodes"] = json!([{ "mesh": 0, "children": [0] }]);
    let e = err(&json);
    assert!(
        matches!(&e, GltfError::NodeCycle { node: 0, cycle, .. } if cycle == &[0, 0]),
        "{e}"
    );
    // A child of two parents.
    json["nodes"] = json!([{ "children": [2] }, { "children": [2] }, { "mesh": 0 }]);
    json["scenes"][0]["nodes"] = json!([0, 1]);
    let e = err(&json);
    assert!(
        matches!(
            e,
            GltfError::SharedChild {
                node: 2,
                first: 0,
                second: 1,
                ..
            }
        ),
        "{e}"
    );
    assert!(
        e.to_string()
            .contains("node 2: is a child of both node 0 and node 1"),
        "{e}"
    );
    // A scene root that is somebody's child.
    json["nodes"] = json!([{ "children": [1] }, { "mesh": 0 }]);
    json["scenes"][0]["nodes"] = json!([0, 1]);
    let e = err(&json);
    assert!(
        matches!(
            e,
            GltfError::SceneRoot {
                node: 1,
                parent: 0,
                ..
            }
        ),
        "{e}"
    );
    // Deeper than 1024 levels.
    let chain: Vec<Value> = (0..1100)
        .map(|i| {
            if i < 1099 {
                json!({ "children": [i + 1] })
            } else {
                json!({ "mesh": 0 })
            }
        })
        .collect();
    json["nodes"] = Value::Array(chain);
    json["scenes"][0]["nodes"] = json!([0]);
    let e = err(&json);
    assert!(matches!(e, GltfError::TooDeep { node: 1025, .. }), "{e}");
}

#[test]
fn bad_transforms_materials_cameras_and_lights_name_their_part() {
    let mut json = triangle();
    json["nodes"][0]["scale"] = json!([1.0, 0.0, 1.0]);
    let e = err(&json);
    assert!(matches!(e, GltfError::Transform { node: 0, .. }), "{e}");
    assert!(e.to_string().contains("node 0: zero scale"), "{e}");
    let mut json = triangle();
    // Shear: x' = x + y.
    json["nodes"][0]["matrix"] = json!([1, 0, 0, 0, 1, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]);
    json["nodes"][0]["name"] = json!("sheared");
    let e = err(&json);
    assert!(
        e.to_string()
            .contains("node 0 `sheared`: matrix is not translation"),
        "{e}"
    );
    let mut json = triangle();
    json["materials"] =
        json!([{ "name": "hot", "pbrMetallicRoughness": { "baseColorFactor": [2, 0, 0, 1] } }]);
    json["meshes"][0]["primitives"][0]["material"] = json!(0);
    let e = err(&json);
    assert!(matches!(e, GltfError::Material { material: 0, .. }), "{e}");
    assert!(
        e.to_string().contains("material 0 `hot`: baseColorFactor"),
        "{e}"
    );
    let mut json = triangle();
    json["cameras"] = json!([{ "type": "perspective", "perspective": { "yfov": 0.0, "znear": 0.1, "zfar": 10 } }]);
    json["nodes"][0]["camera"] = json!(0);
    let e = err(&json);
    assert!(
        matches!(
            e,
            GltfError::Camera {
                camera: 0,
                node: 0,
                ..
            }
        ),
        "{e}"
    );
    let mut json = triangle();
    json["extensionsUsed"] = json!(["KHR_lights_punctual"]);
    json["extensions"] =
        json!({ "KHR_lights_punctual": { "lights": [{ "type": "point", "intensity": -1 }] } });
    json["nodes"][0]["extensions"] = json!({ "KHR_lights_punctual": { "light": 0 } });
    let e = err(&json);
    assert!(
        matches!(
            e,
            GltfError::Light {
                light: 0,
                node: 0,
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("light 0 (on node 0)"), "{e}");
}

#[test]
fn a_huge_declared_buffer_with_a_short_payload_fails_fast() {
    let mut json = triangle();
    json["buffers"][0]["byteLength"] = json!(4_294_967_295u64);
    let start = Instant::now();
    let e = err(&json);
    assert!(start.elapsed().as_secs_f64() < 1.0);
    assert!(matches!(e, GltfError::Buffer { buffer: 0, .. }), "{e}");
    assert!(
        e.to_string()
            .contains("buffer 0: has 44 bytes of data but declares byteLength 4294967295"),
        "{e}"
    );
}

#[test]
fn an_embedded_png_declaring_100000_squared_pixels_is_an_error() {
    let mut json = triangle();
    let png = png_header(100_000, 100_000);
    json["images"] = json!([{ "uri": format!("data:image/png;base64,{}", b64encode(&png)) }]);
    json["textures"] = json!([{ "source": 0 }]);
    json["materials"] = json!([{ "pbrMetallicRoughness": { "baseColorTexture": { "index": 0 } } }]);
    json["meshes"][0]["primitives"][0]["material"] = json!(0);
    let start = Instant::now();
    let e = err(&json);
    assert!(start.elapsed().as_secs_f64() < 5.0);
    assert!(matches!(e, GltfError::Image { image: 0, .. }), "{e}");
    assert!(e.to_string().starts_with("test.gltf: image 0:"), "{e}");
}

#[test]
fn images_share_one_texel_budget_checked_before_decoding() {
    // Two images declaring 16384 × 8192 texels each (2²⁷ together, the limit): the
    // first is within it (and fails to decode, having no data), so put a small valid
    // one first and make the second push the sum over it.
    let mut json = triangle();
    let small = {
        let mut png = Vec::new();
        image::RgbaImage::new(2, 2)
            .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
            .unwrap();
        png
    };
    // A header whose size a decoder reads (IHDR, then an empty IDAT and IEND), no data.
    let mut huge = png_header(16_384, 8_192);
    for name in [&b"IDAT"[..], &b"IEND"[..]] {
        huge.extend(0u32.to_be_bytes());
        huge.extend(name);
        huge.extend(crc32(name).to_be_bytes());
    }
    let uri = |png: &[u8]| format!("data:image/png;base64,{}", b64encode(png));
    json["images"] = json!([{ "uri": uri(&small) }, { "uri": uri(&huge) }, { "uri": uri(&huge) }]);
    json["textures"] = json!([{ "source": 0 }, { "source": 1 }]);
    json["materials"] = json!([
        { "pbrMetallicRoughness": { "baseColorTexture": { "index": 0 } },
          "emissiveTexture": { "index": 1 } }
    ]);
    json["meshes"][0]["primitives"][0]["material"] = json!(0);
    // 4 + 2²⁷ texels > 2²⁷: refused from the header, before any allocation.
    let e = err(&json);
    assert!(matches!(e, GltfError::Image { image: 1, .. }), "{e}");
    assert!(e.to_string().contains("above the limit"), "{e}");
}

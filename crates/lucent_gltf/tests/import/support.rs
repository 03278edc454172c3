//! Helpers shared by the test binaries: sample paths, base64, GLB and PNG builders,
//! temporary folders.

#![allow(dead_code)]

use lucent_gltf::{GltfError, ImportOptions, Model};
use serde_json::Value;
use std::path::{Path, PathBuf};

pub fn samples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/gltf-samples")
}

pub fn sample_bytes(name: &str) -> Vec<u8> {
    std::fs::read(samples().join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

pub fn sample_json(name: &str) -> Value {
    serde_json::from_slice(&sample_bytes(name)).expect("sample JSON")
}

const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

pub fn b64encode(bytes: &[u8]) -> String {
    let mut out = String::new();
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ALPHABET[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

pub fn b64decode(text: &str) -> Vec<u8> {
    let mut out = Vec::new();
    let (mut acc, mut bits) = (0u32, 0);
    for c in text.bytes().filter(|&c| c != b'=') {
        let v = ALPHABET.iter().position(|&a| a == c).expect("base64") as u32;
        acc = acc << 6 | v;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    out
}

/// The decoded bytes of buffer `i` of a JSON document with `data:` buffers.
pub fn buffer_bytes(json: &Value, i: usize) -> Vec<u8> {
    let uri = json["buffers"][i]["uri"].as_str().expect("uri");
    b64decode(uri.split_once(',').expect("data URI").1)
}

/// Replaces buffer `i`'s data (and byteLength) with `bytes`.
pub fn set_buffer(json: &mut Value, i: usize, bytes: &[u8]) {
    json["buffers"][i]["uri"] = Value::String(format!(
        "data:application/octet-stream;base64,{}",
        b64encode(bytes)
    ));
    json["buffers"][i]["byteLength"] = Value::from(bytes.len());
}

pub fn import(json: &Value) -> Result<Model, GltfError> {
    let bytes = serde_json::to_vec(json).expect("JSON");
    Model::from_slice(&bytes, "test.gltf", None, &ImportOptions::default())
}

/// A GLB file: `json` (its buffer 0 should have no `uri`) and `bin` as the BIN chunk.
pub fn glb(json: &Value, bin: &[u8]) -> Vec<u8> {
    let mut text = serde_json::to_vec(json).expect("JSON");
    while !text.len().is_multiple_of(4) {
        text.push(b' ');
    }
    let mut bin = bin.to_vec();
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let total = 12 + 8 + text.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend(b"glTF");
    out.extend(2u32.to_le_bytes());
    out.extend((total as u32).to_le_bytes());
    out.extend((text.len() as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(text);
    out.extend((bin.len() as u32).to_le_bytes());
    out.extend(b"BIN\0");
    out.extend(bin);
    out
}

/// A sample with one data: buffer as GLB: the buffer moves into the BIN chunk.
pub fn sample_glb(name: &str) -> Vec<u8> {
    let mut json = sample_json(name);
    let bin = buffer_bytes(&json, 0);
    json["buffers"][0]
        .as_object_mut()
        .expect("buffer")
        .remove("uri");
    glb(&json, &bin)
}

pub fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in bytes {
        crc ^= b as u32;
        for _ in 0..8 {
            crc = if crc & 1 == 1 {
                (crc >> 1) ^ 0xEDB8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

/// A PNG signature and an IHDR chunk declaring `width × height` RGBA8 pixels, no data.
pub fn png_header(width: u32, height: u32) -> Vec<u8> {
    let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
    let mut ihdr = b"IHDR".to_vec();
    ihdr.extend(width.to_be_bytes());
    ihdr.extend(height.to_be_bytes());
    ihdr.extend([8, 6, 0, 0, 0]);
    png.extend(13u32.to_be_bytes());
    png.extend(&ihdr);
    png.extend(crc32(&ihdr).to_be_bytes());
    png
}

/// A fresh, empty folder under the system's temporary folder.
pub fn temp_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lucent_gltf_{}_{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// Little-endian f32 bytes.
pub fn f32s(values: &[f32]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_le_bytes()).collect()
}

/// Builds buffer 0 of a synthetic file view by view (each view 4-byte aligned).
#[derive(Default)]
pub struct Bin {
    pub bytes: Vec<u8>,
    pub views: Vec<Value>,
}

impl Bin {
    /// Appends `data` as a new buffer view and returns its index.
    pub fn view(&mut self, data: &[u8], stride: Option<usize>) -> usize {
        while !self.bytes.len().is_multiple_of(4) {
            self.bytes.push(0);
        }
        let mut view = serde_json::json!({
            "buffer": 0,
            "byteOffset": self.bytes.len(),
            "byteLength": data.len(),
        });
        if let Some(stride) = stride {
            view["byteStride"] = Value::from(stride);
        }
        self.bytes.extend(data);
        self.views.push(view);
        self.views.len() - 1
    }

    /// Stores the views and the buffer (as a data: URI) in `json`.
    pub fn finish(self, json: &mut Value) {
        json["bufferViews"] = Value::Array(self.views);
        json["buffers"] = serde_json::json!([{}]);
        set_buffer(json, 0, &self.bytes);
    }
}

/// Whether two points agree within 1e-5 per coordinate.
pub fn close(a: lucent_scene::glam::Vec3, b: lucent_scene::glam::Vec3) -> bool {
    (a - b).abs().max_element() < 1e-5
}

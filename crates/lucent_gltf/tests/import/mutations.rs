//! A deterministic mutation corpus of every sample (truncations, byte replacements,
//! count inflations): each input imports to a valid scene or is an error, never a panic.

use crate::support::*;
use bevy_ecs::world::World;
use lucent_gltf::{ImportOptions, Model};
use lucent_scene::{Material, MeshHandle, Meshes, Transform};
use std::time::Instant;

struct XorShift(u64);

impl XorShift {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
}

const COUNT_KEYS: &[&str] = &["count", "byteLength", "byteOffset", "byteStride"];
const INDEX_KEYS: &[&str] = &[
    "bufferView",
    "buffer",
    "mesh",
    "material",
    "indices",
    "POSITION",
    "NORMAL",
    "TEXCOORD_0",
    "COLOR_0",
    "source",
    "sampler",
    "index",
    "camera",
    "scene",
    "node",
    "input",
    "output",
    "light",
    "texCoord",
    "mode",
    "componentType",
];
const LIST_KEYS: &[&str] = &["nodes", "children"];

/// Byte ranges of the integers that follow `"key" :` for the keys above (and of the
/// integers in `nodes` / `children` lists).
fn number_spans(text: &[u8]) -> Vec<(usize, usize)> {
    let mut spans = Vec::new();
    let mut i = 0;
    while i < text.len() {
        if text[i] != b'"' {
            i += 1;
            continue;
        }
        let Some(len) = text[i + 1..].iter().position(|&c| c == b'"') else {
            break;
        };
        let key = &text[i + 1..i + 1 + len];
        let mut j = i + 2 + len;
        while j < text.len() && text[j].is_ascii_whitespace() {
            j += 1;
        }
        i = j;
        if text.get(j) != Some(&b':') {
            continue;
        }
        j += 1;
        while j < text.len() && text[j].is_ascii_whitespace() {
            j += 1;
        }
        let is = |keys: &[&str]| keys.iter().any(|k| k.as_bytes() == key);
        let digits = |from: usize| {
            from + text[from..]
                .iter()
                .take_while(|c| c.is_ascii_digit())
                .count()
        };
        if is(COUNT_KEYS) || is(INDEX_KEYS) {
            let end = digits(j);
            if end > j {
                spans.push((j, end));
            }
        } else if is(LIST_KEYS) && text.get(j) == Some(&b'[') {
            let mut k = j + 1;
            while k < text.len() && text[k] != b']' {
                let end = digits(k);
                if end > k {
                    spans.push((k, end));
                    k = end;
                } else {
                    k += 1;
                }
            }
        }
    }
    spans
}

fn mutants(name: &str, bytes: &[u8], seed: u64) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    for k in 0..64 {
        let len = bytes.len() * k / 64;
        out.push((format!("{name}: truncated to {len}"), bytes[..len].to_vec()));
    }
    let mut rng = XorShift(seed);
    for _ in 0..300 {
        let at = (rng.next() % bytes.len() as u64) as usize;
        let set = [b'0', b'9', b'"', b'}', b'-', b'e', 0u8, rng.next() as u8];
        let byte = set[(rng.next() % set.len() as u64) as usize];
        let mut m = bytes.to_vec();
        m[at] = byte;
        out.push((format!("{name}: byte {at} = {byte:#04x}"), m));
    }
    if !bytes.starts_with(b"glTF") {
        for (start, end) in number_spans(bytes) {
            let Some(n) = std::str::from_utf8(&bytes[start..end])
                .ok()
                .and_then(|s| s.parse::<u64>().ok())
            else {
                continue;
            };
            for value in [
                (n + 1).to_string(),
                (2 * n).to_string(),
                "65535".to_owned(),
                "4294967295".to_owned(),
                "-1".to_owned(),
            ] {
                let mut m = bytes[..start].to_vec();
                m.extend(value.as_bytes());
                m.extend(&bytes[end..]);
                out.push((format!("{name}: number at {start} ({n}) = {value}"), m));
            }
        }
    }
    out
}

/// Imports `bytes`; on success checks the summary against what spawn creates and that
/// every spawned mesh index is below its vertex count.
fn exercise(bytes: &[u8]) -> bool {
    let Ok(model) = Model::from_slice(bytes, "mutant.gltf", None, &ImportOptions::default()) else {
        return false;
    };
    let summary = model.summary();
    let mut world = World::new();
    let spawned = model.spawn(&mut world, None);
    assert_eq!(spawned.entities.len(), summary.entities);
    let meshes = world.resource::<Meshes>();
    assert_eq!(meshes.len(), summary.meshes);
    for &e in &spawned.entities {
        let entity = world.entity(e);
        assert!(
            entity
                .get::<Transform>()
                .expect("Transform")
                .validate()
                .is_ok()
        );
        if let Some(material) = entity.get::<Material>() {
            material.validate().expect("valid material");
        }
        if let Some(&handle) = entity.get::<MeshHandle>() {
            let mesh = meshes.get(handle).expect("mesh in store");
            let n = mesh.positions().len();
            assert!(mesh.indices().iter().all(|&i| (i as usize) < n));
        }
    }
    // Posing (animation, skins, bounds) and the renderers' deformation checks run too.
    lucent_scene::pose_world(&mut world);
    let mut bounds = bevy_ecs::schedule::Schedule::default();
    bounds.add_systems(lucent_scene::update_world_bounds);
    bounds.run(&mut world);
    for &e in &spawned.entities {
        let entity = world.entity(e);
        if let Some(&handle) = entity.get::<MeshHandle>() {
            let mesh = world
                .resource::<Meshes>()
                .get(handle)
                .expect("mesh in store");
            let skin = entity.get::<lucent_scene::SkinnedMesh>();
            let pose = entity.get::<lucent_scene::SkinPose>();
            let weights = entity.get::<lucent_scene::MorphWeights>();
            let _ = lucent_scene::deform::deform_problem(mesh, skin.zip(pose), weights);
        }
    }
    true
}

#[test]
fn mutated_samples_never_panic() {
    let start = Instant::now();
    let mut names: Vec<String> = std::fs::read_dir(samples())
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".gltf"))
        .collect();
    names.sort();
    let mut inputs: Vec<(String, Vec<u8>)> = Vec::new();
    for name in &names {
        inputs.push((name.clone(), sample_bytes(name)));
    }
    for name in ["Triangle.gltf", "Box.gltf", "BoxTextured.gltf"] {
        inputs.push((name.replace(".gltf", ".glb"), sample_glb(name)));
    }
    // The skinned and the morphed model of tests/data/gltf-deform.
    let deform = samples().join("../gltf-deform");
    for name in ["SkinnedStrip.gltf", "MorphQuad.gltf"] {
        let bytes = std::fs::read(deform.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        inputs.push((name.to_owned(), bytes));
    }
    let (mut tried, mut ok) = (0usize, 0usize);
    let mut panics: Vec<String> = Vec::new();
    for (seed, (name, bytes)) in inputs.iter().enumerate() {
        for (what, mutant) in mutants(name, bytes, 0x9E37_79B9_7F4A_7C15 ^ (seed as u64 + 1)) {
            tried += 1;
            match std::panic::catch_unwind(|| exercise(&mutant)) {
                Ok(true) => ok += 1,
                Ok(false) => {}
                Err(_) => panics.push(what),
            }
        }
    }
    eprintln!(
        "mutation corpus: {tried} inputs ({ok} imported, {} rejected) in {:.1} s",
        tried - ok - panics.len(),
        start.elapsed().as_secs_f64()
    );
    assert!(
        panics.is_empty(),
        "{} panics, first: {:?}",
        panics.len(),
        &panics[..panics.len().min(5)]
    );
    assert!(tried > 3000 && ok > 0, "{tried} tried, {ok} imported");
}

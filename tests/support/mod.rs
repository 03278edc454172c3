//! Shared helpers of Lucent's integration tests. The harness itself is the public test
//! kit, `lucent_test` (backends, devices, the SPEC §5 comparison, goldens, frame
//! expectations), so every run of this suite exercises what users test with; what is
//! left here is this suite's own: scenes from RON text, pixel access, vendored data.

pub use lucent_test::reference as accuracy;
pub use lucent_test::{backends, gpu, output_dir, parse_backends, strict};

use bevy_ecs::world::World;
use image::RgbaImage;
use lucent_render::BackendChoice;
use lucent_scene::SceneFile;
use std::path::PathBuf;

/// Parses a scene written as RON text into a fresh world.
pub fn world(ron: &str) -> World {
    let scene = SceneFile::parse(ron, "test scene").unwrap_or_else(|e| panic!("{e}"));
    let mut world = World::new();
    scene.spawn(&mut world);
    world
}

/// Asserts `a` and `b` are the same image, byte for byte, naming `case`, the adapter,
/// how many pixels differ and the first of them (`a` first, as "with", `b` "without").
pub fn assert_identical(
    case: &str,
    adapter: &impl std::fmt::Display,
    a: &RgbaImage,
    b: &RgbaImage,
) {
    assert_eq!(a.dimensions(), b.dimensions(), "{case} on {adapter}: sizes");
    let differing = a.pixels().zip(b.pixels()).filter(|(p, q)| p != q).count();
    let first = a
        .enumerate_pixels()
        .zip(b.pixels())
        .find(|((_, _, p), q)| p != q)
        .map(|((x, y, p), q)| format!("first at ({x}, {y}): {p:?} with, {q:?} without"));
    assert_eq!(
        differing,
        0,
        "{case} on {adapter}: {differing} pixels differ; {}",
        first.unwrap_or_default()
    );
}

/// Applies `f` to every camera of `world`.
pub fn set_cameras(world: &mut World, f: impl Fn(&mut lucent_scene::Camera)) {
    let mut query = world.query::<&mut lucent_scene::Camera>();
    for mut camera in query.iter_mut(world) {
        f(&mut camera);
    }
}

/// Renders `world` once on `backend`; a render error fails the test.
pub fn render(backend: BackendChoice, world: &mut World, width: u32, height: u32) -> RgbaImage {
    let gpu = gpu(backend);
    let adapter = gpu.adapter.to_string();
    let mut renderer = strict(gpu);
    renderer
        .render(world, width, height)
        .unwrap_or_else(|e| panic!("render on {adapter} failed: {e}"))
}

/// Renders `ron` on every required backend, returning `(backend name, image)` pairs.
pub fn render_each(ron: &str, width: u32, height: u32) -> Vec<(String, RgbaImage)> {
    backends()
        .into_iter()
        .map(|backend| {
            let mut w = world(ron);
            let image = render(backend, &mut w, width, height);
            eprintln!("rendered on {}", gpu(backend).adapter);
            (gpu(backend).adapter.to_string(), image)
        })
        .collect()
}

/// RGB of pixel `(x, y)` (row 0 at the top).
pub fn rgb(image: &RgbaImage, x: u32, y: u32) -> [u8; 3] {
    let p = image.get_pixel(x, y).0;
    [p[0], p[1], p[2]]
}

/// `round(255 · clamp(c, 0, 1))` per channel: SPEC §1's 8-bit encoding.
pub fn to_u8(c: [f64; 3]) -> [u8; 3] {
    c.map(|v| (255.0 * v.clamp(0.0, 1.0)).round() as u8)
}

/// Largest per-channel distance between two RGB triples.
pub fn channel_distance(a: [u8; 3], b: [u8; 3]) -> u8 {
    (0..3).map(|i| a[i].abs_diff(b[i])).max().unwrap_or(0)
}

/// FNV-1a, 64 bits (Fowler, Noll, Vo), written here as the checksum of `CHECKSUMS`.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// Every file under `dir`, as paths relative to it with `/` separators, sorted.
fn files_under(dir: &std::path::Path) -> Vec<String> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap_or_else(|e| panic!("{}: {e}", d.display())) {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else {
                let relative = path.strip_prefix(dir).unwrap();
                let parts: Vec<String> = relative
                    .components()
                    .map(|c| c.as_os_str().to_string_lossy().into_owned())
                    .collect();
                out.push(parts.join("/"));
            }
        }
    }
    out.sort();
    out
}

/// Checks the vendored copy `tests/data/<folder>` against its `CHECKSUMS` list (`hash
/// size path` per line; the path may contain spaces) — every copy matches it and it
/// names every copy, so a clean clone (which has no shared folder) notices a file that
/// drifted — and, where the shared originals sit beside the repository
/// (`../shared/<folder>`), against them byte for byte. Returns the number of files.
pub fn check_vendored(folder: &str) -> usize {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("data")
        .join(folder);
    let list = std::fs::read_to_string(dir.join("CHECKSUMS")).expect("CHECKSUMS");
    let mut listed = Vec::new();
    for line in list
        .lines()
        .filter(|l| !l.starts_with('#') && !l.is_empty())
    {
        let mut fields = line.splitn(3, ' ');
        let (Some(hash), Some(size), Some(name)) = (fields.next(), fields.next(), fields.next())
        else {
            panic!("{folder}/CHECKSUMS: bad line `{line}`")
        };
        let bytes = std::fs::read(dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(bytes.len().to_string(), size, "{name}: size");
        assert_eq!(
            format!("{:016x}", fnv1a64(&bytes)),
            hash,
            "{name}: checksum"
        );
        listed.push(name.to_owned());
    }
    let mut present = files_under(&dir);
    present.retain(|n| n != "CHECKSUMS");
    listed.sort();
    assert_eq!(
        present, listed,
        "every vendored file is listed, and only those"
    );
    let shared = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../shared")
        .join(folder);
    if shared.is_dir() {
        for name in files_under(&shared) {
            assert_eq!(
                std::fs::read(shared.join(&name)).unwrap(),
                std::fs::read(dir.join(&name)).unwrap_or_else(|e| panic!("{name}: {e}")),
                "{name} differs from the shared original"
            );
        }
    }
    listed.len()
}

//! The `lucent` binary as a user runs it: exit statuses, messages, output files.
//! GPU-free cases only; rendering is covered by the `lucent_tests` crate.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn lucent(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lucent"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("the lucent binary runs")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lucent-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// Runs `lucent render bad.ron --out out.png` on `text`: exit 2, a one-line message
/// containing every `needle`, and no output file.
fn assert_bad_scene(name: &str, text: &str, needles: &[&str]) {
    let dir = scratch(name);
    std::fs::write(dir.join("bad.ron"), text).expect("write scene");
    let out = lucent(&["render", "bad.ron", "--out", "out.png"], &dir);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{name}: {stderr}");
    let message: Vec<&str> = stderr
        .lines()
        .filter(|l| l.starts_with("lucent: error:"))
        .collect();
    assert_eq!(
        message.len(),
        1,
        "{name}: one error line expected:\n{stderr}"
    );
    for needle in needles {
        assert!(
            message[0].contains(needle),
            "{name}: `{needle}` missing in: {}",
            message[0]
        );
    }
    assert!(
        !dir.join("out.png").exists(),
        "{name}: an output file was written"
    );
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .expect("dir")
        .map(|e| e.expect("entry").file_name())
        .collect();
    assert_eq!(
        leftovers,
        vec![std::ffi::OsString::from("bad.ron")],
        "{name}: stray files"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn unknown_field_exits_2_naming_it() {
    assert_bad_scene(
        "unknown",
        "Scene(\n  ambiance: (0.1, 0.1, 0.1),\n)",
        &["bad.ron:2:", "ambiance"],
    );
}

#[test]
fn wrong_type_exits_2() {
    assert_bad_scene("type", "Scene(ambient: 3)", &["bad.ron:1:"]);
}

#[test]
fn index_out_of_range_exits_2() {
    assert_bad_scene(
        "index",
        "Scene(entities: [(mesh: Triangles(positions: [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)], indices: Some([0, 1, 3])))])",
        &["index 3", "out of range"],
    );
}

#[test]
fn nan_exits_2() {
    assert_bad_scene(
        "nan",
        "Scene(ambient: (0.1, NaN, 0.1))",
        &["ambient", "finite"],
    );
}

#[test]
fn missing_scene_file_exits_2() {
    let dir = scratch("missing");
    let out = lucent(&["render", "nope.ron", "--out", "out.png"], &dir);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("nope.ron"));
    assert!(!dir.join("out.png").exists());
}

#[test]
fn bad_flags_exit_2() {
    let dir = scratch("flags");
    for args in [
        &["render", "--width", "0"][..],
        &["render", "--height", "-4"],
        &["render", "--backend", "metal"],
        &["render", "--shading", "toon"],
        &["render", "--out", "picture.jpg"],
        &["frobnicate"],
    ] {
        let out = lucent(args, &dir);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let files: Vec<_> = std::fs::read_dir(&dir).expect("dir").collect();
    assert!(files.is_empty(), "no output for bad flags");
}

#[test]
fn reference_backend_renders_the_showcase_without_a_gpu() {
    let dir = scratch("reference");
    let out = lucent(
        &[
            "render",
            "--backend",
            "reference",
            "--width",
            "160",
            "--height",
            "120",
            "--out",
            "s.png",
        ],
        &dir,
    );
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let image = image::open(dir.join("s.png")).expect("a PNG").to_rgba8();
    assert_eq!(image.dimensions(), (160, 120));
    let distinct: std::collections::HashSet<_> = image.pixels().map(|p| p.0).collect();
    assert!(
        distinct.len() > 50,
        "the showcase is not blank: {} colours",
        distinct.len()
    );
}

#[test]
fn diff_exits_0_when_alike_1_when_different_2_on_bad_input() {
    let dir = scratch("diff");
    let a = image::RgbaImage::from_pixel(20, 10, image::Rgba([10, 20, 30, 255]));
    let mut b = a.clone();
    for x in 0..20 {
        b.get_pixel_mut(x, 0).0 = [200, 20, 30, 255];
    }
    a.save(dir.join("a.png")).expect("save");
    b.save(dir.join("b.png")).expect("save");
    image::RgbaImage::new(5, 5)
        .save(dir.join("small.png"))
        .expect("save");

    let same = lucent(&["diff", "a.png", "a.png"], &dir);
    assert_eq!(same.status.code(), Some(0));
    let report = String::from_utf8_lossy(&same.stdout);
    assert!(
        report.contains("within 2/255 100.000%") && report.contains("FLIP mean"),
        "{report}"
    );

    // 10 % of the pixels differ by 190: fails the default 99.9 % share.
    let differ = lucent(&["diff", "a.png", "b.png", "--difference", "d.png"], &dir);
    assert_eq!(
        differ.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&differ.stderr)
    );
    assert!(dir.join("d.png").exists());
    // ...but passes a 90 % share, and fails again on a channel limit.
    assert_eq!(
        lucent(&["diff", "a.png", "b.png", "--min-within", "90"], &dir)
            .status
            .code(),
        Some(0)
    );
    let limited = lucent(
        &[
            "diff",
            "a.png",
            "b.png",
            "--min-within",
            "90",
            "--max-channel-diff",
            "8",
        ],
        &dir,
    );
    assert_eq!(limited.status.code(), Some(1));

    assert_eq!(
        lucent(&["diff", "a.png", "small.png"], &dir).status.code(),
        Some(2)
    );
    assert_eq!(
        lucent(&["diff", "a.png", "missing.png"], &dir)
            .status
            .code(),
        Some(2)
    );
    assert_eq!(
        lucent(&["diff", "a.png", "a.png", "--min-within", "120"], &dir)
            .status
            .code(),
        Some(2)
    );
}

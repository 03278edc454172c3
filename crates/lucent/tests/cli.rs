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

//! Which backends a test runs on, one shared device each, and where failed checks write
//! their images.

use lucent::render::{BackendChoice, GpuContext, RenderOptions, Renderer};
use std::path::PathBuf;
use std::sync::OnceLock;

/// The backends every GPU test must run on: `LUCENT_TEST_BACKENDS` (comma-separated,
/// `vulkan` and/or `gl`), by default both.
pub fn backends() -> Vec<BackendChoice> {
    let spec = std::env::var("LUCENT_TEST_BACKENDS").unwrap_or_else(|_| "vulkan,gl".into());
    parse_backends(&spec)
}

/// The backends named in `spec` (comma-separated); panics on an unknown name or on a
/// list that names none, which would let every GPU test pass without rendering.
pub fn parse_backends(spec: &str) -> Vec<BackendChoice> {
    let list = spec
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| match s {
            "vulkan" => BackendChoice::Vulkan,
            "gl" => BackendChoice::Gl,
            other => panic!("LUCENT_TEST_BACKENDS: unknown backend `{other}` (use vulkan, gl)"),
        })
        .collect::<Vec<_>>();
    assert!(
        !list.is_empty(),
        "LUCENT_TEST_BACKENDS=`{spec}` names no backend (use vulkan, gl)"
    );
    list
}

/// The device of `backend`, made once per test process and shared. Panics — never
/// skips — when there is no adapter, saying what to install.
pub fn gpu(backend: BackendChoice) -> GpuContext {
    static VULKAN: OnceLock<Result<GpuContext, String>> = OnceLock::new();
    static GL: OnceLock<Result<GpuContext, String>> = OnceLock::new();
    let cell = match backend {
        BackendChoice::Vulkan => &VULKAN,
        BackendChoice::Gl => &GL,
        BackendChoice::Auto => panic!("tests name their backend explicitly (vulkan or gl)"),
    };
    match cell.get_or_init(|| GpuContext::new(backend).map_err(|e| e.to_string())) {
        Ok(gpu) => gpu.clone(),
        Err(e) => panic!(
            "GPU test needs the {} backend and found none: {e}",
            backend.name()
        ),
    }
}

/// A renderer on `gpu` in strict mode (`RenderOptions::strict`): a frame fails at the
/// first entity it cannot draw, so no test passes by leaving one out.
pub fn strict(gpu: GpuContext) -> Renderer {
    let mut renderer = Renderer::new(gpu);
    renderer.set_options(RenderOptions {
        strict: true,
        ..Default::default()
    });
    renderer
}

/// `<target>/test-output/<name>`, created on demand: the target folder of the running
/// test binary (`target/debug/deps/…` → `target`), or `LUCENT_TEST_OUTPUT` when set, or
/// the system's temporary folder.
pub fn output_dir(name: &str) -> PathBuf {
    try_output_dir(name).unwrap_or_else(|e| panic!("{e}"))
}

/// [`output_dir`], or why the folder cannot be made.
pub(crate) fn try_output_dir(name: &str) -> Result<PathBuf, String> {
    let base = std::env::var_os("LUCENT_TEST_OUTPUT")
        .map(PathBuf::from)
        .or_else(|| target_dir().map(|t| t.join("test-output")))
        .unwrap_or_else(|| std::env::temp_dir().join("lucent-test-output"));
    let dir = base.join(name);
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    Ok(dir)
}

/// The cargo target folder the running test binary was built into.
fn target_dir() -> Option<PathBuf> {
    let exe = std::env::current_exe().ok()?;
    let deps = exe.parent()?;
    if deps.file_name()? != "deps" {
        return None;
    }
    Some(deps.parent()?.parent()?.to_path_buf())
}

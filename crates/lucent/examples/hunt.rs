//! Lantern hunt: walk the lantern-bearer (WASD or the arrow keys) and click the crates
//! to open them — a light and a camera parented to the player, picking by ray cast,
//! hidden and shown entities, an animated glTF model, written only against
//! `lucent::prelude`. Headless runs play it with a scripted player.
//!
//! ```sh
//! cargo run --release --example hunt [-- --headless out.png --frames 240]
//! ```

#[path = "shared/hunt.rs"]
mod hunt;

fn main() -> std::process::ExitCode {
    let model = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data/gltf-samples/BoxAnimated.gltf");
    let mut app = lucent::app::App::new();
    app.set_title("lantern hunt — WASD to walk, click a crate to open it");
    if let Err(e) = hunt::build(&mut app, &model) {
        eprintln!("hunt: error: {e}");
        return std::process::ExitCode::from(1);
    }
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.iter().any(|a| a == "--headless") {
        hunt::enable_autopilot(&mut app);
    }
    app.run_example("hunt", args)
}

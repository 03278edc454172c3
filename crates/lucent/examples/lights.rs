//! Every light kind and lighting model (`examples/lights.ron`) under an orbit camera.
//!
//! ```sh
//! cargo run --release --example lights [-- --headless out.png]
//! ```

#[path = "shared/lights.rs"]
mod scene;

fn main() -> std::process::ExitCode {
    let mut app = lucent::app::App::new();
    app.set_title("lights — drag to orbit, wheel to zoom")
        .set_size(800, 500)
        .ok();
    if let Err(e) = scene::build(&mut app) {
        eprintln!("lights: error: {e}");
        return std::process::ExitCode::from(2);
    }
    app.run_example("lights", std::env::args().skip(1))
}

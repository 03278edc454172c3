//! Gouraud against Phong on one low-poly sphere under a moving light.
//!
//! ```sh
//! cargo run --release --example gouraud_vs_phong [-- --headless out.png --frames 60]
//! ```

#[path = "shared/gouraud_vs_phong.rs"]
mod scene;

fn main() -> std::process::ExitCode {
    let mut app = lucent::app::App::new();
    app.set_title("Gouraud (left) vs Phong (right)");
    scene::build(&mut app);
    app.run_example("gouraud_vs_phong", std::env::args().skip(1))
}

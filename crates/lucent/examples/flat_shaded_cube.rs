//! The lecture's rotating flat-shaded cube.
//!
//! ```sh
//! cargo run --release --example flat_shaded_cube                      # a window
//! cargo run --release --example flat_shaded_cube -- --headless cube.png --frames 60
//! ```

#[path = "shared/flat_shaded_cube.rs"]
mod scene;

fn main() -> std::process::ExitCode {
    let mut app = lucent::app::App::new();
    app.set_title("flat-shaded cube");
    scene::build(&mut app);
    app.run_example("flat_shaded_cube", std::env::args().skip(1))
}

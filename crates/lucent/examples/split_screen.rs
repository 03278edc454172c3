//! Orb race for two on one screen: two cameras side by side, a minimap camera above
//! them, markers only the minimap draws, each player's score as text. W/A/S/D drives
//! red, the arrow keys blue.
//!
//! ```sh
//! cargo run --release --example split_screen [-- --headless out.png --frames 90]
//! ```

#[path = "shared/split_screen.rs"]
mod split_screen;

fn main() -> std::process::ExitCode {
    let mut app = lucent::app::App::new();
    app.set_title("orb race — W/A/S/D and the arrow keys");
    split_screen::build(&mut app);
    app.run_example("split_screen", std::env::args().skip(1))
}

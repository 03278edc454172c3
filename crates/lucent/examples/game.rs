//! Gates: steer through the gaps of transparent gates (Left/Right or A/D, R restarts),
//! written only against Lucent's public API.
//!
//! ```sh
//! cargo run --release --example game [-- --headless out.png --frames 90]
//! ```

#[path = "shared/game.rs"]
mod game;

fn main() -> std::process::ExitCode {
    let mut app = lucent::app::App::new();
    app.set_title("gates — Left/Right to steer, R to restart");
    game::build(&mut app);
    app.run_example("game", std::env::args().skip(1))
}

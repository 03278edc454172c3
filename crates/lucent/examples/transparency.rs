//! Transparent panes and a glass sphere; T toggles sorted / unsorted, P depth peeling,
//! W weighted blending.
//!
//! ```sh
//! cargo run --release --example transparency [-- --headless out.png]
//! ```

#[path = "shared/transparency.rs"]
mod scene;

fn main() -> std::process::ExitCode {
    let mut app = lucent::app::App::new();
    app.set_title("transparency — T: sorted/unsorted, P: peeling, W: weighted");
    scene::build(&mut app);
    app.run_example("transparency", std::env::args().skip(1))
}

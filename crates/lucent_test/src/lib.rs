//! # lucent_test — headless tests of your own Lucent scenes
//!
//! What Lucent's own test suite uses, for your scenes: render a `World` headless on
//! every backend the machine must have, hold the image to the rendering contract
//! (`docs/SPEC.md` §5) against the CPU reference renderer, or to a golden PNG of your
//! own, and assert on what a frame did without timing it.
//!
//! - [`scene_world`] / [`gltf_world`]: a scene file or a glTF model as a world (or
//!   build one with the API).
//! - [`backends`] / [`gpu`]: the backends a test runs on (`LUCENT_TEST_BACKENDS=vulkan,gl`,
//!   both by default) and one shared device each. **A missing adapter fails the test**
//!   with a message saying what to install; nothing is ever skipped.
//! - [`assert_matches_reference`]: renders the world on each backend and on the
//!   reference and checks SPEC §5 (≥ 99.9 % of pixels within 2/255, none further than
//!   8/255 off the silhouette-edge mask).
//! - [`assert_matches_golden!`] / [`Golden`]: against a PNG under your crate's `tests/golden/`,
//!   written when `LUCENT_BLESS=1` is set, compared by FLIP mean and the share within
//!   2/255 otherwise ([`GoldenThresholds`]).
//! - [`FrameExpect`]: frame-statistics assertions (a still frame uploads nothing, at most
//!   N draws, a pass that does not run).
//!
//! Every failed image check writes `actual.png`, `expected.png` and `difference.png`
//! under `target/test-output/<name>/` and names them in its panic message.
//!
//! It is a crate of its own, for `[dev-dependencies]`: FLIP (`nv-flip`) and the
//! harness stay out of a game's build.
//!
//! ```
//! use lucent::prelude::*;
//!
//! // A title screen of your game: a lit cube and a line of text.
//! fn title_screen() -> World {
//!     let mut world = World::new();
//!     world.init_resource::<Meshes>();
//!     let cube = world.resource_mut::<Meshes>().add(primitives::cube(1.0).unwrap());
//!     world.spawn((cube, Material::colored(Vec3::new(0.9, 0.3, 0.1), Shading::Phong)));
//!     world.spawn(PointLight::new(Vec3::new(2.0, 3.0, 4.0), Vec3::ONE));
//!     world.spawn(Camera::default());
//!     world.spawn((
//!         Text::new("PRESS START"),
//!         ScreenPosition::new(Anchor::Bottom, Vec2::new(0.0, -8.0)),
//!     ));
//!     world
//! }
//!
//! // In a `#[test] fn` of your crate's `tests/`: the screen as the contract says, on
//! // every backend…
//! lucent_test::assert_matches_reference("doc-title", title_screen, (96, 64));
//! // …and a still frame that uploads nothing and draws one cube.
//! let mut world = title_screen();
//! let mut renderer = lucent_test::strict(lucent_test::gpu(lucent_test::backends()[0]));
//! renderer.render(&mut world, 96, 64).unwrap();
//! renderer.render(&mut world, 96, 64).unwrap();
//! lucent_test::FrameExpect::still()
//!     .max_draws(1)
//!     .without_pass("transparent")
//!     .assert(&lucent::render::Renderer::stats(&world));
//! // A golden image of your own (`tests/golden/title.png`, written by
//! // `LUCENT_BLESS=1 cargo test`):
//! // lucent_test::assert_matches_golden!(&image, "title");
//! ```

#![warn(missing_docs)]

mod backend;
pub mod diff;
mod golden;
pub mod reference;
mod stats;

pub use backend::{backends, gpu, output_dir, parse_backends, strict};
pub use golden::{Golden, GoldenThresholds, blessing_from};
pub use reference::{Report, check_against_reference, check_image};
pub use stats::FrameExpect;

/// A fresh world of the scene file at `path` (its `Gltf(...)` meshes imported), posed
/// for its first frame; panics with the file's error (a test's input is part of the
/// test).
pub fn scene_world(path: impl AsRef<std::path::Path>) -> bevy_ecs::world::World {
    let path = path.as_ref();
    let scene = lucent::load_scene(Some(path)).unwrap_or_else(|e| panic!("{e}"));
    lucent::world_from(&scene)
}

/// A fresh world of the glTF model at `path` as `lucent render` draws it (a framing
/// camera and a default light where the file has none; sRGB output); panics with the
/// import's error.
pub fn gltf_world(path: impl AsRef<std::path::Path>) -> bevy_ecs::world::World {
    let path = path.as_ref();
    let mut world = bevy_ecs::world::World::new();
    lucent::gltf_world::model_world(path, &Default::default(), &Default::default(), &mut world)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    world
}

/// Renders `make_world()` at `size` on every backend of [`backends`] and on the CPU
/// reference renderer and holds each GPU image to SPEC §5 (see [`mod@reference`]); panics,
/// with the three images written and named, when one fails. Returns each backend's
/// [`Report`]. `case` names the images' folder.
pub fn assert_matches_reference(
    case: &str,
    make_world: impl Fn() -> bevy_ecs::world::World,
    size: (u32, u32),
) -> Vec<Report> {
    check_against_reference(case, make_world, size.0, size.1)
}

/// Holds `image` to the golden PNG `tests/golden/<name>.png` of the calling crate
/// ([`Golden::of_crate`]): written when `LUCENT_BLESS=1` is set, compared with the
/// default [`GoldenThresholds`] otherwise.
#[macro_export]
macro_rules! assert_matches_golden {
    ($image:expr, $name:expr) => {
        $crate::Golden::of_crate(env!("CARGO_MANIFEST_DIR")).assert_matches($image, $name)
    };
}

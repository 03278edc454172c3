//! The built-in showcase scene: a flat cube, a Gouraud sphere and a Phong sphere side by
//! side on a floor under a point and a directional light, both casting shadows. Its source is `examples/showcase.ron`.

use crate::{SceneError, SceneFile};

/// The RON text of the showcase (`examples/showcase.ron`, compiled in).
pub const SHOWCASE_RON: &str = include_str!("showcase.ron");

/// The showcase, parsed. The file is part of the build and a test parses it, so an
/// error here means that file was broken.
pub fn showcase() -> Result<SceneFile, SceneError> {
    SceneFile::parse(SHOWCASE_RON, "examples/showcase.ron")
}

//! Lucent's integration tests, one binary (links once). Modules by area:
//! - `shaders`: naga validation of every WGSL file and pipeline variant (CPU only);
//! - `scene_file`: scene-file loading and its errors (CPU only);
//! - `shading`: GPU images checked against the lighting equation worked by hand.

mod support;

mod scene_file;
mod shaders;
mod shading;

//! lucent_gltf's tests, one binary: every sample against numbers worked from its JSON
//! (`samples`), synthetic files for the rest (`synthetic`),
//! every class of bad input (`robustness`), a mutation corpus (`mutations`), animations
//! (`animation`), skins and morph targets (`deform`), and JPEG and WebP images (`images`).

mod animation;
mod deform;
mod images;
mod mutations;
mod robustness;
mod samples;
mod support;
mod synthetic;

//! lucent_gltf's tests, one binary: every sample against numbers worked from its JSON
//! (`samples`), synthetic files for the rest (`synthetic`),
//! every class of bad input (`robustness`), a mutation corpus (`mutations`), animations
//! (`animation`), and skins and morph targets (`deform`).

mod animation;
mod deform;
mod mutations;
mod robustness;
mod samples;
mod support;
mod synthetic;

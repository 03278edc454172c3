//! lucent_gltf's tests, one binary: every sample against numbers worked from its JSON
//! (`samples`), every class of bad input and a mutation corpus (`robustness`), and
//! animations (`animation`).

mod animation;
mod robustness;
mod samples;
mod support;

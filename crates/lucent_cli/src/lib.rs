//! # lucent_cli — the `lucent` command-line tool and what only it uses
//!
//! The binary (`src/main.rs`, installed as `lucent`) renders scene files and glTF models,
//! inspects models, opens the viewer, lists adapters, compares images and runs the
//! benchmarks. This library holds the parts of it that tests and benchmarks reuse:
//!
//! | module | what |
//! |---|---|
//! | [`diff`] | image metrics: shares within 1/255 and 2/255, max difference, PSNR, FLIP (`lucent diff`, the accuracy tests) |
//! | [`gameplay`] | ray casts into the many-cubes scene and entity churn (`lucent bench gameplay`) |
//! | [`scale`] | the many-cubes scene of the Bevy anchor and its measurement (`lucent bench scale`) |
//! | [`accuracy`] | scenes with an exact answer per pixel, the shading × tessellation × size sweep, its plot (`lucent bench accuracy`) |
//! | [`transparency`] | every transparency mode against the exact per-fragment composite (`lucent bench transparency`) |
//! | [`viewer`] | `lucent view`'s reload and keys on `lucent::app::App` |
//!
//! A game depends on `lucent` alone: this crate is where clap, nv-flip (FLIP),
//! indicatif, plotters and serde_json come in.

#![warn(missing_docs)]

pub mod accuracy;
/// Image comparison metrics (the test kit's: `lucent_test::diff`).
pub use lucent_test::diff;
pub mod gameplay;
pub mod scale;
pub mod shadows;
pub mod transparency;
pub mod viewer;

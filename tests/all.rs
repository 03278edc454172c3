//! Lucent's integration tests, one binary (links once). Modules by area:
//! - `analytic`: the exact ray–sphere oracle and the convergence of Phong (CPU + GPU);
//! - `analytic_models`: Blinn-Phong and Cook-Torrance on that sphere against the papers' formulas (CPU + GPU);
//! - `accuracy`: the GPU-vs-reference matrix of SPEC §5 (GPU);
//! - `assets`: SPEC §6 — hierarchy, emissive, texture and vertex alpha, mask (GPU);
//! - `deform`: skinning and morph targets — hand-computed vertices and bounds, GPU vs reference, errors (GPU);
//! - `sampling`: sRGB textures and output, samplers and mipmaps, the level of detail (GPU);
//! - `gltf_lights`: glTF light falloff and cones, the infinite far plane (GPU);
//! - `gltf`: every glTF sample renders on every backend, several against the reference, models in scene files (GPU);
//! - `gltf_materials`: the Khronos material samples — warnings, maps, transforms — against the reference in every shading model (GPU);
//! - `examples`: every example's headless frame against the reference, the game by scripted input (GPU);
//! - `frame`: `FrameStats` (lazy pipelines, one upload per mesh) and validation errors (GPU);
//! - `harness`: the comparison harness's own rules on images made to break them (CPU only);
//! - `hardening`: API component validation, unknown meshes, in-frame validation errors, examples and docs images (GPU);
//! - `lighting_probe`: property tests of lit.wgsl's lighting (compute pass) against the f64 reference (GPU);
//! - `material_models`: our glTF map models by hand, maps under skins, mirrors and back faces, the map-sensitive exemption (GPU);
//! - `materials`: normal, metallic-roughness and occlusion maps, UV transforms and set 1, by hand and against the reference (GPU);
//! - `lights`: spot lights, attenuation, many lights, two-sided, Blinn-Phong, Cook-Torrance, unlit (GPU);
//! - `msaa`: multisampled edges, unchanged interiors, and its errors (GPU);
//! - `oit`: `DepthPeeling` and `WeightedBlended` against the lecture, the exact answer and the reference (GPU);
//! - `scale`: instancing, change-driven uploads, culling, shared meshes, `FrameStats` (GPU);
//! - `shaders`: naga validation of every WGSL file and pipeline variant (CPU only);
//! - `scene_file`: scene-file loading and its errors (CPU only);
//! - `shading`: GPU images checked against the lighting equation worked by hand.
//! - `stress`: degenerate geometry, extreme materials, lights and cameras, tie jitter (GPU);
//! - `textures`: diffuse textures and vertex colours (GPU), texture loading errors;
//! - `transparency`: blending, back-to-front order, its stability and the `Unsorted` fudge (GPU);
//! - `transparency_modes`: other blend functions, the exact per-fragment answer, `SortedTriangles` (GPU).

mod support;

mod accuracy;
mod analytic;
mod analytic_models;
mod assets;
mod deform;
mod examples;
mod frame;
mod gltf;
mod gltf_lights;
mod gltf_materials;
mod hardening;
mod harness;
mod lighting_probe;
mod lights;
mod material_models;
mod materials;
mod msaa;
mod oit;
mod sampling;
mod scale;
mod scene_file;
mod shaders;
mod shading;
mod stress;
mod textures;
mod transparency;
mod transparency_modes;

//! Every WGSL file in `shaders/` parses and validates with naga, and every pipeline
//! variant's entry points exist with the right stage. CPU only.

use lucent_render::PipelineKey;
use std::path::PathBuf;

fn validate(name: &str, source: &str) -> naga::Module {
    let module = naga::front::wgsl::parse_str(source)
        .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(source)));
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::default(),
    )
    .validate(&module)
    .unwrap_or_else(|e| panic!("{name}: {}", e.emit_to_string(source)));
    module
}

#[test]
fn every_wgsl_file_validates() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shaders");
    let mut count = 0;
    for entry in std::fs::read_dir(&dir).expect("shaders/ exists") {
        let path = entry.expect("readable dir entry").path();
        if path.extension().is_some_and(|e| e == "wgsl") {
            let mut source = std::fs::read_to_string(&path).expect("readable shader");
            // Parts of the lit module are valid only within it (LIT_WGSL, checked whole
            // below and here through lit.wgsl's entry).
            if source.starts_with("// lucent: part of lit.wgsl") {
                continue;
            }
            if path.file_name().is_some_and(|n| n == "lit.wgsl") {
                source = lucent_render::LIT_WGSL.to_owned();
            }
            // A test-only appendix (the lighting probe) is valid only after lit.wgsl.
            if source.starts_with("// lucent: appended to lit.wgsl") {
                source = format!("{}\n{source}", lucent_render::LIT_WGSL);
            }
            validate(&path.display().to_string(), &source);
            count += 1;
        }
    }
    assert!(count > 0, "no .wgsl files found in {}", dir.display());
}

#[test]
fn every_pipeline_variant_specialises_validates_and_compiles_to_spirv() {
    let module = validate("lit.wgsl", lucent_render::LIT_WGSL);
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::default(),
    )
    .validate(&module)
    .expect("validated above");
    let mut checked = 0;
    // Keys that differ only in fixed-function state (blend equation) specialise the
    // shader identically: each distinct (entry point, constants) is compiled once.
    let mut compiled = std::collections::HashSet::new();
    for key in PipelineKey::all() {
        let mut constants = naga::back::PipelineConstants::default();
        for (name, value) in key.constants() {
            assert!(
                module
                    .overrides
                    .iter()
                    .any(|(_, o)| o.name.as_deref() == Some(name)),
                "{key:?}: constant {name} is not an override of lit.wgsl"
            );
            constants.insert(name.to_owned(), value);
        }
        let (vs, fs) = key.entry_points();
        for (name, stage) in [
            (vs, naga::ShaderStage::Vertex),
            (fs, naga::ShaderStage::Fragment),
        ] {
            let found = module.entry_points.iter().find(|e| e.name == name);
            let found = found.unwrap_or_else(|| panic!("{key:?}: entry point {name} missing"));
            assert_eq!(found.stage, stage, "{key:?}: {name} has the wrong stage");
            let specialisation: Vec<(&str, u64)> = key
                .constants()
                .iter()
                .map(|&(n, v)| (n, v.to_bits()))
                .collect();
            if !compiled.insert((name, specialisation)) {
                continue;
            }
            // Specialise exactly as the pipeline will be, re-validate, and emit SPIR-V.
            let (specialised, specialised_info) =
                naga::back::pipeline_constants::process_overrides(
                    &module,
                    &info,
                    Some((stage, name)),
                    &constants,
                )
                .unwrap_or_else(|e| panic!("{key:?} {name}: {e}"));
            let pipeline = naga::back::spv::PipelineOptions {
                shader_stage: stage,
                entry_point: name.to_owned(),
            };
            let words = naga::back::spv::write_vec(
                &specialised,
                &specialised_info,
                &naga::back::spv::Options::default(),
                Some(&pipeline),
            )
            .unwrap_or_else(|e| panic!("{key:?} {name}: SPIR-V: {e}"));
            assert!(
                words.len() > 100,
                "{key:?} {name}: suspiciously small SPIR-V"
            );
        }
        checked += 1;
    }
    // Lit: 3 shading × (Phong and Blinn-Phong with or without a specular term, plus
    // Cook-Torrance, which always has one) × 8 light-kind sets ×
    // 6 alpha modes (opaque, mask, and four blend functions) × 3 face modes, each with or
    // without a diffuse and an emissive texture; unlit keys drop the lighting axes:
    // 3 × 4 × 6 × 3. Deformed (the *_deformed entry points): 3 shading × (skinned,
    // morphed, both) × 3 alpha modes (opaque, mask, blend) × 3 face modes × with or
    // without a diffuse texture, under Phong with every light kind.
    // Order-independent passes: depth peeling's depth passes by shading × faces ×
    // plain or skinned × first layer or not (materials share them); its colour pass
    // and weighted accumulation by 3 shading × 3 faces × with or without a diffuse
    // texture × plain or skinned × 4 (colour) or 2 (weighted) blended alpha modes.
    assert_eq!(
        checked,
        3 * (2 * 2 + 1) * 8 * 4 * 6 * 3
            + 3 * 4 * 6 * 3
            + 3 * 3 * 3 * 3 * 2
            + 3 * 3 * 2 * 2
            + 3 * 3 * 2 * 2 * (4 + 2)
            // Surface maps (the *_maps vertex entry points): 3 shading × 4 reflection
            // models (Phong, Blinn-Phong, Cook-Torrance, unlit) × 3 face modes × 5
            // (deformation, textures) pairs (none textured and not, skinned, morphed
            // untextured, both) × (4 alpha modes + colour peeling of the 2 blended ones
            // + weighted accumulation of the 1 order-dependent one).
            + 3 * 4 * 3 * 5 * (4 + 2 + 1)
            // Shadows: receivers by 3 shading × 3 faces × textured or not × 4 alpha
            // modes (opaque, mask, blend, multiply), each plain, with maps and skinned,
            // plus colour peeling of the 2 blended and weighted accumulation of the 1
            // order-dependent; the shadow pass: 4 (alpha, texture, maps) × 4 deformations.
            + 3 * 3 * 2 * (4 * 3 + 2 + 1)
            + 4 * 4
            // The back faces only of closed opaque casters.
            + 1
            // The transmittance pass of translucent casters: 2 alpha groups (blend,
            // multiply) × 3 (texture, maps) × 4 deformations.
            + 2 * 3 * 4
    );
}

/// GL pairs each texture with one sampler and limits what a GLSL 4.5 shader may do:
/// every shadow-receiving and shadow-pass variant must translate to GLSL (a texture
/// read through two samplers, say, fails here rather than on the GL backend at run time).
#[test]
fn every_shadow_variant_translates_to_glsl() {
    let module = validate("lit.wgsl", lucent_render::LIT_WGSL);
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(&module)
    .expect("validated above");
    let mut done = std::collections::HashSet::new();
    let shadowish = |k: &PipelineKey| {
        k.shadows
            || matches!(
                k.variant,
                lucent_render::DrawVariant::Shadow | lucent_render::DrawVariant::ShadowTransmit
            )
    };
    let mut checked = 0;
    for key in PipelineKey::all().filter(shadowish) {
        let (vs, fs) = key.entry_points();
        let mut constants = naga::back::PipelineConstants::default();
        for (name, value) in key.constants() {
            constants.insert(name.to_owned(), value);
        }
        for (name, stage) in [
            (vs, naga::ShaderStage::Vertex),
            (fs, naga::ShaderStage::Fragment),
        ] {
            let signature: Vec<u64> = key.constants().iter().map(|c| c.1.to_bits()).collect();
            if !done.insert((name, signature)) {
                continue;
            }
            let (m, i) = naga::back::pipeline_constants::process_overrides(
                &module,
                &info,
                Some((stage, name)),
                &constants,
            )
            .unwrap_or_else(|e| panic!("{key:?} {name}: {e}"));
            let options = naga::back::glsl::Options {
                version: naga::back::glsl::Version::Desktop(450),
                ..Default::default()
            };
            let pipeline = naga::back::glsl::PipelineOptions {
                shader_stage: stage,
                entry_point: name.into(),
                multiview: None,
            };
            let mut out = String::new();
            naga::back::glsl::Writer::new(
                &mut out,
                &m,
                &i,
                &options,
                &pipeline,
                naga::proc::BoundsCheckPolicies::default(),
            )
            .and_then(|mut w| w.write().map(|_| ()))
            .unwrap_or_else(|e| panic!("{key:?} {name}: GLSL: {e}"));
            checked += 1;
        }
    }
    assert!(
        checked > 50,
        "only {checked} shadow entry points translated"
    );
}

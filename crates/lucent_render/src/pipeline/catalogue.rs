//! The catalogue of every pipeline key the renderer can ask for, so a CPU test can
//! validate each one with naga.

use super::key::{Alpha, DrawVariant, Faces, LightKinds, PipelineKey};
use lucent_scene::{LightingModel, Shading};

impl PipelineKey {
    /// Every distinct key of the material axes, and a sample of the orthogonal ones
    /// (deformation, the order-independent variants, `MAPS`: each combined with every
    /// shading, alpha group and face mode, not with every light kind or texture set),
    /// which naga validates in a CPU test. A key outside it compiles from the same
    /// entry points and constants.
    pub fn all() -> impl Iterator<Item = PipelineKey> {
        all_keys().into_iter()
    }
}

fn all_keys() -> Vec<PipelineKey> {
    let mut keys = Vec::new();
    for shading in Shading::ALL {
        for lighting in [
            LightingModel::Phong,
            LightingModel::BlinnPhong,
            LightingModel::CookTorrance,
        ] {
            for unlit in [false, true] {
                for lights in LightKinds::all() {
                    for (textured, emissive_textured) in
                        [(false, false), (true, false), (false, true), (true, true)]
                    {
                        for specular in [false, true] {
                            for alpha in [
                                Alpha::Opaque,
                                Alpha::Mask,
                                Alpha::Blend,
                                Alpha::Premultiplied,
                                Alpha::Add,
                                Alpha::Multiply,
                            ] {
                                for faces in Faces::ALL {
                                    keys.push(PipelineKey::new(
                                        shading,
                                        lighting,
                                        unlit,
                                        lights,
                                        textured,
                                        emissive_textured,
                                        specular,
                                        alpha,
                                        faces,
                                    ));
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    // Deformation and the order-independent passes are orthogonal to the material axes
    // (their own entry points and constants): every combination with each shading,
    // alpha, faces and texture, under Phong with every light kind.
    let lit = |shading, alpha, faces, textured| {
        let all = LightKinds::all().last().unwrap_or(LightKinds::NONE);
        PipelineKey::new(
            shading,
            LightingModel::Phong,
            false,
            all,
            textured,
            false,
            true,
            alpha,
            faces,
        )
    };
    for shading in Shading::ALL {
        for faces in Faces::ALL {
            for textured in [false, true] {
                for alpha in [Alpha::Opaque, Alpha::Mask, Alpha::Blend] {
                    for (skinned, morphed) in [(true, false), (false, true), (true, true)] {
                        keys.push(
                            lit(shading, alpha, faces, textured).with_deform(skinned, morphed),
                        );
                    }
                }
                for alpha in [
                    Alpha::Blend,
                    Alpha::Premultiplied,
                    Alpha::Add,
                    Alpha::Multiply,
                ] {
                    let weighted = alpha.is_order_dependent();
                    for skinned in [false, true] {
                        let key = lit(shading, alpha, faces, textured).with_deform(skinned, false);
                        for variant in [
                            DrawVariant::PeelDepth { first: true },
                            DrawVariant::PeelDepth { first: false },
                            DrawVariant::PeelColor,
                            DrawVariant::WeightedAccum,
                        ] {
                            if variant != DrawVariant::WeightedAccum || weighted {
                                keys.push(key.in_variant(variant));
                            }
                        }
                    }
                }
            }
        }
    }
    // Surface maps: with every shading, reflection model (lit or unlit), alpha, faces,
    // deformation (none, skinned, morphed, both), with and without the diffuse and
    // emissive textures, and the ordinary and order-independent variants that draw
    // colour.
    let all = LightKinds::all().last().unwrap_or(LightKinds::NONE);
    for shading in Shading::ALL {
        for (lighting, unlit) in [
            (LightingModel::Phong, false),
            (LightingModel::BlinnPhong, false),
            (LightingModel::CookTorrance, false),
            (LightingModel::Phong, true),
        ] {
            for faces in Faces::ALL {
                for alpha in [Alpha::Opaque, Alpha::Mask, Alpha::Blend, Alpha::Multiply] {
                    for (skinned, morphed, textured) in [
                        (false, false, true),
                        (false, false, false),
                        (true, false, true),
                        (false, true, false),
                        (true, true, true),
                    ] {
                        let key = PipelineKey::new(
                            shading, lighting, unlit, all, textured, textured, true, alpha, faces,
                        )
                        .with_deform(skinned, morphed)
                        .with_maps(true);
                        keys.push(key);
                        if alpha.is_blended() {
                            keys.push(key.in_variant(DrawVariant::PeelColor));
                        }
                        if alpha.is_order_dependent() {
                            keys.push(key.in_variant(DrawVariant::WeightedAccum));
                        }
                    }
                }
            }
        }
    }
    // Shadows (SHADOWS, the *_shadow entry points of the shadow pass): receivers with
    // every shading, faces, alpha group and texture, with maps, skinned, and in the
    // order-independent colour variants; the shadow pass's own keys (opaque, and mask
    // with or without a texture and maps, each plain, skinned, morphed or both).
    for shading in Shading::ALL {
        for faces in Faces::ALL {
            for textured in [false, true] {
                for alpha in [Alpha::Opaque, Alpha::Mask, Alpha::Blend, Alpha::Multiply] {
                    let key = lit(shading, alpha, faces, textured).with_shadows(true);
                    keys.push(key);
                    keys.push(key.with_maps(true));
                    keys.push(key.with_deform(true, false));
                    if alpha.is_blended() {
                        keys.push(key.in_variant(DrawVariant::PeelColor));
                    }
                    if alpha.is_order_dependent() {
                        keys.push(key.in_variant(DrawVariant::WeightedAccum));
                    }
                }
            }
        }
    }
    for (alpha, textured, maps) in [
        (Alpha::Opaque, false, false),
        (Alpha::Mask, false, false),
        (Alpha::Mask, true, false),
        (Alpha::Mask, true, true),
    ] {
        for (skinned, morphed) in [(false, false), (true, false), (false, true), (true, true)] {
            let key = lit(Shading::Phong, alpha, Faces::Front, textured)
                .with_maps(maps)
                .with_deform(skinned, morphed)
                .in_variant(DrawVariant::Shadow);
            keys.push(key);
            // Closed opaque casters draw their back faces only.
            if alpha == Alpha::Opaque && !skinned && !morphed {
                keys.push(PipelineKey {
                    faces: Faces::Back,
                    ..key
                });
            }
        }
    }
    for alpha in [Alpha::Blend, Alpha::Multiply] {
        for (textured, maps) in [(false, false), (true, false), (true, true)] {
            for (skinned, morphed) in [(false, false), (true, false), (false, true), (true, true)] {
                let key = lit(Shading::Phong, alpha, Faces::Front, textured)
                    .with_maps(maps)
                    .with_deform(skinned, morphed)
                    .in_variant(DrawVariant::ShadowTransmit);
                keys.push(key);
            }
        }
    }
    keys.sort();
    keys.dedup();
    keys
}

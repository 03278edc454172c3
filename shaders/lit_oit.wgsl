// lucent: part of lit.wgsl (concatenated after it by lucent_render; validated as a whole).
// Order-independent transparency: depth peeling's depth passes and weighted blended
// accumulation (TransparencyMode::DepthPeeling, WeightedBlended).

// Weighted blended OIT: the colour is already premultiplied by alpha.
override PREMULTIPLIED: bool = false;

// Depth32Float targets read as unfilterable floats (GLSL cannot textureLoad a depth
// texture); the depth is in .r.
@group(4) @binding(0) var opaque_depth: texture_2d<f32>;
@group(4) @binding(1) var previous_layer: texture_2d<f32>;

@fragment
fn fs_flat_weighted(in: FlatVarying, @builtin(front_facing) front_facing: bool) -> Weighted {
    return weighted(flat_color(in, front_facing), in.clip.z);
}

@fragment
fn fs_gouraud_weighted(in: GouraudVarying, @builtin(front_facing) front_facing: bool) -> Weighted {
    return weighted(gouraud_color(in, front_facing), in.clip.z);
}

@fragment
fn fs_flat_shadowed_weighted(in: FlatVarying, s: ShadowVaryings, @builtin(front_facing) front_facing: bool) -> Weighted {
    return weighted(flat_shadowed_color(in, s, front_facing), in.clip.z);
}

@fragment
fn fs_gouraud_shadowed_weighted(in: GouraudVarying, s: ShadowVaryings, @builtin(front_facing) front_facing: bool) -> Weighted {
    return weighted(gouraud_shadowed_color(in, s, front_facing), in.clip.z);
}

@fragment
fn fs_phong_weighted(in: PhongVarying, @builtin(front_facing) front_facing: bool) -> Weighted {
    return weighted(phong_color(in, front_facing), in.clip.z);
}

@fragment
fn fs_phong_maps_weighted(in: PhongMapsVarying, @builtin(front_facing) front_facing: bool) -> Weighted {
    return weighted(phong_maps_color(in, front_facing), in.clip.z);
}

// ---- Depth peeling (TransparencyMode::DepthPeeling) --------------------------------
// Layer k's depth pass keeps, per pixel, the nearest transparent fragment that is in
// front of the opaque surface and strictly behind layer k − 1 (reversed-Z: nearer is
// greater); its colour pass then blends exactly the fragments at that depth.

fn in_front_of_opaque(position: vec4<f32>) -> bool {
    return position.z > textureLoad(opaque_depth, vec2<i32>(position.xy), 0).r;
}

@fragment
fn fs_peel_first(@builtin(position) position: vec4<f32>) {
    if !in_front_of_opaque(position) {
        discard;
    }
}

@fragment
fn fs_peel(@builtin(position) position: vec4<f32>) {
    if !in_front_of_opaque(position) || position.z >= textureLoad(previous_layer, vec2<i32>(position.xy), 0).r {
        discard;
    }
}

// ---- Weighted blended OIT (TransparencyMode::WeightedBlended) ----------------------
// McGuire & Bavoil 2013. Target 0 accumulates (Σ w·c̃, Σ w·α) and target 1 Σ w·α·v, both
// blended One, One; target 2 the revealage Π (1 − α) (blend Zero, OneMinusSrc). c̃ is
// the premultiplied colour, v the value the fragment's equation blends into the
// target's alpha (α for Blend, 1 for Premultiplied), and `w = α · max(1e-2, 3e3 · z³)`
// with z the reversed-Z depth (their eq. 10 with d = 1 − z). shaders/oit.wgsl
// composites.

struct Weighted {
    @location(0) accum: vec4<f32>,
    @location(1) alpha_accum: vec4<f32>,
    @location(2) revealage: vec4<f32>,
};

fn weighted(color: vec4<f32>, z: f32) -> Weighted {
    // The float targets do not clamp as the 8-bit one does.
    let alpha = clamp(color.a, 0.0, 1.0);
    var premultiplied = color.rgb * alpha;
    var value = alpha;
    if PREMULTIPLIED {
        premultiplied = color.rgb;
        value = 1.0;
    }
    let w = alpha * max(1e-2, 3e3 * z * z * z);
    var out: Weighted;
    out.accum = vec4<f32>(premultiplied * w, alpha * w);
    out.alpha_accum = vec4<f32>(alpha * w * value);
    out.revealage = vec4<f32>(alpha);
    return out;
}

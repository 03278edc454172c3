// Weighted blended OIT's composite (McGuire & Bavoil 2013), drawn as full-screen
// triangles over the opaque image after lit.wgsl's *_weighted accumulation. With
// A = Σ w·c̃, B = Σ w·α, V = Σ w·α·v (v: what each fragment blends into the target's
// alpha) and R = Π (1 − α):
//   colour ← (1 − R) · A/B + R · colour       (fs_composite_color: premultiplied
//   alpha  ← (1 − R) · V/B + R · alpha         output, then fs_composite_alpha adds)
// Pixels nothing transparent covered (R = 1) are left alone, and so are pixels whose
// half-float sums overflowed (about 20 layers of maximal weight, near the near plane):
// they keep the opaque colour rather than receive an infinite or NaN one (SPEC §2).

@group(0) @binding(0) var accum_texture: texture_2d<f32>;
@group(0) @binding(1) var alpha_accum_texture: texture_2d<f32>;
@group(0) @binding(2) var revealage_texture: texture_2d<f32>;

@vertex
fn vs_fullscreen(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    // (−1, −1), (3, −1), (−1, 3): one triangle covering the viewport.
    let x = f32((i << 1u) & 2u) * 2.0 - 1.0;
    let y = f32(i & 2u) * 2.0 - 1.0;
    return vec4<f32>(x, y, 0.0, 1.0);
}

// Blended One / OneMinusSrcAlpha on colour, Zero / OneMinusSrcAlpha on alpha: the
// colour becomes (1 − R)·A/B + R·colour, the alpha R·alpha.
@fragment
fn fs_composite_color(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let p = vec2<i32>(position.xy);
    let revealage = textureLoad(revealage_texture, p, 0).r;
    if revealage >= 1.0 {
        discard;
    }
    let accum = textureLoad(accum_texture, p, 0);
    // False for +∞ and NaN alike (an ordered comparison, not a NaN test).
    if !(accum.a < 65504.0) {
        discard;
    }
    let coverage = 1.0 - revealage;
    return vec4<f32>(coverage * accum.rgb / max(accum.a, 1e-5), coverage);
}

// Blended One / One into alpha only: adds (1 − R)·V/B.
@fragment
fn fs_composite_alpha(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    let p = vec2<i32>(position.xy);
    let revealage = textureLoad(revealage_texture, p, 0).r;
    if revealage >= 1.0 {
        discard;
    }
    let b = textureLoad(accum_texture, p, 0).a;
    let v = textureLoad(alpha_accum_texture, p, 0).r;
    if !(b < 65504.0) || !(v < 65504.0) {
        discard;
    }
    return vec4<f32>(0.0, 0.0, 0.0, (1.0 - revealage) * v / max(b, 1e-5));
}

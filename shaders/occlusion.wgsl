// Occlusion culling's depth reduction (crates/lucent_render/src/techniques/occlusion.rs):
// one full-screen triangle over a target of ⌈w/4⌉ × ⌈h/4⌉ texels; each texel is the
// smallest reversed-Z depth — the farthest surface — of its 4 × 4 block of the view's
// depth target after the first opaque pass. An entity whose nearest point lies behind
// that depth everywhere under its screen rectangle is hidden by what is drawn already.

// Depth targets read as unfilterable floats: GLSL has no `textureLoad` of a depth
// texture.
@group(0) @binding(0) var depth: texture_2d<f32>;

@vertex
fn vs_fullscreen(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let x = f32((i << 1u) & 2u) * 2.0 - 1.0;
    let y = f32(i & 2u) * 2.0 - 1.0;
    return vec4<f32>(x, y, 0.0, 1.0);
}

// The depth's bits in an R32Uint target (renderable everywhere, where R32Float is not
// on GL): the CPU reads them back as the f32 they are.
@fragment
fn fs_block_min(@builtin(position) position: vec4<f32>) -> @location(0) vec4<u32> {
    let size = vec2<i32>(textureDimensions(depth));
    let base = vec2<i32>(position.xy) * 4;
    var farthest = 1.0;
    for (var y = 0; y < 4; y++) {
        for (var x = 0; x < 4; x++) {
            // Blocks on the right and bottom edges repeat the last pixel.
            let at = min(base + vec2<i32>(x, y), size - vec2<i32>(1, 1));
            farthest = min(farthest, textureLoad(depth, at, 0).r);
        }
    }
    return vec4<u32>(bitcast<u32>(farthest), 0u, 0u, 1u);
}

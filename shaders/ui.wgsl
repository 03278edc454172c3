// The screen-space layer (SPEC §10): rectangles and glyphs as quads over the finished
// frame, blended with SPEC's Blend (SrcAlpha, OneMinusSrcAlpha). Positions arrive in
// clip space (the CPU places quads on whole pixels); a glyph quad reads its coverage
// from the atlas texel under the pixel, exactly (no filtering): texel = pixel − the
// quad's top-left pixel + the glyph's place in the atlas. A rectangle's image
// (`UiImage`) shows the base-level texel under each pixel's centre, texel =
// ⌊(2·pixel + 1)·texels / (2·pixels)⌋ per axis, in integers (`lucent_scene::image_texel`).

@group(0) @binding(0) var atlas: texture_2d<f32>;
// A white texel for quads without an image.
@group(1) @binding(0) var image: texture_2d<f32>;

struct UiVarying {
    @builtin(position) position: vec4<f32>,
    // RGBA, straight alpha.
    @location(0) color: vec4<f32>,
    // xy: the quad's top-left pixel; zw: its glyph's top-left texel in the atlas
    // (z = −1: a rectangle; z < −1: a rectangle of −z − 2 × w pixels showing `image`).
    @location(1) @interpolate(flat) quad: vec4<i32>,
};

@vertex
fn vs_ui(@location(0) clip: vec2<f32>, @location(1) color: vec4<f32>, @location(2) quad: vec4<i32>) -> UiVarying {
    var out: UiVarying;
    out.position = vec4<f32>(clip, 0.0, 1.0);
    out.color = color;
    out.quad = quad;
    return out;
}

@fragment
fn fs_ui(in: UiVarying) -> @location(0) vec4<f32> {
    // Colours are clamped to [0, 1] first, as the reference does.
    var color = clamp(in.color, vec4<f32>(0.0), vec4<f32>(1.0));
    if in.quad.z >= 0 {
        let texel = vec2<i32>(floor(in.position.xy)) - in.quad.xy + in.quad.zw;
        color.a = color.a * textureLoad(atlas, texel, 0).r;
    } else if in.quad.z < -1 {
        let pixel = vec2<u32>(vec2<i32>(floor(in.position.xy)) - in.quad.xy);
        let pixels = vec2<u32>(u32(-in.quad.z - 2), u32(in.quad.w));
        let texels = textureDimensions(image, 0);
        let texel = min((2u * pixel + 1u) * texels / (2u * max(pixels, vec2<u32>(1u))), texels - 1u);
        color = color * textureLoad(image, texel, 0);
    }
    return color;
}

// Presents the renderer's colour target in a window: one full-screen triangle copying
// texel (x, y) of the target to pixel (x, y) of the surface (the two are the same size).
// The surface format matches the camera's output encoding (non-sRGB for Linear, sRGB
// for Srgb), so the bytes of the window equal those of the headless image.

@group(0) @binding(0) var frame: texture_2d<f32>;

@vertex
fn vs_fullscreen(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let x = f32((i << 1u) & 2u) * 2.0 - 1.0;
    let y = f32(i & 2u) * 2.0 - 1.0;
    return vec4<f32>(x, y, 0.0, 1.0);
}

@fragment
fn fs_blit(@builtin(position) position: vec4<f32>) -> @location(0) vec4<f32> {
    return textureLoad(frame, vec2<i32>(position.xy), 0);
}

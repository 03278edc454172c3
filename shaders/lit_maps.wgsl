// lucent: part of lit.wgsl (concatenated after it by lucent_render; validated as a whole).
// Texture coordinates at each slot's set and transform (lucent_scene::UvTransform), the
// world tangent, and the second vertex buffer of MAPS pipelines.

// Texture slot k's coordinates (0 diffuse, 1 emissive, 2 normal, 3 metallic-roughness,
// 4 occlusion): its set, transformed (lucent_scene::UvTransform).
fn slot_uv(material: MaterialData, k: u32, uv0: vec2<f32>, uv1: vec2<f32>) -> vec2<f32> {
    let r0 = material.uv[2u * k];
    let r1 = material.uv[2u * k + 1u];
    var uv = uv0;
    if r0.w > 0.5 {
        uv = uv1;
    }
    let h = vec3<f32>(uv, 1.0);
    return vec2<f32>(dot(r0.xyz, h), dot(r1.xyz, h));
}

// The coordinates flat and Gouraud fragments sample: the diffuse texture's (xy) and the
// emissive texture's (zw), transformed here when MAPS (see the header).
fn vertex_uvs(material: MaterialData, uv0: vec2<f32>, uv1: vec2<f32>) -> vec4<f32> {
    if MAPS {
        return vec4<f32>(slot_uv(material, 0u, uv0, uv1), slot_uv(material, 1u, uv0, uv1));
    }
    return vec4<f32>(uv0, uv0);
}

// A world tangent: the direction moves with the surface (the linear part `l`), and a
// mirroring `l` flips the bitangent's handedness, so w takes the sign of det(l).
fn world_tangent(l: mat3x3<f32>, tangent: vec4<f32>) -> vec4<f32> {
    var w = tangent.w;
    if determinant(l) < 0.0 {
        w = -w;
    }
    return vec4<f32>(l * tangent.xyz, w);
}

// The second vertex buffer of MAPS pipelines (see lucent_render's `MapsVertex`).
struct FlatExtra {
    @location(6) uv1: vec2<f32>,
};

struct SmoothExtra {
    @location(4) uv1: vec2<f32>,
    // xyz: object-space tangent, w: bitangent sign.
    @location(5) tangent: vec4<f32>,
};

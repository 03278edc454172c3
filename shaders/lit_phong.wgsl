// lucent: part of lit.wgsl (concatenated after it by lucent_render; validated as a whole).
// Phong shading: the varyings (plain, and MAPS pipelines' with every slot's
// coordinates), the vertex and fragment entry points, and the surface maps SPEC §6
// applies per fragment (normal, metallic-roughness, occlusion).

struct PhongVarying {
    @builtin(position) clip: vec4<f32>,
    @location(0) relative_position: vec3<f32>, // camera-relative
    @location(1) world_normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) tint: vec4<f32>,
    @location(4) @interpolate(flat, either) material: u32,
};

// The varyings of MAPS pipelines: every slot's coordinates at its set, transformed in
// the vertex stage (see the header; a fragment never computes texture coordinates from
// a buffer read, which a helper invocation may not perform), and the world tangent.
struct PhongMapsVarying {
    @builtin(position) clip: vec4<f32>,
    @location(0) relative_position: vec3<f32>,
    @location(1) world_normal: vec3<f32>,
    // xy: the diffuse texture's, zw: the emissive texture's.
    @location(2) uv: vec4<f32>,
    @location(3) tint: vec4<f32>,
    @location(4) @interpolate(flat, either) material: u32,
    // xyz: world tangent, w: bitangent sign.
    @location(5) tangent: vec4<f32>,
    // xy: the normal map's, zw: the metallic-roughness map's.
    @location(6) uv_maps: vec4<f32>,
    @location(7) uv_occlusion: vec2<f32>,
};

fn phong_varying(instance: Instance, p: vec3<f32>, normal: vec3<f32>, in: SmoothVertex) -> PhongVarying {
    var out: PhongVarying;
    out.clip = to_clip(p);
    out.relative_position = p;
    out.world_normal = normal;
    out.material = instance.material.x;
    out.uv = in.uv;
    out.tint = in.tint;
    return out;
}

fn phong_maps_varying(instance: Instance, p: vec3<f32>, normal: vec3<f32>, in: SmoothVertex, uv1: vec2<f32>, tangent: vec4<f32>) -> PhongMapsVarying {
    var out: PhongMapsVarying;
    out.clip = to_clip(p);
    out.relative_position = p;
    out.world_normal = normal;
    out.material = instance.material.x;
    let material = materials[instance.material.x];
    out.uv = vec4<f32>(slot_uv(material, 0u, in.uv, uv1), slot_uv(material, 1u, in.uv, uv1));
    out.uv_maps = vec4<f32>(slot_uv(material, 2u, in.uv, uv1), slot_uv(material, 3u, in.uv, uv1));
    out.uv_occlusion = slot_uv(material, 4u, in.uv, uv1);
    out.tint = in.tint;
    out.tangent = tangent;
    return out;
}

@vertex
fn vs_phong(in: SmoothVertex, @builtin(instance_index) instance_index: u32) -> PhongVarying {
    let instance = instance_at(instance_index);
    return phong_varying(instance, world_point(instance, in.position), instance.normal_matrix * in.normal, in);
}

@vertex
fn vs_phong_maps(in: SmoothVertex, extra: SmoothExtra, @builtin(instance_index) instance_index: u32) -> PhongMapsVarying {
    let instance = instance_at(instance_index);
    let m = instance.model;
    let tangent = world_tangent(mat3x3<f32>(m[0].xyz, m[1].xyz, m[2].xyz), extra.tangent);
    return phong_maps_varying(instance, world_point(instance, in.position), instance.normal_matrix * in.normal, in, extra.uv1, tangent);
}

// SPEC §6's normal map: normalize(n.x t̂ + n.y b + n.z n̂) with b = w (n̂ × t̂); the
// interpolated normal where a vector is zero (`lighting` normalises the result).
fn perturbed_normal(normal: vec3<f32>, tangent: vec4<f32>, n: vec3<f32>) -> vec3<f32> {
    let n2 = dot(normal, normal);
    let t2 = dot(tangent.xyz, tangent.xyz);
    if n2 <= TINY || t2 <= TINY {
        return normal;
    }
    let nn = normal * inverseSqrt(n2);
    let tt = tangent.xyz * inverseSqrt(t2);
    var w = 1.0;
    if tangent.w < 0.0 {
        w = -1.0;
    }
    let m = n.x * tt + n.y * (w * cross(nn, tt)) + n.z * nn;
    if dot(m, m) <= TINY {
        return nn;
    }
    return m;
}

// What a Phong fragment shades, from either varying struct.
struct PhongFragment {
    p: vec3<f32>,
    normal: vec3<f32>,
    tint: vec4<f32>,
    material: u32,
    // xy diffuse, zw emissive; xy normal, zw metallic-roughness; occlusion.
    uv: vec4<f32>,
    uv_maps: vec4<f32>,
    uv_occlusion: vec2<f32>,
    tangent: vec4<f32>,
};

fn phong_shade(in: PhongFragment, front_facing: bool) -> vec4<f32> {
    let material = materials[in.material];
    let t = diffuse_texel(in.uv.xy);
    let glow = emissive_texel(in.uv.zw);
    var normal = in.normal;
    var surface = plain_surface(material);
    // Phong samples the texture where it evaluates the equation: F₀ takes it (SPEC §6).
    surface.f0_texel = t.rgb;
    if MAPS {
        let texel_n = textureSample(normal_texture, normal_sampler, in.uv_maps.xy).rgb;
        let texel_mr = textureSample(metallic_roughness_texture, metallic_roughness_sampler, in.uv_maps.zw);
        let texel_ao = textureSample(occlusion_texture, occlusion_sampler, in.uv_occlusion).r;
        if material.maps.z > 0.5 {
            let scale = material.maps.x;
            normal = perturbed_normal(normal, in.tangent, (2.0 * texel_n - vec3<f32>(1.0)) * vec3<f32>(scale, scale, 1.0));
        }
        if material.maps.w > 0.5 {
            surface.roughness_metallic = vec2<f32>(max(0.01, material.pbr.x * texel_mr.g), material.pbr.y * texel_mr.b);
        }
        // A material without an occlusion map binds white: the factor is exactly 1.
        surface.ambient_occlusion = 1.0 + material.maps.y * (texel_ao - 1.0);
    }
    if TWO_SIDED && !front_facing {
        normal = -normal;
    }
    // `lighting` re-normalises the interpolated normal.
    let c = lighting_surface(in.p, normal, in.tint.rgb, material, surface);
    return output_texels(c.base, c.specular, material.emissive.rgb, t, glow, vec2<f32>(material.diffuse.w * in.tint.a, material.emissive.w));
}

fn phong_color(in: PhongVarying, front_facing: bool) -> vec4<f32> {
    var f: PhongFragment;
    f.p = in.relative_position;
    f.normal = in.world_normal;
    f.tint = in.tint;
    f.material = in.material;
    f.uv = vec4<f32>(in.uv, in.uv);
    return phong_shade(f, front_facing);
}

fn phong_maps_color(in: PhongMapsVarying, front_facing: bool) -> vec4<f32> {
    var f: PhongFragment;
    f.p = in.relative_position;
    f.normal = in.world_normal;
    f.tint = in.tint;
    f.material = in.material;
    f.uv = in.uv;
    f.uv_maps = in.uv_maps;
    f.uv_occlusion = in.uv_occlusion;
    f.tangent = in.tangent;
    return phong_shade(f, front_facing);
}

@fragment
fn fs_phong(in: PhongVarying, @builtin(front_facing) front_facing: bool) -> @location(0) vec4<f32> {
    return phong_color(in, front_facing);
}

@fragment
fn fs_phong_maps(in: PhongMapsVarying, @builtin(front_facing) front_facing: bool) -> @location(0) vec4<f32> {
    return phong_maps_color(in, front_facing);
}

// Lucent's lit surface shader: the lighting equation of SPEC.md §2 evaluated at the
// three frequencies of §3. One module, one entry-point pair per shading model:
//   vs_flat / fs_flat        once per triangle, at its first vertex, geometric normal
//   vs_gouraud / fs_gouraud  once per vertex, colour interpolated, clamped on write
//   vs_phong / fs_phong      once per fragment, normal re-normalised
//
// Bindings
//   group 0: Frame (uniform), lights (read-only storage array)
//   group 1: instances (one per drawable entity), materials (one per distinct material),
//            draw_list (this frame's instance slots: draw i of an instanced draw reads
//            instance draw_list[instance_index]; instanced draws are ranges of it)
//            and `poses` (joint matrices and morph weights of deformed instances)
//   group 2: the diffuse texture and its sampler (TEXTURED only), the emissive texture
//            and its sampler (EMISSIVE_TEXTURED only), the normal, metallic-roughness
//            and occlusion textures and their samplers (MAPS only; white where the
//            material has none)
//   group 3: the drawn mesh's deformation data (the *_deformed entry points only;
//            lit_deform.wgsl)
//   group 4: depth peeling's depth passes: the opaque depth and the previous layer's
//            (fs_peel_first, fs_peel only; lit_oit.wgsl)
//
// The module is this file followed by lit_maps.wgsl (texture coordinates at their sets
// and transforms, the second vertex buffer), lit_phong.wgsl (Phong's varyings and entry
// points, the surface maps), lit_deform.wgsl (skinning and morph targets) and
// lit_oit.wgsl (depth peeling and weighted blended OIT): lucent_render concatenates
// them (WGSL declarations may come in any order).
//
// Pipeline-overridable constants (set per PipelineKey, never by editing this text)
//   TWO_SIDED: back faces are lit with the negated normal (SPEC §2). When false the
//              back-face code is compiled out, so one-sided materials pay nothing.
//   HAS_POINT, HAS_DIRECTIONAL, HAS_SPOT: which light kinds the frame has.
//   LIGHTING: the reflection model; UNLIT: no lighting; TEXTURED: sample the diffuse
//   texture; EMISSIVE_TEXTURED: sample the emissive texture.
//   SPECULAR: false when ρ_sp = 0 under Phong or Blinn-Phong, so the specular term is
//             never evaluated (it would be exactly 0).
//   ALPHA: 0 opaque (alpha 1), 1 mask (alpha test against the material's cutoff, then
//          opaque), 2 blend. Alpha is the material's times the texture's (SPEC §6).
//   MAPS: the material has surface maps or UV transforms (lucent_scene::SurfaceMaps):
//         the *_maps vertex entry points read the second vertex buffer (texture
//         coordinate set 1, tangents), Phong fragments read every texture at its set
//         and transform and apply the normal, metallic-roughness and occlusion maps.
//
// Texture coordinates: each slot's at its set, transformed in the vertex stage (the
// transform is affine, so interpolating transformed coordinates is transforming the
// interpolated ones). Flat and Gouraud carry a vec4 (xy the diffuse texture's, zw the
// emissive texture's); MAPS Phong pipelines all five (PhongMapsVarying, fs_phong_maps).
//
// Modulation (see lucent_scene::Material): lighting is split into `base` (ambient +
// diffuse, with ρ_a and ρ_d multiplied by the vertex colour `tint`) and `specular`. The
// fragment writes clamp(texture · base + specular + ρ_e · emissive texture) (SPEC §6).
//
// NaN guards: every input is validated finite on the CPU, so the guards below compare
// squared lengths and denominators against thresholds; none relies on `x != x`, which a
// compiler may delete (SPEC §2).

// Camera-relative rendering: every position the shaders work with is `world − camera
// position` (the camera sits at the origin), so a scene far from the origin keeps the
// precision it has near it. `world_point` forms it as R·S·p + (t − eye), where t and
// eye are exact f32 values whose difference is exact when they are close; light
// positions arrive relative already (computed in f64 on the CPU).
struct Frame {
    // projection · view rotation (no translation): for camera-relative positions.
    view_proj: mat4x4<f32>,
    // xyz: camera position (world); w: 1 for perspective, 0 for orthographic.
    camera_position: vec4<f32>,
    // xyz: unit forward axis of the camera.
    camera_forward: vec4<f32>,
    // rgb: I_a.
    ambient: vec4<f32>,
    // x: point lights, y: directional lights, z: spot lights, stored in `lights` in
    // that order; w: shadow slots in use (`shadow_lights`, lit_shadow.wgsl).
    light_count: vec4<u32>,
};

struct Light {
    // xyz: position relative to the camera (point, spot).
    position: vec4<f32>,
    // xyz: unit direction the light travels along (directional, spot).
    direction: vec4<f32>,
    // rgb: I_s.
    intensity: vec4<f32>,
    // x, y, z: k_c, k_l, k_q of att = window / (k_c + k_l d + k_q d²); w: the range of
    // glTF's window clamp(1 − (d/range)⁴, 0, 1)², 0 for none.
    attenuation: vec4<f32>,
    // Spot lights: x = cos(cutoff), y = exponent e, z = cos(inner cutoff), w = 1 for
    // glTF's smooth cone t² (SPEC §6) instead of OpenGL's exponent.
    spot: vec4<f32>,
    // x: the light's shadow slot (SPEC §9), −1 without shadows.
    shadow: vec4<f32>,
};

override TWO_SIDED: bool = false;
// Light kinds present in the frame; an absent kind's loop is compiled out.
override HAS_POINT: bool = true;
override HAS_DIRECTIONAL: bool = true;
override HAS_SPOT: bool = true;
// 0: Phong (r̂·v̂), 1: Blinn-Phong (m̂·ĥ), 2: Cook-Torrance (GGX, Smith, Schlick).
override LIGHTING: u32 = 0u;
// No lighting: the output is ρ_d.
override UNLIT: bool = false;
// The material samples `diffuse_texture` (group 2); untextured pipelines never sample.
override TEXTURED: bool = false;
// The material has a specular term (see the header).
override SPECULAR: bool = true;
// 0: opaque, 1: mask, 2: blend (see the header).
override ALPHA: u32 = 0u;
// The material samples `emissive_texture` (group 2).
override EMISSIVE_TEXTURED: bool = false;
// Surface maps and UV transforms (see the header).
override MAPS: bool = false;
// The frame has lights with shadows and the entity receives them (SPEC §9): each
// shadowed light's share is kept apart and multiplied by its visibility per fragment.
override SHADOWS: bool = false;

struct Instance {
    model: mat4x4<f32>,
    // Inverse transpose of the model matrix's upper 3×3.
    normal_matrix: mat3x3<f32>,
    // x: slot in `materials`; y: first vec4 of the joint matrices in `poses` (skinned);
    // z: first vec4 of the morph weights in `poses`, four per vec4; w: morph targets.
    material: vec4<u32>,
};


struct MaterialData {
    // rgb: ρ_a.
    ambient: vec4<f32>,
    // rgb: ρ_d; w: alpha written to the target (1 for opaque materials).
    diffuse: vec4<f32>,
    // rgb: ρ_sp; w: shininess f.
    specular: vec4<f32>,
    // x: Cook-Torrance roughness, y: metallic.
    pbr: vec4<f32>,
    // rgb: ρ_e; w: alpha cutoff (mask materials).
    emissive: vec4<f32>,
    // x: normal scale, y: occlusion strength, z: 1 with a normal map, w: 1 with a
    // metallic-roughness map (MAPS pipelines).
    maps: vec4<f32>,
    // Per texture slot (diffuse, emissive, normal, metallic-roughness, occlusion) two
    // rows of the UV transform: u' = uv[2k].xyz · (u, v, 1), v' = uv[2k + 1].xyz ·
    // (u, v, 1); uv[2k].w is the coordinate set (0 or 1).
    uv: array<vec4<f32>, 10>,
};

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var<storage, read> lights: array<Light>;
@group(1) @binding(0) var<storage, read> instances: array<Instance>;
@group(1) @binding(1) var<storage, read> materials: array<MaterialData>;
@group(1) @binding(2) var<storage, read> draw_list: array<u32>;
@group(1) @binding(3) var<storage, read> poses: array<vec4<f32>>;
@group(2) @binding(0) var diffuse_texture: texture_2d<f32>;
@group(2) @binding(1) var diffuse_sampler: sampler;
@group(2) @binding(2) var emissive_texture: texture_2d<f32>;
@group(2) @binding(3) var emissive_sampler: sampler;
@group(2) @binding(4) var normal_texture: texture_2d<f32>;
@group(2) @binding(5) var normal_sampler: sampler;
@group(2) @binding(6) var metallic_roughness_texture: texture_2d<f32>;
@group(2) @binding(7) var metallic_roughness_sampler: sampler;
@group(2) @binding(8) var occlusion_texture: texture_2d<f32>;
@group(2) @binding(9) var occlusion_sampler: sampler;

// Squared lengths at or below this are treated as zero vectors.
const TINY: f32 = 1e-20;
const PI: f32 = 3.14159265358979;

// pow+(x, f) of SPEC §2: never evaluates pow on a non-positive base.
fn pow_plus(x: f32, f: f32) -> f32 {
    if f == 0.0 {
        return 1.0;
    }
    if x <= 0.0 {
        return 0.0;
    }
    return pow(x, f);
}

// v̂ at the camera-relative point p: towards the eye at the origin (perspective) or
// against the forward axis (orthographic).
fn view_vector(p: vec3<f32>) -> vec3<f32> {
    if frame.camera_position.w == 0.0 {
        return -frame.camera_forward.xyz;
    }
    let to_eye = -p;
    let len2 = dot(to_eye, to_eye);
    if len2 <= TINY {
        return vec3<f32>(0.0);
    }
    return to_eye * inverseSqrt(len2);
}

// Smith's G₁ for GGX: 2x / (x + √(α² + (1 − α²) x²)).
fn smith_g1(x: f32, a2: f32) -> f32 {
    return 2.0 * x / (x + sqrt(a2 + (1.0 - a2) * x * x));
}

// The two parts of a lit colour: `base` is multiplied by the texture, `specular` not.
struct Lit {
    base: vec3<f32>,
    specular: vec3<f32>,
};

fn lit(base: vec3<f32>, specular: vec3<f32>) -> Lit {
    var out: Lit;
    out.base = base;
    out.specular = specular;
    return out;
}

fn add(a: Lit, b: Lit, weight: f32) -> Lit {
    return lit(a.base + weight * b.base, a.specular + weight * b.specular);
}

// A lit colour with each shadowed light's share apart (SPEC §9): `p0`…`p3` are the
// lights of shadow slots 0…3; `rest` holds ambient and every other light. Without
// SHADOWS everything is in `rest` and the parts are compiled out. (Fields, not an
// array: a dynamically indexed local array lives in memory on software GPUs.)
struct Shaded {
    rest: Lit,
    p0: Lit,
    p1: Lit,
    p2: Lit,
    p3: Lit,
};

fn unshadowed(rest: Lit) -> Shaded {
    let zero = lit(vec3<f32>(0.0), vec3<f32>(0.0));
    return Shaded(rest, zero, zero, zero, zero);
}

// Slot k's share.
fn part(s: Shaded, k: u32) -> Lit {
    switch k {
        case 0u: { return s.p0; }
        case 1u: { return s.p1; }
        case 2u: { return s.p2; }
        default: { return s.p3; }
    }
}

// `s` plus `weight · l` of `light`, in its slot's part or in `rest`.
fn accumulate(s: Shaded, light: Light, l: Lit, weight: f32) -> Shaded {
    var out = s;
    if SHADOWS && light.shadow.x >= 0.0 {
        switch u32(light.shadow.x) {
            case 0u: { out.p0 = add(out.p0, l, weight); }
            case 1u: { out.p1 = add(out.p1, l, weight); }
            case 2u: { out.p2 = add(out.p2, l, weight); }
            default: { out.p3 = add(out.p3, l, weight); }
        }
    } else {
        out.rest = add(out.rest, l, weight);
    }
    return out;
}

// What a fragment's maps change in the equation (SPEC §6): the texel that multiplies
// ρ_d in Cook-Torrance's F₀ (the diffuse texel under Phong, else 1), Cook-Torrance's
// (roughness, metallic), and the factor of the ambient term (occlusion).
struct Surface {
    f0_texel: vec3<f32>,
    roughness_metallic: vec2<f32>,
    ambient_occlusion: f32,
};

// No map: the material's own values.
fn plain_surface(material: MaterialData) -> Surface {
    var out: Surface;
    out.f0_texel = vec3<f32>(1.0);
    out.roughness_metallic = material.pbr.xy;
    out.ambient_occlusion = 1.0;
    return out;
}

// diffuse and g · specular of one light with unit ŝ, m̂, v̂; `rho_d` is the tinted ρ_d
// (see `Lighting` in lucent_scene for the formulas of the three models).
fn reflect_light(s: vec3<f32>, m: vec3<f32>, v: vec3<f32>, intensity: vec3<f32>, rho_d: vec3<f32>, material: MaterialData, surface: Surface) -> Lit {
    let sm = dot(s, m);
    let shininess = material.specular.w;
    if LIGHTING == 2u {
        let roughness = surface.roughness_metallic.x;
        let metallic = surface.roughness_metallic.y;
        let diffuse = max(vec3<f32>(0.0), intensity * rho_d * (1.0 - metallic) * sm);
        let nv = dot(m, v);
        let h_raw = s + v;
        let h2 = dot(h_raw, h_raw);
        if sm <= 0.0 || nv <= 0.0 || h2 <= TINY {
            return lit(diffuse, vec3<f32>(0.0));
        }
        let h = h_raw * inverseSqrt(h2);
        let a = roughness * roughness;
        let a2 = a * a;
        let nh = max(dot(m, h), 0.0);
        let q = nh * nh * (a2 - 1.0) + 1.0;
        let d = a2 / (PI * q * q);
        let g = smith_g1(sm, a2) * smith_g1(nv, a2);
        let f0 = mix(material.specular.rgb, rho_d * surface.f0_texel, metallic);
        // Rounding can put ĥ·v̂ a little above 1: clamp, so pow never sees a negative
        // base (undefined in WGSL, SPEC §2).
        let f = f0 + (vec3<f32>(1.0) - f0) * pow(1.0 - clamp(dot(h, v), 0.0, 1.0), 5.0);
        return lit(diffuse, intensity * f * (d * g / (4.0 * nv)));
    }
    let diffuse = max(vec3<f32>(0.0), intensity * rho_d * sm);
    if !SPECULAR || sm <= 0.0 {
        return lit(diffuse, vec3<f32>(0.0));
    }
    var cosine = 0.0;
    var defined = false;
    if LIGHTING == 1u {
        // Blinn-Phong: no half vector where ŝ = −v̂.
        let h = s + v;
        let h2 = dot(h, h);
        if h2 > TINY {
            cosine = dot(m, h * inverseSqrt(h2));
            defined = true;
        }
    } else {
        let r = -s + 2.0 * sm * m;
        let r2 = dot(r, r);
        if r2 > TINY {
            cosine = dot(r * inverseSqrt(r2), v);
            defined = true;
        }
    }
    if !defined {
        return lit(diffuse, vec3<f32>(0.0));
    }
    return lit(diffuse, intensity * material.specular.rgb * pow_plus(cosine, shininess));
}

// ŝ and the attenuation of a positional light at p; att = 0 means no contribution.
struct Incidence {
    s: vec3<f32>,
    att: f32,
};

fn positional(light: Light, p: vec3<f32>) -> Incidence {
    var out: Incidence;
    out.s = vec3<f32>(0.0);
    out.att = 0.0;
    let to_light = light.position.xyz - p;
    let d2 = dot(to_light, to_light);
    if d2 <= TINY {
        return out;
    }
    let d = sqrt(d2);
    let k = light.attenuation.xyz;
    let denominator = k.x + k.y * d + k.z * d2;
    if denominator <= 0.0 {
        return out;
    }
    var window = 1.0;
    let range = light.attenuation.w;
    if range > 0.0 {
        let ratio2 = d2 / (range * range);
        let t = clamp(1.0 - ratio2 * ratio2, 0.0, 1.0);
        window = t * t;
    }
    out.s = to_light / d;
    out.att = window / denominator;
    return out;
}

// I = I_a ρ_a + Σ att · spot · [diffuse + g · specular] with ρ_a, ρ_d tinted by the
// vertex colour, split into base and specular, unclamped (SPEC §2).
fn lighting(p: vec3<f32>, normal: vec3<f32>, tint: vec3<f32>, material: MaterialData) -> Lit {
    return lighting_parts(p, normal, tint, material, plain_surface(material)).rest;
}

// `lighting` with a fragment's maps: the parts combined with the visibility at p
// (normal offsets along `normal`).
fn lighting_surface(p: vec3<f32>, normal: vec3<f32>, tint: vec3<f32>, material: MaterialData, surface: Surface) -> Lit {
    return shadowed(lighting_parts(p, normal, tint, material, surface), p, normal);
}

// The equation of SPEC §2 at p with each shadowed light's share apart.
fn lighting_parts(p: vec3<f32>, normal: vec3<f32>, tint: vec3<f32>, material: MaterialData, surface: Surface) -> Shaded {
    let rho_d = tint * material.diffuse.rgb;
    if UNLIT {
        return unshadowed(lit(rho_d, vec3<f32>(0.0)));
    }
    var color = unshadowed(lit(frame.ambient.rgb * tint * material.ambient.rgb * surface.ambient_occlusion, vec3<f32>(0.0)));
    let n2 = dot(normal, normal);
    if n2 <= TINY {
        return color;
    }
    let m = normal * inverseSqrt(n2);
    let v = view_vector(p);
    let points = frame.light_count.x;
    let directionals = frame.light_count.y;
    let spots = frame.light_count.z;
    if HAS_POINT {
        for (var i = 0u; i < points; i = i + 1u) {
            let light = lights[i];
            let inc = positional(light, p);
            if inc.att > 0.0 {
                color = accumulate(color, light, reflect_light(inc.s, m, v, light.intensity.rgb, rho_d, material, surface), inc.att);
            }
        }
    }
    if HAS_DIRECTIONAL {
        for (var i = points; i < points + directionals; i = i + 1u) {
            let light = lights[i];
            color = accumulate(color, light, reflect_light(-light.direction.xyz, m, v, light.intensity.rgb, rho_d, material, surface), 1.0);
        }
    }
    if HAS_SPOT {
        for (var i = points + directionals; i < points + directionals + spots; i = i + 1u) {
            let light = lights[i];
            let inc = positional(light, p);
            // Outside the cone (angle between −ŝ and the axis above the cutoff): nothing.
            let cosine = dot(-inc.s, light.direction.xyz);
            if inc.att > 0.0 && cosine >= light.spot.x {
                var spot = 0.0;
                if light.spot.w > 0.5 {
                    let t = clamp((cosine - light.spot.x) / max(1e-3, light.spot.z - light.spot.x), 0.0, 1.0);
                    spot = t * t;
                } else {
                    spot = pow_plus(max(cosine, 0.0), light.spot.y);
                }
                color = accumulate(color, light, reflect_light(inc.s, m, v, light.intensity.rgb, rho_d, material, surface), inc.att * spot);
            }
        }
    }
    return color;
}

// The instance that draw `instance_index` of the current instanced draw renders.
fn instance_at(instance_index: u32) -> Instance {
    return instances[draw_list[instance_index]];
}

// The camera-relative position of object point p (see the note at `Frame`).
fn world_point(instance: Instance, p: vec3<f32>) -> vec3<f32> {
    let m = instance.model;
    let linear = mat3x3<f32>(m[0].xyz, m[1].xyz, m[2].xyz);
    return linear * p + (m[3].xyz - frame.camera_position.xyz);
}

fn to_clip(relative: vec3<f32>) -> vec4<f32> {
    return frame.view_proj * vec4<f32>(relative, 1.0);
}

// The diffuse texel at `uv` (1 without a diffuse texture).
fn diffuse_texel(uv: vec2<f32>) -> vec4<f32> {
    if TEXTURED {
        return textureSample(diffuse_texture, diffuse_sampler, uv);
    }
    return vec4<f32>(1.0);
}

// The emissive texel at `uv` (1 without an emissive texture).
fn emissive_texel(uv: vec2<f32>) -> vec3<f32> {
    if EMISSIVE_TEXTURED {
        return textureSample(emissive_texture, emissive_sampler, uv).rgb;
    }
    return vec3<f32>(1.0);
}

// texture · base + specular + ρ_e · emissive texture, clamped to [0, 1] before it is
// written or blended (SPEC §4, §6). The material's alpha (diffuse.w) is read once per
// vertex (flat, Gouraud) or with the material (Phong).
// `emissive`: ρ_e; `uv`: xy the diffuse texture's coordinates, zw the emissive
// texture's; `alpha_cutoff`: x = the material's alpha times the vertex alpha, y = its
// mask cutoff.
fn output(base: vec3<f32>, specular: vec3<f32>, emissive: vec3<f32>, uv: vec4<f32>, alpha_cutoff: vec2<f32>) -> vec4<f32> {
    return output_texels(base, specular, emissive, diffuse_texel(uv.xy), emissive_texel(uv.zw), alpha_cutoff);
}

// `output` with the texels sampled already (`t` diffuse, `glow` emissive).
fn output_texels(base: vec3<f32>, specular: vec3<f32>, emissive: vec3<f32>, t: vec4<f32>, glow: vec3<f32>, alpha_cutoff: vec2<f32>) -> vec4<f32> {
    let e = emissive * glow;
    let color = clamp(t.rgb * base + specular + e, vec3<f32>(0.0), vec3<f32>(1.0));
    if ALPHA == 0u {
        return vec4<f32>(color, 1.0);
    }
    let alpha = alpha_cutoff.x * t.a;
    if ALPHA == 1u {
        if alpha < alpha_cutoff.y {
            discard;
        }
        return vec4<f32>(color, 1.0);
    }
    return vec4<f32>(color, alpha);
}

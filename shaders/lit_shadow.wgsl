// lucent: part of lit.wgsl (concatenated after it by lucent_render; validated as a whole).
// Shadows (SPEC §9): the visibility V_k of each shadowed light at a fragment, read from
// its shadow maps, and the entry points of the shadow pass that renders those maps.
//
// Bindings (group 0, beside the frame uniform and the lights)
//   2: every shadow map, one layer each (reversed-Z depth), 3: a comparison sampler
//      (nearest, `GreaterEqual`: 1 where the receiver is at least as near the light as
//      the stored caster), 4: the shadowed lights, by slot, 5: the maps' views,
//      6: the transmittance of the translucent casters in front of the opaque ones (RGB
//      product), 7: the nearest translucent caster's depth (6 and 7 are 1 × 1
//      placeholders unless a translucent caster casts: `light.z` says).
// The shadow pass binds a group 0 of its own holding only a frame uniform whose
// `view_proj` is the map's (camera-relative, as every pass draws).

struct ShadowLight {
    // x: first layer (view), y: layers, z: filter radius in texels, w: kind (0
    // cascades, 1 one perspective map, 2 six cube faces).
    layers: vec4<f32>,
    // The cascades' far view depths.
    splits: vec4<f32>,
    // x: normal offset in texels, y: offset towards the light in texels (both the
    // manual bias's), z: texels per side of the light's maps, w: the light's share of a
    // layer's side (its resolution over the layers' size).
    bias: vec4<f32>,
    // x: the light's index in `lights`, y: 1 for the automatic bias, z: 1 when the
    // transmittance maps are real.
    light: vec4<u32>,
};

struct ShadowView {
    // Camera-relative position → the map's clip space.
    clip: mat4x4<f32>,
    // xyz: unit axis of the map; w: texel size (orthographic) or texel size at unit
    // distance along the axis (perspective).
    axis: vec4<f32>,
    // xyz: the light's camera-relative position; w: 1 for a perspective map.
    origin: vec4<f32>,
};

@group(0) @binding(2) var shadow_maps: texture_depth_2d_array;
@group(0) @binding(3) var shadow_sampler: sampler_comparison;
@group(0) @binding(4) var<storage, read> shadow_lights: array<ShadowLight>;
@group(0) @binding(5) var<storage, read> shadow_views: array<ShadowView>;
@group(0) @binding(6) var shadow_transmittance: texture_2d_array<f32>;
// The same comparison, filtered bilinearly: each PCF tap weighs 2 × 2 texels.
@group(0) @binding(8) var shadow_filtered: sampler_comparison;
@group(0) @binding(7) var shadow_translucent_depth: texture_depth_2d_array;

// The transmittance pass writes the colour of Multiply casters (else 1 − α).
override MULTIPLY: bool = false;

// The cube face of direction d: the largest component's axis, +X, −X, +Y, −Y, +Z, −Z
// (ties to the earlier axis), as lucent_scene::shadow_views::cube_face.
fn cube_face(d: vec3<f32>) -> u32 {
    let a = abs(d);
    if a.x >= a.y && a.x >= a.z {
        return select(1u, 0u, d.x >= 0.0);
    }
    if a.y >= a.z {
        return select(3u, 2u, d.y >= 0.0);
    }
    return select(5u, 4u, d.z >= 0.0);
}

// V of shadow slot k at camera-relative p whose surface normal is `normal` (SPEC §9):
// the filtered depth comparison around p, times —
// for a receiver behind the nearest translucent caster of p's texel — that texel's
// transmittance; p is first moved along the normal (towards the light) by the bias.
fn visibility(k: u32, p: vec3<f32>, normal: vec3<f32>) -> vec3<f32> {
    let sl = shadow_lights[k];
    let light = lights[sl.light.x];
    let kind = u32(sl.layers.w);
    var index = 0u;
    var to_light = -light.direction.xyz;
    if kind == 0u {
        let depth = dot(p, frame.camera_forward.xyz);
        let count = u32(sl.layers.y);
        index = count;
        for (var c = count; c > 0u; c = c - 1u) {
            if depth <= sl.splits[c - 1u] {
                index = c - 1u;
            }
        }
        if index >= count {
            return vec3<f32>(1.0);
        }
    } else {
        let d = p - light.position.xyz;
        let d2 = dot(d, d);
        if d2 <= TINY {
            return vec3<f32>(1.0);
        }
        to_light = -d * inverseSqrt(d2);
        if kind == 2u {
            index = cube_face(d);
        }
    }
    let view = shadow_views[u32(sl.layers.x) + index];
    var texel = view.axis.w;
    if view.origin.w > 0.5 {
        texel = texel * max(dot(p - view.origin.xyz, view.axis.xyz), 0.0);
    }
    // The normal, turned towards the light.
    var n = vec3<f32>(0.0);
    let n2 = dot(normal, normal);
    if n2 > TINY {
        n = normal * inverseSqrt(n2);
        if dot(n, to_light) < 0.0 {
            n = -n;
        }
    }
    let radius = sl.layers.z;
    var q = p + (n * sl.bias.x + to_light * sl.bias.y) * texel;
    if sl.light.y == 1u {
        // Automatic: a point of the receiver's plane under any texel the filter reads
        // lies at most (r + ½)·√2 texels sideways from p in the map's plane, so its
        // depth differs from p's by at most that times the sine of the angle between
        // the normal and the map's axis; moving p that far along the normal (plus half
        // a texel for the depth's rounding) keeps the plane behind it (SPEC §9).
        let along = clamp(abs(dot(n, view.axis.xyz)), 0.0, 1.0);
        let sine = sqrt(max(0.0, 1.0 - along * along));
        q = p + n * ((1.4143 * (radius + 0.5) * sine + 0.5) * texel);
    }
    let c = view.clip * vec4<f32>(q, 1.0);
    if c.w <= 0.0 {
        return vec3<f32>(1.0);
    }
    let ndc = c.xyz / c.w;
    // Nearer than the near plane or past the far one: no caster can be in front.
    if ndc.z > 1.0 || ndc.z < 0.0 {
        return vec3<f32>(1.0);
    }
    let res = sl.bias.z;
    let share = sl.bias.w;
    // Texel coordinates in the light's square, the centre texel, then the layer's uv.
    // Clamped to the map: the margin keeps every lookup the map shades inside it, so
    // this only guards rounding.
    let st = clamp(vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5) * res, vec2<f32>(0.0), vec2<f32>(res - 0.5));
    let centre = floor(st) + vec2<f32>(0.5);
    let size = res / share;
    let layer = i32(sl.layers.x) + i32(index);
    let r = i32(radius);
    var lit = 0.0;
    if r == 0 {
        // At the texel's centre the bilinear weights are (1, 0, 0, 0): one comparison.
        // (GL pairs a texture with one sampler, so the map is always read through the
        // filtered one.)
        lit = textureSampleCompareLevel(shadow_maps, shadow_filtered, centre / size, layer, ndc.z);
    } else {
        // Pcf(k), r = (k − 1)/2: 2r × 2r bilinear taps one texel apart around p, so
        // the (2r + 1)² texels nearest it count with tent weights (SPEC §9).
        for (var dy = 0; dy < 2 * r; dy = dy + 1) {
            for (var dx = 0; dx < 2 * r; dx = dx + 1) {
                let offset = vec2<f32>(f32(dx), f32(dy)) - vec2<f32>(f32(r) - 0.5);
                let at = (st + offset) / size;
                lit = lit + textureSampleCompareLevel(shadow_maps, shadow_filtered, at, layer, ndc.z);
            }
        }
        lit = lit / f32(4 * r * r);
    }
    // Behind the nearest translucent caster at the centre texel: its transmittance.
    var through = vec3<f32>(1.0);
    if sl.light.z == 1u && lit > 0.0 {
        let front = textureSampleCompareLevel(shadow_translucent_depth, shadow_sampler, centre / size, layer, ndc.z);
        let xy = clamp(vec2<i32>(centre), vec2<i32>(0), vec2<i32>(i32(res) - 1));
        let t = textureLoad(shadow_transmittance, xy, layer, 0).rgb;
        through = mix(t, vec3<f32>(1.0), front);
    }
    return through * lit;
}

// `s` combined: rest + Σ V_k · (slot k's share) over the frame's shadow slots.
fn shadowed(s: Shaded, p: vec3<f32>, normal: vec3<f32>) -> Lit {
    var out = s.rest;
    if SHADOWS {
        for (var k = 0u; k < min(frame.light_count.w, 4u); k = k + 1u) {
            // A light that adds nothing here (facing away, outside its cone) needs no
            // lookup.
            let share = part(s, k);
            if any(share.base != vec3<f32>(0.0)) || any(share.specular != vec3<f32>(0.0)) {
                let v = visibility(k, p, normal);
                out = lit(out.base + v * share.base, out.specular + v * share.specular);
            }
        }
    }
    return out;
}

// ---- The shadow pass --------------------------------------------------------------
// Casters draw their smooth (indexed) stream into a map, both faces, depth only;
// `Mask` casters discard where their alpha (material · vertex · diffuse texture at
// level 0) is below the cutoff, the rule of the colour pass and of the reference.

struct ShadowVarying {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
    // rgb: vertex colour, a: vertex alpha.
    @location(1) tint: vec4<f32>,
    @location(2) @interpolate(flat, either) material: u32,
};

fn shadow_varying(instance: Instance, p: vec3<f32>, uv0: vec2<f32>, uv1: vec2<f32>, tint: vec4<f32>) -> ShadowVarying {
    var out: ShadowVarying;
    out.clip = to_clip(p);
    out.material = instance.material.x;
    out.uv = vertex_uvs(materials[instance.material.x], uv0, uv1).xy;
    out.tint = tint;
    return out;
}

@vertex
fn vs_shadow(in: SmoothVertex, @builtin(instance_index) instance_index: u32) -> ShadowVarying {
    let instance = instance_at(instance_index);
    return shadow_varying(instance, world_point(instance, in.position), in.uv, in.uv, in.tint);
}

@vertex
fn vs_shadow_maps(in: SmoothVertex, extra: SmoothExtra, @builtin(instance_index) instance_index: u32) -> ShadowVarying {
    let instance = instance_at(instance_index);
    return shadow_varying(instance, world_point(instance, in.position), in.uv, extra.uv1, in.tint);
}

@vertex
fn vs_shadow_deformed(in: SmoothVertex, @builtin(vertex_index) vertex_index: u32, @builtin(instance_index) instance_index: u32) -> ShadowVarying {
    let instance = instance_at(instance_index);
    let d = deform(instance, vertex_index, vec4<f32>(0.0));
    return shadow_varying(instance, d.position, in.uv, in.uv, in.tint);
}

@vertex
fn vs_shadow_deformed_maps(in: SmoothVertex, extra: SmoothExtra, @builtin(vertex_index) vertex_index: u32, @builtin(instance_index) instance_index: u32) -> ShadowVarying {
    let instance = instance_at(instance_index);
    let d = deform(instance, vertex_index, vec4<f32>(0.0));
    return shadow_varying(instance, d.position, in.uv, extra.uv1, in.tint);
}

// What a translucent caster lets through: its colour (Multiply) or 1 − α.
@fragment
fn fs_shadow_transmit(in: ShadowVarying) -> @location(0) vec4<f32> {
    let material = materials[in.material];
    var texel = vec4<f32>(1.0);
    if TEXTURED {
        texel = textureSampleLevel(diffuse_texture, diffuse_sampler, in.uv, 0.0);
    }
    if MULTIPLY {
        return vec4<f32>(clamp(material.diffuse.rgb * in.tint.rgb * texel.rgb, vec3<f32>(0.0), vec3<f32>(1.0)), 1.0);
    }
    let alpha = clamp(material.diffuse.w * in.tint.a * texel.a, 0.0, 1.0);
    return vec4<f32>(vec3<f32>(1.0 - alpha), 1.0);
}

@fragment
fn fs_shadow_mask(in: ShadowVarying) {
    let material = materials[in.material];
    var alpha = material.diffuse.w * in.tint.a;
    if TEXTURED {
        alpha = alpha * textureSampleLevel(diffuse_texture, diffuse_sampler, in.uv, 0.0).a;
    }
    if alpha < material.emissive.w {
        discard;
    }
}

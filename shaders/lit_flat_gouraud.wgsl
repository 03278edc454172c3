// lucent: part of lit.wgsl (concatenated after it by lucent_render; validated as a whole).
// Flat and Gouraud: the equation evaluated once per triangle or per vertex in the vertex
// stage, both faces when TWO_SIDED; with SHADOWS, each shadowed light's share travels
// in varyings of its own and is multiplied by its visibility per fragment (SPEC §9).

// Flat and Gouraud light both sides in the vertex stage; the fragment picks one.
struct Sides {
    front: Shaded,
    // Lit with the negated normal; zero unless TWO_SIDED.
    back: Shaded,
};

fn light_sides(p: vec3<f32>, normal: vec3<f32>, tint: vec3<f32>, material: MaterialData) -> Sides {
    var out: Sides;
    let surface = plain_surface(material);
    out.front = lighting_parts(p, normal, tint, material, surface);
    out.back = unshadowed(lit(vec3<f32>(0.0), vec3<f32>(0.0)));
    if TWO_SIDED {
        out.back = lighting_parts(p, -normal, tint, material, surface);
    }
    return out;
}

// The shadowed lights' shares of one face as the varyings carry them (SHADOWS only):
// slot k's base and specular.
struct Carried {
    b0: vec3<f32>,
    s0: vec3<f32>,
    b1: vec3<f32>,
    s1: vec3<f32>,
    b2: vec3<f32>,
    s2: vec3<f32>,
    b3: vec3<f32>,
    s3: vec3<f32>,
};

fn carry(s: Shaded) -> Carried {
    var out: Carried;
    out.b0 = s.p0.base;
    out.s0 = s.p0.specular;
    out.b1 = s.p1.base;
    out.s1 = s.p1.specular;
    out.b2 = s.p2.base;
    out.s2 = s.p2.specular;
    out.b3 = s.p3.base;
    out.s3 = s.p3.specular;
    return out;
}

// The face's colour at a fragment: `rest` plus each carried share times its light's
// visibility at camera-relative p (normal offsets along `normal`).
fn arrive(rest: Lit, c: Carried, p: vec3<f32>, normal: vec3<f32>) -> Lit {
    var s = unshadowed(rest);
    if SHADOWS {
        s.p0 = lit(c.b0, c.s0);
        s.p1 = lit(c.b1, c.s1);
        s.p2 = lit(c.b2, c.s2);
        s.p3 = lit(c.b3, c.s3);
    }
    return shadowed(s, p, normal);
}

fn pick_side(front: vec3<f32>, back: vec3<f32>, front_facing: bool) -> vec3<f32> {
    if TWO_SIDED && !front_facing {
        return back;
    }
    return front;
}

// What the shadowed pipelines (SHADOWS) pass besides a model's own varyings: the
// fragment's camera-relative position, the normal its lookups offset along, and each
// shadowed light's share of the front and back faces. Only the *_shadowed entry points
// carry them, so a pipeline without shadows needs no more varyings than before (26 in
// all for these; `lucent info` prints an adapter's limit).
struct ShadowVaryings {
    @location(8) point: vec3<f32>,
    @location(9) normal: vec3<f32>,
    @location(10) b0: vec3<f32>,
    @location(11) s0: vec3<f32>,
    @location(12) b1: vec3<f32>,
    @location(13) s1: vec3<f32>,
    @location(14) b2: vec3<f32>,
    @location(15) s2: vec3<f32>,
    @location(16) b3: vec3<f32>,
    @location(17) s3: vec3<f32>,
    @location(18) back_b0: vec3<f32>,
    @location(19) back_s0: vec3<f32>,
    @location(20) back_b1: vec3<f32>,
    @location(21) back_s1: vec3<f32>,
    @location(22) back_b2: vec3<f32>,
    @location(23) back_s2: vec3<f32>,
    @location(24) back_b3: vec3<f32>,
    @location(25) back_s3: vec3<f32>,
};

fn shadow_varyings(sides: Sides, point: vec3<f32>, normal: vec3<f32>) -> ShadowVaryings {
    var out: ShadowVaryings;
    out.point = point;
    out.normal = normal;
    let f = carry(sides.front);
    let b = carry(sides.back);
    out.b0 = f.b0; out.s0 = f.s0; out.b1 = f.b1; out.s1 = f.s1;
    out.b2 = f.b2; out.s2 = f.s2; out.b3 = f.b3; out.s3 = f.s3;
    out.back_b0 = b.b0; out.back_s0 = b.s0; out.back_b1 = b.b1; out.back_s1 = b.s1;
    out.back_b2 = b.b2; out.back_s2 = b.s2; out.back_b3 = b.b3; out.back_s3 = b.s3;
    return out;
}

// `c` with each shadowed light's share times its visibility (the face's shares).
fn arrive_shadows(c: Lit, s: ShadowVaryings, front_facing: bool) -> Lit {
    let front = Carried(s.b0, s.s0, s.b1, s.s1, s.b2, s.s2, s.b3, s.s3);
    let back = Carried(s.back_b0, s.back_s0, s.back_b1, s.back_s1, s.back_b2, s.back_s2, s.back_b3, s.back_s3);
    return arrive(c, carried(front, back, front_facing), s.point, s.normal);
}

// The shares a fragment of the front (or, TWO_SIDED, back) face receives.
fn carried(front: Carried, back: Carried, front_facing: bool) -> Carried {
    if TWO_SIDED && !front_facing {
        return back;
    }
    return front;
}

// ---- Flat -------------------------------------------------------------------------
// The flat vertex stream is de-indexed: every vertex carries its own position and
// texture coordinate, the three corners of its triangle in index order and the colour
// of the first corner. All three vertices compute the same colour from the same inputs,
// so whichever vertex the API treats as provoking (first on Vulkan, last on GL) yields
// the colour of the *first* vertex, as SPEC §3 demands.

struct FlatVertex {
    @location(0) position: vec3<f32>,
    @location(1) corner0: vec3<f32>,
    @location(2) corner1: vec3<f32>,
    @location(3) corner2: vec3<f32>,
    @location(4) uv: vec2<f32>,
    // rgb: colour, a: alpha of the first corner.
    @location(5) tint0: vec4<f32>,
};

struct FlatVarying {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat, either) base: vec3<f32>,
    @location(1) @interpolate(flat, either) specular: vec3<f32>,
    // The back face (TWO_SIDED only): lit with the negated normal.
    @location(2) @interpolate(flat, either) back_base: vec3<f32>,
    @location(3) @interpolate(flat, either) back_specular: vec3<f32>,
    @location(4) uv: vec4<f32>,
    // The material's alpha (the same on every vertex of an instance).
    @location(5) @interpolate(flat, either) alpha_cutoff: vec2<f32>,
    @location(6) @interpolate(flat, either) emissive: vec3<f32>,
};

// FlatVarying and ShadowVaryings in one struct: what a *_shadowed flat vertex writes.
struct FlatShadowedVarying {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat, either) base: vec3<f32>,
    @location(1) @interpolate(flat, either) specular: vec3<f32>,
    // The back face (TWO_SIDED only): lit with the negated normal.
    @location(2) @interpolate(flat, either) back_base: vec3<f32>,
    @location(3) @interpolate(flat, either) back_specular: vec3<f32>,
    @location(4) uv: vec4<f32>,
    // The material's alpha (the same on every vertex of an instance).
    @location(5) @interpolate(flat, either) alpha_cutoff: vec2<f32>,
    @location(6) @interpolate(flat, either) emissive: vec3<f32>,
    @location(8) point: vec3<f32>,
    @location(9) normal: vec3<f32>,
    @location(10) b0: vec3<f32>,
    @location(11) s0: vec3<f32>,
    @location(12) b1: vec3<f32>,
    @location(13) s1: vec3<f32>,
    @location(14) b2: vec3<f32>,
    @location(15) s2: vec3<f32>,
    @location(16) b3: vec3<f32>,
    @location(17) s3: vec3<f32>,
    @location(18) back_b0: vec3<f32>,
    @location(19) back_s0: vec3<f32>,
    @location(20) back_b1: vec3<f32>,
    @location(21) back_s1: vec3<f32>,
    @location(22) back_b2: vec3<f32>,
    @location(23) back_s2: vec3<f32>,
    @location(24) back_b3: vec3<f32>,
    @location(25) back_s3: vec3<f32>,
};

// A flat vertex's varyings and, for the shadowed pipelines, its shadow varyings.
struct FlatLit {
    v: FlatVarying,
    s: ShadowVaryings,
};

// The varyings of a flat vertex at camera-relative `own` in the triangle (p0, p1, p2).
fn flat_lit(instance: Instance, own: vec3<f32>, p0: vec3<f32>, p1: vec3<f32>, p2: vec3<f32>, uv: vec2<f32>, uv1: vec2<f32>, tint0: vec4<f32>) -> FlatLit {
    let material = materials[instance.material.x];
    var out: FlatVarying;
    out.clip = to_clip(own);
    out.uv = vertex_uvs(material, uv, uv1);
    out.alpha_cutoff = vec2<f32>(material.diffuse.w * tint0.a, material.emissive.w);
    out.emissive = material.emissive.rgb;
    let normal = cross(p1 - p0, p2 - p0);
    let sides = light_sides(p0, normal, tint0.rgb, material);
    out.base = sides.front.rest.base;
    out.specular = sides.front.rest.specular;
    out.back_base = sides.back.rest.base;
    out.back_specular = sides.back.rest.specular;
    return FlatLit(out, shadow_varyings(sides, own, normal));
}

fn flat_varying(instance: Instance, own: vec3<f32>, p0: vec3<f32>, p1: vec3<f32>, p2: vec3<f32>, uv: vec2<f32>, uv1: vec2<f32>, tint0: vec4<f32>) -> FlatVarying {
    return flat_lit(instance, own, p0, p1, p2, uv, uv1, tint0).v;
}

fn flat_joined(l: FlatLit) -> FlatShadowedVarying {
    let v = l.v;
    let s = l.s;
    var out: FlatShadowedVarying;
    out.clip = v.clip;
    out.base = v.base;
    out.specular = v.specular;
    out.back_base = v.back_base;
    out.back_specular = v.back_specular;
    out.uv = v.uv;
    out.alpha_cutoff = v.alpha_cutoff;
    out.emissive = v.emissive;
    out.point = s.point;
    out.normal = s.normal;
    out.b0 = s.b0; out.s0 = s.s0; out.b1 = s.b1; out.s1 = s.s1;
    out.b2 = s.b2; out.s2 = s.s2; out.b3 = s.b3; out.s3 = s.s3;
    out.back_b0 = s.back_b0; out.back_s0 = s.back_s0; out.back_b1 = s.back_b1; out.back_s1 = s.back_s1;
    out.back_b2 = s.back_b2; out.back_s2 = s.back_s2; out.back_b3 = s.back_b3; out.back_s3 = s.back_s3;
    return out;
}

@vertex
fn vs_flat(in: FlatVertex, @builtin(instance_index) instance_index: u32) -> FlatVarying {
    let instance = instance_at(instance_index);
    let p0 = world_point(instance, in.corner0);
    let p1 = world_point(instance, in.corner1);
    let p2 = world_point(instance, in.corner2);
    return flat_varying(instance, world_point(instance, in.position), p0, p1, p2, in.uv, in.uv, in.tint0);
}

@vertex
fn vs_flat_maps(in: FlatVertex, extra: FlatExtra, @builtin(instance_index) instance_index: u32) -> FlatVarying {
    let instance = instance_at(instance_index);
    let p0 = world_point(instance, in.corner0);
    let p1 = world_point(instance, in.corner1);
    let p2 = world_point(instance, in.corner2);
    return flat_varying(instance, world_point(instance, in.position), p0, p1, p2, in.uv, extra.uv1, in.tint0);
}


@vertex
fn vs_flat_shadowed(in: FlatVertex, @builtin(instance_index) instance_index: u32) -> FlatShadowedVarying {
    let instance = instance_at(instance_index);
    let p0 = world_point(instance, in.corner0);
    let p1 = world_point(instance, in.corner1);
    let p2 = world_point(instance, in.corner2);
    return flat_joined(flat_lit(instance, world_point(instance, in.position), p0, p1, p2, in.uv, in.uv, in.tint0));
}

@vertex
fn vs_flat_maps_shadowed(in: FlatVertex, extra: FlatExtra, @builtin(instance_index) instance_index: u32) -> FlatShadowedVarying {
    let instance = instance_at(instance_index);
    let p0 = world_point(instance, in.corner0);
    let p1 = world_point(instance, in.corner1);
    let p2 = world_point(instance, in.corner2);
    return flat_joined(flat_lit(instance, world_point(instance, in.position), p0, p1, p2, in.uv, extra.uv1, in.tint0));
}

fn flat_color(in: FlatVarying, front_facing: bool) -> vec4<f32> {
    return flat_output(in, flat_face(in, front_facing));
}

// The lit colour of the face the fragment shows (without shadowed lights' shares).
fn flat_face(in: FlatVarying, front_facing: bool) -> Lit {
    return lit(
        pick_side(in.base, in.back_base, front_facing),
        pick_side(in.specular, in.back_specular, front_facing),
    );
}

fn flat_output(in: FlatVarying, c: Lit) -> vec4<f32> {
    return output(c.base, c.specular, in.emissive, in.uv, in.alpha_cutoff);
}

fn flat_shadowed_color(in: FlatVarying, s: ShadowVaryings, front_facing: bool) -> vec4<f32> {
    return flat_output(in, arrive_shadows(flat_face(in, front_facing), s, front_facing));
}

@fragment
fn fs_flat(in: FlatVarying, @builtin(front_facing) front_facing: bool) -> @location(0) vec4<f32> {
    return flat_color(in, front_facing);
}

@fragment
fn fs_flat_shadowed(in: FlatVarying, s: ShadowVaryings, @builtin(front_facing) front_facing: bool) -> @location(0) vec4<f32> {
    return flat_shadowed_color(in, s, front_facing);
}

// ---- Gouraud and Phong share the indexed smooth vertex stream -----------------------

struct SmoothVertex {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    // rgb: vertex colour, a: vertex alpha.
    @location(3) tint: vec4<f32>,
};

struct GouraudVarying {
    @builtin(position) clip: vec4<f32>,
    // Unclamped: the clamp happens on the framebuffer write (SPEC §3).
    @location(0) base: vec3<f32>,
    @location(1) specular: vec3<f32>,
    // Back face (TWO_SIDED only), also unclamped.
    @location(2) back_base: vec3<f32>,
    @location(3) back_specular: vec3<f32>,
    @location(4) uv: vec4<f32>,
    @location(5) @interpolate(flat, either) alpha_cutoff: vec2<f32>,
    @location(6) vertex_alpha: f32,
    @location(7) @interpolate(flat, either) emissive: vec3<f32>,
};

// GouraudVarying and ShadowVaryings in one struct: what a *_shadowed Gouraud vertex writes.
struct GouraudShadowedVarying {
    @builtin(position) clip: vec4<f32>,
    // Unclamped: the clamp happens on the framebuffer write (SPEC §3).
    @location(0) base: vec3<f32>,
    @location(1) specular: vec3<f32>,
    // Back face (TWO_SIDED only), also unclamped.
    @location(2) back_base: vec3<f32>,
    @location(3) back_specular: vec3<f32>,
    @location(4) uv: vec4<f32>,
    @location(5) @interpolate(flat, either) alpha_cutoff: vec2<f32>,
    @location(6) vertex_alpha: f32,
    @location(7) @interpolate(flat, either) emissive: vec3<f32>,
    @location(8) point: vec3<f32>,
    @location(9) normal: vec3<f32>,
    @location(10) b0: vec3<f32>,
    @location(11) s0: vec3<f32>,
    @location(12) b1: vec3<f32>,
    @location(13) s1: vec3<f32>,
    @location(14) b2: vec3<f32>,
    @location(15) s2: vec3<f32>,
    @location(16) b3: vec3<f32>,
    @location(17) s3: vec3<f32>,
    @location(18) back_b0: vec3<f32>,
    @location(19) back_s0: vec3<f32>,
    @location(20) back_b1: vec3<f32>,
    @location(21) back_s1: vec3<f32>,
    @location(22) back_b2: vec3<f32>,
    @location(23) back_s2: vec3<f32>,
    @location(24) back_b3: vec3<f32>,
    @location(25) back_s3: vec3<f32>,
};

struct GouraudLit {
    v: GouraudVarying,
    s: ShadowVaryings,
};

fn gouraud_lit(instance: Instance, p: vec3<f32>, normal: vec3<f32>, in: SmoothVertex, uv1: vec2<f32>) -> GouraudLit {
    var out: GouraudVarying;
    out.clip = to_clip(p);
    let material = materials[instance.material.x];
    out.uv = vertex_uvs(material, in.uv, uv1);
    out.alpha_cutoff = vec2<f32>(material.diffuse.w, material.emissive.w);
    out.vertex_alpha = in.tint.a;
    out.emissive = material.emissive.rgb;
    let sides = light_sides(p, normal, in.tint.rgb, material);
    out.base = sides.front.rest.base;
    out.specular = sides.front.rest.specular;
    out.back_base = sides.back.rest.base;
    out.back_specular = sides.back.rest.specular;
    return GouraudLit(out, shadow_varyings(sides, p, normal));
}

fn gouraud_varying(instance: Instance, p: vec3<f32>, normal: vec3<f32>, in: SmoothVertex, uv1: vec2<f32>) -> GouraudVarying {
    return gouraud_lit(instance, p, normal, in, uv1).v;
}

fn gouraud_joined(l: GouraudLit) -> GouraudShadowedVarying {
    let v = l.v;
    let s = l.s;
    var out: GouraudShadowedVarying;
    out.clip = v.clip;
    out.base = v.base;
    out.specular = v.specular;
    out.back_base = v.back_base;
    out.back_specular = v.back_specular;
    out.uv = v.uv;
    out.alpha_cutoff = v.alpha_cutoff;
    out.vertex_alpha = v.vertex_alpha;
    out.emissive = v.emissive;
    out.point = s.point;
    out.normal = s.normal;
    out.b0 = s.b0; out.s0 = s.s0; out.b1 = s.b1; out.s1 = s.s1;
    out.b2 = s.b2; out.s2 = s.s2; out.b3 = s.b3; out.s3 = s.s3;
    out.back_b0 = s.back_b0; out.back_s0 = s.back_s0; out.back_b1 = s.back_b1; out.back_s1 = s.back_s1;
    out.back_b2 = s.back_b2; out.back_s2 = s.back_s2; out.back_b3 = s.back_b3; out.back_s3 = s.back_s3;
    return out;
}

@vertex
fn vs_gouraud(in: SmoothVertex, @builtin(instance_index) instance_index: u32) -> GouraudVarying {
    let instance = instance_at(instance_index);
    return gouraud_varying(instance, world_point(instance, in.position), instance.normal_matrix * in.normal, in, in.uv);
}

@vertex
fn vs_gouraud_maps(in: SmoothVertex, extra: SmoothExtra, @builtin(instance_index) instance_index: u32) -> GouraudVarying {
    let instance = instance_at(instance_index);
    return gouraud_varying(instance, world_point(instance, in.position), instance.normal_matrix * in.normal, in, extra.uv1);
}

@vertex
fn vs_gouraud_shadowed(in: SmoothVertex, @builtin(instance_index) instance_index: u32) -> GouraudShadowedVarying {
    let instance = instance_at(instance_index);
    return gouraud_joined(gouraud_lit(instance, world_point(instance, in.position), instance.normal_matrix * in.normal, in, in.uv));
}

@vertex
fn vs_gouraud_maps_shadowed(in: SmoothVertex, extra: SmoothExtra, @builtin(instance_index) instance_index: u32) -> GouraudShadowedVarying {
    let instance = instance_at(instance_index);
    return gouraud_joined(gouraud_lit(instance, world_point(instance, in.position), instance.normal_matrix * in.normal, in, extra.uv1));
}

fn gouraud_color(in: GouraudVarying, front_facing: bool) -> vec4<f32> {
    return gouraud_output(in, gouraud_face(in, front_facing));
}

fn gouraud_face(in: GouraudVarying, front_facing: bool) -> Lit {
    return lit(
        pick_side(in.base, in.back_base, front_facing),
        pick_side(in.specular, in.back_specular, front_facing),
    );
}

fn gouraud_output(in: GouraudVarying, c: Lit) -> vec4<f32> {
    return output(c.base, c.specular, in.emissive, in.uv, in.alpha_cutoff * vec2<f32>(in.vertex_alpha, 1.0));
}

fn gouraud_shadowed_color(in: GouraudVarying, s: ShadowVaryings, front_facing: bool) -> vec4<f32> {
    return gouraud_output(in, arrive_shadows(gouraud_face(in, front_facing), s, front_facing));
}

@fragment
fn fs_gouraud(in: GouraudVarying, @builtin(front_facing) front_facing: bool) -> @location(0) vec4<f32> {
    return gouraud_color(in, front_facing);
}

@fragment
fn fs_gouraud_shadowed(in: GouraudVarying, s: ShadowVaryings, @builtin(front_facing) front_facing: bool) -> @location(0) vec4<f32> {
    return gouraud_shadowed_color(in, s, front_facing);
}

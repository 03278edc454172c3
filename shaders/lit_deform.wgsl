// lucent: part of lit.wgsl (concatenated after it by lucent_render; validated as a whole).
// Skinning and morph targets (lucent_scene::deform): the vertex data of group 3, the
// deformation, and the *_deformed vertex entry points of the three shading models.

// The *_deformed entry points: the instance is skinned (joint matrices in `poses`) and/or
// morphed (weights in `poses`, offsets in group 3). See lucent_scene::deform.
override SKINNED: bool = false;
override MORPHED: bool = false;

// One vertex of a deformable mesh (group 3), by its index in the mesh.
struct DeformVertex {
    position: vec4<f32>,
    normal: vec4<f32>,
    joints: vec4<u32>,
    weights: vec4<f32>,
};

@group(3) @binding(0) var<storage, read> deform_vertices: array<DeformVertex>;
// Target k's offsets of vertex v: position at 2(k·n + v), normal at 2(k·n + v) + 1.
@group(3) @binding(1) var<storage, read> morph_deltas: array<vec4<f32>>;
// The mesh's index list (the flat stream is de-indexed: vertex i is index i).
@group(3) @binding(2) var<storage, read> mesh_indices: array<u32>;

// ---- Deformation (lucent_scene::deform) -------------------------------------------
// p' = p + Σ w_k Δp_k, n' = n + Σ w_k Δn_k; skinned: S = Σ u_c J_{j_c}, position S·p',
// normal cof(S)·n'·sign(det S); else the instance's model and normal matrices.

struct Deformed {
    // Camera-relative position.
    position: vec3<f32>,
    // World-space normal, not normalised.
    normal: vec3<f32>,
    // World-space tangent and bitangent sign (`world_tangent` of the deformation).
    tangent: vec4<f32>,
};

fn joint_matrix(base: u32, joint: u32) -> mat4x4<f32> {
    let i = base + 4u * joint;
    return mat4x4<f32>(poses[i], poses[i + 1u], poses[i + 2u], poses[i + 3u]);
}

// `tangent`: the vertex's object-space tangent (zero where none is needed); morph
// targets do not move it (SPEC §6).
fn deform(instance: Instance, v: u32, tangent: vec4<f32>) -> Deformed {
    let source = deform_vertices[v];
    var p = source.position.xyz;
    var n = source.normal.xyz;
    if MORPHED {
        let count = arrayLength(&deform_vertices);
        for (var k = 0u; k < instance.material.w; k = k + 1u) {
            let w = poses[instance.material.z + k / 4u][k % 4u];
            if w != 0.0 {
                let at = 2u * (k * count + v);
                p = p + w * morph_deltas[at].xyz;
                n = n + w * morph_deltas[at + 1u].xyz;
            }
        }
    }
    var out: Deformed;
    if SKINNED {
        var s = mat4x4<f32>(vec4<f32>(0.0), vec4<f32>(0.0), vec4<f32>(0.0), vec4<f32>(0.0));
        for (var c = 0u; c < 4u; c = c + 1u) {
            let u = source.weights[c];
            if u != 0.0 {
                let j = joint_matrix(instance.material.y, source.joints[c]);
                s = s + mat4x4<f32>(u * j[0], u * j[1], u * j[2], u * j[3]);
            }
        }
        let l = mat3x3<f32>(s[0].xyz, s[1].xyz, s[2].xyz);
        out.position = l * p + (s[3].xyz - frame.camera_position.xyz);
        let cof = mat3x3<f32>(cross(l[1], l[2]), cross(l[2], l[0]), cross(l[0], l[1]));
        var sign = 1.0;
        if determinant(l) < 0.0 {
            sign = -1.0;
        }
        out.normal = sign * (cof * n);
        out.tangent = world_tangent(l, tangent);
    } else {
        out.position = world_point(instance, p);
        out.normal = instance.normal_matrix * n;
        let m = instance.model;
        out.tangent = world_tangent(mat3x3<f32>(m[0].xyz, m[1].xyz, m[2].xyz), tangent);
    }
    return out;
}

// Deformed: the corners are the deformed vertices of the triangle's indices, so the
// geometric normal is the deformed triangle's (vertex i of the flat stream is index i).
fn flat_deformed(in: FlatVertex, uv1: vec2<f32>, vertex_index: u32, instance_index: u32) -> FlatLit {
    let instance = instance_at(instance_index);
    let first = vertex_index - vertex_index % 3u;
    let none = vec4<f32>(0.0);
    let p0 = deform(instance, mesh_indices[first], none).position;
    let p1 = deform(instance, mesh_indices[first + 1u], none).position;
    let p2 = deform(instance, mesh_indices[first + 2u], none).position;
    var own = p0;
    if vertex_index % 3u == 1u {
        own = p1;
    } else if vertex_index % 3u == 2u {
        own = p2;
    }
    return flat_lit(instance, own, p0, p1, p2, in.uv, uv1, in.tint0);
}

@vertex
fn vs_flat_deformed(in: FlatVertex, @builtin(vertex_index) vertex_index: u32, @builtin(instance_index) instance_index: u32) -> FlatVarying {
    return flat_deformed(in, in.uv, vertex_index, instance_index).v;
}

@vertex
fn vs_flat_deformed_shadowed(in: FlatVertex, @builtin(vertex_index) vertex_index: u32, @builtin(instance_index) instance_index: u32) -> FlatShadowedVarying {
    return flat_joined(flat_deformed(in, in.uv, vertex_index, instance_index));
}

@vertex
fn vs_flat_deformed_maps(in: FlatVertex, extra: FlatExtra, @builtin(vertex_index) vertex_index: u32, @builtin(instance_index) instance_index: u32) -> FlatVarying {
    return flat_deformed(in, extra.uv1, vertex_index, instance_index).v;
}

@vertex
fn vs_flat_deformed_maps_shadowed(in: FlatVertex, extra: FlatExtra, @builtin(vertex_index) vertex_index: u32, @builtin(instance_index) instance_index: u32) -> FlatShadowedVarying {
    return flat_joined(flat_deformed(in, extra.uv1, vertex_index, instance_index));
}

@vertex
fn vs_gouraud_deformed(in: SmoothVertex, @builtin(vertex_index) vertex_index: u32, @builtin(instance_index) instance_index: u32) -> GouraudVarying {
    let instance = instance_at(instance_index);
    let d = deform(instance, vertex_index, vec4<f32>(0.0));
    return gouraud_varying(instance, d.position, d.normal, in, in.uv);
}

@vertex
fn vs_gouraud_deformed_shadowed(in: SmoothVertex, @builtin(vertex_index) vertex_index: u32, @builtin(instance_index) instance_index: u32) -> GouraudShadowedVarying {
    let instance = instance_at(instance_index);
    let d = deform(instance, vertex_index, vec4<f32>(0.0));
    return gouraud_joined(gouraud_lit(instance, d.position, d.normal, in, in.uv));
}

@vertex
fn vs_gouraud_deformed_maps(in: SmoothVertex, extra: SmoothExtra, @builtin(vertex_index) vertex_index: u32, @builtin(instance_index) instance_index: u32) -> GouraudVarying {
    let instance = instance_at(instance_index);
    let d = deform(instance, vertex_index, vec4<f32>(0.0));
    return gouraud_varying(instance, d.position, d.normal, in, extra.uv1);
}

@vertex
fn vs_gouraud_deformed_maps_shadowed(in: SmoothVertex, extra: SmoothExtra, @builtin(vertex_index) vertex_index: u32, @builtin(instance_index) instance_index: u32) -> GouraudShadowedVarying {
    let instance = instance_at(instance_index);
    let d = deform(instance, vertex_index, vec4<f32>(0.0));
    return gouraud_joined(gouraud_lit(instance, d.position, d.normal, in, extra.uv1));
}

@vertex
fn vs_phong_deformed(in: SmoothVertex, @builtin(vertex_index) vertex_index: u32, @builtin(instance_index) instance_index: u32) -> PhongVarying {
    let instance = instance_at(instance_index);
    let d = deform(instance, vertex_index, vec4<f32>(0.0));
    return phong_varying(instance, d.position, d.normal, in);
}

@vertex
fn vs_phong_deformed_maps(in: SmoothVertex, extra: SmoothExtra, @builtin(vertex_index) vertex_index: u32, @builtin(instance_index) instance_index: u32) -> PhongMapsVarying {
    let instance = instance_at(instance_index);
    let d = deform(instance, vertex_index, extra.tangent);
    return phong_maps_varying(instance, d.position, d.normal, in, extra.uv1, d.tangent);
}

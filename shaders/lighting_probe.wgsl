// lucent: appended to lit.wgsl (validated that way by tests/shaders.rs)
// A compute entry point that evaluates lit.wgsl's `lighting` at given points, so the
// property tests (tests/lighting_probe.rs) can check the very shader code against the
// f64 reference. It is appended to lit.wgsl by those tests only; the renderer never
// loads it. Positions are camera-relative (the camera sits at the origin), as in
// lit.wgsl; override constants select the lighting model and light kinds.

struct ProbeIn {
    // xyz: camera-relative position.
    position: vec4<f32>,
    // xyz: surface normal (not necessarily unit length).
    normal: vec4<f32>,
    ambient: vec4<f32>,
    diffuse: vec4<f32>,
    specular: vec4<f32>,
    pbr: vec4<f32>,
};

@group(3) @binding(0) var<storage, read> probes: array<ProbeIn>;
// rgb: base + specular, unclamped (untextured, white tint).
@group(3) @binding(1) var<storage, read_write> results: array<vec4<f32>>;

@compute @workgroup_size(64)
fn cs_lighting(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= arrayLength(&probes) {
        return;
    }
    let probe = probes[id.x];
    var material: MaterialData;
    material.ambient = probe.ambient;
    material.diffuse = probe.diffuse;
    material.specular = probe.specular;
    material.pbr = probe.pbr;
    let c = lighting(probe.position.xyz, probe.normal.xyz, vec3<f32>(1.0), material);
    results[id.x] = vec4<f32>(c.base + c.specular, 0.0);
}

//! What one fragment of a covered pixel is: its texels (SPEC §6: every texture at its
//! coordinate set and transform, the level of detail from the pixel's quad) and its lit
//! colour at the shading model's frequency (SPEC §3).

use super::{ScreenTriangle, Varying, edge};
use crate::extract::{MaterialF64, Snapshot};
use crate::lighting::{Lit, LitParts, SurfaceF64, shade_parts};
use crate::surface::{Footprint, Texels, perturbed_normal, texels};
use glam::DVec3;
use lucent_scene::{Lighting, Shading, TextureSlot};

/// The lit colour of a fragment with perspective-correct weights `q` (not normalised):
/// the first vertex's for flat shading, the interpolated vertex colours for Gouraud,
/// the equation at the interpolated position and normal for Phong, with the maps of
/// SPEC §6 (`texels`).
pub(super) fn shade_fragment(
    tri: &ScreenTriangle,
    q: [f64; 3],
    material: &MaterialF64,
    texels: &Texels,
    s: &Snapshot,
) -> (Lit, Visibility) {
    let [a, b, c] = &tri.v;
    let [qa, qb, qc] = q;
    let q = qa + qb + qc;
    let mix = |f: fn(&Varying) -> DVec3| {
        (f(&a.varying) * qa + f(&b.varying) * qb + f(&c.varying) * qc) / q
    };
    let p = mix(|v| v.world);
    let gouraud = |side: fn(&Varying) -> &LitParts| {
        LitParts::mix(
            [side(&a.varying), side(&b.varying), side(&c.varying)],
            [qa, qb, qc],
        )
    };
    // The parts, and the normal the shader offsets its shadow lookups along: the
    // geometric one (flat), the interpolated vertex normal (Gouraud), the shading
    // normal (Phong).
    let geometric = || (b.varying.world - a.varying.world).cross(c.varying.world - a.varying.world);
    let (parts, normal) = match (tri.shading, tri.front) {
        (Shading::Flat, true) => (a.varying.front, geometric()),
        (Shading::Flat, false) => (a.varying.back, geometric()),
        (Shading::Gouraud, true) => (gouraud(|v| &v.front), mix(|v| v.normal)),
        (Shading::Gouraud, false) => (gouraud(|v| &v.back), mix(|v| v.normal)),
        (Shading::Phong, front) => {
            let mut normal = mix(|v| v.normal);
            if let Some(n) = texels.normal {
                let t =
                    (a.varying.tangent * qa + b.varying.tangent * qb + c.varying.tangent * qc) / q;
                let w = if t.w < 0.0 { -1.0 } else { 1.0 };
                normal = perturbed_normal(normal, t.truncate(), w, n);
            }
            let roughness_metallic = match (material.lighting, texels.metallic_roughness) {
                (
                    Lighting::CookTorrance {
                        roughness,
                        metallic,
                    },
                    Some(gb),
                ) => Some(((roughness as f64 * gb.x).max(0.01), metallic as f64 * gb.y)),
                _ => None,
            };
            let surface = SurfaceF64 {
                f0_texel: texels.diffuse.truncate(),
                roughness_metallic,
                ambient_occlusion: texels.ambient_occlusion(material.maps.occlusion_strength),
            };
            let shadows: &[_] = if tri.receives_shadows && !s.casters.is_empty() {
                &s.shadows
            } else {
                &[]
            };
            let normal = if front { normal } else { -normal };
            let parts = shade_parts(
                p,
                normal,
                mix(|v| v.tint),
                material,
                &surface,
                (s.ambient, &s.lights, &s.view),
                shadows,
            );
            (parts, normal)
        }
    };
    // SPEC §9: every shadowed light's share times its visibility at this fragment.
    let v = visibility(p, normal, &parts, tri.receives_shadows, s);
    (parts.combine(&v.v), v)
}

/// `V_k` of each shadow slot at a fragment.
#[derive(Clone, Copy, Debug)]
pub(super) struct Visibility {
    /// By slot.
    pub v: [DVec3; lucent_scene::MAX_SHADOWED_LIGHTS],
    /// The shadow-map model cannot decide a slot whose light reaches the fragment.
    pub uncertain: bool,
}

/// `V_k(p)` of each shadow slot for a fragment at `p` whose lookups offset along
/// `normal` (SPEC §9): 1 for a draw that does not receive shadows and for unused slots;
/// the exact answer, or the shadow-map model's where the snapshot has one (only for
/// slots whose light reaches the fragment, as the shader looks up only those).
fn visibility(
    p: DVec3,
    normal: DVec3,
    parts: &LitParts,
    receives_shadows: bool,
    s: &Snapshot,
) -> Visibility {
    let mut out = Visibility {
        v: [DVec3::ONE; lucent_scene::MAX_SHADOWED_LIGHTS],
        uncertain: false,
    };
    if !receives_shadows || s.casters.is_empty() {
        return out;
    }
    let mut k = 0;
    for (light, shadows) in s.lights.iter().zip(&s.shadows) {
        if shadows.is_some() && k < out.v.len() {
            let share = parts.shadowed[k];
            let reaches = share.base != DVec3::ZERO || share.specular != DVec3::ZERO;
            match &s.shadow_model {
                Some(model) if reaches => {
                    let m = model.visibility(k, p, normal);
                    out.v[k] = m.v;
                    out.uncertain |= m.uncertain;
                }
                Some(_) => {}
                None => out.v[k] = s.casters.visibility(p, light),
            }
            k += 1;
        }
    }
    out
}

/// Every texel of the fragment at pixel `(x, y)` with perspective-correct weights `q`:
/// the diffuse and emissive textures always, the normal, metallic-roughness and
/// occlusion maps under Phong shading (SPEC §6).
pub(super) fn textures_at(
    tri: &ScreenTriangle,
    x: usize,
    y: usize,
    q3: [f64; 3],
    material: &MaterialF64,
    s: &Snapshot,
) -> Texels {
    let [a, b, c] = &tri.v;
    let [qa, qb, qc] = q3;
    let q = qa + qb + qc;
    let maps_too = tri.shading == Shading::Phong;
    let maps = &material.maps;
    let mut reads = [false; 2];
    let slots = [
        (TextureSlot::Diffuse, material.texture.is_some()),
        (TextureSlot::Emissive, material.emissive_texture.is_some()),
        (TextureSlot::Normal, maps_too && maps.normal.is_some()),
        (
            TextureSlot::MetallicRoughness,
            maps_too && maps.metallic_roughness.is_some(),
        ),
        (TextureSlot::Occlusion, maps_too && maps.occlusion.is_some()),
    ];
    for (slot, present) in slots {
        if present {
            reads[(maps.uv(slot).set as usize).min(1)] = true;
        }
    }
    // Textures: at the fragment's UV, with the level of detail from the UV plane
    // at the centres of the pixel's 2×2 quad (inside the triangle or not, as a
    // GPU's helper invocations). (uv, ddx, ddy) per coordinate set, computed once for
    // every texture of the fragment; each slot's transform is applied to it.
    let footprint = |set: usize| -> Option<Footprint> {
        if !reads[set] {
            return None;
        }
        let pick = |v: &Varying| if set == 0 { v.uv } else { v.uv1 };
        let (ua, ub, uc) = (pick(&a.varying), pick(&b.varying), pick(&c.varying));
        let uv_at = |px: f64, py: f64| {
            let w = [edge(b, c, px, py), edge(c, a, px, py), edge(a, b, px, py)];
            let q = [w[0] * a.inv_w, w[1] * b.inv_w, w[2] * c.inv_w];
            (ua * q[0] + ub * q[1] + uc * q[2]) / (q[0] + q[1] + q[2])
        };
        let (qx, qy) = ((x & !1) as f64 + 0.5, (y & !1) as f64 + 0.5);
        let origin = uv_at(qx, qy);
        let uv = (ua * qa + ub * qb + uc * qc) / q;
        Some((
            uv,
            uv_at(qx + 1.0, qy) - origin,
            uv_at(qx, qy + 1.0) - origin,
        ))
    };
    texels(
        material.texture.as_deref(),
        material.emissive_texture.as_deref(),
        maps,
        [footprint(0), footprint(1)],
        s.lod,
        maps_too,
    )
}

/// Whether the fragment's colour `color` is ill-conditioned in its maps (Phong with a
/// normal or metallic-roughness map): shading it again with the tangent-space normal's
/// x or y moved by ±2·scale·[`super::MAP_TEXEL_AMBIGUITY`] (a texel step through
/// `(2t − 1) · scale`), or the roughness and metallic
/// texels by ±[`super::MAP_TEXEL_AMBIGUITY`], moves a channel of the clamped colour by
/// more than [`super::MAP_SENSITIVITY`].
pub(super) fn map_sensitive(
    tri: &ScreenTriangle,
    q: [f64; 3],
    material: &MaterialF64,
    texels: &Texels,
    s: &Snapshot,
    color: DVec3,
) -> bool {
    if tri.shading != Shading::Phong
        || (texels.normal.is_none() && texels.metallic_roughness.is_none())
    {
        return false;
    }
    let d = super::MAP_TEXEL_AMBIGUITY;
    let scale = material.maps.normal_scale;
    let mut variants: Vec<Texels> = Vec::with_capacity(8);
    if let Some(n) = texels.normal {
        for delta in [
            DVec3::new(2.0 * d * scale, 0.0, 0.0),
            DVec3::new(-2.0 * d * scale, 0.0, 0.0),
            DVec3::new(0.0, 2.0 * d * scale, 0.0),
            DVec3::new(0.0, -2.0 * d * scale, 0.0),
        ] {
            variants.push(Texels {
                normal: Some(n + delta),
                ..*texels
            });
        }
    }
    if let Some(gb) = texels.metallic_roughness {
        for delta in [
            glam::DVec2::new(d, 0.0),
            glam::DVec2::new(-d, 0.0),
            glam::DVec2::new(0.0, d),
            glam::DVec2::new(0.0, -d),
        ] {
            variants.push(Texels {
                metallic_roughness: Some((gb + delta).clamp(glam::DVec2::ZERO, glam::DVec2::ONE)),
                ..*texels
            });
        }
    }
    let clamp = |c: DVec3| c.clamp(DVec3::ZERO, DVec3::ONE);
    let centre = clamp(color);
    variants.iter().any(|v| {
        let (lit, _) = shade_fragment(tri, q, material, v, s);
        let other = clamp(lit.with_texture(v.diffuse.truncate()) + material.emissive * v.emissive);
        (other - centre).abs().max_element() > super::MAP_SENSITIVITY
    })
}

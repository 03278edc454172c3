//! SPEC §9's band in the reference: each fragment's exact shadow state and how far a
//! shadow map may move an edge of it, in pixels.

use crate::extract::Snapshot;
use crate::lights::LightF64;
use crate::shadow::{MAX_BAND, ShadowMark, UNSHADOWED, quantise};
use glam::DVec3;

/// The mark of a fragment at `p` (geometric normal `normal`) whose slots see `v`, in an
/// image `height` pixels high. The band radius of slot k (SPEC §9) is
/// `⌈(r + 1 + o·sin φ) · f⌉ + 1` pixels: `r` the filter's radius in texels, `o` the
/// receiver's offset in texels (the automatic bias's `√2·(r + ½)·sin φ + ½`, or the
/// manual normal plus depth offsets), `φ` the angle between the normal and the map's
/// axis, and `f = t / (max(cos θ, 0.05) · px)` the map texel's footprint on the
/// receiver in pixels (`θ` the angle between the normal and the light, `t` the texel's
/// world size at p, `px` a pixel's world size at p).
pub(super) fn mark(
    s: &Snapshot,
    p: DVec3,
    normal: DVec3,
    v: &[DVec3; lucent_scene::MAX_SHADOWED_LIGHTS],
    height: f64,
) -> ShadowMark {
    let mut out = UNSHADOWED;
    let n = normal.normalize_or_zero();
    let lights = s.lights.iter().zip(&s.shadows);
    for (k, (light, settings)) in lights
        .filter_map(|(l, s)| Some((l, s.as_ref()?)))
        .enumerate()
        .take(v.len())
    {
        out.state |= quantise(v[k]) << (2 * k);
        let Some(layout) = s.shadow_maps.get(k) else {
            continue;
        };
        let Some(view) = layout.select(p, s.view.position, s.view.forward) else {
            continue;
        };
        let to_light = match *light {
            LightF64::Directional { direction, .. } => -direction,
            LightF64::Point { position, .. } | LightF64::Spot { position, .. } => {
                (position - p).normalize_or_zero()
            }
        };
        let cos = n.dot(to_light).abs().min(1.0);
        let map = &layout.views[view];
        let along = n.dot(map.axis).abs().min(1.0);
        let sin = (1.0 - along * along).sqrt();
        let r = settings.filter.radius() as f64;
        let offset = match settings.bias {
            lucent_scene::ShadowBias::Auto => lucent_scene::ShadowBias::auto_offset_texels(r, sin),
            lucent_scene::ShadowBias::Manual { depth, normal } => (depth + normal) as f64,
        };
        let texel = map.texel_at(p);
        let footprint = texel / (cos.max(0.05) * s.view.pixel_size(p, height));
        let radius = ((r + 1.0 + offset * sin) * footprint).ceil() + 1.0;
        out.radius = out.radius.max(radius.min(MAX_BAND) as f32);
    }
    out
}

//! Triangle setup, clipping and rasterisation.
//!
//! For each triangle, in draw order: evaluate what the shading model evaluates per
//! vertex or per triangle (SPEC §3), transform to clip space, clip against the near
//! (`z ≤ w`) and far (`z ≥ 0`) planes (reversed-Z), project to pixels (`x` right, `y` down, pixel
//! centres at `+½`), cull back faces of one-sided materials (counter-clockwise in NDC
//! is front; two-sided materials light back faces with the negated normal), and cover
//! every pixel centre inside under the top-left rule. Attributes are interpolated
//! perspective-correctly; depth (`z/w`) linearly in screen space, tested with `Greater`
//! against a buffer cleared to 0 (reversed-Z: depth 1 at the near plane).
//!
//! Blended draws (SPEC §4) test depth without writing it and store
//! `α·clamp(src) + (1 − α)·dst` on all four channels (or the premultiplied, additive or
//! multiplicative equation of their `AlphaMode`), rounded to the 8-bit target after
//! every write, as an `Rgba8Unorm` target holds it. With `Snapshot::exact` they are
//! instead collected per pixel and composited back to front by depth in `f64` after
//! every draw, quantised once: the order-independent truth every transparency mode is
//! measured against. A two-sided blended draw covers its
//! back faces first, then its front faces.

use crate::ReferenceImage;
use crate::encoding::TargetEncoding;
pub use crate::encoding::to_unorm8;
use crate::extract::{DrawF64, Snapshot};
use crate::lighting::{LitParts, SurfaceF64, shade_parts};
use fragment::{map_sensitive, shade_fragment, textures_at};
use glam::DVec2;
use glam::{DVec3, DVec4};
use lucent_scene::{AlphaMode, Shading};

mod band;
mod fragment;
use rayon::prelude::*;

/// What is interpolated across a triangle. Flat and Gouraud use `front` and `back` (the
/// lit colour of each face, in two parts); Phong uses `world`, `normal` and `tint`; all
/// sample the texture at `uv`.
#[derive(Clone, Copy, Debug, Default)]
struct Varying {
    world: DVec3,
    normal: DVec3,
    uv: DVec2,
    uv1: DVec2,
    /// World tangent and bitangent sign (zero without a normal map).
    tangent: DVec4,
    tint: DVec3,
    /// Vertex alpha (flat: the first corner's on every vertex).
    alpha: f64,
    front: LitParts,
    back: LitParts,
}

impl Varying {
    fn lerp(a: &Varying, b: &Varying, t: f64) -> Varying {
        Varying {
            world: a.world.lerp(b.world, t),
            normal: a.normal.lerp(b.normal, t),
            uv: a.uv.lerp(b.uv, t),
            uv1: a.uv1.lerp(b.uv1, t),
            tangent: a.tangent.lerp(b.tangent, t),
            tint: a.tint.lerp(b.tint, t),
            alpha: a.alpha + (b.alpha - a.alpha) * t,
            front: a.front.lerp(&b.front, t),
            back: a.back.lerp(&b.back, t),
        }
    }
}

#[derive(Clone, Copy, Debug)]
struct ClipVertex {
    clip: DVec4,
    varying: Varying,
}

/// A projected vertex: pixel coordinates, depth `z/w`, `1/w`, and the varyings.
#[derive(Clone, Copy, Debug)]
struct ScreenVertex {
    x: f64,
    y: f64,
    z: f64,
    inv_w: f64,
    varying: Varying,
}

/// A front-facing, clipped triangle ready to cover pixels, oriented so its edge
/// functions are positive inside.
#[derive(Clone, Debug)]
struct ScreenTriangle {
    v: [ScreenVertex; 3],
    area: f64,
    draw: u32,
    triangle: u32,
    shading: Shading,
    /// Whether the triangle faces the camera (false only for two-sided materials).
    front: bool,
    /// Its draw receives shadows (SPEC §9).
    receives_shadows: bool,
    /// `Some((α, mode))` for blended draws.
    blend: Option<(f64, AlphaMode)>,
    /// View depth of the (unclipped) triangle's centroid: the `SortedTriangles` key.
    depth: f64,
    y_min: f64,
    y_max: f64,
}

/// `E_ab(p)`: positive when `p` is on the inner side of edge `a → b`.
fn edge(a: &ScreenVertex, b: &ScreenVertex, px: f64, py: f64) -> f64 {
    (b.x - a.x) * (py - a.y) - (b.y - a.y) * (px - a.x)
}

/// Top-left rule for an edge of a triangle with positive edge functions inside (`y`
/// down): a top edge is horizontal with the inside below it (`dy = 0, dx > 0`); a left
/// edge has the inside to its right (`dy < 0`). Pixel centres exactly on such an edge
/// are covered; on other edges they are not.
fn is_top_left(a: &ScreenVertex, b: &ScreenVertex) -> bool {
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    (dy == 0.0 && dx > 0.0) || dy < 0.0
}

/// Clips a convex polygon against the half-space `distance(v) ≥ 0`.
fn clip_polygon(polygon: &[ClipVertex], distance: impl Fn(&DVec4) -> f64) -> Vec<ClipVertex> {
    let mut out = Vec::with_capacity(polygon.len() + 1);
    for (i, a) in polygon.iter().enumerate() {
        let b = &polygon[(i + 1) % polygon.len()];
        let (da, db) = (distance(&a.clip), distance(&b.clip));
        if da >= 0.0 {
            out.push(*a);
        }
        if (da >= 0.0) != (db >= 0.0) {
            let t = da / (da - db);
            out.push(ClipVertex {
                clip: a.clip.lerp(b.clip, t),
                varying: Varying::lerp(&a.varying, &b.varying, t),
            });
        }
    }
    out
}

fn project(v: &ClipVertex, width: f64, height: f64) -> ScreenVertex {
    let inv_w = 1.0 / v.clip.w;
    ScreenVertex {
        x: (v.clip.x * inv_w + 1.0) * 0.5 * width,
        y: (1.0 - v.clip.y * inv_w) * 0.5 * height,
        z: v.clip.z * inv_w,
        inv_w,
        varying: v.varying,
    }
}

/// Lights what the shading model lights before rasterisation and sets up the
/// triangles of one draw.
fn setup_draw(
    s: &Snapshot,
    draw_index: usize,
    draw: &DrawF64,
    width: f64,
    height: f64,
    out: &mut Vec<ScreenTriangle>,
) {
    let material = &draw.material;
    let shading = material.shading;
    let two_sided = material.two_sided;
    // Each shadowed light apart (SPEC §9), for a draw that receives shadows.
    let shadows: &[_] = if draw.receives_shadows {
        &s.shadows
    } else {
        &[]
    };
    let scene = (s.ambient, s.lights.as_slice(), &s.view);
    let light = |p: DVec3, n: DVec3, tint: DVec3| {
        shade_parts(p, n, tint, material, &SurfaceF64::PLAIN, scene, shadows)
    };
    let (vertex_front, vertex_back): (Vec<LitParts>, Vec<LitParts>) = if shading == Shading::Gouraud
    {
        let lit_all = |sign: f64| -> Vec<LitParts> {
            (0..draw.positions.len())
                .map(|i| light(draw.positions[i], sign * draw.normals[i], draw.colors[i]))
                .collect()
        };
        (
            lit_all(1.0),
            if two_sided { lit_all(-1.0) } else { Vec::new() },
        )
    } else {
        (Vec::new(), Vec::new())
    };
    // A blended two-sided draw covers its back faces before its front faces.
    let mut back_faces = Vec::new();
    for (t, tri) in draw.indices.chunks_exact(3).enumerate() {
        let idx = [tri[0], tri[1], tri[2]].map(|i| i as usize);
        let p = idx.map(|i| draw.positions[i]);
        let (flat_front, flat_back) = if shading == Shading::Flat {
            let geometric = (p[1] - p[0]).cross(p[2] - p[0]);
            let tint = draw.colors[idx[0]];
            let back = if two_sided {
                light(p[0], -geometric, tint)
            } else {
                LitParts::default()
            };
            (light(p[0], geometric, tint), back)
        } else {
            (LitParts::default(), LitParts::default())
        };
        let polygon: Vec<ClipVertex> = (0..3)
            .map(|k| {
                let (front, back) = match shading {
                    Shading::Flat => (flat_front, flat_back),
                    Shading::Gouraud => (
                        vertex_front[idx[k]],
                        vertex_back.get(idx[k]).copied().unwrap_or_default(),
                    ),
                    Shading::Phong => (LitParts::default(), LitParts::default()),
                };
                ClipVertex {
                    clip: s.view.view_projection * p[k].extend(1.0),
                    varying: Varying {
                        world: p[k],
                        normal: draw.normals[idx[k]],
                        uv: draw.uvs[idx[k]],
                        uv1: draw.uvs1[idx[k]],
                        tangent: draw.tangents.get(idx[k]).copied().unwrap_or_default(),
                        tint: draw.colors[idx[k]],
                        alpha: if shading == Shading::Flat {
                            draw.alphas[idx[0]]
                        } else {
                            draw.alphas[idx[k]]
                        },
                        front,
                        back,
                    },
                }
            })
            .collect();
        let polygon = clip_polygon(&polygon, |c| c.z);
        let polygon = clip_polygon(&polygon, |c| c.w - c.z);
        if polygon.len() < 3 {
            continue;
        }
        let screen: Vec<ScreenVertex> = polygon.iter().map(|v| project(v, width, height)).collect();
        for k in 1..screen.len() - 1 {
            let (a, mut b, mut c) = (screen[0], screen[k], screen[k + 1]);
            let area = edge(&a, &b, c.x, c.y);
            // y points down on screen, so counter-clockwise in NDC (front) has area < 0.
            let front = area < 0.0;
            if area == 0.0 || (!front && !two_sided) {
                continue; // degenerate, or a culled back face
            }
            if front {
                std::mem::swap(&mut b, &mut c);
            }
            let triangle = ScreenTriangle {
                y_min: a.y.min(b.y).min(c.y),
                y_max: a.y.max(b.y).max(c.y),
                v: [a, b, c],
                area: area.abs(),
                draw: draw_index as u32,
                triangle: t as u32,
                shading,
                front,
                receives_shadows: draw.receives_shadows,
                blend: material.blend,
                depth: ((p[0] + p[1] + p[2]) / 3.0 - s.view.position).dot(s.view.forward),
            };
            if material.blend.is_some() && !front {
                back_faces.push(triangle);
            } else {
                out.push(triangle);
            }
        }
    }
    if !back_faces.is_empty() {
        // Front faces of this draw were pushed after everything before it; put the back
        // faces in front of them.
        let first_front = out
            .iter()
            .rposition(|t| t.draw != draw_index as u32)
            .map_or(0, |i| i + 1);
        out.splice(first_front..first_front, back_faces);
    }
}

/// Pixel centres closer than this (in pixels) to a triangle edge are "ambiguous": a
/// GPU snaps vertices to a sub-pixel grid (8 bits on Mesa's rasterisers) and computes
/// edges in fixed point, so its coverage decision there may differ from exact
/// arithmetic. 1/64 px is several snapping steps.
pub const AMBIGUITY: f64 = 1.0 / 64.0;

/// Fragments whose `Mask` alpha is closer than this to the cutoff are ambiguous: the
/// GPU's alpha (f32, filtered 8-bit texels) may land on the other side.
pub const MASK_AMBIGUITY: f64 = 1.0 / 255.0;

/// How far a GPU's filtered map texel may be from the exact one, per channel: 1/255
/// (8-bit texels, filtering weights of a few bits). A normal-map channel `2t − 1` moves
/// twice that.
pub const MAP_TEXEL_AMBIGUITY: f64 = 1.0 / 255.0;

/// A fragment is map-sensitive when moving its normal or metallic-roughness texel by
/// [`MAP_TEXEL_AMBIGUITY`] moves a channel of its 8-bit colour by more than this (SPEC
/// §5's bound off edges).
pub const MAP_SENSITIVITY: f64 = 8.0 / 255.0;

/// One band of rows of the framebuffer.
use crate::composite::{Fragment, blend};

struct Band<'a> {
    y0: usize,
    width: usize,
    /// With exact compositing: the blended fragments of each pixel of the band.
    fragments: Vec<Vec<Fragment>>,
    color: &'a mut [[f64; 4]],
    depth: &'a mut [f64],
    entity: &'a mut [u32],
    coverage: &'a mut [u64],
    ambiguous: &'a mut [bool],
    triangle: &'a mut [u32],
    /// SPEC §9's shadow state and band radius of the fragments that made each pixel.
    shadow: &'a mut [crate::shadow::ShadowMark],
    /// The image's height in pixels (what sizes a pixel in the world).
    height: f64,
}

fn cover(band: &mut Band, tri: &ScreenTriangle, s: &Snapshot, draws: &[DrawF64]) {
    let rows = band.depth.len() / band.width;
    let [a, b, c] = &tri.v;
    let (sx, sy) = s.sample;
    let top = ((tri.y_min - sy - AMBIGUITY).ceil().max(band.y0 as f64)) as usize;
    let bottom = ((tri.y_max - sy + AMBIGUITY)
        .floor()
        .min((band.y0 + rows) as f64 - 1.0))
    .max(-1.0);
    if bottom < top as f64 {
        return;
    }
    let bottom = bottom as usize;
    let x_min = a.x.min(b.x).min(c.x);
    let x_max = a.x.max(b.x).max(c.x);
    let left = (x_min - sx - AMBIGUITY).ceil().max(0.0) as usize;
    let right = (x_max - sx + AMBIGUITY)
        .floor()
        .min(band.width as f64 - 1.0);
    if right < left as f64 {
        return;
    }
    let right = right as usize;
    let (tl_a, tl_b, tl_c) = (is_top_left(b, c), is_top_left(c, a), is_top_left(a, b));
    let inside = |w: f64, top_left: bool| w > 0.0 || (w == 0.0 && top_left);
    let length = |p: &ScreenVertex, q: &ScreenVertex| (q.x - p.x).hypot(q.y - p.y);
    let (la, lb, lc) = (length(b, c), length(c, a), length(a, b));
    let material = &draws[tri.draw as usize].material;
    for y in top..=bottom {
        let py = y as f64 + sy;
        for x in left..=right {
            let px = x as f64 + sx;
            let (wa, wb, wc) = (edge(b, c, px, py), edge(c, a, px, py), edge(a, b, px, py));
            // Signed distances (pixels) of the centre from the three edges.
            let (da, db, dc) = (wa / la, wb / lb, wc / lc);
            if da.min(db).min(dc) > -AMBIGUITY && da.abs().min(db.abs()).min(dc.abs()) < AMBIGUITY {
                band.ambiguous[(y - band.y0) * band.width + x] = true;
            }
            if !(inside(wa, tl_a) && inside(wb, tl_b) && inside(wc, tl_c)) {
                continue;
            }
            let (ba, bb, bc) = (wa / tri.area, wb / tri.area, wc / tri.area);
            let z = ba * a.z + bb * b.z + bc * c.z;
            let i = (y - band.y0) * band.width + x;
            // Depth test `Greater` (reversed-Z); depths are finite, so `<=` is its
            // exact negation.
            if z <= band.depth[i] {
                continue;
            }
            // Perspective-correct weights of the shading point: the pixel centre, where a
            // GPU evaluates the fragment even when coverage and depth were sampled
            // elsewhere (multisampling; extrapolated when the centre lies outside).
            let (ba, bb, bc) = if s.sample == (0.5, 0.5) {
                (ba, bb, bc)
            } else {
                let (cx, cy) = (x as f64 + 0.5, y as f64 + 0.5);
                let w = [edge(b, c, cx, cy), edge(c, a, cx, cy), edge(a, b, cx, cy)];
                (w[0] / tri.area, w[1] / tri.area, w[2] / tri.area)
            };
            let (qa, qb, qc) = (ba * a.inv_w, bb * b.inv_w, bc * c.inv_w);
            let q = qa + qb + qc;
            let q3 = [qa, qb, qc];
            let texels = textures_at(tri, x, y, q3, material, s);
            let (lit, visibility) = shade_fragment(tri, q3, material, &texels, s);
            let texel = texels.diffuse;
            // SPEC §6: I = ρ_e · e + t · base + specular, clamped below.
            let color = lit.with_texture(texel.truncate()) + material.emissive * texels.emissive;
            // Alpha: the material's times the texture's times the vertex's (SPEC §6).
            let vertex_alpha =
                (a.varying.alpha * qa + b.varying.alpha * qb + c.varying.alpha * qc) / q;
            let alpha_scale = texel.w * vertex_alpha;
            if let Some((alpha, cutoff)) = material.mask {
                let alpha = alpha * alpha_scale;
                // An alpha within rounding of the cutoff may be kept by one renderer and
                // discarded by the other (f32 vs f64, 8-bit texels): an alpha-test edge,
                // exempt like a coverage edge.
                if (alpha - cutoff).abs() < MASK_AMBIGUITY {
                    band.ambiguous[i] = true;
                }
                if alpha < cutoff {
                    continue;
                }
            }
            // A normal or metallic-roughness map sampled in 8-bit filtering may move the
            // colour past SPEC §5's bound where the equation is steep (a sharp highlight):
            // such a pixel is exempt like an edge. (Like every ambiguity, the mark stays
            // if a nearer fragment later covers the pixel: conservative.)
            if map_sensitive(tri, q3, material, &texels, s, color) {
                band.ambiguous[i] = true;
            }
            // The shadow-map model has no band (SPEC §9), only its undecided lookups.
            let mark = if s.shadow_model.is_some() {
                crate::shadow::ShadowMark {
                    undecided: visibility.uncertain,
                    ..crate::shadow::UNSHADOWED
                }
            } else if tri.receives_shadows && !s.shadow_maps.is_empty() {
                let p = (a.varying.world * qa + b.varying.world * qb + c.varying.world * qc) / q;
                let n =
                    (b.varying.world - a.varying.world).cross(c.varying.world - a.varying.world);
                band::mark(s, p, n, &visibility.v, band.height)
            } else {
                crate::shadow::UNSHADOWED
            };
            store_fragment(band, i, tri, (z, mark), color, alpha_scale, s);
        }
    }
}

/// Writes a fragment that passed the depth and alpha tests into pixel `i`: opaque ones
/// replace colour and depth, blended ones blend with what the 8-bit target holds (or
/// are kept for a per-fragment composite).
fn store_fragment(
    band: &mut Band,
    i: usize,
    tri: &ScreenTriangle,
    (z, mark): (f64, crate::shadow::ShadowMark),
    color: DVec3,
    alpha_scale: f64,
    s: &Snapshot,
) {
    match tri.blend.map(|(alpha, mode)| (alpha * alpha_scale, mode)) {
        None => {
            band.shadow[i] = mark;
            band.depth[i] = z;
            band.color[i] = [color.x, color.y, color.z, 1.0];
            band.coverage[i] = tri.draw as u64 + 1;
        }
        Some((alpha, mode)) => {
            // The fragment is clamped, then blended with what the 8-bit target
            // holds, and the result is rounded back to 8 bits (clamping to 1).
            let src = [color.x, color.y, color.z, alpha].map(|v| v.clamp(0.0, 1.0));
            let alpha = src[3];
            let stored = |c: usize, v: f64| s.output.stored(v, c == 3);
            let dst: [f64; 4] = std::array::from_fn(|c| stored(c, band.color[i][c]));
            if collects(s) {
                band.fragments[i].push(Fragment {
                    z,
                    src,
                    mode,
                    draw: tri.draw,
                });
            } else {
                // `lucent_scene::AlphaMode`'s equations, on all four channels.
                band.color[i] =
                    std::array::from_fn(|c| stored(c, blend(mode, alpha, src[c], dst[c], c == 3)));
            }
            band.coverage[i] = band.coverage[i]
                .wrapping_mul(0x9E37_79B9_7F4A_7C15)
                .wrapping_add(tri.draw as u64 + 1);
            band.shadow[i] = band.shadow[i].layered(mark);
        }
    }
    band.entity[i] = tri.draw + 1;
    band.triangle[i] = tri.triangle;
}

/// Whether blended fragments are kept per pixel and composited at the end (the exact
/// answer, and the modes that order per fragment) instead of blended as they come.
fn collects(s: &Snapshot) -> bool {
    s.exact || s.transparency.is_order_independent()
}

/// Draws the snapshot into a fresh framebuffer.
pub fn rasterise(s: &Snapshot, width: u32, height: u32) -> ReferenceImage {
    let (w, h) = (width as usize, height as usize);
    let mut triangles = Vec::new();
    for (i, draw) in s.draws.iter().enumerate() {
        setup_draw(s, i, draw, width as f64, height as f64, &mut triangles);
    }
    if s.transparency == lucent_scene::TransparencyMode::SortedTriangles {
        // Every blended triangle (they follow the opaque ones), back to front by its
        // centroid's view depth; ties by draw (entity order), then triangle index, as
        // on the GPU (not the back-faces-first order `setup_draw` made).
        let first = triangles
            .iter()
            .position(|t| t.blend.is_some())
            .unwrap_or(triangles.len());
        triangles[first..].sort_by(|a, b| {
            b.depth
                .total_cmp(&a.depth)
                .then(a.draw.cmp(&b.draw))
                .then(a.triangle.cmp(&b.triangle))
        });
    }
    let mut color = match &s.background {
        Some(background) if background.len() == w * h => background.to_vec(),
        _ => vec![s.clear.to_array(); w * h],
    };
    // Reversed-Z: cleared to the far plane, 0.
    let mut depth = vec![0.0f64; w * h];
    let mut entity = vec![0u32; w * h];
    let mut coverage = vec![0u64; w * h];
    let mut ambiguous = vec![false; w * h];
    let mut triangle = vec![0u32; w * h];
    let mut shadow = vec![crate::shadow::UNSHADOWED; w * h];
    const BAND_ROWS: usize = 8;
    let band_len = BAND_ROWS * w;
    color
        .par_chunks_mut(band_len)
        .zip(depth.par_chunks_mut(band_len))
        .zip(entity.par_chunks_mut(band_len))
        .zip(coverage.par_chunks_mut(band_len))
        .zip(ambiguous.par_chunks_mut(band_len))
        .zip(triangle.par_chunks_mut(band_len))
        .zip(shadow.par_chunks_mut(band_len))
        .enumerate()
        .for_each(
            |(k, ((((((color, depth), entity), coverage), ambiguous), triangle), shadow))| {
                let mut band = Band {
                    y0: k * BAND_ROWS,
                    width: w,
                    fragments: if collects(s) {
                        vec![Vec::new(); depth.len()]
                    } else {
                        Vec::new()
                    },
                    color,
                    depth,
                    entity,
                    coverage,
                    ambiguous,
                    triangle,
                    shadow,
                    height: height as f64,
                };
                let (y0, y1) = (band.y0 as f64, (band.y0 + band.depth.len() / w) as f64);
                for tri in &triangles {
                    if tri.y_max >= y0 && tri.y_min <= y1 {
                        cover(&mut band, tri, s, &s.draws);
                    }
                }
                // Per-fragment compositing (the exact answer, depth peeling, weighted
                // blending): see `composite`.
                if collects(s) {
                    for (i, fragments) in band.fragments.iter_mut().enumerate() {
                        band.color[i] = crate::composite::resolve(s, fragments, band.color[i]);
                    }
                }
            },
        );
    let mut rgba = image::RgbaImage::new(width, height);
    for (pixel, c) in rgba.pixels_mut().zip(&color) {
        pixel.0 = std::array::from_fn(|k| s.output.encode(c[k], k == 3));
    }
    ReferenceImage {
        width,
        height,
        rgba,
        linear: color,
        entity,
        coverage,
        ambiguous,
        triangle,
        shadow,
    }
}

//! The shadow-map model's maps: caster triangles in each map's texel space, binned,
//! and what a texel holds (its depth range, the translucent casters' nearest depth and
//! transmittance), decided at the texel's centre as a watertight rasteriser would.

use super::{COVERAGE_AMBIGUITY, Stored, Texel};
use crate::draws::DrawF64;
use crate::shadow::{Casters, Transmit};
use glam::{DVec2, DVec3, DVec4};
use lucent_scene::shadow_views::ShadowMapView;

/// Texels per side of a bin of the triangle lists.
const BIN: usize = 8;

/// What a caster triangle is to a map.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Role {
    /// Writes its depth.
    Opaque,
    /// Writes its depth where its alpha reaches the cutoff.
    Mask,
    /// Writes the translucent depth and multiplies the transmittance.
    Translucent,
}

/// One (clipped) caster triangle in a map's texel space.
#[derive(Clone, Debug)]
struct MapTriangle {
    /// Corners in texels from the map's top-left corner, `y` down.
    xy: [DVec2; 3],
    /// Corners' reversed-Z depth and `1/w`.
    z: [f64; 3],
    inv_w: [f64; 3],
    /// Each corner's weights on the caster's triangle (clipping makes new corners).
    weights: [DVec3; 3],
    /// Twice the signed area in texels (non-zero).
    area: f64,
    /// `max(|∂z/∂x|, |∂z/∂y|)` and `|∇z|` per texel: the bias's two readings.
    slope: (f64, f64),
    caster: u32,
    /// The caster triangle's vertex indices.
    corners: [u32; 3],
    role: Role,
    /// Whether it writes the (opaque or translucent) depth map: not the front faces of
    /// a closed caster, which only a translucent one's transmittance takes.
    in_depth: bool,
    /// Per edge (`k`: the edge opposite corner `k`), whether it bounds what the caster
    /// covers in this map: no neighbour drawn into the map continues it on its other
    /// side (clipped pieces count every edge). A centre near an inner edge is covered
    /// by one of the two triangles either way, as watertight rasterisation covers it —
    /// but which one, rounding decides.
    boundary: [bool; 3],
}

/// How a triangle covers a texel centre.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Coverage {
    /// Inside, clear of every edge by more than [`COVERAGE_AMBIGUITY`].
    Sure,
    /// Within [`COVERAGE_AMBIGUITY`] of an inner edge only: it or its neighbour across
    /// that edge covers the centre.
    Shared,
    /// Within [`COVERAGE_AMBIGUITY`] of a boundary edge: it may or may not.
    Open,
}

/// The stored depth a texel may hold, gathered over the triangles covering it.
#[derive(Clone, Copy, Debug)]
struct DepthBounds {
    stored: Stored,
    /// The least biased depth of the [`Coverage::Shared`] covers: one of them covers
    /// the centre — unless an [`Coverage::Open`] one is near (a silhouette's corner).
    shared_lo: Option<f64>,
    open: bool,
}

impl DepthBounds {
    const EMPTY: DepthBounds = DepthBounds {
        stored: Stored { lo: 0.0, hi: 0.0 },
        shared_lo: None,
        open: false,
    };

    /// A cover at depth `z` whose slope bias reads `m_lo..=m_hi`.
    fn take(&mut self, z: f64, (m_lo, m_hi): (f64, f64), coverage: Coverage) {
        self.stored.hi = self.stored.hi.max(z - m_lo);
        match coverage {
            Coverage::Sure => self.stored.lo = self.stored.lo.max(z - m_hi),
            Coverage::Shared => {
                self.shared_lo = Some(self.shared_lo.map_or(z - m_hi, |lo| lo.min(z - m_hi)));
            }
            Coverage::Open => self.open = true,
        }
    }

    fn finish(self) -> Stored {
        let shared = if self.open { None } else { self.shared_lo };
        Stored {
            lo: self.stored.lo.max(shared.unwrap_or(0.0)),
            hi: self.stored.hi,
        }
    }
}

/// One map's triangles, binned by texel.
#[derive(Debug)]
pub(crate) struct MapRaster {
    res: usize,
    bins_x: usize,
    bins: Vec<Vec<u32>>,
    /// Each bin's texels, computed at their first read.
    cache: Vec<std::sync::OnceLock<Box<[Texel]>>>,
    triangles: Vec<MapTriangle>,
    /// Perspective (depth rounding is relative) or orthographic (absolute).
    perspective: bool,
}

impl MapRaster {
    pub(crate) fn new(view: &ShadowMapView, res: usize, casters: &Casters) -> Self {
        let bins_x = res.div_ceil(BIN);
        let mut raster = MapRaster {
            res,
            bins_x,
            bins: vec![Vec::new(); bins_x * bins_x],
            cache: (0..bins_x * bins_x)
                .map(|_| std::sync::OnceLock::new())
                .collect(),
            triangles: Vec::new(),
            perspective: view.perspective,
        };
        for (c, caster) in casters.casters.iter().enumerate() {
            let role = match caster.transmit {
                Transmit::Opaque => Role::Opaque,
                Transmit::Mask(..) => Role::Mask,
                Transmit::Over(_) | Transmit::Multiply => Role::Translucent,
            };
            // A closed caster draws only its faces turned from the light into the depth
            // maps (a translucent one takes every face into its transmittance).
            let back_only = role != Role::Mask && caster.draw.closed;
            let mut triangles = Vec::new();
            for tri in caster.draw.indices.chunks_exact(3) {
                let corners = [tri[0], tri[1], tri[2]];
                raster.project(
                    view,
                    &caster.draw,
                    c as u32,
                    corners,
                    role,
                    back_only,
                    &mut triangles,
                );
            }
            mark_boundaries(&caster.draw, &mut triangles);
            for t in triangles {
                raster.bin(t);
            }
        }
        raster
    }

    /// Rounding of a reversed-Z depth `z` in `f32` (relative in a perspective map).
    pub(crate) fn rounding(&self, z: f64) -> f64 {
        if self.perspective {
            4e-6 * z.abs() + 1e-9
        } else {
            4e-6 * z.abs() + 1e-6
        }
    }

    /// The pieces of caster triangle `corners` the map rasterises (clipped to its depth
    /// range; for `back_only`, front faces dropped from the depth maps), appended to
    /// `out`.
    #[allow(clippy::too_many_arguments)]
    fn project(
        &self,
        view: &ShadowMapView,
        draw: &DrawF64,
        caster: u32,
        corners: [u32; 3],
        role: Role,
        back_only: bool,
        out: &mut Vec<MapTriangle>,
    ) {
        let clip: Vec<(DVec4, DVec3)> = corners
            .iter()
            .enumerate()
            .map(|(k, &i)| {
                let mut w = DVec3::ZERO;
                w[k] = 1.0;
                (
                    view.view_projection * draw.positions[i as usize].extend(1.0),
                    w,
                )
            })
            .collect();
        // The map's depth range, 0 ≤ z ≤ w (the GPU's clip volume in depth).
        let clipped = clip_plane(clip_plane(clip, |c| c.z), |c| c.w - c.z);
        if clipped.len() < 3 {
            return;
        }
        let res = self.res as f64;
        let to_texels = |(c, w): &(DVec4, DVec3)| {
            let ndc = c.truncate() / c.w;
            (
                DVec2::new((ndc.x * 0.5 + 0.5) * res, (0.5 - ndc.y * 0.5) * res),
                ndc.z,
                1.0 / c.w,
                *w,
            )
        };
        let whole = clipped.len() == 3 && clipped.iter().all(|(_, w)| w.max_element() == 1.0);
        let verts: Vec<_> = clipped.iter().map(to_texels).collect();
        for k in 1..verts.len() - 1 {
            let [a, b, c] = [verts[0], verts[k], verts[k + 1]];
            let xy = [a.0, b.0, c.0];
            // Texel space has y down: counter-clockwise in the map's NDC (front, as
            // the pipeline's `FrontFace::Ccw`) is a negative area here.
            let area = (xy[1] - xy[0]).perp_dot(xy[2] - xy[0]);
            let in_depth = !(back_only && area < 0.0);
            if area == 0.0 || !area.is_finite() || (!in_depth && role != Role::Translucent) {
                continue;
            }
            let z = [a.1, b.1, c.1];
            // z = z₀ + gx·(x − x₀) + gy·(y − y₀) over the triangle.
            let (e1, e2) = (xy[1] - xy[0], xy[2] - xy[0]);
            let (dz1, dz2) = (z[1] - z[0], z[2] - z[0]);
            let gx = (dz1 * e2.y - dz2 * e1.y) / area;
            let gy = (dz2 * e1.x - dz1 * e2.x) / area;
            let t = MapTriangle {
                xy,
                z,
                inv_w: [a.2, b.2, c.2],
                weights: [a.3, b.3, c.3],
                area,
                slope: (gx.abs().max(gy.abs()), gx.hypot(gy)),
                caster,
                corners,
                role,
                in_depth,
                boundary: [!whole; 3],
            };
            out.push(t);
        }
    }

    /// Files `t` in the bins its box (grown by a texel) meets.
    fn bin(&mut self, t: MapTriangle) {
        let res = self.res as f64;
        let lo = t.xy[0].min(t.xy[1]).min(t.xy[2]) - DVec2::splat(1.0);
        let hi = t.xy[0].max(t.xy[1]).max(t.xy[2]) + DVec2::splat(1.0);
        if hi.x < 0.0 || hi.y < 0.0 || lo.x > res || lo.y > res {
            return;
        }
        let bin = |v: f64| ((v.max(0.0) as usize) / BIN).min(self.bins_x - 1);
        let id = self.triangles.len() as u32;
        self.triangles.push(t);
        for by in bin(lo.y)..=bin(hi.y) {
            for bx in bin(lo.x)..=bin(hi.x) {
                self.bins[by * self.bins_x + bx].push(id);
            }
        }
    }

    /// What texel `(x, y)` holds; `None` outside the map.
    pub(crate) fn texel(&self, casters: &Casters, x: i64, y: i64) -> Option<Texel> {
        if x < 0 || y < 0 || x as usize >= self.res || y as usize >= self.res {
            return None;
        }
        let (x, y) = (x as usize, y as usize);
        let bin = (y / BIN) * self.bins_x + x / BIN;
        let texels = self.cache[bin].get_or_init(|| {
            let (x0, y0) = ((bin % self.bins_x) * BIN, (bin / self.bins_x) * BIN);
            (0..BIN * BIN)
                .map(|i| self.texel_at(casters, bin, x0 + i % BIN, y0 + i / BIN))
                .collect()
        });
        Some(texels[(y % BIN) * BIN + x % BIN])
    }

    /// [`Self::texel`], computed: the covers of the triangles in `bin`.
    fn texel_at(&self, casters: &Casters, bin: usize, x: usize, y: usize) -> Texel {
        let centre = DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
        let (mut opaque, mut front) = (DepthBounds::EMPTY, DepthBounds::EMPTY);
        // Translucent covers: (caster, depth, slope, transmittance, coverage).
        let mut translucent: Vec<(u32, f64, f64, DVec3, Coverage)> = Vec::new();
        for &id in &self.bins[bin] {
            let t = &self.triangles[id as usize];
            let Some((lambda, mut coverage)) = t.cover(centre) else {
                continue;
            };
            let z = lambda[0] * t.z[0] + lambda[1] * t.z[1] + lambda[2] * t.z[2];
            let caster = &casters.casters[t.caster as usize];
            // The caster triangle's weights at the centre, perspective-correct.
            let weights = || {
                let q: [f64; 3] = std::array::from_fn(|k| lambda[k] * t.inv_w[k]);
                let sum = q[0] + q[1] + q[2];
                let w = (t.weights[0] * q[0] + t.weights[1] * q[1] + t.weights[2] * q[2]) / sum;
                [w.x, w.y, w.z]
            };
            let corners = t.corners.map(|i| i as usize);
            match t.role {
                Role::Opaque | Role::Mask => {
                    if let Transmit::Mask(material_alpha, cutoff) = caster.transmit {
                        let alpha =
                            crate::shadow::alpha_at(caster, corners, weights(), material_alpha);
                        if (alpha - cutoff).abs() < crate::raster::MASK_AMBIGUITY {
                            coverage = Coverage::Open;
                        } else if alpha < cutoff {
                            continue;
                        }
                    }
                    opaque.take(z, t.slope, coverage);
                }
                Role::Translucent => {
                    if t.in_depth {
                        front.take(z, t.slope, coverage);
                    }
                    let through = crate::shadow::transmittance(caster, corners, weights());
                    translucent.push((t.caster, z, t.slope.1, through, coverage));
                }
            }
        }
        let opaque = opaque.finish();
        let (transmittance, transmittance_sure) = transmittance(&translucent, opaque, self);
        Texel {
            opaque,
            front: front.finish(),
            transmittance,
            transmittance_sure,
        }
    }
}

/// The transmittance pass at one texel: the product of the translucent covers
/// (`(caster, depth, slope, transmittance, coverage)`) in front of the opaque depth,
/// unbiased depths tested against the biased `opaque`; and whether rounding cannot
/// change it. Shared covers of one caster at one depth (the two sides of an inner
/// edge) count once, when they agree.
fn transmittance(
    covers: &[(u32, f64, f64, DVec3, Coverage)],
    opaque: Stored,
    raster: &MapRaster,
) -> (DVec3, bool) {
    let eps = raster.rounding(opaque.hi);
    let mut product = DVec3::ONE;
    let mut sure = true;
    let mut counted: Vec<usize> = Vec::new();
    for &(caster, z, slope, through, coverage) in covers {
        let in_front = if z > opaque.hi + eps {
            true
        } else if z < opaque.lo - eps {
            false
        } else {
            sure &= through == DVec3::ONE;
            continue;
        };
        if !in_front {
            continue;
        }
        match coverage {
            Coverage::Sure => product *= through,
            Coverage::Open => sure &= through == DVec3::ONE,
            Coverage::Shared => {
                let near = |&(c, w, s, _, k): &(u32, f64, f64, DVec3, Coverage)| {
                    c == caster
                        && k == Coverage::Shared
                        && (w - z).abs() <= 2.0 * COVERAGE_AMBIGUITY * (s + slope) + eps
                };
                let group: Vec<usize> = (0..covers.len()).filter(|&j| near(&covers[j])).collect();
                if counted.iter().any(|j| group.contains(j)) {
                    continue;
                }
                let agree = group
                    .iter()
                    .all(|&j| (covers[j].3 - through).abs().max_element() <= 1e-9);
                sure &= agree && group.len() > 1;
                product *= through;
                counted.extend(group);
            }
        }
    }
    (product, sure)
}

impl MapTriangle {
    /// The screen-space weights of `p` and how the triangle covers it; `None` when `p`
    /// lies outside an edge by more than [`COVERAGE_AMBIGUITY`] (texels).
    fn cover(&self, p: DVec2) -> Option<([f64; 3], Coverage)> {
        let mut lambda = [0.0; 3];
        let mut coverage = Coverage::Sure;
        let sign = self.area.signum();
        for (k, weight) in lambda.iter_mut().enumerate() {
            let (a, b) = (self.xy[(k + 1) % 3], self.xy[(k + 2) % 3]);
            let e = (b - a).perp_dot(p - a);
            *weight = e / self.area;
            // Inside has the area's sign.
            let inside = e * sign / (b - a).length().max(1e-300);
            if inside < -COVERAGE_AMBIGUITY {
                return None;
            }
            if inside <= COVERAGE_AMBIGUITY {
                coverage = if self.boundary[k] {
                    Coverage::Open
                } else if coverage == Coverage::Sure {
                    Coverage::Shared
                } else {
                    coverage
                };
            }
        }
        Some((lambda, coverage))
    }
}

/// Sets [`MapTriangle::boundary`] of one caster's whole (unclipped) triangles: an edge
/// is inner where another drawn triangle of the caster has the same two corners (by
/// position) and its third corner on the edge's other side in the map.
fn mark_boundaries(draw: &DrawF64, triangles: &mut [MapTriangle]) {
    use std::collections::HashMap;
    let key = |i: u32| draw.positions[i as usize].to_array().map(f64::to_bits);
    let edge = |t: &MapTriangle, k: usize| {
        let (a, b) = (key(t.corners[(k + 1) % 3]), key(t.corners[(k + 2) % 3]));
        if a <= b { (a, b) } else { (b, a) }
    };
    let mut edges: HashMap<_, Vec<(usize, usize)>> = HashMap::new();
    for (i, t) in triangles.iter().enumerate() {
        if t.boundary == [true; 3] {
            continue;
        }
        for k in 0..3 {
            edges.entry(edge(t, k)).or_default().push((i, k));
        }
    }
    // Which side of the line through `t`'s edge `k` a point lies on.
    let side = |t: &MapTriangle, k: usize, p: DVec2| {
        let (a, b) = (t.xy[(k + 1) % 3], t.xy[(k + 2) % 3]);
        (b - a).perp_dot(p - a).signum()
    };
    let mut boundary: Vec<[bool; 3]> = triangles.iter().map(|t| t.boundary).collect();
    for sharing in edges.values() {
        for &(i, k) in sharing {
            let t = &triangles[i];
            let own = side(t, k, t.xy[k]);
            let continued = sharing
                .iter()
                .any(|&(j, l)| j != i && side(t, k, triangles[j].xy[l]) == -own && own != 0.0);
            boundary[i][k] = !continued;
        }
    }
    for (t, b) in triangles.iter_mut().zip(boundary) {
        t.boundary = b;
    }
}

/// The polygon (corners with their weights on the caster's triangle) where
/// `distance(corner) ≥ 0`.
fn clip_plane(poly: Vec<(DVec4, DVec3)>, distance: impl Fn(DVec4) -> f64) -> Vec<(DVec4, DVec3)> {
    let mut out = Vec::with_capacity(poly.len() + 1);
    for (i, &(c, w)) in poly.iter().enumerate() {
        let (n, nw) = poly[(i + 1) % poly.len()];
        let (dc, dn) = (distance(c), distance(n));
        if dc >= 0.0 {
            out.push((c, w));
        }
        if (dc >= 0.0) != (dn >= 0.0) {
            let t = dc / (dc - dn);
            out.push((c + (n - c) * t, w + (nw - w) * t));
        }
    }
    out
}

/// An orthographic map looking down −Y over `[−half, half]²` (rows along +Z), depth 1
/// at y = 2 and 0 at y = −2: where the unit tests place their casters.
#[cfg(test)]
fn orthographic_down(res: f64, half: f64) -> ShadowMapView {
    let view_projection = glam::DMat4::from_cols(
        DVec4::new(1.0 / half, 0.0, 0.0, 0.0),
        DVec4::new(0.0, 0.0, 0.25, 0.0),
        DVec4::new(0.0, -1.0 / half, 0.0, 0.0),
        DVec4::new(0.0, 0.0, 0.5, 1.0),
    );
    ShadowMapView {
        view_projection,
        texel: 2.0 * half / res,
        perspective: false,
        origin: DVec3::ZERO,
        axis: DVec3::NEG_Y,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::draws::{DrawF64, MaterialF64};
    use crate::shadow_map::compare;

    fn quad(y: f64, half: f64, material: MaterialF64) -> DrawF64 {
        let positions = vec![
            DVec3::new(-half, y, -half),
            DVec3::new(-half, y, half),
            DVec3::new(half, y, half),
            DVec3::new(half, y, -half),
        ];
        DrawF64 {
            normals: vec![DVec3::Y; 4],
            indices: vec![0, 1, 2, 0, 2, 3],
            uvs: vec![DVec2::ZERO; 4],
            uvs1: vec![DVec2::ZERO; 4],
            tangents: Vec::new(),
            colors: vec![DVec3::ONE; 4],
            alphas: vec![1.0; 4],
            material,
            depth: 0.0,
            entity: 0,
            casts_shadows: true,
            receives_shadows: true,
            closed: false,
            positions,
        }
    }

    fn plain() -> MaterialF64 {
        MaterialF64::from(&lucent_scene::Material::default())
    }

    #[test]
    fn a_flat_occluder_stores_its_depth_at_the_texel_centres_it_covers() {
        // A 1 × 1 quad at height 1 in a 16-texel map 4 units wide (¼ unit per texel):
        // it covers texels 6..10 on both axes; depth 0.5 + y/4 = 0.75, no slope.
        let casters = Casters::new(&[quad(1.0, 0.5, plain())]);
        let map = MapRaster::new(&orthographic_down(16.0, 2.0), 16, &casters);
        let inside = map.texel(&casters, 7, 8).unwrap();
        assert!((inside.opaque.lo - 0.75).abs() < 1e-12 && (inside.opaque.hi - 0.75).abs() < 1e-12);
        let outside = map.texel(&casters, 5, 8).unwrap();
        assert_eq!(outside.opaque, Stored { lo: 0.0, hi: 0.0 });
        // The quad's edge x = −0.5 is texel 6's left border: centre 6.5 is inside by ½.
        assert!(map.texel(&casters, 6, 8).unwrap().opaque.lo > 0.7);
        assert!(map.texel(&casters, 16, 0).is_none());
        // The quad's diagonal is inner (each triangle continues the other), its sides
        // bound it.
        let inner: usize = map
            .triangles
            .iter()
            .map(|t| t.boundary.iter().filter(|b| !**b).count())
            .sum();
        assert_eq!((map.triangles.len(), inner), (2, 2));
        // A receiver on the floor (depth 0.5) under it is shadowed, beside it lit.
        assert_eq!(compare(inside.opaque, 0.5, 1e-6), (0.0, 0.0));
        assert_eq!(compare(outside.opaque, 0.5, 1e-6), (1.0, 1.0));
        // A receiver at the occluder's own depth is undecided.
        assert_eq!(compare(inside.opaque, 0.75, 1e-6), (0.0, 1.0));
    }

    #[test]
    fn a_texel_centre_on_a_casters_edge_is_undecided() {
        // Edges at x = ±0.375: texel 6's centre (x = −0.375) lies on the left one.
        let casters = Casters::new(&[quad(1.0, 0.375, plain())]);
        let map = MapRaster::new(&orthographic_down(16.0, 2.0), 16, &casters);
        let edge = map.texel(&casters, 6, 8).unwrap();
        assert_eq!(edge.opaque.lo, 0.0);
        assert!((edge.opaque.hi - 0.75).abs() < 1e-12);
        assert_eq!(compare(edge.opaque, 0.5, 1e-6), (0.0, 1.0));
    }

    #[test]
    fn a_blended_pane_halves_the_transmittance_in_front_of_the_opaque_depth() {
        let mut glass = plain();
        glass.blend = Some((0.5, lucent_scene::AlphaMode::Blend));
        let casters = Casters::new(&[quad(1.0, 0.5, glass), quad(-1.0, 1.0, plain())]);
        let map = MapRaster::new(&orthographic_down(16.0, 2.0), 16, &casters);
        let t = map.texel(&casters, 8, 8).unwrap();
        assert!((t.transmittance - DVec3::splat(0.5)).abs().max_element() < 1e-12);
        assert!(t.transmittance_sure);
        assert!((t.front.lo - 0.75).abs() < 1e-12);
        // The floor quad at y = −1 is the opaque depth: 0.25.
        assert!((t.opaque.lo - 0.25).abs() < 1e-12);
    }

    #[test]
    fn clipping_keeps_the_part_inside_the_depth_range() {
        let w = |k: usize| DVec3::from_array(std::array::from_fn(|i| f64::from(i == k)));
        let poly = vec![
            (DVec4::new(0.0, 0.0, -1.0, 1.0), w(0)),
            (DVec4::new(1.0, 0.0, 1.0, 1.0), w(1)),
            (DVec4::new(0.0, 1.0, 1.0, 1.0), w(2)),
        ];
        let out = clip_plane(poly, |c| c.z);
        assert_eq!(out.len(), 4);
        assert!(out.iter().all(|(c, _)| c.z >= 0.0));
        // The new corners' weights are on the clipped edges, halfway.
        assert!(
            out.iter()
                .any(|(_, w)| (*w - DVec3::new(0.5, 0.5, 0.0)).length() < 1e-12)
        );
    }
}

//! # lucent_reference — the CPU reference renderer
//!
//! The contract (`docs/SPEC.md`) in executable form: a plain, readable rasteriser in `f64` that draws a
//! bevy_ecs `World` of `lucent_scene` components exactly as the contract says, so that
//! every GPU image can be checked against it. It shares the scene model with the GPU
//! renderer and nothing else — no wgpu, no WGSL.
//!
//! - [`extract`] turns the world into an `f64` snapshot (camera, lights, draws).
//! - [`lighting`] evaluates the lighting equation of SPEC §2 with its guards.
//! - [`raster`] clips to the near and far planes, rasterises with pixel centres and the
//!   top-left rule, interpolates perspective-correctly and depth-tests with `Greater` (reversed-Z).
//!
//! Conventions shared with the GPU: counter-clockwise front faces, back faces culled,
//! flat shading at the first vertex with the geometric normal, Gouraud per vertex
//! (unclamped colour interpolated), Phong per pixel with a re-normalised normal, output
//! `round(255 · clamp(I, 0, 1))`. Rows of the image are split among threads (rayon);
//! the result does not depend on how many.
//!
//! Blended draws follow SPEC §4: after all opaque draws, back to front (or in entity
//! order for `TransparencyMode::Unsorted`), depth test without writes, and every blend
//! rounded to the 8-bit target as an `Rgba8Unorm` target does.
//!
//! SPEC §6: world matrices composed up the `ChildOf` chain (in `f64`, independently of
//! the GPU's `GlobalTransform`), emissive colour, texture alpha and `Mask`, sRGB
//! textures and output, samplers with mipmaps and the quad-derivative level of detail
//! ([`sampling`]), glTF's light falloff and cones.
//!
//! Not done here: windowing.

#![warn(missing_docs)]

pub mod composite;
pub mod deform;
mod draws;
mod encoding;
mod error;
pub mod extract;
mod frames;
pub mod lighting;
pub mod lights;
pub mod raster;
pub mod sampling;
pub mod shadow;
pub mod shadow_map;
pub mod surface;
mod ui;
mod view;
mod views;

use bevy_ecs::world::World;
use encoding::TargetEncoding;
use image::RgbaImage;

pub use error::ExtractError;
pub use sampling::LodRule;

/// What the reference produced for one frame.
#[derive(Clone, Debug)]
pub struct ReferenceImage {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// The 8-bit image, as the GPU's `Rgba8Unorm` target would hold it.
    pub rgba: RgbaImage,
    /// The unclamped `f64` colour of each pixel (row-major); the clear colour where
    /// nothing was drawn. For analytic comparisons.
    pub linear: Vec<[f64; 4]>,
    /// The draw written last at each pixel: 0 for background, else `draw index + 1`.
    pub entity: Vec<u32>,
    /// A signature of every draw that wrote the pixel since its last opaque write (0
    /// for background): equal signatures mean the same stack of layers.
    pub coverage: Vec<u64>,
    /// Pixels whose centre lies within [`raster::AMBIGUITY`] of a triangle edge, where
    /// a GPU's fixed-point rasteriser may decide coverage differently.
    pub ambiguous: Vec<bool>,
    /// Which triangle of that draw covers the pixel (meaningless for background).
    pub triangle: Vec<u32>,
    /// SPEC §9: each pixel's exact shadow state (of every shadowed light) and the
    /// radius in pixels of the band around shadow edges its fragments need.
    pub shadow: Vec<shadow::ShadowMark>,
}

impl ReferenceImage {
    /// Pixels on a coverage edge, SPEC §5's "silhouette edges", where a GPU's sub-pixel
    /// snapping may decide coverage differently from exact arithmetic: the centre is
    /// [ambiguous](Self::ambiguous) (within [`raster::AMBIGUITY`] of any triangle's
    /// edge — so a flat-shaded pixel is exempt only that close to a colour edge, like
    /// every other model), or an 8-connected neighbour is covered by another stack of
    /// draws (or the background).
    pub fn edge_mask(&self) -> Vec<bool> {
        let (w, h) = (self.width as i64, self.height as i64);
        let at = |x: i64, y: i64| (y * w + x) as usize;
        let mut mask = vec![false; self.entity.len()];
        for y in 0..h {
            for x in 0..w {
                let i = at(x, y);
                if self.ambiguous[i] {
                    mask[i] = true;
                    continue;
                }
                'neighbours: for dy in -1..=1 {
                    for dx in -1..=1 {
                        let (nx, ny) = (x + dx, y + dy);
                        if nx < 0 || ny < 0 || nx >= w || ny >= h {
                            continue;
                        }
                        let j = at(nx, ny);
                        if self.coverage[j] != self.coverage[i] {
                            mask[i] = true;
                            break 'neighbours;
                        }
                    }
                }
            }
        }
        mask
    }
}

impl ReferenceImage {
    /// SPEC §9's band: pixels within their fragments' band radius of a pixel whose
    /// exact shadow state differs, where a shadow map may put the edge elsewhere (for
    /// [`render_shadow_model`]: the pixels whose visibility the model cannot decide).
    pub fn shadow_band(&self) -> Vec<bool> {
        shadow::band(&self.shadow, self.width as usize, self.height as usize)
    }
}

/// Renders `world` at `width × height` on the CPU with the exact level-of-detail rule.
pub fn render(world: &World, width: u32, height: u32) -> Result<ReferenceImage, ExtractError> {
    render_with(world, width, height, LodRule::Log2)
}

/// [`render`] with textures choosing their level of detail by `lod` (use
/// [`LodRule::for_adapter`] to compare with a given GPU).
pub fn render_with(
    world: &World,
    width: u32,
    height: u32,
    lod: LodRule,
) -> Result<ReferenceImage, ExtractError> {
    draw(world, (width, height), lod, false, Sampling::Centre)
}

/// wgpu's 4× multisample positions (Vulkan's standard pattern), in pixels from each
/// pixel's top-left corner.
pub const MSAA4_SAMPLES: [(f64, f64); 4] = [
    (0.375, 0.125),
    (0.875, 0.375),
    (0.125, 0.625),
    (0.625, 0.875),
];

/// `world` as a 4× multisampled target holds it once resolved (`Camera::msaa = 4`):
/// coverage and depth are tested at each of [`MSAA4_SAMPLES`], each covered sample
/// takes the fragment's colour evaluated once at the pixel centre (as a GPU shades it,
/// extrapolated where the centre lies outside the triangle) and is blended in the 8-bit
/// target on its own, and the resolve averages the four stored samples in linear
/// values and stores the mean. A pixel is [ambiguous](ReferenceImage::ambiguous) when
/// any of its samples is; `linear` is the mean of the samples', the other per-pixel
/// fields the first sample's.
pub fn render_msaa4(
    world: &World,
    width: u32,
    height: u32,
    lod: LodRule,
) -> Result<ReferenceImage, ExtractError> {
    draw(world, (width, height), lod, false, Sampling::Msaa4)
}

/// How each view's pixels are sampled.
#[derive(Clone, Copy)]
enum Sampling {
    /// Pixel centres, shadows exact.
    Centre,
    /// [`MSAA4_SAMPLES`], resolved.
    Msaa4,
    /// Pixel centres, shadows by SPEC §9's shadow-map model.
    ShadowModel,
}

/// One view's image as `sampling` draws it (without the screen-space layer).
fn sampled(
    mut snapshot: extract::Snapshot,
    width: u32,
    height: u32,
    sampling: Sampling,
) -> ReferenceImage {
    match sampling {
        Sampling::Centre => raster::rasterise(&snapshot, width, height),
        Sampling::Msaa4 => msaa4(snapshot, width, height),
        Sampling::ShadowModel => {
            if snapshot.shadows.iter().any(Option::is_some) {
                let model = shadow_map::MapModel::new(&shadow_map::MapInputs {
                    lights: &snapshot.lights,
                    shadows: &snapshot.shadows,
                    layouts: &snapshot.shadow_maps,
                    casters: &snapshot.casters,
                    view: &snapshot.view,
                    height: height as f64,
                });
                snapshot.shadow_model = Some(std::sync::Arc::new(model));
            }
            raster::rasterise(&snapshot, width, height)
        }
    }
}

/// The four samples of [`MSAA4_SAMPLES`] drawn and resolved.
fn msaa4(mut snapshot: extract::Snapshot, width: u32, height: u32) -> ReferenceImage {
    let samples: Vec<ReferenceImage> = MSAA4_SAMPLES
        .iter()
        .map(|&sample| {
            snapshot.sample = sample;
            raster::rasterise(&snapshot, width, height)
        })
        .collect();
    // The resolve averages what the samples store, in linear values (an sRGB target is
    // decoded first), and stores the mean once.
    let output = snapshot.output;
    let mut out = samples[0].clone();
    for (i, px) in out.rgba.pixels_mut().enumerate() {
        let (x, y) = (i as u32 % width, i as u32 / width);
        for c in 0..4 {
            let sum: f64 = samples
                .iter()
                .map(|s| output.decode(s.rgba.get_pixel(x, y).0[c], c == 3))
                .sum();
            px.0[c] = output.encode(sum / 4.0, c == 3);
        }
    }
    for (i, linear) in out.linear.iter_mut().enumerate() {
        *linear =
            std::array::from_fn(|c| samples.iter().map(|s| s.linear[i][c]).sum::<f64>() / 4.0);
        out.ambiguous[i] = samples.iter().any(|s| s.ambiguous[i]);
    }
    out
}

/// The f64 snapshot of `world` for a `width × height` image (refusing an empty size).
fn snapshot(
    world: &World,
    width: u32,
    height: u32,
    lod: LodRule,
    exact: bool,
) -> Result<extract::Snapshot, ExtractError> {
    if width == 0 || height == 0 {
        return Err(ExtractError::BadSize { width, height });
    }
    let mut snapshot = extract::extract(world, width as f64 / height as f64)?;
    snapshot.lod = lod;
    snapshot.exact = exact;
    Ok(snapshot)
}

/// The frame: its one camera's image, or its views composed (SPEC §11), then the
/// screen-space layer over it (SPEC §10, on the resolved image).
fn draw(
    world: &World,
    (width, height): (u32, u32),
    lod: LodRule,
    exact: bool,
    sampling: Sampling,
) -> Result<ReferenceImage, ExtractError> {
    let (mut image, output) = match lucent_scene::frame_views(world, (width, height)) {
        Some(views) => views::compose(
            world,
            &views,
            (width, height),
            |mut s| {
                s.lod = lod;
                s.exact = exact;
                s
            },
            |s, w, h| sampled(s, w, h, sampling),
        )?,
        None => {
            let snapshot = snapshot(world, width, height, lod, exact)?;
            let output = snapshot.output;
            (sampled(snapshot, width, height, sampling), output)
        }
    };
    ui::composite(world, &mut image, output)?;
    Ok(image)
}

/// SPEC §9's shadow-map model: like [`render_with`], but each shadowed light's `V` is
/// what its shadow maps under the light's `ShadowSettings` give ([`shadow_map`]: the
/// maps rasterised at texel centres in `f64`, looked up as the GPU's shader does)
/// instead of the exact ray cast. A GPU image is held to SPEC §5 against it everywhere
/// but where the model cannot decide a fragment's visibility: those pixels alone make
/// its [`ReferenceImage::shadow_band`].
pub fn render_shadow_model(
    world: &World,
    width: u32,
    height: u32,
    lod: LodRule,
) -> Result<ReferenceImage, ExtractError> {
    draw(world, (width, height), lod, false, Sampling::ShadowModel)
}

/// The exact answer for transparency: like [`render_with`], but every blended fragment
/// of a pixel is collected, sorted by depth and composited back to front in `f64`
/// (each with its alpha mode's equation), then quantised once — independent of draw
/// order, so it is what sorting approximates.
pub fn render_exact(
    world: &World,
    width: u32,
    height: u32,
    lod: LodRule,
) -> Result<ReferenceImage, ExtractError> {
    draw(world, (width, height), lod, true, Sampling::Centre)
}

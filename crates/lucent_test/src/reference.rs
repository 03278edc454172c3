//! Held to the contract: the accuracy harness renders a scene on a GPU backend and on the CPU reference and
//! holds the GPU image to SPEC §5 — at least 99.9 % of pixels with every channel within
//! 2/255, and none further than 8/255 away except on the reference's coverage edges.
//! On failure it writes `actual.png`, `expected.png` and `difference.png` under
//! `target/test-output/<case>/` and names them in the panic message.

use crate::diff::{ImageDiff, compare, pixel_differences};
use crate::{backends, gpu};
use bevy_ecs::world::World;
use lucent::render::Renderer;

/// [`check_against_reference`] for `scene` with every material overridden to each
/// shading model in turn.
pub fn check_all_shadings(
    case: &str,
    scene: &lucent::scene::SceneFile,
    width: u32,
    height: u32,
) -> Vec<Report> {
    let mut reports = Vec::new();
    for shading in lucent::scene::Shading::ALL {
        let case = format!("{case}-{}", shading.name());
        let make = shaded(scene, shading);
        reports.extend(check_against_reference(&case, make, width, height));
    }
    reports
}

/// Makes worlds of `scene` with every material overridden to `shading`.
pub fn shaded(
    scene: &lucent::scene::SceneFile,
    shading: lucent::scene::Shading,
) -> impl Fn() -> World {
    let mut scene = scene.clone();
    scene.override_shading(shading);
    move || {
        let mut world = World::new();
        scene.spawn(&mut world);
        world
    }
}

/// SPEC §5: a pixel is "within" when every channel is within this many 1/255 steps.
pub const WITHIN: u8 = 2;
/// SPEC §5: the share of pixels that must be within [`WITHIN`].
pub const MIN_SHARE_WITHIN: f64 = 0.999;
/// SPEC §5: no pixel off the edge mask may be further than this many 1/255 steps.
pub const MAX_OFF_EDGE: u8 = 8;
/// The most of the covered pixels the edge mask may exempt: past it a comparison holds
/// too little (a scene of sub-pixel objects is nearly all "edge"), and the case must be
/// drawn larger.
pub const MAX_EDGE_SHARE: f64 = 0.30;

/// The measured agreement of one GPU image with the reference.
#[derive(Debug)]
pub struct Report {
    /// The case and the adapter it ran on.
    pub case: String,
    /// The metrics over the whole image.
    pub diff: ImageDiff,
    /// Share of the pixels the reference covers (not background) whose every channel is
    /// within 2/255: the share above, without the easy background pixels.
    pub covered_within_2: f64,
    /// Pixels the reference covers.
    pub covered: usize,
    /// Share of the covered pixels off the edge mask whose every channel is within
    /// 2/255 (held to SPEC §5's 99.9 %, so the background cannot carry the share).
    pub covered_off_edge_within_2: f64,
    /// Share of the covered pixels that the edge mask exempts.
    pub edge_share: f64,
    /// Pixels more than 8/255 away that are not on a coverage edge.
    pub off_edge_outliers: usize,
    /// Pixels more than 8/255 away on coverage edges (allowed).
    pub edge_outliers: usize,
    /// Up to five off-edge outliers: `(x, y, expected RGBA, actual RGBA)`.
    pub worst: Vec<(u32, u32, [u8; 4], [u8; 4])>,
    /// Share of the pixels in SPEC §9's band around exact shadow edges, which every
    /// other criterion leaves out.
    pub shadow_band: f64,
    /// Share of all pixels outside the band within 2/255 (SPEC §5's share).
    pub within_2_off_band: f64,
}

impl std::fmt::Display for Report {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}: {}; shadow band {:.1}% (off it within 2/255 {:.3}%); covered pixels within 2/255 {:.3}% of {} ({:.3}% off edges; {:.1}% are edges); >8/255 off edges: {}, on edges: {}",
            self.case,
            self.diff,
            self.shadow_band * 100.0,
            self.within_2_off_band * 100.0,
            self.covered_within_2 * 100.0,
            self.covered,
            self.covered_off_edge_within_2 * 100.0,
            self.edge_share * 100.0,
            self.off_edge_outliers,
            self.edge_outliers
        )?;
        for (x, y, e, a) in &self.worst {
            write!(
                f,
                "\n  off-edge pixel ({x}, {y}): expected {e:?}, got {a:?}"
            )?;
        }
        Ok(())
    }
}

/// Renders `make_world()` on every required backend and on the reference at
/// `width × height`, checks each GPU image against SPEC §5 and returns the reports.
pub fn check_against_reference(
    case: &str,
    make_world: impl Fn() -> World,
    width: u32,
    height: u32,
) -> Vec<Report> {
    check_against_reference_with(case, make_world, width, height, MAX_EDGE_SHARE)
}

/// [`check_against_reference`] for a scene whose edge mask must exempt more than
/// [`MAX_EDGE_SHARE`] of the covered pixels at any practical size (sub-pixel triangles,
/// a deep stack of blended layers, a sliver); the caller says why in a comment.
pub fn check_against_reference_with(
    case: &str,
    make_world: impl Fn() -> World,
    width: u32,
    height: u32,
    max_edge_share: f64,
) -> Vec<Report> {
    check_against(
        case,
        make_world,
        width,
        height,
        max_edge_share,
        lucent::reference::render_with,
    )
}

/// [`check_against_reference`] against SPEC §9's shadow-map model
/// (`lucent::reference::render_shadow_model`): the visibility the scene's shadow
/// settings should give, so SPEC §5 holds with no band (the model's undecided
/// fragments join the edge mask).
pub fn check_against_shadow_model(
    case: &str,
    make_world: impl Fn() -> World,
    width: u32,
    height: u32,
) -> Vec<Report> {
    let render = lucent::reference::render_shadow_model;
    check_against(case, make_world, width, height, MAX_EDGE_SHARE, render)
}

type ReferenceRender =
    fn(
        &World,
        u32,
        u32,
        lucent::reference::LodRule,
    ) -> Result<lucent::reference::ReferenceImage, lucent::reference::ExtractError>;

fn check_against(
    case: &str,
    make_world: impl Fn() -> World,
    width: u32,
    height: u32,
    max_edge_share: f64,
    render: ReferenceRender,
) -> Vec<Report> {
    let reference_world = make_world();
    let mut references = std::collections::HashMap::new();
    let mut reports = Vec::new();
    for backend in backends() {
        let gpu = gpu(backend);
        let label = format!("{case}-{}", backend.name());
        // The level-of-detail rule of this adapter (only textures can tell).
        let rule = lucent::reference::LodRule::for_adapter(&gpu.adapter.name);
        let (expected, edges) = references.entry(rule).or_insert_with(|| {
            let image = render(&reference_world, width, height, rule)
                .unwrap_or_else(|e| panic!("{case}: reference render failed: {e}"));
            let edges = image.edge_mask();
            (image, edges)
        });
        let (expected, edges): (&lucent::reference::ReferenceImage, &[bool]) = (expected, edges);
        let mut world = make_world();
        let actual = crate::strict(gpu.clone())
            .render(&mut world, width, height)
            .unwrap_or_else(|e| panic!("{label}: render on {} failed: {e}", gpu.adapter));
        // No NaN or infinity in anything the renderer computed on the CPU.
        let non_finite = Renderer::non_finite_cpu_values(&world);
        assert_eq!(non_finite, 0, "{label}: non-finite CPU values");
        let adapter = &gpu.adapter.name;
        let report = check_image_with(&label, adapter, expected, edges, &actual, max_edge_share);
        reports.push(report);
    }
    reports
}

/// Holds `actual` to SPEC §5 against the reference image `expected` (its coverage-edge
/// mask `edges` exempt): panics with a report and writes `actual/expected/difference.png`
/// under `target/test-output/<label>/` when it fails.
pub fn check_image(
    label: &str,
    adapter: &str,
    expected: &lucent::reference::ReferenceImage,
    edges: &[bool],
    actual: &image::RgbaImage,
) -> Report {
    check_image_with(label, adapter, expected, edges, actual, MAX_EDGE_SHARE)
}

/// [`check_image`] with the edge mask allowed to exempt up to `max_edge_share` of the
/// covered pixels (see [`check_against_reference_with`]).
pub fn check_image_with(
    label: &str,
    adapter: &str,
    expected: &lucent::reference::ReferenceImage,
    edges: &[bool],
    actual: &image::RgbaImage,
    max_edge_share: f64,
) -> Report {
    let width = expected.rgba.width();
    assert_eq!(
        edges.len(),
        expected.entity.len(),
        "{label}: the edge mask has one entry per pixel"
    );
    let diff = compare(&expected.rgba, actual).unwrap_or_else(|e| panic!("{label}: {e}"));
    let per_pixel = pixel_differences(&expected.rgba, actual);
    // SPEC §9: shadow maps may move a shadow's edge within the band; SPEC §5 holds
    // everywhere else.
    let band = expected.shadow_band();
    let off_band = band.iter().filter(|b| !**b).count();
    let within_off_band = per_pixel
        .iter()
        .zip(&band)
        .filter(|(d, b)| !**b && **d <= WITHIN)
        .count();
    let within_2_off_band = within_off_band as f64 / off_band.max(1) as f64;
    let shadow_band = 1.0 - off_band as f64 / band.len().max(1) as f64;
    let (mut off_edge, mut on_edge) = (0, 0);
    let (mut covered, mut covered_within) = (0usize, 0usize);
    let (mut covered_edge, mut off_edge_within) = (0usize, 0usize);
    for (((d, &draw), &edge), &in_band) in
        per_pixel.iter().zip(&expected.entity).zip(edges).zip(&band)
    {
        if draw != 0 && !in_band {
            covered += 1;
            covered_within += (*d <= WITHIN) as usize;
            covered_edge += edge as usize;
            off_edge_within += (!edge && *d <= WITHIN) as usize;
        }
    }
    let covered_within_2 = covered_within as f64 / covered.max(1) as f64;
    let off_edge_covered = covered - covered_edge;
    let covered_off_edge_within_2 = if off_edge_covered == 0 {
        1.0
    } else {
        off_edge_within as f64 / off_edge_covered as f64
    };
    let edge_share = covered_edge as f64 / covered.max(1) as f64;
    let mut worst = Vec::new();
    for (i, (d, &edge)) in per_pixel.iter().zip(edges).enumerate() {
        if *d > MAX_OFF_EDGE && !band[i] {
            if edge {
                on_edge += 1;
            } else {
                off_edge += 1;
                if worst.len() < 5 {
                    let (x, y) = (i as u32 % width, i as u32 / width);
                    worst.push((
                        x,
                        y,
                        expected.rgba.get_pixel(x, y).0,
                        actual.get_pixel(x, y).0,
                    ));
                }
            }
        }
    }
    let report = Report {
        case: format!("{label} on {adapter}"),
        diff,
        covered_within_2,
        covered,
        covered_off_edge_within_2,
        edge_share,
        off_edge_outliers: off_edge,
        edge_outliers: on_edge,
        worst,
        shadow_band,
        within_2_off_band,
    };
    eprintln!("{report}");
    // SPEC §5's share over all pixels, the same share over the covered pixels off the
    // edge mask (so a small object on a large background cannot pass on the background),
    // no off-edge outlier, and an edge mask that leaves most of the object to check.
    let broken: Vec<&str> = [
        (within_2_off_band < MIN_SHARE_WITHIN, "share-within-2"),
        (
            covered_off_edge_within_2 < MIN_SHARE_WITHIN,
            "covered-off-edge-share",
        ),
        (off_edge > 0, "off-edge-outliers"),
        (edge_share > max_edge_share, "edge-share"),
    ]
    .into_iter()
    .filter_map(|(failed, name)| failed.then_some(name))
    .collect();
    if !broken.is_empty() {
        let written = crate::golden::write_failure(label, &expected.rgba, actual)
            .unwrap_or_else(|e| format!("(the images could not be written: {e})"));
        panic!(
            "{report}\nbroken: {broken:?}\nSPEC §5 needs ≥ {:.1}% within {WITHIN}/255 (of all pixels and of the covered ones off edges) and no pixel > {MAX_OFF_EDGE}/255 off edges; the edge mask may exempt at most {:.0}% of the covered pixels.\nwrote {written}",
            MIN_SHARE_WITHIN * 100.0,
            max_edge_share * 100.0,
        );
    }
    report
}

/// [`check_image`] against an exact per-fragment answer (`render_exact`), its coverage
/// edges exempt.
pub fn check_exact(
    label: &str,
    adapter: &str,
    exact: &lucent::reference::ReferenceImage,
    actual: &image::RgbaImage,
) -> Report {
    check_image(label, adapter, exact, &exact.edge_mask(), actual)
}

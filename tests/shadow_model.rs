//! SPEC §9's shadow-map model (`lucent_reference::render_shadow_model`): GPU images
//! held to SPEC §5 against what their own shadow settings should give — every pixel,
//! with no band; only the fragments the model cannot decide (and coverage edges) are
//! exempt, and they must be fewer than the band the exact answer needs. Every filter,
//! a range of resolutions and cascade counts, the manual bias, translucent and masked
//! casters, grazing light (GPU, both backends).

use crate::shadow_casters::{masked_board, pane_over_floor};
use crate::shadows::{H, THREE_LIGHTS, W, ball_over_floor, grazing};
use crate::support::accuracy::{Report, check_against_shadow_model, shaded};
use crate::support::{backends, gpu, strict, world};
use bevy_ecs::world::World;
use lucent_reference::LodRule;
use lucent_scene::SceneFile;

/// The share of all pixels each reference exempts for `world`: the model's edge mask
/// (coverage edges and undecided lookups), and the exact answer's edge mask with its
/// band.
fn exempt_shares(world: &World) -> (f64, f64) {
    let model = lucent_reference::render_shadow_model(world, W, H, LodRule::Log2).unwrap();
    let exact = lucent_reference::render(world, W, H).unwrap();
    let share = |mask: &[bool]| mask.iter().filter(|m| **m).count() as f64 / mask.len() as f64;
    let model_mask: Vec<bool> = model
        .edge_mask()
        .iter()
        .zip(model.shadow_band())
        .map(|(edge, band)| *edge || band)
        .collect();
    let exact_mask: Vec<bool> = exact
        .edge_mask()
        .iter()
        .zip(exact.shadow_band())
        .map(|(edge, band)| *edge || band)
        .collect();
    (share(&model_mask), share(&exact_mask))
}

/// The most of the image the model's edges and undecided pixels may exempt.
const MAX_EXEMPT: f64 = 0.10;

/// The ball scene under a slanted sun whose shadows have `setting` (RON).
fn sun_over_ball(setting: &str) -> String {
    ball_over_floor(&format!(
        "Directional(direction: (0.5, -1.0, -0.3), intensity: (0.8, 0.8, 0.8), shadows: Some(({setting})))"
    ))
}

/// Pixels of `actual` more than 8/255 from `expected` where neither of its masks
/// (coverage edges, band) exempts them.
fn outliers(expected: &lucent_reference::ReferenceImage, actual: &image::RgbaImage) -> usize {
    let diff = lucent_cli::diff::pixel_differences(&expected.rgba, actual);
    let (edges, band) = (expected.edge_mask(), expected.shadow_band());
    (0..diff.len())
        .filter(|&i| diff[i] > 8 && !edges[i] && !band[i])
        .count()
}

/// Checks `make` against the model on every backend, and that the model exempts less
/// than the exact answer's band does (else this check would hold less than the other).
fn check(case: &str, make: impl Fn() -> World) -> Vec<Report> {
    let reports = check_against_shadow_model(case, &make, W, H);
    let (model, exact) = exempt_shares(&make());
    eprintln!(
        "{case}: the model exempts {:.2}% of the pixels, the exact answer {:.2}%",
        model * 100.0,
        exact * 100.0
    );
    // Far fewer than the exact answer (whose band covers up to 80 % at grazing light),
    // and few in any case.
    assert!(
        model < exact && model <= MAX_EXEMPT,
        "{case}: the model exempts {:.2}% of the pixels (at most {:.0}%), the exact answer's edges and band {:.2}%",
        model * 100.0,
        MAX_EXEMPT * 100.0,
        exact * 100.0
    );
    reports
}

#[test]
fn every_shading_model_with_shadows_matches_the_shadow_map_model_off_its_undecided_pixels() {
    let scene = SceneFile::parse(THREE_LIGHTS, "three lights").unwrap();
    for shading in lucent_scene::Shading::ALL {
        let case = format!("shadow-model-three-lights-{}", shading.name());
        check(&case, shaded(&scene, shading));
    }
}

#[test]
fn every_filter_resolution_and_cascade_count_matches_the_shadow_map_model() {
    // The ball over the floor under a slanted sun, a point light and a spot, each
    // setting on every light: the coarse maps' blocky edges must be where the model
    // puts them.
    let settings = [
        "resolution: 64, filter: Hard, cascades: 1",
        "resolution: 256, filter: Pcf(3), cascades: 1",
        "resolution: 512, filter: Pcf(5), cascades: 3",
        "resolution: 2048, filter: Pcf(7), cascades: 4",
        "resolution: 128, filter: Pcf(3), cascades: 2, bias: Manual(depth: 1.0, normal: 1.5)",
    ];
    for (i, setting) in settings.iter().enumerate() {
        let lights = format!(
            "Directional(direction: (0.5, -1.0, -0.3), intensity: (0.5, 0.5, 0.5), shadows: Some(({setting}))),
             Point(position: (-1.0, 3.0, 1.0), intensity: (0.4, 0.4, 0.4), shadows: Some(({setting}))),
             Spot(position: (1.5, 3.5, 1.5), direction: (-0.4, -1.0, -0.4), cutoff_degrees: 35.0,
                  intensity: (0.4, 0.4, 0.4), shadows: Some(({setting})))"
        );
        let ron = ball_over_floor(&lights);
        check(&format!("shadow-model-settings-{i}"), || world(&ron));
    }
}

#[test]
fn translucent_and_masked_casters_match_the_shadow_map_model() {
    check("shadow-model-mask", masked_board);
    for material in [
        "(diffuse: (0.2, 0.4, 0.9), alpha: 0.5, alpha_mode: Blend, two_sided: true)",
        "(diffuse: (1.0, 0.0, 0.0), alpha_mode: Multiply, two_sided: true)",
    ] {
        let ron = pane_over_floor(material);
        check("shadow-model-pane", || world(&ron));
    }
    // A closed glass ball: its translucent depth holds the faces turned from the light
    // (as the GPU draws them), its transmittance both.
    let ball = ball_over_floor(
        "Directional(direction: (0.3, -1.0, -0.2), intensity: (0.8, 0.8, 0.8), shadows: Some(()))",
    )
    .replace(
        "material: (ambient: (1.0, 0.5, 0.5), diffuse: (1.0, 0.5, 0.5), specular: (0.0, 0.0, 0.0))",
        "material: (ambient: (0.3, 0.6, 1.0), diffuse: (0.3, 0.6, 1.0), alpha: 0.4, alpha_mode: Blend, two_sided: true)",
    );
    assert!(ball.contains("alpha_mode: Blend"));
    check("shadow-model-glass-ball", || world(&ball));
    let glass = || {
        lucent_cli::shadows::ShadowScene::Glass
            .world(lucent_scene::ShadowSettings::default())
            .unwrap()
    };
    check("shadow-model-glass", glass);
}

#[test]
fn grazing_light_matches_the_shadow_map_model() {
    for elevation in [2.0, 30.0, 88.0] {
        check(&format!("shadow-model-grazing-{elevation}"), || {
            grazing(elevation)
        });
    }
}

#[test]
fn the_model_tells_a_coarse_map_from_a_fine_one() {
    // A 64-texel hard map draws the ball's shadow in blocks: held against the model of
    // a 2048-texel map (or the model of its own map against a 2048-texel GPU image),
    // pixels off every mask must differ; against its own, none may.
    let (coarse, fine) = (
        sun_over_ball("resolution: 64, filter: Hard, cascades: 1"),
        sun_over_ball("resolution: 2048, filter: Hard, cascades: 1"),
    );
    let model = |ron: &str| {
        lucent_reference::render_shadow_model(&world(ron), W, H, LodRule::Log2).unwrap()
    };
    let (coarse_model, fine_model) = (model(&coarse), model(&fine));
    for backend in backends() {
        let render = |ron: &str| strict(gpu(backend)).render(&mut world(ron), W, H).unwrap();
        let (coarse_image, fine_image) = (render(&coarse), render(&fine));
        let name = backend.name();
        assert_eq!(outliers(&coarse_model, &coarse_image), 0, "{name}: coarse");
        assert_eq!(outliers(&fine_model, &fine_image), 0, "{name}: fine");
        for (what, n) in [
            (
                "coarse image, fine model",
                outliers(&fine_model, &coarse_image),
            ),
            (
                "fine image, coarse model",
                outliers(&coarse_model, &fine_image),
            ),
        ] {
            assert!(n > 20, "{name}: {what}: only {n} pixels differ");
        }
    }
}

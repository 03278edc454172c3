//! The examples are tests too: each runs headless for a few frames on every required
//! backend and its last frame is compared with the reference renderer (SPEC §5); the
//! game's logic is driven by scripted input; the window opens under Xvfb where one is
//! installed (`.ci/run` installs it).

use crate::support::accuracy::check_image;
use crate::support::backends;
use lucent::app::{App, Input, Key};

#[path = "../crates/lucent/examples/shared/flat_shaded_cube.rs"]
mod flat_shaded_cube;
#[path = "../crates/lucent/examples/shared/game.rs"]
mod game;
#[path = "../crates/lucent/examples/shared/gouraud_vs_phong.rs"]
mod gouraud_vs_phong;
#[path = "../crates/lucent/examples/shared/lights.rs"]
mod lights;
#[path = "../crates/lucent/examples/shared/split_screen.rs"]
mod split_screen;
#[path = "../crates/lucent/examples/shared/transparency.rs"]
mod transparency;

/// Runs `build`'s app headless for `frames` frames on every backend and holds the
/// last frame to SPEC §5 against the reference renderer's image of the final world.
fn check_example(name: &str, build: impl Fn(&mut App), frames: u32, size: (u32, u32)) {
    for backend in backends() {
        let mut app = App::new();
        app.set_size(size.0, size.1).unwrap();
        app.set_backend(backend);
        build(&mut app);
        let image = app
            .run_headless(frames)
            .unwrap_or_else(|e| panic!("{name} on {}: {e}", backend.name()));
        let expected = lucent_reference::render(app.world(), size.0, size.1)
            .unwrap_or_else(|e| panic!("{name}: reference: {e}"));
        let label = format!("example-{name}-{}", backend.name());
        check_image(
            &label,
            backend.name(),
            &expected,
            &expected.edge_mask(),
            &image,
        );
    }
}

#[test]
fn every_example_renders_its_last_headless_frame_as_the_reference_does() {
    check_example("flat_shaded_cube", flat_shaded_cube::build, 30, (160, 120));
    check_example("gouraud_vs_phong", gouraud_vs_phong::build, 45, (192, 96));
    check_example("transparency", transparency::build, 5, (160, 120));
    check_example("lights", |app| lights::build(app).unwrap(), 3, (200, 125));
    check_example("game", game::build, 40, (160, 120));
    check_example("split_screen", split_screen::build, 20, (192, 96));
}

#[test]
fn the_split_screen_race_scores_an_orb_per_player_who_drives_through_one() {
    // Red is placed half a unit behind an orb (within reach: 0.7) and drives forward:
    // the orb is collected, red scores 1, blue 0, and red's label shows it.
    let mut app = App::new();
    split_screen::build(&mut app);
    app.update(0.0);
    let world = app.world_mut();
    let orb = world
        .query_filtered::<&lucent::scene::Transform, bevy_ecs::prelude::With<split_screen::Orb>>()
        .iter(world)
        .next()
        .unwrap()
        .translation;
    let mut karts = world.query::<(&split_screen::Player, &mut lucent::scene::Transform)>();
    for (player, mut transform) in karts.iter_mut(world) {
        if player.index == 0 {
            // Half a reach short of the orb along −z, heading 0 (looking along −z).
            transform.translation = orb + lucent::scene::glam::Vec3::Z * 0.5;
        }
    }
    app.world_mut().resource_mut::<Input>().press(Key::W);
    for _ in 0..6 {
        app.update(1.0 / 60.0);
        app.end_frame();
    }
    let world = app.world_mut();
    let scores: Vec<(usize, u32)> = world
        .query::<&split_screen::Player>()
        .iter(world)
        .map(|p| (p.index, p.score))
        .collect();
    assert!(
        scores.contains(&(0, 1)) && scores.contains(&(1, 0)),
        "{scores:?}"
    );
    let shown: Vec<String> = world
        .query::<&lucent::scene::Text>()
        .iter(world)
        .map(|t| t.text.clone())
        .collect();
    assert!(shown.contains(&"1".to_owned()), "{shown:?}");
}

#[test]
fn the_examples_animate_their_scenes() {
    // The cube has turned and the light has moved after a second of app time: the
    // last frames differ from the first (so the comparisons above see animated
    // worlds, not the first frame).
    for build in [
        flat_shaded_cube::build as fn(&mut App),
        gouraud_vs_phong::build,
    ] {
        let mut first = App::new();
        build(&mut first);
        first.update(0.0);
        let a = lucent_reference::render(first.world(), 64, 48).unwrap();
        let mut later = App::new();
        build(&mut later);
        for _ in 0..60 {
            later.update(1.0 / 60.0);
            later.end_frame();
        }
        let b = lucent_reference::render(later.world(), 64, 48).unwrap();
        let diff = lucent_cli::diff::compare(&a.rgba, &b.rgba).unwrap();
        assert!(diff.within_2 < 0.99, "{diff}");
    }
    // T switches the transparency example to the unsorted order for one press.
    let mut app = App::new();
    transparency::build(&mut app);
    app.world_mut().resource_mut::<Input>().press(Key::T);
    app.update(1.0 / 60.0);
    app.end_frame();
    let mode = |app: &mut App| {
        let w = app.world_mut();
        w.query::<&lucent::scene::Camera>()
            .single(w)
            .unwrap()
            .transparency
    };
    assert_eq!(mode(&mut app), lucent::scene::TransparencyMode::Unsorted);
    app.update(1.0 / 60.0); // still held: not a new press
    app.end_frame();
    assert_eq!(mode(&mut app), lucent::scene::TransparencyMode::Unsorted);
}

/// Plays the game headlessly (no GPU): `pilot` chooses the keys held each fixed step.
fn play(pilot: impl Fn(&game::Game) -> Option<Key>, steps: u32) -> game::Game {
    let mut app = App::new();
    game::build(&mut app);
    let mut held: Option<Key> = None;
    for _ in 0..steps {
        let want = pilot(app.world().resource::<game::Game>());
        let mut input = app.world_mut().resource_mut::<Input>();
        if want != held {
            if let Some(k) = held {
                input.release(k);
            }
            if let Some(k) = want {
                input.press(k);
            }
            held = want;
        }
        // One frame of exactly one fixed step.
        app.update(app.world().resource::<lucent::app::Time>().fixed_step());
        app.end_frame();
    }
    app.world().resource::<game::Game>().clone()
}

#[test]
fn the_game_is_won_by_steering_through_every_gap_and_costs_a_life_per_pane_flying_straight() {
    use game::{GATES, SPACING, SPEED, State};
    // Long enough to reach the last gate: distance = SPEED · steps / 60.
    let steps = ((SPACING * (GATES as f32 + 1.0) / SPEED) * 60.0) as u32;
    // A pilot that steers towards the next gap.
    let pilot = |g: &game::Game| {
        let k = g.next_gate()?;
        let error = g.gaps[k] - g.x;
        if error > 0.05 {
            Some(Key::Right)
        } else if error < -0.05 {
            Some(Key::Left)
        } else {
            None
        }
    };
    let won = play(pilot, steps);
    assert_eq!(won.state, State::Won, "{won:?}");
    assert_eq!(won.score as usize, GATES);
    assert_eq!(won.lives, game::LIVES, "the pilot touches no pane");
    // Deterministic: the same input gives the same state, to the bit.
    assert_eq!(play(pilot, steps), won);
    // Flying straight: through every gap whose span holds x = 0, a life lost at each
    // other (worked out from the course itself); with three misses or more, lost at the
    // third, else to the end with a life for each miss spared.
    let course = game::Game::new();
    let misses: Vec<usize> = course
        .gaps
        .iter()
        .enumerate()
        .filter(|(_, gap)| gap.abs() + game::SHIP > game::GAP)
        .map(|(k, _)| k)
        .collect();
    assert!(
        !misses.is_empty(),
        "the course has a gate off the centre line"
    );
    let straight = play(|_| None, steps);
    assert_eq!(straight.x, 0.0);
    match misses.get(game::LIVES as usize - 1) {
        Some(&last) => {
            assert_eq!(straight.state, State::Lost, "{straight:?}");
            assert_eq!(straight.lives, 0);
            assert_eq!(straight.score as usize, last + 1 - game::LIVES as usize);
            // It stops where it hit: at that gate's distance (within one step).
            let at = SPACING * (last + 1) as f32;
            assert!(
                (straight.distance - at).abs() <= SPEED / 60.0 + 1e-4,
                "{}",
                straight.distance
            );
        }
        None => {
            assert_eq!(straight.state, State::Won, "{straight:?}");
            assert_eq!(straight.lives, game::LIVES - misses.len() as u32);
            assert_eq!(straight.score as usize, GATES - misses.len());
        }
    }
    // The scoreboard says both.
    assert_eq!(
        game::scoreboard(&straight),
        format!(
            "gates {} / {GATES}  lives {}{}",
            straight.score,
            straight.lives,
            if straight.state == State::Lost {
                " - crashed, R to restart"
            } else {
                " - made it to the end!"
            }
        )
    );
}

#[test]
fn a_window_opens_draws_resizes_and_closes_under_xvfb() {
    // The test runs itself again inside Xvfb (xvfb-run), as a child process of this
    // test binary, once per backend and output encoding (linear and sRGB cameras get
    // different surface formats); the child, seeing LUCENT_TEST_WINDOW_OUTPUT, opens the
    // window. A missing xvfb-run fails, never skips.
    match std::env::var("LUCENT_TEST_WINDOW_OUTPUT") {
        Ok(output) => windowed_run(&output),
        Err(_) => {
            let exe = std::env::current_exe().expect("the test binary");
            for backend in backends() {
                for output in ["linear", "srgb"] {
                    let out = std::process::Command::new("xvfb-run")
                        .args(["-a", "-s", "-screen 0 1024x768x24"])
                        .arg(&exe)
                        .args([
                            "examples::a_window_opens_draws_resizes_and_closes_under_xvfb",
                            "--exact",
                            "--test-threads=1",
                        ])
                        .env("LUCENT_TEST_BACKENDS", backend.name())
                        .env("LUCENT_TEST_WINDOW_OUTPUT", output)
                        .output()
                        .unwrap_or_else(|e| {
                            panic!("xvfb-run: {e} (install xvfb and xauth; .ci/run does)")
                        });
                    let stdout = String::from_utf8_lossy(&out.stdout);
                    let stderr = String::from_utf8_lossy(&out.stderr);
                    assert!(
                        out.status.success() && stdout.contains("1 passed"),
                        "{} {output}: the windowed run failed ({:?}):\n{stdout}\n{stderr}",
                        backend.name(),
                        out.status
                    );
                }
            }
        }
    }
}

/// The child's part: a window of `flat_shaded_cube` with a linear or sRGB camera.
fn windowed_run(output: &str) {
    use bevy_ecs::prelude::*;
    use lucent::app::{Time, Update, WindowSize};
    let backend = backends()[0];
    let setup = |app: &mut App, size: (u32, u32)| {
        app.set_size(size.0, size.1).unwrap();
        app.set_backend(backend);
        flat_shaded_cube::build(app);
        if output == "srgb" {
            let world = app.world_mut();
            for mut c in world.query::<&mut lucent::scene::Camera>().iter_mut(world) {
                c.output = lucent::scene::OutputEncoding::Srgb;
            }
        }
    };
    let mut app = App::new();
    setup(&mut app, (160, 120));
    app.set_frame_time(Some(1.0 / 60.0))
        .set_window_screenshots(true)
        .set_frame_limit(Some(24));
    // At frame 10 the game asks for a bigger window.
    app.add_systems(Update, |time: Res<Time>, mut size: ResMut<WindowSize>| {
        if time.frame() == 10 {
            *size = WindowSize {
                width: 200,
                height: 150,
            };
        }
    });
    let mut app = app.run().expect("a windowed run");
    assert_eq!(app.world().resource::<Time>().frame(), 24);
    let offscreen = app.read_image().unwrap();
    assert_eq!(
        offscreen.dimensions(),
        (200, 150),
        "the frames followed the resize"
    );
    // What a headless run of as many frames at that size draws, byte for byte (same
    // frames, same times, same driver)…
    let mut headless = App::new();
    setup(&mut headless, (200, 150));
    let image = headless.run_headless(24).unwrap();
    let diff = lucent_cli::diff::compare(&image, &offscreen).unwrap();
    assert!(image == offscreen, "{} {output}: {diff}", backend.name());
    // …is exactly what the window shows, where its surface can be read back (Vulkan;
    // wgpu's GL surfaces offer no COPY_SRC).
    match app.window_screenshot() {
        Some(shot) => {
            assert_eq!(shot.dimensions(), (200, 150));
            let diff = lucent_cli::diff::compare(&offscreen, shot).unwrap();
            assert!(
                shot == &offscreen,
                "{output}: window and offscreen target differ: {diff}"
            );
        }
        None => assert_eq!(backend.name(), "gl", "only GL surfaces cannot be read back"),
    }
}

#[test]
fn the_game_runs_the_same_whatever_the_frame_rate() {
    // Flying straight for 4 s of app time at 64 fixed steps a second, in frames of 1,
    // 2 or 4 steps (exact binary fractions): the same state to the bit.
    let fly = |frame: f32| {
        let mut app = App::new();
        app.set_fixed_step(1.0 / 64.0).unwrap();
        game::build(&mut app);
        let frames = (4.0 / frame) as u32;
        for _ in 0..frames {
            app.update(frame);
            app.end_frame();
        }
        let steps = app.world().resource::<lucent::app::Time>().fixed_steps();
        (app.world().resource::<game::Game>().clone(), steps)
    };
    let (a, steps) = fly(1.0 / 64.0);
    assert_eq!(steps, 256);
    assert_eq!(fly(1.0 / 32.0), (a.clone(), 256));
    assert_eq!(fly(1.0 / 16.0), (a.clone(), 256));
    // A one-second stall runs at most MAX_FIXED_STEPS_PER_FRAME steps and drops the rest.
    let mut app = App::new();
    app.set_fixed_step(1.0 / 64.0).unwrap();
    game::build(&mut app);
    app.update(1.0);
    let steps = app.world().resource::<lucent::app::Time>().fixed_steps();
    assert_eq!(steps, lucent::app::MAX_FIXED_STEPS_PER_FRAME as u64);
    app.update(1.0 / 64.0);
    let after = app.world().resource::<lucent::app::Time>().fixed_steps();
    assert!(
        after - steps <= 2,
        "the dropped time does not come back: {after}"
    );
}

//! The app's frame without a GPU: schedule order, animation, bookkeeping, title.

use super::*;
use lucent_scene::animation::{AnimationClip, Channel, Interpolation, Keyframes, Property};
use lucent_scene::{AnimationPlayer, Transform, WorldBounds};

#[derive(Resource, Default)]
struct Log(Vec<&'static str>);

fn logger(name: &'static str) -> impl FnMut(ResMut<Log>) {
    move |mut log: ResMut<Log>| log.0.push(name)
}

#[test]
fn the_title_is_the_games_with_its_status_and_statistics_only_when_asked() {
    use super::time::title_text;
    assert_eq!(title_text("Breakout", None, None), "Breakout");
    assert_eq!(title_text("Breakout", Some(""), None), "Breakout");
    assert_eq!(
        title_text("Breakout", Some("paused"), None),
        "Breakout — paused"
    );
    assert_eq!(
        title_text("Breakout", Some("paused"), Some("3 draws".into())),
        "Breakout — paused — 3 draws"
    );
    let mut app = App::new();
    app.set_title("Breakout");
    assert_eq!(app.world().resource::<WindowTitle>().0, "Breakout");
    assert!(!app.title_statistics, "statistics only when asked");
}

#[test]
fn post_update_reads_current_world_bounds_without_a_renderer() {
    #[derive(Resource, Default)]
    struct Seen(Option<lucent_scene::Aabb>);
    let mut app = App::new();
    let cube = app
        .world_mut()
        .resource_mut::<Meshes>()
        .add(lucent_scene::primitives::cube(1.0).unwrap());
    let parent = app
        .world_mut()
        .spawn(Transform::from_translation(glam::Vec3::new(3.0, 0.0, 0.0)))
        .id();
    app.world_mut().spawn((
        cube,
        lucent_scene::Material::default(),
        Transform::from_translation(glam::Vec3::new(0.0, 1.0, 0.0)),
        bevy_ecs::hierarchy::ChildOf(parent),
    ));
    app.world_mut().insert_resource(Seen::default());
    app.add_systems(
        PostUpdate,
        |bounds: Query<&WorldBounds>, mut seen: ResMut<Seen>| {
            seen.0 = bounds.iter().next().map(|b| b.0);
        },
    );
    app.update(0.0);
    let b = app
        .world()
        .resource::<Seen>()
        .0
        .expect("bounds in PostUpdate");
    // The unit cube at (0, 1, 0) under a parent at (3, 0, 0).
    assert!(
        b.min.abs_diff_eq(glam::Vec3::new(2.5, 0.5, -0.5), 1e-6),
        "{b:?}"
    );
    assert!(
        b.max.abs_diff_eq(glam::Vec3::new(3.5, 1.5, 0.5), 1e-6),
        "{b:?}"
    );
}

#[test]
fn schedules_run_in_bevy_order_and_startup_once() {
    let mut app = App::new();
    app.world_mut().insert_resource(Log::default());
    // Added out of order on purpose.
    app.add_systems(PostUpdate, logger("post"))
        .add_systems(Update, logger("update"))
        .add_systems(FixedUpdate, logger("fixed"))
        .add_systems(Startup, logger("startup"))
        .add_systems(PreUpdate, logger("pre"));
    let step = app.world().resource::<Time>().fixed_step();
    app.update(0.0);
    app.update(step);
    app.update(step);
    assert_eq!(
        app.world().resource::<Log>().0,
        [
            "startup", "pre", "update", "post", // frame 0: no fixed step due yet
            "pre", "fixed", "update", "post", //
            "pre", "fixed", "update", "post",
        ]
    );
}

#[test]
fn playing_animation_players_advance_with_time_and_paused_ones_stay() {
    let mut app = App::new();
    let target = app.world_mut().spawn(Transform::IDENTITY).id();
    let keys = Keyframes::new(
        Property::Translation,
        Interpolation::Linear,
        vec![0.0, 10.0],
        vec![0.0, 0.0, 0.0, 10.0, 0.0, 0.0],
    )
    .unwrap();
    let clip = std::sync::Arc::new(AnimationClip {
        name: "slide".into(),
        channels: vec![Channel {
            target: 0,
            keyframes: keys,
        }],
    });
    let playing = app
        .world_mut()
        .spawn(AnimationPlayer::new(clip.clone(), vec![target]))
        .id();
    let mut paused = AnimationPlayer::new(clip, vec![target]);
    paused.pause();
    let paused = app.world_mut().spawn(paused).id();
    for _ in 0..3 {
        app.update(0.25);
    }
    let time = |e: Entity, app: &App| app.world().get::<AnimationPlayer>(e).unwrap().time;
    assert!(
        (time(playing, &app) - 0.75).abs() < 1e-6,
        "{}",
        time(playing, &app)
    );
    assert_eq!(time(paused, &app), 0.0);
    // The app posed the target too, with no renderer: only the playing player changed
    // after the first frame, so the target is at its 0.75 s key mix, x = 0.75.
    let x = app.world().get::<Transform>(target).unwrap().translation.x;
    assert!((x - 0.75).abs() < 1e-5, "{x}");
}

//! Sampling and playback tests.

use super::*;

fn translation(interpolation: Interpolation, times: &[f32], values: &[f32]) -> Keyframes {
    Keyframes::new(
        Property::Translation,
        interpolation,
        times.to_vec(),
        values.to_vec(),
    )
    .unwrap()
}

fn x(k: &Keyframes, t: f32) -> f32 {
    k.sample(t)[0]
}

#[test]
fn step_and_linear_at_keys_midway_and_outside() {
    // x: 0 at t = 1, 10 at t = 2, 4 at t = 4.
    let values = [0.0, 0.0, 0.0, 10.0, 0.0, 0.0, 4.0, 0.0, 0.0];
    let step = translation(Interpolation::Step, &[1.0, 2.0, 4.0], &values);
    let linear = translation(Interpolation::Linear, &[1.0, 2.0, 4.0], &values);
    for (t, s, l) in [
        (0.0, 0.0, 0.0), // before the first key: the first value
        (1.0, 0.0, 0.0), // at a key
        (1.5, 0.0, 5.0), // midway
        (2.0, 10.0, 10.0),
        (3.0, 10.0, 7.0), // 10 + (4 − 10) · ½
        (3.5, 10.0, 5.5), // 10 − 6 · ¾
        (4.0, 4.0, 4.0),
        (9.0, 4.0, 4.0), // after the last key: the last value
    ] {
        assert_eq!(x(&step, t), s, "step at {t}");
        assert!(
            (x(&linear, t) - l).abs() < 1e-6,
            "linear at {t}: {}",
            x(&linear, t)
        );
    }
}

#[test]
fn rotations_are_slerped_on_the_short_arc_and_normalised() {
    let a = Quat::IDENTITY;
    let b = Quat::from_rotation_y(std::f32::consts::FRAC_PI_2);
    // The same rotation as −b: the short arc still passes 45°.
    let values: Vec<f32> = [a.to_array(), (-b).to_array()].concat();
    let k = Keyframes::new(
        Property::Rotation,
        Interpolation::Linear,
        vec![0.0, 1.0],
        values,
    )
    .unwrap();
    let q = Quat::from_slice(&k.sample(0.5));
    let want = Quat::from_rotation_y(std::f32::consts::FRAC_PI_4);
    assert!(q.angle_between(want) < 1e-5, "{q} vs {want}");
    assert!((q.length() - 1.0).abs() < 1e-6);
}

#[test]
fn cubic_spline_follows_the_hermite_basis_with_scaled_tangents() {
    // Keys at t = 0 (value 0, out-tangent 2) and t = 2 (in-tangent −1, value 1);
    // Δ = 2. At s = ½: h00 = ½, h10 = ⅛, h01 = ½, h11 = −⅛:
    // p = ½·0 + ⅛·2·2 + ½·1 − ⅛·2·(−1) = 0.5 + 0.5 + 0.25 = 1.25.
    let v = |x: f32| [x, 0.0, 0.0];
    let values: Vec<f32> = [v(0.0), v(0.0), v(2.0), v(-1.0), v(1.0), v(0.0)].concat();
    let k = translation(Interpolation::CubicSpline, &[0.0, 2.0], &values);
    assert!((x(&k, 1.0) - 1.25).abs() < 1e-6, "{}", x(&k, 1.0));
    assert_eq!(x(&k, 0.0), 0.0);
    assert_eq!(x(&k, 2.0), 1.0);
    assert_eq!(x(&k, 3.0), 1.0);
    // s = ¼: h00 = 0.84375, h10 = 0.140625, h01 = 0.15625, h11 = −0.046875:
    // p = 0.140625·4 + 0.15625 + 0.046875·2 = 0.8125.
    assert!((x(&k, 0.5) - 0.8125).abs() < 1e-6, "{}", x(&k, 0.5));
}

#[test]
fn nan_times_zero_scales_and_huge_keys_leave_a_valid_transform() {
    let k = translation(
        Interpolation::Linear,
        &[0.0, 1.0],
        &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0],
    );
    assert_eq!(k.sample(f32::NAN), vec![0.0, 0.0, 0.0]);
    // Scale 1 → 0: at the end it is 0, written as MIN_SCALE.
    let scale = Keyframes::new(
        Property::Scale,
        Interpolation::Linear,
        vec![0.0, 1.0],
        vec![1.0, 1.0, 1.0, 0.0, -0.0, 1.0],
    )
    .unwrap();
    let mut t = Transform::IDENTITY;
    scale.apply(1.0, &mut t);
    assert_eq!(t.scale, Vec3::new(MIN_SCALE, -MIN_SCALE, 1.0));
    assert!(t.validate().is_ok(), "{:?}", t.validate());
    // Keys at ±f32::MAX: midway is 0 in f64 arithmetic (f32 would give NaN).
    let huge = translation(
        Interpolation::Linear,
        &[0.0, 1.0],
        &[f32::MAX, 0.0, 0.0, -f32::MAX, 0.0, 0.0],
    );
    let mut t = Transform::IDENTITY;
    huge.apply(0.5, &mut t);
    assert_eq!(t.translation, Vec3::ZERO);
    // Time stays finite and within a looping clip.
    assert_eq!(looped(f32::INFINITY, 2.0), 0.0);
}

#[test]
fn malformed_keyframes_are_typed_errors() {
    let new = |times: Vec<f32>, values: Vec<f32>| {
        Keyframes::new(Property::Scale, Interpolation::Linear, times, values)
    };
    assert_eq!(new(vec![], vec![]), Err(KeyframeError::Empty));
    assert!(matches!(
        new(vec![0.0, 0.0], vec![1.0; 6]),
        Err(KeyframeError::NotIncreasing { index: 1, .. })
    ));
    assert_eq!(
        new(vec![0.0, f32::NAN], vec![1.0; 6]),
        Err(KeyframeError::NonFiniteTime(1))
    );
    assert!(matches!(
        new(vec![0.0, 1.0], vec![1.0; 5]),
        Err(KeyframeError::ValueCount { expected: 6, .. })
    ));
    assert_eq!(
        new(vec![0.0, 1.0], vec![1.0, 1.0, f32::INFINITY, 1.0, 1.0, 1.0]),
        Err(KeyframeError::NonFiniteValue(2))
    );
}

#[test]
fn players_loop_pause_and_only_changed_players_pose() {
    let mut world = World::new();
    let target = world.spawn(Transform::IDENTITY).id();
    let clip = Arc::new(AnimationClip {
        name: "slide".into(),
        channels: vec![Channel {
            target: 0,
            keyframes: translation(
                Interpolation::Linear,
                &[0.0, 2.0],
                &[0.0, 0.0, 0.0, 2.0, 0.0, 0.0],
            ),
        }],
    });
    let player = world.spawn(AnimationPlayer::new(clip, vec![target])).id();
    let mut schedule = bevy_ecs::schedule::Schedule::default();
    schedule.add_systems(animate);
    let mut step = |world: &mut World, dt: f32| {
        world
            .get_mut::<AnimationPlayer>(player)
            .unwrap()
            .advance(dt);
        schedule.run(world);
        world.get::<Transform>(target).unwrap().translation.x
    };
    assert!((step(&mut world, 0.5) - 0.5).abs() < 1e-6);
    // 0.5 + 2.0 = 2.5 wraps to 0.5 of a 2-second clip.
    assert!((step(&mut world, 2.0) - 0.5).abs() < 1e-6);
    world.get_mut::<AnimationPlayer>(player).unwrap().pause();
    assert!((step(&mut world, 1.0) - 0.5).abs() < 1e-6, "paused");
    // A paused player that nobody touches writes nothing: a target moved by hand
    // stays where it was put.
    world.clear_trackers();
    world.get_mut::<Transform>(target).unwrap().translation = Vec3::new(9.0, 0.0, 0.0);
    schedule.run(&mut world);
    assert_eq!(world.get::<Transform>(target).unwrap().translation.x, 9.0);
}

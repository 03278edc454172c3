//! The transparent phase's per-frame sort: radix (`sort_back_to_front`) against a
//! comparison sort producing the same order (`sort_by` on `partial_cmp`, ties by
//! entity), and the floor: a bare radix sort of the `f32` keys alone. The items arrive
//! as the renderer holds them each frame: in entity order (the member list, re-sorted
//! only when membership changes), with fresh depths.
//!
//! `cargo bench -p lucent_render --bench transparent_sort`

use bevy_ecs::entity::Entity;
use criterion::{BatchSize, BenchmarkId, Criterion, criterion_group, criterion_main};
use lucent_render::sort::{TransparentItem, by_entity, sort_back_to_front};
use std::hint::black_box;

/// `n` items with pseudo-random depths (with ties), in entity order.
fn items(n: usize) -> Vec<TransparentItem> {
    let mut state = 0x9E37_79B9_7F4A_7C15u64;
    let mut next = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 32) as u32
    };
    let mut items: Vec<TransparentItem> = (0..n as u32)
        .map(|i| TransparentItem {
            // 2^20 distinct depths over [0, 100): ties appear at the larger sizes.
            depth: (next() >> 12) as f32 * (100.0 / (1u32 << 20) as f32),
            entity: Entity::from_raw_u32(i).expect("index below u32::MAX"),
            slot: i,
        })
        .collect();
    // Already ascending by entity; `by_entity` states the invariant the frame keeps.
    by_entity(&mut items);
    items
}

fn comparison_sort(items: &mut [TransparentItem]) {
    items.sort_by(|a, b| {
        b.depth
            .partial_cmp(&a.depth)
            .unwrap_or(std::cmp::Ordering::Equal)
            .then(a.entity.index_u32().cmp(&b.entity.index_u32()))
    });
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("transparent_sort");
    for n in [1_000usize, 10_000, 100_000, 1_000_000] {
        if n >= 1_000_000 {
            group.sample_size(10);
        }
        let input = items(n);
        let keys: Vec<f32> = input.iter().map(|i| i.depth).collect();
        group.bench_with_input(BenchmarkId::new("radix", n), &input, |b, input| {
            b.iter_batched_ref(
                || input.clone(),
                |v| sort_back_to_front(black_box(v)),
                BatchSize::LargeInput,
            )
        });
        group.bench_with_input(
            BenchmarkId::new("sort_by_partial_cmp", n),
            &input,
            |b, input| {
                b.iter_batched_ref(
                    || input.clone(),
                    |v| comparison_sort(black_box(v)),
                    BatchSize::LargeInput,
                )
            },
        );
        group.bench_with_input(
            BenchmarkId::new("bare_radix_f32_keys", n),
            &keys,
            |b, keys| {
                b.iter_batched_ref(
                    || keys.clone(),
                    |v| radsort::sort(black_box(v)),
                    BatchSize::LargeInput,
                )
            },
        );
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

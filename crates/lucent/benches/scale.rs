//! Criterion twin of `lucent bench scale`: one `render_frame` of the many-cubes scene
//! (camera orbiting 0.5° per frame, frames pipelined) at 320×180, where the per-entity
//! CPU work — not rasterisation — decides the frame time.
//!
//! `cargo bench -p lucent --bench scale` (needs a Vulkan or GL adapter).

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use lucent::bench::ScaleScene;
use lucent::render::{BackendChoice, GpuContext, Renderer};

fn scale(c: &mut Criterion) {
    let gpu = GpuContext::new(BackendChoice::Auto).expect("a Vulkan or GL adapter");
    let mut group = c.benchmark_group("render_frame_320x180");
    group.sample_size(20);
    for n in [1_000u32, 10_000] {
        let scene = ScaleScene::new(n, 0.5);
        let mut world = scene.world();
        let mut renderer = Renderer::new(gpu.clone());
        let mut frame = 0;
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| {
                scene.set_frame(&mut world, frame);
                frame += 1;
                renderer
                    .render_frame(&mut world, 320, 180)
                    .expect("frame renders");
            })
        });
        renderer.wait_idle().expect("GPU idle");
    }
    group.finish();
}

criterion_group!(benches, scale);
criterion_main!(benches);

//! Criterion twin of `lucent bench scale`: one `render_frame` of the many-cubes scene
//! (camera orbiting 0.5° per frame, frames pipelined) for N = 1k, 10k, 100k at 1280×720
//! and 320×180.
//!
//! `cargo bench -p lucent_cli --bench scale` (needs a Vulkan or GL adapter; 100k frames
//! take a quarter of a second each on lavapipe, so a full run takes minutes).

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use lucent::render::{BackendChoice, GpuContext, Renderer};
use lucent_cli::scale::ScaleScene;

fn scale(c: &mut Criterion) {
    let gpu = GpuContext::new(BackendChoice::Auto).expect("a Vulkan or GL adapter");
    for (width, height) in [(1280u32, 720u32), (320, 180)] {
        let mut group = c.benchmark_group(format!("render_frame_{width}x{height}"));
        group.sample_size(10);
        for n in [1_000u32, 10_000, 100_000] {
            let scene = ScaleScene::new(n, 0.5);
            let mut world = scene.world();
            let mut renderer = Renderer::new(gpu.clone());
            let mut frame = 0;
            group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
                b.iter(|| {
                    scene.set_frame(&mut world, frame);
                    frame += 1;
                    renderer
                        .render_frame(&mut world, width, height)
                        .expect("frame renders");
                })
            });
            renderer.wait_idle().expect("GPU idle");
        }
        group.finish();
    }
}

criterion_group!(benches, scale);
criterion_main!(benches);

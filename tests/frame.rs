//! What a frame does and skips (`FrameStats`), and that wgpu validation errors surface
//! as errors instead of passing silently.

use crate::support::{backends, gpu, world};
use lucent_render::{RenderError, Renderer};

#[test]
fn pipelines_and_uploads_happen_once_and_only_when_needed() {
    let showcase = lucent_scene::showcase::SHOWCASE_RON;
    for backend in backends() {
        let mut w = world(showcase);
        let mut renderer = crate::support::strict(gpu(backend));
        renderer
            .render(&mut w, 64, 48)
            .unwrap_or_else(|e| panic!("{e}"));
        let first = Renderer::stats(&w);
        // A Phong floor, one flat cube, one Gouraud and one Phong sphere: three
        // pipelines (the floor draws like the Phong sphere) plus the shadow pass's two
        // for opaque casters (both faces for the open floor, back faces only for the
        // closed cube and spheres), and four mesh streams (the flat cube's, and the
        // smooth ones of the floor, of the two identical spheres' shared mesh, and of the
        // cube for the shadow pass, which draws every caster's smooth stream).
        assert_eq!(first.pipelines_created, 5, "{first:?}");
        assert_eq!(first.pipelines_cached, 5, "{first:?}");
        assert_eq!(first.mesh_uploads, 4, "{first:?}");
        assert_eq!((first.draws, first.instances), (4, 4), "{first:?}");
        assert!(
            !first.transparent_sorted,
            "nothing transparent, nothing sorted"
        );
        assert_eq!(first.lights, 2);
        renderer
            .render(&mut w, 64, 48)
            .unwrap_or_else(|e| panic!("{e}"));
        let second = Renderer::stats(&w);
        assert_eq!(second.mesh_uploads, 0, "meshes are uploaded once");
        assert_eq!(second.pipelines_created, 0, "no new pipelines");
        assert_eq!(second.pipelines_cached, 5);
        // Grouped by pipeline: one switch per pipeline; the shadow maps are reused (the
        // camera kept still), so no shadow pass switches.
        assert_eq!(second.shadow_maps_rendered, 0);
        assert_eq!(second.pipeline_switches, 3);
    }
}

#[test]
fn wgpu_validation_errors_are_reported_not_swallowed() {
    for backend in backends() {
        // A device of its own: the deliberate error must not reach other tests' frames.
        let gpu = lucent_render::GpuContext::new(backend).unwrap_or_else(|e| panic!("{e}"));
        // MAP_READ may only be combined with COPY_DST: an invalid buffer.
        let scope = gpu.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let _ = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("deliberately invalid"),
            size: 16,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        });
        let error = pollster::block_on(scope.pop());
        assert!(
            error.is_some(),
            "{}: the error scope saw nothing",
            backend.name()
        );
        // Outside any scope, the context's handler records it and check_errors fails.
        let _ = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("deliberately invalid, uncaptured"),
            size: 16,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        });
        match gpu.check_errors() {
            Err(RenderError::Validation(message)) => {
                eprintln!("{}: {message}", backend.name());
                assert!(
                    message.contains("deliberately invalid, uncaptured"),
                    "{message}"
                );
            }
            other => panic!(
                "{}: expected a validation error, got {other:?}",
                backend.name()
            ),
        }
    }
}

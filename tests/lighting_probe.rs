//! Property tests of the lighting functions: random finite inputs through the very
//! WGSL of `shaders/lit.wgsl` (its `lighting` function, run by a compute entry point,
//! `shaders/lighting_probe.wgsl`) must give finite, non-negative colours within a
//! stated bound of the f64 reference `lucent_reference::lighting::shade` (GPU, every
//! backend).
//!
//! The bound: after clamping to [0, 1] (what reaches the target), every channel within
//! 1e-4 (0.026/255) of the reference (measured with the fixed seed: 3.7e-6 on both backends; 1.4e-5 worst over earlier random seeds) — except within 1e-3 of the equation's
//! discontinuities (ŝ·m̂ = 0, where the highlight switches on; the spot cutoff; r̂·v̂
//! or m̂·ĥ = 0 under small exponents; m̂·v̂ → 0 for Cook-Torrance; ŝ + v̂ → 0 for
//! Blinn-Phong; a light at the point), where any f32 rounding may flip a case.
//! Unclamped values must agree too, relatively: within 1e-3 of max(1, |reference|).
//! Cook-Torrance roughness is drawn from [0.05, 1]: below that, GGX's peak
//! `1 / (π α²)` (α = roughness², up to 3·10⁷ at 0.01) turns the f32 rounding of m̂·ĥ
//! near 1 into large relative changes, so f32 cannot follow f64 there — the renderer
//! allows [0.01, 1] and the stress tests check that corner against the reference.

use crate::support::{backends, gpu};
use glam::{DMat4, DVec3, Vec3};
use lucent_reference::extract::{LightF64, MaterialF64, ViewF64};
use lucent_render::{GpuContext, LIT_WGSL};
use lucent_scene::Lighting;
use proptest::prelude::*;
use proptest::test_runner::{Config, TestCaseError, TestRunner};
use std::collections::HashMap;

const PROBE_WGSL: &str = include_str!("../shaders/lighting_probe.wgsl");
const BOUND: f64 = 1e-4;
const MARGIN: f64 = 1e-3;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Kind {
    Point,
    Directional,
    Spot,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Model {
    Phong,
    BlinnPhong,
    CookTorrance,
}

#[derive(Clone, Debug)]
struct Light {
    kind: Kind,
    position: Vec3,
    direction: Vec3,
    intensity: Vec3,
    attenuation: Vec3,
    cutoff_degrees: f32,
    exponent: f32,
    /// glTF's range window (SPEC §6).
    range: Option<f32>,
    /// glTF's smooth cone: the inner angle, for spot lights.
    inner_degrees: Option<f32>,
}

#[derive(Clone, Debug)]
struct Probe {
    position: Vec3,
    normal: Vec3,
    ambient: Vec3,
    diffuse: Vec3,
    specular: Vec3,
    shininess: f32,
    roughness: f32,
    metallic: f32,
}

#[derive(Clone, Debug)]
struct Batch {
    model: Model,
    light: Light,
    ambient: f32,
    probes: Vec<Probe>,
}

fn vec3(range: std::ops::Range<f32>) -> impl Strategy<Value = Vec3> {
    (range.clone(), range.clone(), range).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

fn nonzero(range: std::ops::Range<f32>) -> impl Strategy<Value = Vec3> {
    vec3(range).prop_filter("length above 0.1", |v| v.length() > 0.1)
}

fn batch() -> impl Strategy<Value = Batch> {
    let light = (
        prop_oneof![Just(Kind::Point), Just(Kind::Directional), Just(Kind::Spot)],
        vec3(-5.0..5.0),
        nonzero(-1.0..1.0),
        vec3(0.0..3.0),
        (0.2f32..2.0, 0.0f32..1.0, 0.0f32..1.0),
        5.0f32..90.0,
        0.0f32..64.0,
        (
            prop_oneof![Just(None), (1.0f32..20.0).prop_map(Some)],
            prop_oneof![Just(None), (0.0f32..1.0).prop_map(Some)],
        ),
    )
        .prop_map(
            |(
                kind,
                position,
                direction,
                intensity,
                (kc, kl, kq),
                cutoff_degrees,
                exponent,
                (range, inner),
            )| {
                Light {
                    kind,
                    position,
                    direction,
                    intensity,
                    attenuation: Vec3::new(kc, kl, kq),
                    cutoff_degrees,
                    exponent,
                    range,
                    inner_degrees: inner.map(|f| f * cutoff_degrees),
                }
            },
        );
    let probe = (
        nonzero(-5.0..5.0),
        nonzero(-2.0..2.0),
        (vec3(0.0..1.0), vec3(0.0..1.0), vec3(0.0..1.0)),
        prop_oneof![Just(0.0f32), 0.001f32..1.0, 1.0f32..200.0],
        0.05f32..1.0,
        0.0f32..1.0,
    )
        .prop_map(
            |(position, normal, (ambient, diffuse, specular), shininess, roughness, metallic)| {
                Probe {
                    position,
                    normal,
                    ambient,
                    diffuse,
                    specular,
                    shininess,
                    roughness,
                    metallic,
                }
            },
        );
    (
        prop_oneof![
            Just(Model::Phong),
            Just(Model::BlinnPhong),
            Just(Model::CookTorrance)
        ],
        light,
        0.0f32..0.5,
        proptest::collection::vec(probe, 64),
    )
        .prop_map(|(model, light, ambient, probes)| Batch {
            model,
            light,
            ambient,
            probes,
        })
}

/// The compute pipelines, one per (light kind, model), for one device.
struct Probes {
    gpu: GpuContext,
    module: wgpu::ShaderModule,
    pipelines: HashMap<(Kind, Model), wgpu::ComputePipeline>,
}

impl Probes {
    fn new(gpu: GpuContext) -> Self {
        let source = format!("{LIT_WGSL}\n{PROBE_WGSL}");
        let module = gpu
            .device
            .create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("lit.wgsl + lighting_probe.wgsl"),
                source: wgpu::ShaderSource::Wgsl(source.into()),
            });
        Self {
            gpu,
            module,
            pipelines: HashMap::new(),
        }
    }

    fn pipeline(&mut self, kind: Kind, model: Model) -> &wgpu::ComputePipeline {
        let (gpu, module) = (&self.gpu, &self.module);
        self.pipelines.entry((kind, model)).or_insert_with(|| {
            let flag = |b: bool| if b { 1.0 } else { 0.0 };
            let constants = [
                ("HAS_POINT", flag(kind == Kind::Point)),
                ("HAS_DIRECTIONAL", flag(kind == Kind::Directional)),
                ("HAS_SPOT", flag(kind == Kind::Spot)),
                (
                    "LIGHTING",
                    match model {
                        Model::Phong => 0.0,
                        Model::BlinnPhong => 1.0,
                        Model::CookTorrance => 2.0,
                    },
                ),
                ("SPECULAR", 1.0),
            ];
            gpu.device
                .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some("lighting probe"),
                    layout: None,
                    module,
                    entry_point: Some("cs_lighting"),
                    compilation_options: wgpu::PipelineCompilationOptions {
                        constants: &constants,
                        ..Default::default()
                    },
                    cache: None,
                })
        })
    }

    /// Runs `batch` through the shader; returns one RGB colour per probe.
    fn run(&mut self, batch: &Batch) -> Result<Vec<[f32; 3]>, String> {
        let scope = self
            .gpu
            .device
            .push_error_scope(wgpu::ErrorFilter::Validation);
        let pipeline = self.pipeline(batch.light.kind, batch.model).clone();
        let device = &self.gpu.device;
        let storage = |label, data: &[f32], usage| {
            wgpu::util::DeviceExt::create_buffer_init(
                device,
                &wgpu::util::BufferInitDescriptor {
                    label: Some(label),
                    contents: bytemuck::cast_slice(data),
                    usage,
                },
            )
        };
        // Frame: identity view_proj, camera at the origin (perspective), forward −Z.
        let mut frame: Vec<f32> = DMat4::IDENTITY
            .to_cols_array()
            .iter()
            .map(|&v| v as f32)
            .collect();
        frame.extend([0.0, 0.0, 0.0, 1.0, 0.0, 0.0, -1.0, 0.0]);
        frame.extend([batch.ambient, batch.ambient, batch.ambient, 0.0]);
        let count = match batch.light.kind {
            Kind::Point => [1u32, 0, 0, 0],
            Kind::Directional => [0, 1, 0, 0],
            Kind::Spot => [0, 0, 1, 0],
        };
        frame.extend(count.map(f32::from_bits));
        let l = &batch.light;
        let direction = l.direction.normalize();
        let light: Vec<f32> = [
            l.position.extend(1.0).to_array(),
            direction.extend(0.0).to_array(),
            l.intensity.extend(0.0).to_array(),
            l.attenuation.extend(l.range.unwrap_or(0.0)).to_array(),
            [
                l.cutoff_degrees.to_radians().cos(),
                l.exponent,
                l.inner_degrees.map_or(1.0, |i| i.to_radians().cos()),
                if l.inner_degrees.is_some() { 1.0 } else { 0.0 },
            ],
            // No shadow slot.
            [-1.0, 0.0, 0.0, 0.0],
        ]
        .concat();
        let probes: Vec<f32> = batch
            .probes
            .iter()
            .flat_map(|p| {
                [
                    p.position.extend(1.0).to_array(),
                    p.normal.extend(0.0).to_array(),
                    p.ambient.extend(0.0).to_array(),
                    p.diffuse.extend(1.0).to_array(),
                    p.specular.extend(p.shininess).to_array(),
                    [p.roughness, p.metallic, 0.0, 0.0],
                ]
                .concat()
            })
            .collect();
        let n = batch.probes.len();
        let frame = storage("frame", &frame, wgpu::BufferUsages::UNIFORM);
        let lights = storage("lights", &light, wgpu::BufferUsages::STORAGE);
        let input = storage("probes", &probes, wgpu::BufferUsages::STORAGE);
        let output = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("results"),
            size: (n * 16) as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("results readback"),
            size: (n * 16) as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let group = |index, entries: &[wgpu::BindGroupEntry]| {
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: None,
                layout: &pipeline.get_bind_group_layout(index),
                entries,
            })
        };
        let frame_group = group(
            0,
            &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: frame.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: lights.as_entire_binding(),
                },
            ],
        );
        let probe_group = group(
            3,
            &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: input.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: output.as_entire_binding(),
                },
            ],
        );
        let mut encoder = device.create_command_encoder(&Default::default());
        {
            let mut pass = encoder.begin_compute_pass(&Default::default());
            pass.set_pipeline(&pipeline);
            pass.set_bind_group(0, &frame_group, &[]);
            pass.set_bind_group(3, &probe_group, &[]);
            pass.dispatch_workgroups((n as u32).div_ceil(64), 1, 1);
        }
        encoder.copy_buffer_to_buffer(&output, 0, &readback, 0, (n * 16) as u64);
        self.gpu.queue.submit([encoder.finish()]);
        let data: Vec<f32> = lucent_render::read_mapped(device, &readback, |bytes| {
            bytemuck::cast_slice(bytes).to_vec()
        })
        .map_err(|e| e.to_string())?;
        if let Some(error) = pollster::block_on(scope.pop()) {
            return Err(format!("wgpu validation error: {error}"));
        }
        Ok(data.chunks_exact(4).map(|c| [c[0], c[1], c[2]]).collect())
    }
}

/// The reference colour of `probe` under `batch`, or `None` within `MARGIN` of a
/// discontinuity of the equation (see the module comment).
fn reference(batch: &Batch, probe: &Probe) -> Option<DVec3> {
    let l = &batch.light;
    let p = probe.position.as_dvec3();
    let m = probe.normal.as_dvec3().normalize();
    let v = (-p).normalize();
    let direction = l.direction.as_dvec3().normalize();
    let s = match l.kind {
        Kind::Directional => -direction,
        Kind::Point | Kind::Spot => {
            let to_light = l.position.as_dvec3() - p;
            if to_light.length() < 1e-2 {
                return None;
            }
            to_light.normalize()
        }
    };
    let sm = s.dot(m);
    if sm.abs() < MARGIN {
        return None;
    }
    let cos_cutoff = (l.cutoff_degrees as f64).to_radians().cos();
    if l.kind == Kind::Spot && ((-s).dot(direction) - cos_cutoff).abs() < MARGIN {
        return None;
    }
    let r = (-s + 2.0 * sm * m).normalize();
    let h = s + v;
    let near_switch = match batch.model {
        Model::Phong => r.dot(v).abs() < MARGIN,
        Model::BlinnPhong => h.length() < 1e-2 || m.dot(h.normalize()).abs() < MARGIN,
        Model::CookTorrance => m.dot(v) < 1e-2 || h.length() < 1e-2,
    };
    if near_switch {
        return None;
    }
    let material = MaterialF64 {
        ambient: probe.ambient.as_dvec3(),
        diffuse: probe.diffuse.as_dvec3(),
        specular: probe.specular.as_dvec3(),
        shininess: probe.shininess as f64,
        lighting: match batch.model {
            Model::Phong => Lighting::Phong,
            Model::BlinnPhong => Lighting::BlinnPhong,
            Model::CookTorrance => Lighting::CookTorrance {
                roughness: probe.roughness,
                metallic: probe.metallic,
            },
        },
        // Phong shading, opaque, one-sided, lit, untextured, no emission.
        ..MaterialF64::from(&lucent_scene::Material::default())
    };
    let light = match l.kind {
        Kind::Point => LightF64::Point {
            position: l.position.as_dvec3(),
            intensity: l.intensity.as_dvec3(),
            attenuation: l
                .attenuation
                .as_dvec3()
                .extend(l.range.unwrap_or(0.0) as f64),
        },
        Kind::Directional => LightF64::Directional {
            direction,
            intensity: l.intensity.as_dvec3(),
        },
        Kind::Spot => LightF64::Spot {
            position: l.position.as_dvec3(),
            direction,
            cos_cutoff,
            exponent: l.exponent as f64,
            cos_inner: l.inner_degrees.map(|i| (i as f64).to_radians().cos()),
            intensity: l.intensity.as_dvec3(),
            attenuation: l
                .attenuation
                .as_dvec3()
                .extend(l.range.unwrap_or(0.0) as f64),
        },
    };
    let view = ViewF64 {
        view_projection: DMat4::IDENTITY,
        position: DVec3::ZERO,
        forward: DVec3::NEG_Z,
        orthographic: false,
        y_scale: 1.0,
    };
    Some(lucent_reference::lighting::shade(
        p,
        probe.normal.as_dvec3(),
        &material,
        DVec3::splat(batch.ambient as f64),
        &[light],
        &view,
    ))
}

#[test]
fn the_shaders_lighting_is_finite_and_within_its_bound_of_the_f64_reference() {
    for backend in backends() {
        // `TestRunner::run` takes an `Fn`: the device and the tallies sit in cells.
        let probes = std::cell::RefCell::new(Probes::new(gpu(backend)));
        let (compared, worst) = (std::cell::Cell::new(0usize), std::cell::Cell::new(0.0f64));
        // A fixed seed: the same 48 × 64 random probes every run, so CI cannot flake;
        // set PROPTEST_CASES to explore more.
        let config = Config {
            cases: std::env::var("PROPTEST_CASES")
                .ok()
                .and_then(|c| c.parse().ok())
                .unwrap_or(48),
            failure_persistence: None,
            ..Config::default()
        };
        let rng = proptest::test_runner::TestRng::deterministic_rng(config.rng_algorithm);
        let mut runner = TestRunner::new_with_rng(config, rng);
        let result = runner.run(&batch(), |batch| {
            let colours = probes
                .borrow_mut()
                .run(&batch)
                .map_err(TestCaseError::fail)?;
            for (probe, colour) in batch.probes.iter().zip(&colours) {
                prop_assert!(
                    colour.iter().all(|c| c.is_finite() && *c >= 0.0),
                    "not finite or negative: {colour:?} for {probe:?} under {batch:?}"
                );
                let Some(want) = reference(&batch, probe) else {
                    continue;
                };
                for (c, (&got, want)) in colour.iter().zip(want.to_array()).enumerate() {
                    let unclamped = (got as f64 - want).abs();
                    prop_assert!(
                        unclamped <= 1e-3 * want.abs().max(1.0),
                        "channel {c} unclamped: {got} vs {want} for {probe:?} under {:?} {:?}",
                        batch.model,
                        batch.light
                    );
                    let error = (got.clamp(0.0, 1.0) as f64 - want.clamp(0.0, 1.0)).abs();
                    worst.set(worst.get().max(error));
                    prop_assert!(
                        error <= BOUND,
                        "channel {c}: {got} vs {want} ({error:.2e}) for {probe:?} under {:?} {:?}",
                        batch.model,
                        batch.light
                    );
                }
                compared.set(compared.get() + 1);
            }
            Ok(())
        });
        if let Err(e) = result {
            panic!("{}: {e}", backend.name());
        }
        let (compared, worst) = (compared.get(), worst.get());
        eprintln!(
            "{}: {compared} probes compared, worst clamped error {worst:.2e} (bound {BOUND:.0e})",
            backend.name()
        );
        let cases = runner.config().cases as usize;
        assert!(
            compared > cases * 64 / 2,
            "{}: too few probes compared: {compared}",
            backend.name()
        );
    }
}

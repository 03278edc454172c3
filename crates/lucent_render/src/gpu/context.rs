//! Instance, adapter and device: the renderer's connection to a GPU.
//!
//! [`GpuContext`] owns the wgpu device and queue and a sink for uncaptured wgpu errors;
//! the renderer checks the sink after every frame and turns any validation error into a
//! [`RenderError::Validation`], so a bad draw never passes silently.

use crate::error::RenderError;
use std::sync::{Arc, Mutex};

/// Which graphics API to render through.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum BackendChoice {
    /// Vulkan when an adapter is found, else OpenGL. The `WGPU_BACKEND` environment
    /// variable (`vulkan`, `gl`), when set, narrows the choice as wgpu documents.
    #[default]
    Auto,
    /// Vulkan only (lavapipe on a headless machine).
    Vulkan,
    /// OpenGL through EGL only (llvmpipe on a headless machine).
    Gl,
}

impl BackendChoice {
    fn backends(self) -> Vec<wgpu::Backends> {
        match self {
            BackendChoice::Vulkan => vec![wgpu::Backends::VULKAN],
            BackendChoice::Gl => vec![wgpu::Backends::GL],
            BackendChoice::Auto => {
                let allowed = wgpu::Backends::from_env().unwrap_or(wgpu::Backends::all());
                [wgpu::Backends::VULKAN, wgpu::Backends::GL]
                    .into_iter()
                    .filter(|b| allowed.contains(*b))
                    .collect()
            }
        }
    }

    /// The name used on the command line and in `LUCENT_TEST_BACKENDS`.
    pub fn name(self) -> &'static str {
        match self {
            BackendChoice::Auto => "auto",
            BackendChoice::Vulkan => "vulkan",
            BackendChoice::Gl => "gl",
        }
    }
}

/// One adapter as `lucent info` lists it.
#[derive(Clone, Debug)]
pub struct AdapterSummary {
    /// The graphics API.
    pub backend: wgpu::Backend,
    /// The adapter's name, as the driver reports it.
    pub name: String,
    /// Discrete, integrated, virtual or CPU.
    pub device_type: wgpu::DeviceType,
    /// Driver name and version, as reported.
    pub driver: String,
    /// Varyings (vec4 locations) a vertex stage may pass to a fragment stage: flat and
    /// Gouraud pipelines receiving shadows use 26 (docs/SPEC.md §9).
    pub inter_stage_variables: u32,
}

impl std::fmt::Display for AdapterSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{:?}: {} ({:?}; driver {}; {} inter-stage variables)",
            self.backend, self.name, self.device_type, self.driver, self.inter_stage_variables
        )
    }
}

fn instance(backends: wgpu::Backends) -> wgpu::Instance {
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
    desc.backends = backends;
    wgpu::Instance::new(desc)
}

fn summary(adapter: &wgpu::Adapter) -> AdapterSummary {
    let info = adapter.get_info();
    AdapterSummary {
        backend: info.backend,
        name: info.name,
        device_type: info.device_type,
        driver: format!("{} {}", info.driver, info.driver_info)
            .trim()
            .to_owned(),
        inter_stage_variables: adapter.limits().max_inter_stage_shader_variables,
    }
}

/// Every adapter wgpu finds on the Vulkan and GL backends.
pub fn list_adapters() -> Vec<AdapterSummary> {
    [wgpu::Backends::VULKAN, wgpu::Backends::GL]
        .into_iter()
        .flat_map(|b| pollster::block_on(instance(b).enumerate_adapters(b)))
        .map(|a| summary(&a))
        .collect()
}

/// Real GPUs before virtual and software ones.
fn preference(device_type: wgpu::DeviceType) -> u8 {
    match device_type {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Cpu => 3,
        wgpu::DeviceType::Other => 4,
    }
}

/// A device, its queue and the adapter it came from. Cheap to clone (all handles).
#[derive(Clone, Debug)]
pub struct GpuContext {
    /// The device every resource is created on.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// Which adapter the device was opened on.
    pub adapter: AdapterSummary,
    errors: Arc<Mutex<Vec<String>>>,
}

impl GpuContext {
    /// Opens a device on the best adapter of the chosen backend.
    pub fn new(choice: BackendChoice) -> Result<Self, RenderError> {
        for backends in choice.backends() {
            let instance = instance(backends);
            let mut adapters = pollster::block_on(instance.enumerate_adapters(backends));
            adapters.sort_by_key(|a| preference(a.get_info().device_type));
            if let Some(adapter) = adapters.into_iter().next() {
                return Self::from_adapter(&adapter);
            }
        }
        Err(RenderError::NoAdapter {
            backend: choice.name().to_owned(),
        })
    }

    /// Opens a device that can present to `window` (a winit window, say), with the
    /// surface made for it: the instance knows the window's display, and only adapters
    /// that support the surface are considered (the best of them, as [`GpuContext::new`]
    /// picks). Also returns the adapter, which the surface's capabilities need.
    pub fn for_window<W>(
        choice: BackendChoice,
        window: W,
    ) -> Result<(Self, wgpu::Surface<'static>, wgpu::Adapter), RenderError>
    where
        W: wgpu::WindowHandle + wgpu::wgt::WgpuHasDisplayHandle + Clone + 'static,
    {
        let mut last = String::from("no adapter");
        for backends in choice.backends() {
            let mut desc =
                wgpu::InstanceDescriptor::new_with_display_handle(Box::new(window.clone()));
            desc.backends = backends;
            let instance = wgpu::Instance::new(desc);
            let surface = match instance.create_surface(window.clone()) {
                Ok(surface) => surface,
                Err(e) => {
                    last = e.to_string();
                    continue;
                }
            };
            let mut adapters = pollster::block_on(instance.enumerate_adapters(backends));
            adapters.retain(|a| a.is_surface_supported(&surface));
            adapters.sort_by_key(|a| preference(a.get_info().device_type));
            if let Some(adapter) = adapters.into_iter().next() {
                let gpu = Self::from_adapter(&adapter)?;
                return Ok((gpu, surface, adapter));
            }
            last = format!("no {backends:?} adapter can present to the window");
        }
        Err(RenderError::NoAdapter {
            backend: format!("{} ({last})", choice.name()),
        })
    }

    fn from_adapter(adapter: &wgpu::Adapter) -> Result<Self, RenderError> {
        let summary = summary(adapter);
        let downlevel = adapter.get_downlevel_capabilities();
        if !downlevel
            .flags
            .contains(wgpu::DownlevelFlags::VERTEX_STORAGE)
        {
            return Err(RenderError::MissingCapability {
                adapter: summary.to_string(),
                what: "storage buffers in vertex shaders (instances, materials, lights)".into(),
            });
        }
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("lucent"),
            // Pass timings (`FrameStats::gpu_us`) where the adapter can measure them.
            required_features: adapter.features() & wgpu::Features::TIMESTAMP_QUERY,
            required_limits: adapter.limits(),
            ..Default::default()
        }))
        .map_err(|e| RenderError::RequestDevice {
            adapter: summary.to_string(),
            reason: e.to_string(),
        })?;
        let errors = Arc::new(Mutex::new(Vec::new()));
        let sink = errors.clone();
        device.on_uncaptured_error(Arc::new(move |error: wgpu::Error| {
            if let Ok(mut sink) = sink.lock() {
                sink.push(error.to_string());
            }
        }));
        Ok(Self {
            device,
            queue,
            adapter: summary,
            errors,
        })
    }

    /// Whether the device records GPU timestamps (`FrameStats::gpu_us`).
    pub fn has_timestamps(&self) -> bool {
        self.device
            .features()
            .contains(wgpu::Features::TIMESTAMP_QUERY)
    }

    /// Whether `other` is this very device (a clone of this context). wgpu's own
    /// `Device` equality compares ids, which repeat across instances: a Vulkan and a GL
    /// device can compare equal.
    pub fn same_device(&self, other: &GpuContext) -> bool {
        Arc::ptr_eq(&self.errors, &other.errors)
    }

    /// Returns (and clears) the wgpu errors raised since the last call.
    pub fn take_errors(&self) -> Vec<String> {
        match self.errors.lock() {
            Ok(mut errors) => std::mem::take(&mut *errors),
            Err(poisoned) => std::mem::take(&mut *poisoned.into_inner()),
        }
    }

    /// Fails with the first wgpu error raised since the last check, if any.
    pub fn check_errors(&self) -> Result<(), RenderError> {
        match self.take_errors().into_iter().next() {
            Some(first) => Err(RenderError::Validation(first)),
            None => Ok(()),
        }
    }
}

/// The GPU device, as a resource of the world being rendered.
#[derive(bevy_ecs::resource::Resource, Clone)]
pub struct RenderDevice(pub GpuContext);

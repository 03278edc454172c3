//! Frame-statistics assertions: tests that guard performance without timing anything.

use lucent::render::FrameStats;

/// What a frame must (not) have done, checked against its `FrameStats`
/// (`Renderer::stats(&world)` after the frame). Every expectation is optional; the
/// failure message lists each one broken.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FrameExpect {
    max_bytes_uploaded: Option<u64>,
    max_draws: Option<usize>,
    max_triangles: Option<u64>,
    max_pipelines_created: Option<usize>,
    passes_run: Vec<String>,
    passes_not_run: Vec<String>,
    sorted: Option<bool>,
    nothing_skipped: bool,
    still: bool,
}

impl FrameExpect {
    /// No expectation yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// A frame in which nothing changed, after at least one before it: it uploads
    /// nothing, builds no pipeline, sorts nothing, tests no box against the frustum
    /// and redraws no shadow map (SPEC §8).
    pub fn still() -> Self {
        Self {
            max_bytes_uploaded: Some(0),
            max_pipelines_created: Some(0),
            sorted: Some(false),
            still: true,
            ..Self::default()
        }
    }

    /// Uploads at most `bytes` bytes.
    pub fn max_uploads(self, bytes: u64) -> Self {
        Self {
            max_bytes_uploaded: Some(bytes),
            ..self
        }
    }

    /// Records at most `draws` draw calls.
    pub fn max_draws(self, draws: usize) -> Self {
        Self {
            max_draws: Some(draws),
            ..self
        }
    }

    /// Submits at most `triangles` triangles.
    pub fn max_triangles(self, triangles: u64) -> Self {
        Self {
            max_triangles: Some(triangles),
            ..self
        }
    }

    /// Builds at most `pipelines` pipelines.
    pub fn max_pipelines_created(self, pipelines: usize) -> Self {
        Self {
            max_pipelines_created: Some(pipelines),
            ..self
        }
    }

    /// Runs the pass `name` (as `FrameStats::passes_run` names it: "opaque",
    /// "transparent", "ui", …; a technique's passes `name: part`, such as
    /// "transparent: peel colour", count as `name` too).
    pub fn with_pass(mut self, name: &str) -> Self {
        self.passes_run.push(name.to_owned());
        self
    }

    /// Does not run the pass `name`: the scene does not need it.
    pub fn without_pass(mut self, name: &str) -> Self {
        self.passes_not_run.push(name.to_owned());
        self
    }

    /// Leaves no entity out (`FrameStats::skipped` empty).
    pub fn nothing_skipped(self) -> Self {
        Self {
            nothing_skipped: true,
            ..self
        }
    }

    /// Every expectation `stats` breaks, described.
    pub fn check(&self, stats: &FrameStats) -> Result<(), Vec<String>> {
        let mut broken = Vec::new();
        let mut at_most = |what: &str, got: u64, max: Option<u64>| {
            if let Some(max) = max
                && got > max
            {
                broken.push(format!("{what}: {got} > {max}"));
            }
        };
        at_most(
            "bytes uploaded",
            stats.bytes_uploaded,
            self.max_bytes_uploaded,
        );
        at_most(
            "draws",
            stats.draws as u64,
            self.max_draws.map(|n| n as u64),
        );
        at_most("triangles", stats.triangles, self.max_triangles);
        at_most(
            "pipelines created",
            stats.pipelines_created as u64,
            self.max_pipelines_created.map(|n| n as u64),
        );
        let ran = |pass: &str| {
            stats
                .passes_run
                .iter()
                .any(|p| *p == pass || p.starts_with(&format!("{pass}:")))
        };
        for pass in &self.passes_run {
            if !ran(pass) {
                broken.push(format!(
                    "pass `{pass}` did not run ({:?})",
                    stats.passes_run
                ));
            }
        }
        for pass in &self.passes_not_run {
            if ran(pass) {
                broken.push(format!("pass `{pass}` ran, but the scene does not need it"));
            }
        }
        if let Some(sorted) = self.sorted
            && stats.transparent_sorted != sorted
        {
            broken.push(format!(
                "transparent_sorted is {}",
                stats.transparent_sorted
            ));
        }
        if self.still {
            if stats.frame == 0 {
                broken.push("the first frame of a world cannot be still".to_owned());
            }
            if stats.cull_tests > 0 {
                broken.push(format!("culling tested {} boxes", stats.cull_tests));
            }
            if stats.shadow_maps_rendered > 0 {
                broken.push(format!(
                    "{} shadow maps redrawn",
                    stats.shadow_maps_rendered
                ));
            }
        }
        if self.nothing_skipped && !stats.skipped.is_empty() {
            broken.push(format!("entities left out: {:?}", stats.skipped));
        }
        if broken.is_empty() {
            Ok(())
        } else {
            Err(broken)
        }
    }

    /// [`FrameExpect::check`], panicking with every broken expectation.
    pub fn assert(&self, stats: &FrameStats) {
        if let Err(broken) = self.check(stats) {
            panic!(
                "frame {} broke {} expectation(s):\n  {}",
                stats.frame,
                broken.len(),
                broken.join("\n  ")
            );
        }
    }
}

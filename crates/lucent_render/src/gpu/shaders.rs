//! The WGSL sources the renderer compiles, from the workspace's `shaders/` folder
//! (reached through the crate's `shaders` link, so a packaged crate carries them).

/// The WGSL source of the lit shader: `shaders/lit.wgsl`, then `lit_flat_gouraud.wgsl`
/// (the two models lit in the vertex stage), `lit_maps.wgsl` (texture coordinate sets
/// and transforms), `lit_phong.wgsl` (Phong and the surface maps), `lit_deform.wgsl`
/// (skinning, morph targets), `lit_oit.wgsl` (depth peeling, weighted blending) and
/// `lit_shadow.wgsl` (shadow visibility and the shadow pass).
pub const LIT_WGSL: &str = concat!(
    include_str!("../../shaders/lit.wgsl"),
    "\n",
    include_str!("../../shaders/lit_flat_gouraud.wgsl"),
    "\n",
    include_str!("../../shaders/lit_maps.wgsl"),
    "\n",
    include_str!("../../shaders/lit_phong.wgsl"),
    "\n",
    include_str!("../../shaders/lit_deform.wgsl"),
    "\n",
    include_str!("../../shaders/lit_oit.wgsl"),
    "\n",
    include_str!("../../shaders/lit_shadow.wgsl"),
);

/// The WGSL source of the weighted blended composite (`shaders/oit.wgsl`).
pub const OIT_WGSL: &str = include_str!("../../shaders/oit.wgsl");

/// The WGSL source of occlusion culling's depth reduction (`shaders/occlusion.wgsl`).
pub const OCCLUSION_WGSL: &str = include_str!("../../shaders/occlusion.wgsl");

/// The WGSL source of the screen-space layer (`shaders/ui.wgsl`).
pub const UI_WGSL: &str = include_str!("../../shaders/ui.wgsl");

//! The WGSL sources the renderer compiles, from the workspace's `shaders/` folder
//! (reached through the crate's `shaders` link, so a packaged crate carries them).

/// The WGSL source of the lit shader: `shaders/lit.wgsl`, then `lit_maps.wgsl` (texture
/// coordinate sets and transforms), `lit_phong.wgsl` (Phong and the surface maps),
/// `lit_deform.wgsl` (skinning, morph targets) and `lit_oit.wgsl` (depth peeling,
/// weighted blending).
pub const LIT_WGSL: &str = concat!(
    include_str!("../../shaders/lit.wgsl"),
    "\n",
    include_str!("../../shaders/lit_maps.wgsl"),
    "\n",
    include_str!("../../shaders/lit_phong.wgsl"),
    "\n",
    include_str!("../../shaders/lit_deform.wgsl"),
    "\n",
    include_str!("../../shaders/lit_oit.wgsl"),
);

/// The WGSL source of the weighted blended composite (`shaders/oit.wgsl`).
pub const OIT_WGSL: &str = include_str!("../../shaders/oit.wgsl");

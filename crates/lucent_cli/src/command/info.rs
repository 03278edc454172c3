//! `lucent info`: the graphics adapters wgpu finds.

use crate::failure::Failure;

pub(crate) fn run() -> Result<(), Failure> {
    let adapters = lucent::render::list_adapters();
    if adapters.is_empty() {
        return Err(Failure::other(
            "no adapters found on Vulkan or GL (install Mesa's lavapipe or llvmpipe for software rendering)",
        ));
    }
    for adapter in adapters {
        println!("{adapter}");
    }
    Ok(())
}

//! `lucent inspect`: what a glTF model holds, as text or JSON.

use crate::failure::Failure;
use lucent::gltf::ImportOptions;
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args)]
pub(crate) struct InspectArgs {
    /// The model (.gltf or .glb).
    model: PathBuf,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
    /// Bound the model posed by its animation at this time in seconds (it loops)
    /// [default: 0, as `lucent render` draws it; the rest pose without animations].
    #[arg(long)]
    time: Option<f32>,
    /// The animation to pose, by name or index [default: the first].
    #[arg(long)]
    animation: Option<String>,
}

pub(crate) fn run(args: InspectArgs) -> Result<(), Failure> {
    if !lucent::gltf_world::is_model(&args.model) {
        return Err(Failure::input(format!(
            "{}: inspect reads glTF models (.gltf, .glb)",
            args.model.display()
        )));
    }
    let start = Instant::now();
    let model = lucent::gltf::Model::load(&args.model, &ImportOptions::default())
        .map_err(Failure::input)?;
    let elapsed = start.elapsed();
    // "No time" means what `lucent render` draws: the first animation at 0 s (the rest
    // pose for a model without animations).
    let pose = lucent::gltf_world::Pose {
        animation: args.animation.clone(),
        time: args.time.unwrap_or(0.0),
    };
    let summary =
        match lucent::gltf_world::pose_index(&model, &args.model, &pose).map_err(Failure::input)? {
            Some(index) => {
                // Loop like the player: the clip time it would sample.
                let duration = model.animations()[index].clip.duration();
                let t = lucent::scene::animation::looped(pose.time, duration);
                model
                    .posed(index, t)
                    .map(|m| m.summary())
                    .unwrap_or_else(|| model.summary())
            }
            None => model.summary(),
        };
    if args.json {
        let json = serde_json::to_string_pretty(&summary)
            .map_err(|e| Failure::other(format!("summary: {e}")))?;
        println!("{json}");
    } else {
        println!("{}", args.model.display());
        println!("  entities   {}", summary.entities);
        println!("  meshes     {}", summary.meshes);
        println!("  triangles  {}", summary.triangles);
        println!("  materials  {}", summary.materials);
        println!("  textures   {}", summary.textures);
        println!("  lights     {}", summary.lights);
        println!("  cameras    {}", summary.cameras);
        match &summary.bounds {
            Some(b) => println!("  bounds     min {:?} max {:?}", b.min, b.max),
            None => println!("  bounds     none (nothing is drawn)"),
        }
        let list = |names: &[String]| {
            if names.is_empty() {
                "none".to_owned()
            } else {
                names.join(", ")
            }
        };
        println!("  extensions {}", list(&summary.extensions_used));
        println!("  unsupported {}", list(&summary.extensions_unsupported));
        println!("  imported in {:.2} ms", elapsed.as_secs_f64() * 1e3);
    }
    for warning in model.warnings() {
        eprintln!("lucent: warning: {}: {warning}", args.model.display());
    }
    Ok(())
}

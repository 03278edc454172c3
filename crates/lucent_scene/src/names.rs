//! How messages name entities.

use bevy_ecs::entity::Entity;

/// How errors and reports name `entity`: by its `Name` when it has one
/// (`` `paddle` (9v0) ``), else as bevy_ecs prints it (`9v0`).
pub fn entity_label(entity: Entity, name: Option<&bevy_ecs::name::Name>) -> String {
    match name {
        Some(name) => format!("`{}` ({entity})", name.as_str()),
        None => format!("{entity}"),
    }
}

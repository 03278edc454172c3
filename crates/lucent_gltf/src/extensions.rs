//! Which glTF extensions Lucent implements, and what a file that uses others gets: a
//! required extension Lucent does not implement is an error naming every such
//! extension; an optional one is a warning (the file loads without it, as the glTF
//! specification allows).

use crate::error::GltfError;
use gltf::json;

/// The extensions Lucent implements (see the crate documentation for what each does).
pub const SUPPORTED_EXTENSIONS: &[&str] = &[
    "EXT_texture_webp",
    "KHR_lights_punctual",
    "KHR_materials_emissive_strength",
    "KHR_materials_unlit",
    "KHR_texture_transform",
];

/// Whether Lucent implements extension `name`.
pub fn is_supported(name: &str) -> bool {
    SUPPORTED_EXTENSIONS.contains(&name)
}

/// The file's `extensionsUsed` and the unsupported ones among them (`extensionsRequired`
/// ones are counted as used even when `extensionsUsed` forgets them).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub(crate) struct Extensions {
    pub used: Vec<String>,
    pub unsupported: Vec<String>,
}

/// Refuses a file requiring extensions Lucent does not implement, warns once for each
/// optional one it ignores, and clears `extensionsRequired` (checked here, so the
/// `gltf` crate's own check, which knows only the extensions compiled into it, does not
/// refuse what Lucent reads itself).
pub(crate) fn check(
    file: &str,
    root: &mut json::Root,
    warnings: &mut Vec<String>,
) -> Result<Extensions, GltfError> {
    let mut used: Vec<String> = root.extensions_used.clone();
    for name in &root.extensions_required {
        if !used.contains(name) {
            used.push(name.clone());
        }
    }
    let required: Vec<String> = root
        .extensions_required
        .iter()
        .filter(|name| !is_supported(name))
        .cloned()
        .collect();
    if !required.is_empty() {
        return Err(GltfError::UnsupportedExtensions {
            file: file.to_owned(),
            names: required,
        });
    }
    let unsupported: Vec<String> = used
        .iter()
        .filter(|name| !is_supported(name))
        .cloned()
        .collect();
    for name in &unsupported {
        warnings.push(format!(
            "extension {name} is not supported (optional in this file); ignored"
        ));
    }
    root.extensions_required.clear();
    Ok(Extensions { used, unsupported })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn root(used: &[&str], required: &[&str]) -> json::Root {
        let text = format!(
            r#"{{"asset":{{"version":"2.0"}},"extensionsUsed":{used:?},"extensionsRequired":{required:?}}}"#
        );
        json::deserialize::from_str(&text).unwrap()
    }

    #[test]
    fn required_unsupported_extensions_are_one_error_naming_each() {
        let mut r = root(
            &[
                "KHR_draco_mesh_compression",
                "KHR_texture_transform",
                "MSFT_lod",
            ],
            &[
                "KHR_draco_mesh_compression",
                "KHR_texture_transform",
                "MSFT_lod",
            ],
        );
        let error = check("f.gltf", &mut r, &mut Vec::new()).unwrap_err();
        let text = error.to_string();
        assert!(text.contains("KHR_draco_mesh_compression"), "{text}");
        assert!(text.contains("MSFT_lod"), "{text}");
        assert!(!text.contains("KHR_texture_transform"), "{text}");
    }

    #[test]
    fn optional_unsupported_extensions_warn_and_supported_ones_pass() {
        let mut r = root(
            &["KHR_materials_clearcoat", "KHR_texture_transform"],
            &["KHR_texture_transform"],
        );
        let mut warnings = Vec::new();
        let found = check("f.gltf", &mut r, &mut warnings).unwrap();
        assert_eq!(
            found.used,
            ["KHR_materials_clearcoat", "KHR_texture_transform"]
        );
        assert_eq!(found.unsupported, ["KHR_materials_clearcoat"]);
        assert_eq!(warnings.len(), 1);
        assert!(warnings[0].contains("KHR_materials_clearcoat"));
        assert!(r.extensions_required.is_empty());
    }
}

//! Where the bytes come from: the GLB container, `data:` URIs (with a strict base64
//! decoder) and external files under the model's folder.

use crate::error::{GltfError, Part};
use std::borrow::Cow;
use std::io::Read;
use std::path::{Component, Path, PathBuf};

/// Largest external image file read, in bytes (the decoder's own memory limit,
/// [`lucent_scene::MAX_IMAGE_ALLOC`], applies after).
const MAX_IMAGE_FILE: u64 = lucent_scene::MAX_IMAGE_ALLOC;

/// What every loading step needs to know: the file's name (for messages), the folder
/// external URIs resolve in, and whether they may leave it.
pub(crate) struct Source<'a> {
    pub file: &'a str,
    pub base_dir: Option<&'a Path>,
    pub allow_outside_folder: bool,
}

/// The two chunks of a GLB file.
pub(crate) struct Glb<'a> {
    pub json: &'a [u8],
    pub bin: Option<&'a [u8]>,
}

fn read_u32(bytes: &[u8], at: usize) -> Option<u32> {
    let end = at.checked_add(4)?;
    let b = bytes.get(at..end)?;
    Some(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
}

/// Splits a GLB file (which starts with `glTF`) into its JSON and BIN chunks. Chunks of
/// other types are skipped, as the GLB specification asks.
pub(crate) fn split_glb<'a>(file: &str, bytes: &'a [u8]) -> Result<Glb<'a>, GltfError> {
    let err = |reason: String| GltfError::Glb {
        file: file.to_owned(),
        reason,
    };
    if bytes.len() < 12 {
        return Err(err(format!(
            "truncated: {} bytes, the header alone has 12",
            bytes.len()
        )));
    }
    let version = read_u32(bytes, 4).unwrap_or(0);
    if version != 2 {
        return Err(err(format!("version {version} is not 2")));
    }
    let length = read_u32(bytes, 8).unwrap_or(0) as usize;
    if length < 12 {
        return Err(err(format!(
            "declared length {length} is below the header's 12 bytes"
        )));
    }
    if length > bytes.len() {
        return Err(err(format!(
            "truncated: the header declares {length} bytes, the file has {}",
            bytes.len()
        )));
    }
    let bytes = &bytes[..length];
    let mut at = 12usize;
    let mut json = None;
    let mut bin = None;
    let mut chunk = 0usize;
    while at < bytes.len() {
        let (Some(len), Some(kind)) = (read_u32(bytes, at), read_u32(bytes, at + 4)) else {
            return Err(err(format!(
                "truncated: chunk {chunk} header at byte {at} needs 8 bytes, {} remain",
                bytes.len() - at
            )));
        };
        let start = at + 8;
        let end = start
            .checked_add(len as usize)
            .filter(|&end| end <= bytes.len())
            .ok_or_else(|| {
                err(format!(
                    "truncated: chunk {chunk} declares {len} bytes, {} remain",
                    bytes.len() - start
                ))
            })?;
        let data = &bytes[start..end];
        match (chunk, kind) {
            (0, 0x4E4F_534A) => json = Some(data),
            (0, _) => {
                return Err(err(format!(
                    "the first chunk has type {kind:#010x}, not JSON"
                )));
            }
            (1, 0x004E_4942) => bin = Some(data),
            (_, 0x004E_4942) | (_, 0x4E4F_534A) => {
                return Err(err(format!(
                    "chunk {chunk}: a second JSON or misplaced BIN chunk"
                )));
            }
            _ => {}
        }
        chunk += 1;
        at = end;
    }
    let json = json.ok_or_else(|| err("no JSON chunk".to_owned()))?;
    Ok(Glb { json, bin })
}

fn sextet(c: u8) -> Option<u8> {
    match c {
        b'A'..=b'Z' => Some(c - b'A'),
        b'a'..=b'z' => Some(c - b'a' + 26),
        b'0'..=b'9' => Some(c - b'0' + 52),
        b'+' => Some(62),
        b'/' => Some(63),
        _ => None,
    }
}

/// Decodes standard base64 (RFC 4648 alphabet `A–Z a–z 0–9 + /`). Padding with `=` is
/// optional but, when present, must complete the last group of four; any other
/// character (whitespace included) is an error naming its offset.
pub(crate) fn decode_base64(text: &[u8]) -> Result<Vec<u8>, String> {
    let body_len = text.iter().rposition(|&c| c != b'=').map_or(0, |p| p + 1);
    let padding = text.len() - body_len;
    if padding > 2 {
        return Err(format!("{padding} padding characters"));
    }
    if padding > 0 && !text.len().is_multiple_of(4) {
        return Err(format!(
            "padded length {} is not a multiple of 4",
            text.len()
        ));
    }
    let body = &text[..body_len];
    let mut out = Vec::with_capacity(body_len / 4 * 3 + 2);
    let mut acc = 0u32;
    let mut bits = 0u32;
    for (at, &c) in body.iter().enumerate() {
        let v = sextet(c).ok_or_else(|| {
            if c.is_ascii_graphic() {
                format!("invalid character `{}` at offset {at}", c as char)
            } else {
                format!("invalid byte {c:#04x} at offset {at}")
            }
        })?;
        acc = (acc << 6) | v as u32;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    if body_len % 4 == 1 {
        return Err(format!(
            "length {body_len} leaves a single character in the last group"
        ));
    }
    Ok(out)
}

/// Decodes `%XX` escapes; a `%` not followed by two hex digits is an error.
pub(crate) fn percent_decode(text: &str) -> Result<String, String> {
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = bytes
                .get(i + 1..i + 3)
                .and_then(|h| std::str::from_utf8(h).ok())
                .and_then(|h| u8::from_str_radix(h, 16).ok())
                .ok_or_else(|| format!("bad percent escape at offset {i}"))?;
            out.push(hex);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).map_err(|_| "percent-decoded path is not UTF-8".to_owned())
}

/// What a buffer or image URI names.
enum Uri<'u> {
    /// A `data:` URI: its media type and base64 payload.
    Data { media: String, payload: &'u str },
    /// A relative (or, when allowed, absolute) file path, percent-decoded.
    File(String),
}

fn shown(uri: &str) -> String {
    if uri.chars().count() > 80 {
        let cut: String = uri.chars().take(77).collect();
        format!("{cut}...")
    } else {
        uri.to_owned()
    }
}

/// The URI's scheme, if it has one (`[a-zA-Z][a-zA-Z0-9+.-]*:`).
fn scheme(uri: &str) -> Option<&str> {
    let colon = uri.find(':')?;
    let s = &uri[..colon];
    let mut chars = s.chars();
    let first = chars.next()?;
    (first.is_ascii_alphabetic()
        && chars.all(|c| c.is_ascii_alphanumeric() || matches!(c, '+' | '-' | '.')))
    .then_some(s)
}

impl Source<'_> {
    fn refuse(&self, part: Part, uri: &str, reason: impl Into<String>) -> GltfError {
        GltfError::Uri {
            file: self.file.to_owned(),
            part,
            uri: shown(uri),
            reason: reason.into(),
        }
    }

    fn parse<'u>(&self, part: Part, uri: &'u str) -> Result<Uri<'u>, GltfError> {
        match scheme(uri) {
            Some(s) if s.eq_ignore_ascii_case("data") => {
                let rest = &uri[5..];
                let comma = rest
                    .find(',')
                    .ok_or_else(|| self.refuse(part, uri, "data URI without `,`"))?;
                let header = &rest[..comma];
                let media = header
                    .strip_suffix(";base64")
                    .or_else(|| header.strip_suffix(";BASE64"))
                    .ok_or_else(|| self.refuse(part, uri, "data URI is not base64"))?;
                let media = media.split(';').next().unwrap_or("").to_ascii_lowercase();
                Ok(Uri::Data {
                    media,
                    payload: &rest[comma + 1..],
                })
            }
            Some(s) if s.eq_ignore_ascii_case("http") || s.eq_ignore_ascii_case("https") => {
                Err(self.refuse(part, uri, "remote URIs are not fetched; download the file"))
            }
            // A one-letter "scheme" before `:\` or `:/` is a Windows drive: absolute.
            Some(s) if s.len() == 1 && matches!(uri.as_bytes().get(2), Some(b'\\' | b'/')) => {
                Ok(Uri::File(uri.to_owned()))
            }
            Some(s) => Err(self.refuse(part, uri, format!("unsupported URI scheme `{s}:`"))),
            None => percent_decode(uri)
                .map(Uri::File)
                .map_err(|reason| self.refuse(part, uri, reason)),
        }
    }

    fn base64(&self, part: Part, payload: &str) -> Result<Vec<u8>, GltfError> {
        decode_base64(payload.as_bytes()).map_err(|reason| GltfError::Base64 {
            file: self.file.to_owned(),
            part,
            reason,
        })
    }

    /// Resolves a percent-decoded relative path under the base folder, enforcing the
    /// folder rules, and returns the path to open.
    fn resolve(&self, part: Part, uri: &str, path: &str) -> Result<PathBuf, GltfError> {
        let Some(base) = self.base_dir else {
            return Err(self.refuse(
                part,
                uri,
                "an external file, but the model was given as bytes without a folder",
            ));
        };
        if path.is_empty() || path.contains('\0') {
            return Err(self.refuse(part, uri, "empty path or NUL byte"));
        }
        let relative = Path::new(path);
        let absolute = relative.is_absolute() || path.starts_with('/') || path.starts_with('\\');
        if !self.allow_outside_folder {
            if absolute || relative.has_root() {
                return Err(self.refuse(part, uri, "absolute paths are not allowed"));
            }
            let mut depth = 0i64;
            for component in relative.components() {
                match component {
                    Component::Normal(_) => depth += 1,
                    Component::CurDir => {}
                    Component::ParentDir => {
                        depth -= 1;
                        if depth < 0 {
                            return Err(self.refuse(part, uri, "`..` leaves the model's folder"));
                        }
                    }
                    Component::RootDir | Component::Prefix(_) => {
                        return Err(self.refuse(part, uri, "absolute paths are not allowed"));
                    }
                }
            }
        }
        let full = base.join(relative);
        if self.allow_outside_folder {
            return Ok(full);
        }
        let missing = |source: std::io::Error, path: &Path| GltfError::MissingFile {
            file: self.file.to_owned(),
            part,
            path: path.display().to_string(),
            source,
        };
        let canonical_base = base.canonicalize().map_err(|e| missing(e, base))?;
        let canonical = full.canonicalize().map_err(|e| missing(e, &full))?;
        if !canonical.starts_with(&canonical_base) {
            return Err(self.refuse(
                part,
                uri,
                format!(
                    "resolves to {} outside the model's folder (a symlink?)",
                    canonical.display()
                ),
            ));
        }
        Ok(canonical)
    }

    /// Reads at most `limit` bytes of an external file.
    fn read_file(&self, part: Part, path: &Path, limit: u64) -> Result<Vec<u8>, GltfError> {
        let missing = |source: std::io::Error| GltfError::MissingFile {
            file: self.file.to_owned(),
            part,
            path: path.display().to_string(),
            source,
        };
        let file = std::fs::File::open(path).map_err(missing)?;
        let mut bytes = Vec::new();
        file.take(limit).read_to_end(&mut bytes).map_err(missing)?;
        Ok(bytes)
    }

    /// The bytes of every buffer, each exactly its declared `byteLength` long (longer
    /// data is cut; shorter data is an error). Nothing is allocated by a declared size:
    /// a buffer declaring 4 GiB with a short payload fails after reading the payload.
    pub(crate) fn load_buffers<'a>(
        &self,
        buffers: &[gltf::json::Buffer],
        bin: Option<&'a [u8]>,
    ) -> Result<Vec<Cow<'a, [u8]>>, GltfError> {
        let mut out = Vec::with_capacity(buffers.len());
        for (i, buffer) in buffers.iter().enumerate() {
            let part = Part::Buffer(i);
            let declared = buffer.byte_length.0;
            let data: Cow<'a, [u8]> = match buffer.uri.as_deref() {
                None => match (i, bin) {
                    (0, Some(bin)) => Cow::Borrowed(bin),
                    (0, None) => {
                        return Err(self.buffer_error(i, "no URI and no GLB BIN chunk"));
                    }
                    _ => {
                        return Err(self
                            .buffer_error(i, "no URI (only buffer 0 may use the GLB BIN chunk)"));
                    }
                },
                Some(uri) => match self.parse(part, uri)? {
                    Uri::Data { media, payload } => {
                        if !matches!(
                            media.as_str(),
                            "" | "application/octet-stream" | "application/gltf-buffer"
                        ) {
                            return Err(self.refuse(
                                part,
                                uri,
                                format!("media type `{media}` is not a buffer's"),
                            ));
                        }
                        Cow::Owned(self.base64(part, payload)?)
                    }
                    Uri::File(path) => {
                        let path = self.resolve(part, uri, &path)?;
                        Cow::Owned(self.read_file(part, &path, declared)?)
                    }
                },
            };
            if (data.len() as u64) < declared {
                return Err(self.buffer_error(
                    i,
                    format!(
                        "has {} bytes of data but declares byteLength {declared}",
                        data.len()
                    ),
                ));
            }
            // `declared <= data.len()`, so it fits in usize.
            let data = match data {
                Cow::Borrowed(b) => Cow::Borrowed(&b[..declared as usize]),
                Cow::Owned(mut v) => {
                    v.truncate(declared as usize);
                    Cow::Owned(v)
                }
            };
            out.push(data);
        }
        Ok(out)
    }

    fn buffer_error(&self, buffer: usize, reason: impl Into<String>) -> GltfError {
        GltfError::Buffer {
            file: self.file.to_owned(),
            buffer,
            reason: reason.into(),
        }
    }

    /// The encoded bytes of an image given by URI (`data:` or an external file).
    pub(crate) fn image_uri(&self, image: usize, uri: &str) -> Result<Vec<u8>, GltfError> {
        let part = Part::Image(image);
        match self.parse(part, uri)? {
            Uri::Data { media, payload } => {
                if !(media.is_empty()
                    || media.starts_with("image/")
                    || media == "application/octet-stream")
                {
                    return Err(self.refuse(
                        part,
                        uri,
                        format!("media type `{media}` is not an image's"),
                    ));
                }
                self.base64(part, payload)
            }
            Uri::File(path) => {
                let path = self.resolve(part, uri, &path)?;
                let bytes = self.read_file(part, &path, MAX_IMAGE_FILE + 1)?;
                if bytes.len() as u64 > MAX_IMAGE_FILE {
                    return Err(GltfError::Limit {
                        file: self.file.to_owned(),
                        part,
                        reason: format!("image file is larger than {MAX_IMAGE_FILE} bytes"),
                    });
                }
                Ok(bytes)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_decodes_with_and_without_padding_and_rejects_garbage() {
        assert_eq!(decode_base64(b"TWFu").unwrap(), b"Man");
        assert_eq!(decode_base64(b"TWE=").unwrap(), b"Ma");
        assert_eq!(decode_base64(b"TWE").unwrap(), b"Ma");
        assert_eq!(decode_base64(b"TQ==").unwrap(), b"M");
        assert_eq!(decode_base64(b"TQ").unwrap(), b"M");
        assert_eq!(decode_base64(b"").unwrap(), b"");
        assert!(decode_base64(b"TWF u").unwrap_err().contains("offset 3"));
        assert!(decode_base64(b"T").is_err());
        assert!(decode_base64(b"TQ=").is_err());
        assert!(decode_base64(b"TQ===").is_err());
        assert!(decode_base64(b"T=Q=").is_err());
        assert!(decode_base64(b"TW-_").is_err());
    }

    #[test]
    fn percent_escapes_decode_strictly() {
        assert_eq!(percent_decode("a%20b.bin").unwrap(), "a b.bin");
        assert!(percent_decode("a%2").is_err());
        assert!(percent_decode("a%zz").is_err());
    }

    #[test]
    fn schemes_are_recognised() {
        assert_eq!(scheme("data:x"), Some("data"));
        assert_eq!(scheme("https://x"), Some("https"));
        assert_eq!(scheme("a/b:c"), None);
        assert_eq!(scheme("file.bin"), None);
    }
}

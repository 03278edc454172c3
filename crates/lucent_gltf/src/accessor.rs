//! Reading accessors out of buffer views, with every byte range checked (in `u64`,
//! overflow-checked) before a byte is read: the `gltf` crate validates the JSON's
//! indices, not its byte ranges.

use crate::error::{GltfError, Part};
use crate::{MAX_ELEMENTS, MAX_UNBACKED_ELEMENTS};
use gltf::json;
use gltf::json::accessor::{ComponentType, Type};
use gltf::json::validation::Checked;
use std::borrow::Cow;

/// Reads accessors and buffer views of one file, counting every element read against
/// [`MAX_ELEMENTS`].
pub(crate) struct Reader<'a> {
    pub file: &'a str,
    pub root: &'a json::Root,
    pub buffers: &'a [Cow<'a, [u8]>],
    /// Elements read so far (all accessors, sparse values included).
    pub elements: u64,
}

/// An accessor's element layout.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Layout {
    pub component: ComponentType,
    pub ty: Type,
    pub normalized: bool,
}

impl Layout {
    /// Components per element.
    pub fn components(&self) -> usize {
        self.ty.multiplicity()
    }
}

pub(crate) fn type_name(ty: Type) -> &'static str {
    match ty {
        Type::Scalar => "SCALAR",
        Type::Vec2 => "VEC2",
        Type::Vec3 => "VEC3",
        Type::Vec4 => "VEC4",
        Type::Mat2 => "MAT2",
        Type::Mat3 => "MAT3",
        Type::Mat4 => "MAT4",
    }
}

pub(crate) fn component_name(c: ComponentType) -> &'static str {
    match c {
        ComponentType::I8 => "BYTE",
        ComponentType::U8 => "UNSIGNED_BYTE",
        ComponentType::I16 => "SHORT",
        ComponentType::U16 => "UNSIGNED_SHORT",
        ComponentType::U32 => "UNSIGNED_INT",
        ComponentType::F32 => "FLOAT",
    }
}

/// One component as `f32`, normalized integers mapped as glTF specifies
/// (`c / 255`, `max(c / 127, −1)`, `c / 65535`, `max(c / 32767, −1)`).
fn decode_f32(component: ComponentType, normalized: bool, b: &[u8]) -> f32 {
    match (component, normalized) {
        (ComponentType::F32, _) => f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
        (ComponentType::U32, _) => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f32,
        (ComponentType::U8, false) => b[0] as f32,
        (ComponentType::U8, true) => b[0] as f32 / 255.0,
        (ComponentType::I8, false) => b[0] as i8 as f32,
        (ComponentType::I8, true) => (b[0] as i8 as f32 / 127.0).max(-1.0),
        (ComponentType::U16, false) => u16::from_le_bytes([b[0], b[1]]) as f32,
        (ComponentType::U16, true) => u16::from_le_bytes([b[0], b[1]]) as f32 / 65535.0,
        (ComponentType::I16, false) => i16::from_le_bytes([b[0], b[1]]) as f32,
        (ComponentType::I16, true) => (i16::from_le_bytes([b[0], b[1]]) as f32 / 32767.0).max(-1.0),
    }
}

/// One unsigned integer component (indices): u8, u16 or u32.
fn decode_u32(component: ComponentType, b: &[u8]) -> u32 {
    match component {
        ComponentType::U8 => b[0] as u32,
        ComponentType::U16 => u16::from_le_bytes([b[0], b[1]]) as u32,
        _ => u32::from_le_bytes([b[0], b[1], b[2], b[3]]),
    }
}

impl<'a> Reader<'a> {
    fn accessor_error(&self, accessor: usize, reason: impl Into<String>) -> GltfError {
        GltfError::Accessor {
            file: self.file.to_owned(),
            accessor,
            reason: reason.into(),
        }
    }

    fn range_error(
        &self,
        part: Part,
        (start, end): (u64, u64),
        container: String,
        length: u64,
    ) -> GltfError {
        GltfError::ByteRange {
            file: self.file.to_owned(),
            part,
            start,
            end,
            container,
            length,
        }
    }

    fn limit(&self, accessor: usize, reason: String) -> GltfError {
        GltfError::Limit {
            file: self.file.to_owned(),
            part: Part::Accessor(accessor),
            reason,
        }
    }

    /// Counts `count` more elements against [`MAX_ELEMENTS`].
    fn charge(&mut self, accessor: usize, count: u64) -> Result<(), GltfError> {
        match self.elements.checked_add(count) {
            Some(total) if total <= MAX_ELEMENTS => {
                self.elements = total;
                Ok(())
            }
            _ => Err(self.limit(
                accessor,
                format!("reading {count} more elements exceeds the import limit of {MAX_ELEMENTS}"),
            )),
        }
    }

    /// The bytes of buffer view `index`, after checking it lies inside its buffer.
    pub fn view(&self, index: usize) -> Result<(&'a [u8], &'a json::buffer::View), GltfError> {
        let part = Part::BufferView(index);
        let view = self
            .root
            .buffer_views
            .get(index)
            .ok_or_else(|| GltfError::Validation {
                file: self.file.to_owned(),
                message: format!("buffer view {index} does not exist"),
            })?;
        let buffer_index = view.buffer.value();
        let buffers: &'a [Cow<'a, [u8]>] = self.buffers;
        let buffer: &'a [u8] = buffers
            .get(buffer_index)
            .map(|b| b.as_ref())
            .ok_or_else(|| GltfError::Validation {
                file: self.file.to_owned(),
                message: format!("buffer view {index}: buffer {buffer_index} does not exist"),
            })?;
        let start = view.byte_offset.map_or(0, |o| o.0);
        let length = buffer.len() as u64;
        let end = start.checked_add(view.byte_length.0);
        match end {
            Some(end) if end <= length => Ok((&buffer[start as usize..end as usize], view)),
            _ => Err(self.range_error(
                part,
                (start, end.unwrap_or(u64::MAX)),
                format!("buffer {buffer_index}"),
                length,
            )),
        }
    }

    /// The accessor's JSON and its layout; matrix types are refused except MAT4 of
    /// FLOAT (inverse bind matrices), whose 16-byte columns need no padding (the column
    /// padding of MAT2/MAT3 of small components is not implemented).
    pub fn layout(&self, index: usize) -> Result<(&'a json::Accessor, Layout), GltfError> {
        let root: &'a json::Root = self.root;
        let accessor = root
            .accessors
            .get(index)
            .ok_or_else(|| self.accessor_error(index, "does not exist"))?;
        let Checked::Valid(component) = accessor.component_type else {
            return Err(self.accessor_error(index, "invalid componentType"));
        };
        let Checked::Valid(ty) = accessor.type_ else {
            return Err(self.accessor_error(index, "invalid type"));
        };
        let component = component.0;
        let float_mat4 = ty == Type::Mat4 && component == ComponentType::F32;
        if matches!(ty, Type::Mat2 | Type::Mat3 | Type::Mat4) && !float_mat4 {
            return Err(self.accessor_error(
                index,
                "matrix accessors other than MAT4 FLOAT are not supported",
            ));
        }
        if accessor.normalized && matches!(component, ComponentType::F32 | ComponentType::U32) {
            return Err(self.accessor_error(
                index,
                format!("normalized {} is not allowed", component_name(component)),
            ));
        }
        Ok((
            accessor,
            Layout {
                component,
                ty,
                normalized: accessor.normalized,
            },
        ))
    }

    /// Every component of accessor `index` (sparse substitution applied), in element
    /// order, decoded by `decode` from exactly `component.size()` bytes.
    fn read<T: Copy + Default>(
        &mut self,
        index: usize,
        decode: &dyn Fn(&[u8]) -> T,
    ) -> Result<Vec<T>, GltfError> {
        let (accessor, layout) = self.layout(index)?;
        let size = layout.component.size();
        let n = layout.components();
        let elem = (size * n) as u64;
        let count = accessor.count.0;
        let part = Part::Accessor(index);
        let mut out: Vec<T> = match accessor.buffer_view {
            Some(view_index) => {
                let view_index = view_index.value();
                let (bytes, view) = self.view(view_index)?;
                let stride = view.byte_stride.map_or(elem, |s| s.0 as u64);
                if stride < elem {
                    return Err(self.accessor_error(
                        index,
                        format!("byteStride {stride} of buffer view {view_index} is smaller than an element ({elem} bytes)"),
                    ));
                }
                let offset = accessor.byte_offset.map_or(0, |o| o.0);
                let end = match count {
                    0 => Some(offset),
                    _ => stride
                        .checked_mul(count - 1)
                        .and_then(|s| s.checked_add(offset))
                        .and_then(|s| s.checked_add(elem)),
                };
                let length = bytes.len() as u64;
                if end.is_none_or(|end| end > length) {
                    return Err(self.range_error(
                        part,
                        (offset, end.unwrap_or(u64::MAX)),
                        format!("buffer view {view_index}"),
                        length,
                    ));
                }
                self.charge(index, count)?;
                // In range: every element start `offset + i·stride` plus `elem` ≤ length,
                // so all of these are valid `usize` offsets into `bytes`.
                let (offset, stride, count) = (offset as usize, stride as usize, count as usize);
                let mut out = Vec::with_capacity(count * n);
                for i in 0..count {
                    let start = offset + i * stride;
                    for c in 0..n {
                        let at = start + c * size;
                        out.push(decode(&bytes[at..at + size]));
                    }
                }
                out
            }
            None => {
                if accessor.sparse.is_none() {
                    return Err(self.accessor_error(index, "has neither bufferView nor sparse"));
                }
                if count > MAX_UNBACKED_ELEMENTS {
                    return Err(self.limit(
                        index,
                        format!("a sparse accessor without bufferView may have at most {MAX_UNBACKED_ELEMENTS} elements, not {count}"),
                    ));
                }
                self.charge(index, count)?;
                vec![T::default(); count as usize * n]
            }
        };
        if let Some(sparse) = &accessor.sparse {
            self.apply_sparse(index, sparse, layout, count, &mut out, decode)?;
        }
        Ok(out)
    }

    fn apply_sparse<T: Copy>(
        &mut self,
        index: usize,
        sparse: &json::accessor::sparse::Sparse,
        layout: Layout,
        count: u64,
        out: &mut [T],
        decode: &dyn Fn(&[u8]) -> T,
    ) -> Result<(), GltfError> {
        let part = Part::Accessor(index);
        let k = sparse.count.0;
        if k > count {
            return Err(self.accessor_error(
                index,
                format!("sparse count {k} exceeds the accessor's count {count}"),
            ));
        }
        self.charge(index, k)?;
        let Checked::Valid(index_type) = sparse.indices.component_type else {
            return Err(self.accessor_error(index, "invalid sparse index componentType"));
        };
        let index_type = index_type.0;
        let index_size = index_type.size() as u64;
        let size = layout.component.size();
        let n = layout.components();
        let elem = (size * n) as u64;
        let slice = |reader: &Self, view: usize, offset: u64, bytes_each: u64| {
            let (bytes, _) = reader.view(view)?;
            let end = bytes_each
                .checked_mul(k)
                .and_then(|b| b.checked_add(offset));
            match end {
                Some(end) if end <= bytes.len() as u64 => Ok(&bytes[offset as usize..end as usize]),
                _ => Err(reader.range_error(
                    part,
                    (offset, end.unwrap_or(u64::MAX)),
                    format!("buffer view {view}"),
                    bytes.len() as u64,
                )),
            }
        };
        let indices = slice(
            self,
            sparse.indices.buffer_view.value(),
            sparse.indices.byte_offset.0,
            index_size,
        )?;
        let values = slice(
            self,
            sparse.values.buffer_view.value(),
            sparse.values.byte_offset.0,
            elem,
        )?;
        let index_size = index_size as usize;
        let elem = elem as usize;
        for i in 0..k as usize {
            let at = i * index_size;
            let target = decode_u32(index_type, &indices[at..at + index_size]);
            if target as u64 >= count {
                return Err(self.accessor_error(
                    index,
                    format!("sparse index {target} (entry {i}) is not below the count {count}"),
                ));
            }
            for c in 0..n {
                let from = i * elem + c * size;
                out[target as usize * n + c] = decode(&values[from..from + size]);
            }
        }
        Ok(())
    }

    /// Accessor `index` as `f32` components, checking its type is one of `types`
    /// (`what` names the use in the message). Returns the components, flat, and the
    /// number per element.
    pub fn floats(
        &mut self,
        index: usize,
        types: &[Type],
        what: &str,
    ) -> Result<(Vec<f32>, usize), GltfError> {
        let (_, layout) = self.layout(index)?;
        if !types.contains(&layout.ty) {
            let allowed: Vec<&str> = types.iter().map(|&t| type_name(t)).collect();
            return Err(self.accessor_error(
                index,
                format!(
                    "{what} must be {}, not {}",
                    allowed.join(" or "),
                    type_name(layout.ty)
                ),
            ));
        }
        let (component, normalized) = (layout.component, layout.normalized);
        let values = self.read(index, &|b| decode_f32(component, normalized, b))?;
        Ok((values, layout.components()))
    }

    /// Accessor `index` as joint indices: VEC4 of UNSIGNED_BYTE or UNSIGNED_SHORT (glTF
    /// `JOINTS_n`), four per vertex.
    pub fn joints(&mut self, index: usize) -> Result<Vec<[u16; 4]>, GltfError> {
        let (_, layout) = self.layout(index)?;
        if layout.ty != Type::Vec4
            || !matches!(layout.component, ComponentType::U8 | ComponentType::U16)
        {
            return Err(self.accessor_error(
                index,
                format!(
                    "JOINTS_0 must be VEC4 UNSIGNED_BYTE or UNSIGNED_SHORT, not {} {}",
                    type_name(layout.ty),
                    component_name(layout.component)
                ),
            ));
        }
        let component = layout.component;
        let flat = self.read(index, &|b| decode_u32(component, b) as u16)?;
        Ok(flat
            .chunks_exact(4)
            .map(|c| [c[0], c[1], c[2], c[3]])
            .collect())
    }

    /// Accessor `index` as vertex indices: SCALAR of UNSIGNED_BYTE, UNSIGNED_SHORT or
    /// UNSIGNED_INT.
    pub fn indices(&mut self, index: usize) -> Result<Vec<u32>, GltfError> {
        let (_, layout) = self.layout(index)?;
        if layout.ty != Type::Scalar
            || !matches!(
                layout.component,
                ComponentType::U8 | ComponentType::U16 | ComponentType::U32
            )
        {
            return Err(self.accessor_error(
                index,
                format!(
                    "indices must be SCALAR UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT, not {} {}",
                    type_name(layout.ty),
                    component_name(layout.component)
                ),
            ));
        }
        let component = layout.component;
        self.read(index, &|b| decode_u32(component, b))
    }
}

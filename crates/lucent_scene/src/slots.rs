//! The storage behind the asset stores ([`crate::Meshes`], [`crate::Textures`]): values
//! by index, removable, with indices never issued twice (a removed slot keeps an empty
//! tombstone) and a count of removals renderers watch.

/// Values by index; see the module docs.
#[derive(Debug)]
pub(crate) struct Slots<T> {
    items: Vec<Option<T>>,
    live: usize,
    removed: u64,
}

impl<T> Default for Slots<T> {
    fn default() -> Self {
        Self {
            items: Vec::new(),
            live: 0,
            removed: 0,
        }
    }
}

impl<T> Slots<T> {
    /// Stores `value` under the next index.
    pub fn push(&mut self, value: T) -> u32 {
        self.items.push(Some(value));
        self.live += 1;
        self.items.len() as u32 - 1
    }

    /// The value under `index`, if it is stored.
    pub fn get(&self, index: u32) -> Option<&T> {
        self.items.get(index as usize)?.as_ref()
    }

    /// Takes the value under `index` out; the index is not issued again.
    pub fn remove(&mut self, index: u32) -> Option<T> {
        let value = self.items.get_mut(index as usize)?.take()?;
        self.live -= 1;
        self.removed += 1;
        Some(value)
    }

    /// Every stored value with its index.
    pub fn iter(&self) -> impl Iterator<Item = (u32, &T)> {
        self.items
            .iter()
            .enumerate()
            .filter_map(|(i, v)| v.as_ref().map(|v| (i as u32, v)))
    }

    /// How many values were ever removed.
    pub fn removals(&self) -> u64 {
        self.removed
    }

    /// Values stored.
    pub fn len(&self) -> usize {
        self.live
    }
}

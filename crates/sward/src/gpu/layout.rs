//! Bind groups declared once per kernel: an ordered list of [`Slot`]s
//! builds the layout, and the bind group takes its resources in the same
//! order (as Bevy's `BindGroupLayoutEntries::sequential`).

/// What a kernel binds at one binding, declared in binding order. Buffers
/// carry their Rust mirror's size as `min_binding_size`, so wgpu rejects a
/// buffer too small for the WGSL struct.
#[derive(Clone, Copy, Debug)]
pub enum Slot {
    /// A uniform buffer of at least `min_size` bytes.
    Uniform {
        /// Bytes of the Rust mirror.
        min_size: u64,
        /// Bound with a dynamic offset (one buffer, several structs).
        dynamic_offset: bool,
    },
    /// A storage buffer holding at least one `min_size`-byte element.
    Storage {
        /// Read-only in the kernel.
        read_only: bool,
        /// Bytes of one element.
        min_size: u64,
    },
    /// A sampled texture.
    Texture {
        /// What the kernel reads from it.
        sample_type: wgpu::TextureSampleType,
        /// Its view dimension.
        dimension: wgpu::TextureViewDimension,
        /// A multisampled 2D texture (read with `textureLoad`).
        multisampled: bool,
    },
    /// A storage texture.
    StorageTexture {
        /// Read, write or both.
        access: wgpu::StorageTextureAccess,
        /// Its texel format.
        format: wgpu::TextureFormat,
        /// Its view dimension.
        dimension: wgpu::TextureViewDimension,
    },
    /// A sampler.
    Sampler(wgpu::SamplerBindingType),
}

impl Slot {
    /// A uniform buffer holding a `T`.
    pub fn uniform<T>() -> Self {
        Slot::Uniform {
            min_size: std::mem::size_of::<T>() as u64,
            dynamic_offset: false,
        }
    }

    /// A uniform buffer of `T`s, one chosen per draw by a dynamic offset.
    pub fn dynamic_uniform<T>() -> Self {
        Slot::Uniform {
            min_size: std::mem::size_of::<T>() as u64,
            dynamic_offset: true,
        }
    }

    /// A storage buffer of `T`s.
    pub fn storage<T>(read_only: bool) -> Self {
        Slot::Storage {
            read_only,
            min_size: std::mem::size_of::<T>() as u64,
        }
    }

    /// A single-sampled texture of `dimension`.
    pub fn texture(sample_type: wgpu::TextureSampleType, dimension: wgpu::TextureViewDimension) -> Self {
        Slot::Texture {
            sample_type,
            dimension,
            multisampled: false,
        }
    }

    /// A filterable float texture of `dimension`.
    pub fn float_texture(dimension: wgpu::TextureViewDimension) -> Self {
        Self::texture(wgpu::TextureSampleType::Float { filterable: true }, dimension)
    }

    fn binding_type(self) -> wgpu::BindingType {
        let buffer = |ty, has_dynamic_offset, min_size| wgpu::BindingType::Buffer {
            ty,
            has_dynamic_offset,
            min_binding_size: wgpu::BufferSize::new(min_size),
        };
        match self {
            Slot::Uniform {
                min_size,
                dynamic_offset,
            } => buffer(wgpu::BufferBindingType::Uniform, dynamic_offset, min_size),
            Slot::Storage { read_only, min_size } => {
                buffer(wgpu::BufferBindingType::Storage { read_only }, false, min_size)
            }
            Slot::Texture {
                sample_type,
                dimension,
                multisampled,
            } => wgpu::BindingType::Texture {
                sample_type,
                view_dimension: dimension,
                multisampled,
            },
            Slot::StorageTexture {
                access,
                format,
                dimension,
            } => wgpu::BindingType::StorageTexture {
                access,
                format,
                view_dimension: dimension,
            },
            Slot::Sampler(ty) => wgpu::BindingType::Sampler(ty),
        }
    }
}

/// Layout entries of `slots` at bindings 0, 1, 2…
fn sequential(visibility: wgpu::ShaderStages, slots: &[Slot]) -> Vec<wgpu::BindGroupLayoutEntry> {
    slots
        .iter()
        .enumerate()
        .map(|(i, slot)| wgpu::BindGroupLayoutEntry {
            binding: i as u32,
            visibility,
            ty: slot.binding_type(),
            count: None,
        })
        .collect()
}

/// A kernel's bind group layout with the slot list it was built from; its
/// bind groups take one resource per slot, in the list's order.
#[derive(Debug)]
pub struct GroupLayout {
    /// The wgpu layout, for pipeline layouts.
    pub layout: wgpu::BindGroupLayout,
    slots: usize,
    label: String,
}

impl GroupLayout {
    /// The layout `"{label} bind group layout"` of `slots` at bindings 0, 1, 2…
    pub fn new(device: &wgpu::Device, label: &str, visibility: wgpu::ShaderStages, slots: &[Slot]) -> Self {
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some(&format!("{label} bind group layout")),
            entries: &sequential(visibility, slots),
        });
        Self {
            layout,
            slots: slots.len(),
            label: label.to_string(),
        }
    }

    /// A bind group `"{label} bind group"` of `resources`, one per slot.
    pub fn group(&self, device: &wgpu::Device, resources: &[wgpu::BindingResource<'_>]) -> wgpu::BindGroup {
        self.group_labelled(device, &format!("{} bind group", self.label), resources)
    }

    /// [`GroupLayout::group`] with its own label (several groups of one layout).
    pub fn group_labelled(
        &self,
        device: &wgpu::Device,
        label: &str,
        resources: &[wgpu::BindingResource<'_>],
    ) -> wgpu::BindGroup {
        assert_eq!(
            resources.len(),
            self.slots,
            "{}: one resource per slot of the layout",
            self.label
        );
        let entries: Vec<wgpu::BindGroupEntry> = resources
            .iter()
            .enumerate()
            .map(|(i, r)| wgpu::BindGroupEntry {
                binding: i as u32,
                resource: r.clone(),
            })
            .collect();
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(label),
            layout: &self.layout,
            entries: &entries,
        })
    }
}

impl std::ops::Deref for GroupLayout {
    type Target = wgpu::BindGroupLayout;

    fn deref(&self) -> &wgpu::BindGroupLayout {
        &self.layout
    }
}

/// Whole-buffer bindings of `buffers`, in order (for [`GroupLayout::group`]).
pub fn buffers<'a>(buffers: &[&'a wgpu::Buffer]) -> Vec<wgpu::BindingResource<'a>> {
    buffers.iter().map(|b| b.as_entire_binding()).collect()
}

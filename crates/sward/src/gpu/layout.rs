//! Bind group layout entries used by every pass.

/// A uniform buffer at `binding`.
pub fn uniform(binding: u32, visibility: wgpu::ShaderStages) -> wgpu::BindGroupLayoutEntry {
    buffer(binding, visibility, wgpu::BufferBindingType::Uniform)
}

/// A storage buffer at `binding`.
pub fn storage(binding: u32, visibility: wgpu::ShaderStages, read_only: bool) -> wgpu::BindGroupLayoutEntry {
    buffer(binding, visibility, wgpu::BufferBindingType::Storage { read_only })
}

fn buffer(binding: u32, visibility: wgpu::ShaderStages, ty: wgpu::BufferBindingType) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Buffer {
            ty,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

/// Whole-buffer bind group entries, `buffers[i]` at binding `first + i`.
pub fn buffer_entries<'a>(first: u32, buffers: &[&'a wgpu::Buffer]) -> Vec<wgpu::BindGroupEntry<'a>> {
    buffers
        .iter()
        .enumerate()
        .map(|(i, b)| wgpu::BindGroupEntry {
            binding: first + i as u32,
            resource: b.as_entire_binding(),
        })
        .collect()
}

/// What a kernel binds at one binding, declared in binding order: one list
/// gives the layout ([`sequential`]), and the bind group takes its
/// resources in the same order ([`sequential_group`]). Buffers carry their
/// Rust type's size as `min_binding_size`, so wgpu rejects a buffer too
/// small for the WGSL struct.
#[derive(Clone, Copy, Debug)]
pub enum Slot {
    /// A uniform buffer of at least `min_size` bytes.
    Uniform {
        /// Bytes of the Rust mirror.
        min_size: u64,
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
    },
}

impl Slot {
    /// A uniform buffer holding a `T`.
    pub fn uniform<T>() -> Self {
        Slot::Uniform {
            min_size: std::mem::size_of::<T>() as u64,
        }
    }

    /// A storage buffer of `T`s.
    pub fn storage<T>(read_only: bool) -> Self {
        Slot::Storage {
            read_only,
            min_size: std::mem::size_of::<T>() as u64,
        }
    }
}

/// Layout entries of `slots` at bindings 0, 1, 2…
pub fn sequential(visibility: wgpu::ShaderStages, slots: &[Slot]) -> Vec<wgpu::BindGroupLayoutEntry> {
    slots
        .iter()
        .enumerate()
        .map(|(i, slot)| {
            let ty = match *slot {
                Slot::Uniform { min_size } => buffer_type(wgpu::BufferBindingType::Uniform, min_size),
                Slot::Storage { read_only, min_size } => {
                    buffer_type(wgpu::BufferBindingType::Storage { read_only }, min_size)
                }
                Slot::Texture { sample_type, dimension } => wgpu::BindingType::Texture {
                    sample_type,
                    view_dimension: dimension,
                    multisampled: false,
                },
            };
            wgpu::BindGroupLayoutEntry {
                binding: i as u32,
                visibility,
                ty,
                count: None,
            }
        })
        .collect()
}

fn buffer_type(ty: wgpu::BufferBindingType, min_size: u64) -> wgpu::BindingType {
    wgpu::BindingType::Buffer {
        ty,
        has_dynamic_offset: false,
        min_binding_size: wgpu::BufferSize::new(min_size),
    }
}

/// A bind group of `resources` at bindings 0, 1, 2… (the order of the
/// layout's [`Slot`] list).
pub fn sequential_group(
    device: &wgpu::Device,
    label: &str,
    layout: &wgpu::BindGroupLayout,
    resources: &[wgpu::BindingResource<'_>],
) -> wgpu::BindGroup {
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
        layout,
        entries: &entries,
    })
}

//! Paper §6.1: ambient-occlusion and irradiance volumes over the scene,
//! baked on the GPU against the static scene (terrain and static meshes),
//! stored as 3D textures (hardware trilinear filtering) and sampled per
//! vertex for two-sided lighting (`shaders/lighting.wgsl`).

pub mod cache;
pub mod cpu;
pub mod env;
pub mod sh;

use crate::gpu::layout::{self, GroupLayout, Slot};
use crate::gpu::readback;
use crate::scene::{Scene, Sky};
use crate::{Error, GpuContext, Result};
use cpu::Occluders;
use env::EnvMap;
use glam::{UVec3, Vec3};
use wgpu::util::DeviceExt;

/// Uniforms of the bake. Mirrors `struct BakeParams` in `shaders/bake.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct BakeParams {
    /// World corner of the volume.
    pub volume_min: [f32; 4],
    /// World size of the volume.
    pub volume_size: [f32; 4],
    /// Voxels (x, y, z) and ray directions per voxel.
    pub res: [u32; 4],
    /// Terrain origin (x, z).
    pub terrain_origin: [f32; 2],
    /// Terrain size (x, z).
    pub terrain_size: [f32; 2],
    /// Heightfield samples.
    pub height_res: [u32; 2],
    /// Environment table size.
    pub env_res: [u32; 2],
    /// Static meshes.
    pub mesh_count: u32,
    /// Texels per output row (rows are padded to 256 bytes).
    pub row_texels: u32,
    /// Longest ray, metres.
    pub max_distance: f32,
    /// Voxels below the ground sample this far above it.
    pub surface_offset: f32,
    /// Unit vector toward the sun (w unused).
    pub sun_dir: [f32; 4],
    /// xyz: the centre the sky surrounds ([`Sky::Around`]); w: 1 then, 0
    /// for [`Sky::Above`] (world up, the heightfield a ground).
    pub sky_centre: [f32; 4],
    /// x: the first of the occluders' meshes that is a chunk of the ground
    /// mesh ([`Scene::occluders`] puts the statics first); y, z, w unused.
    pub ground_meshes: [u32; 4],
}

/// How the sky light of a point comes from the volumes (§6.1).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum AmbientModel {
    /// The irradiance volume alone: each voxel's SH holds only the
    /// environment its rays see, so occlusion is weighted per direction.
    #[default]
    VisibleIrradiance,
    /// As §6.1 describes: the voxel's ambient occlusion times the whole
    /// environment's irradiance ([`LightingVolumes::environment`]).
    OcclusionTimesEnvironment,
}

/// How the volumes are baked and used.
#[derive(Clone, Debug, PartialEq)]
pub struct LightingConfig {
    /// Voxels along x, y, z (`None`: about one per metre across, one per
    /// half metre up, capped at 256).
    pub resolution: Option<UVec3>,
    /// Ray directions per voxel.
    pub directions: u32,
    /// Environment (default: the scene's procedural sky).
    pub environment: Option<EnvMap>,
    /// Darkening toward the clump base, 0 (none) to 1 (black at the root).
    pub self_occlusion: f32,
    /// Share of light passing through a blade from behind (Kharlamov et al.).
    pub translucency: f32,
    /// Cache file: loaded when it matches the inputs, written after a bake.
    pub cache: Option<std::path::PathBuf>,
    /// How the sky light is formed from the volumes.
    pub ambient: AmbientModel,
}

impl Default for LightingConfig {
    fn default() -> Self {
        Self {
            resolution: None,
            directions: 96,
            environment: None,
            self_occlusion: 0.6,
            translucency: 0.45,
            cache: None,
            ambient: AmbientModel::default(),
        }
    }
}

impl LightingConfig {
    /// Checks every parameter's range (cheap: before any bake).
    pub fn validate(&self) -> Result<()> {
        if let Some(res) = self.resolution {
            if res.min_element() < 2 || res.max_element() > 512 {
                return Err(Error::invalid(
                    "lighting volume resolution",
                    format!("{res} (2..=512 per axis)"),
                ));
            }
        }
        if !(1..=4096).contains(&self.directions) {
            return Err(Error::invalid(
                "lighting directions",
                format!("{} (1..=4096)", self.directions),
            ));
        }
        crate::error::check_range("self-occlusion", self.self_occlusion, 0.0..=1.0, "")?;
        crate::error::check_range("translucency", self.translucency, 0.0..=1.0, "")
    }
}

/// The baked volumes on the GPU (cloning shares the textures).
#[derive(Clone)]
pub struct LightingVolumes {
    /// SH red, green, blue (Rgba16Float 3D textures, coefficients
    /// [Y00, Y1x, Y1y, Y1z]); AO (r) and sun visibility (g) in the fourth.
    pub textures: [wgpu::Texture; 4],
    /// Views of `textures`.
    pub views: [wgpu::TextureView; 4],
    /// World corner of the volume.
    pub min: Vec3,
    /// World size of the volume.
    pub size: Vec3,
    /// Voxels.
    pub resolution: UVec3,
    /// Milliseconds the bake took (0 when loaded from the cache).
    pub bake_ms: f64,
    /// Whether the data came from the cache file.
    pub from_cache: bool,
    /// Strength of the self-occlusion toward the clump base.
    pub self_occlusion: f32,
    /// Translucency of the blades.
    pub translucency: f32,
    /// The unoccluded environment's irradiance as L1 SH (for
    /// [`AmbientModel::OcclusionTimesEnvironment`]).
    pub environment: sh::ShRgb,
    /// How the lit passes form the sky light.
    pub ambient: AmbientModel,
    /// [`BakeParams::sky_centre`]: where up points under a sky around a
    /// ground mesh, for [`AmbientModel::OcclusionTimesEnvironment`].
    pub sky_centre: [f32; 4],
}

/// The whole environment projected into L1 SH, with the bake's
/// `directions` Fibonacci directions (no occluders).
pub fn environment_sh(env: &EnvMap, directions: u32) -> sh::ShRgb {
    let n = directions.max(1);
    let weight = 4.0 * std::f32::consts::PI / n as f32;
    let mut out = sh::ShRgb::default();
    for i in 0..n {
        let d = sh::fibonacci_dir(i, n);
        out.add(d, env.radiance(d), weight);
    }
    out
}

impl LightingVolumes {
    /// Bytes of GPU memory the four textures hold.
    pub fn bytes(&self) -> u64 {
        4 * 8 * self.resolution.x as u64 * self.resolution.y as u64 * self.resolution.z as u64
    }
}

/// Static meshes of the scene as bake occluders (world triangles).
pub fn occluders(scene: &Scene) -> Occluders {
    scene.occluders()
}

/// The bake parameters for `scene`.
pub fn bake_params(scene: &Scene, config: &LightingConfig) -> Result<BakeParams> {
    bake_params_with(scene, config, &occluders(scene))
}

/// [`bake_params`] for the scene's occluders `occ`, already gathered.
fn bake_params_with(scene: &Scene, config: &LightingConfig, occ: &Occluders) -> Result<BakeParams> {
    config.validate()?;
    let t = &scene.terrain;
    let (hmin, hmax) = t.height_range(t.origin, t.origin + t.size);
    let top = scene
        .statics
        .iter()
        .map(|s| {
            let (c, r) = s.mesh.bounding_sphere();
            s.transform.matrix().transform_point3(c).y + r * s.transform.scale
        })
        .fold(hmax + 4.0, f32::max);
    let mut min = Vec3::new(t.origin.x, hmin - 0.5, t.origin.y);
    let mut max = Vec3::new(t.origin.x + t.size.x, top, t.origin.y + t.size.y);
    if let Some(g) = &scene.ground {
        // The volumes span the ground mesh and the air above it too.
        let b = g.mesh.bounds();
        min = min.min(b.min - Vec3::new(0.0, 0.5, 0.0));
        max = max.max(b.max + Vec3::new(0.0, 4.0, 0.0));
    }
    let size = max - min;
    let res = config.resolution.unwrap_or_else(|| {
        UVec3::new(size.x.ceil() as u32, (size.y * 2.0).ceil() as u32, size.z.ceil() as u32)
            .clamp(UVec3::splat(2), UVec3::splat(256))
    });
    Ok(BakeParams {
        volume_min: min.extend(0.0).to_array(),
        volume_size: size.extend(0.0).to_array(),
        res: [res.x, res.y, res.z, config.directions],
        terrain_origin: t.origin.to_array(),
        terrain_size: t.size.to_array(),
        height_res: [t.resolution.0, t.resolution.1],
        env_res: [env::ENV_WIDTH, env::ENV_WIDTH / 2],
        mesh_count: occ.ranges.len() as u32,
        row_texels: readback::padded_row_bytes(res.x, 8) / 8,
        max_distance: if scene.ground.is_some() {
            size.length() * 1.5
        } else {
            t.size.length() * 1.5
        },
        surface_offset: 0.1,
        sun_dir: scene.lighting.sun_direction.normalize().extend(0.0).to_array(),
        sky_centre: sky_centre(scene)?,
        ground_meshes: [scene.statics.len() as u32, 0, 0, 0],
    })
}

/// [`BakeParams::sky_centre`] of the scene's [`Sky`].
fn sky_centre(scene: &Scene) -> Result<[f32; 4]> {
    match scene.lighting.sky {
        Sky::Above => Ok([0.0; 4]),
        Sky::Around { .. } if scene.ground.is_none() => Err(Error::invalid(
            "lighting sky",
            "Sky::Around needs a ground mesh (Scene::ground): a heightfield's sky is above it",
        )),
        Sky::Around { centre } if !centre.is_finite() => {
            Err(Error::invalid("lighting sky centre", format!("{centre} is not finite")))
        }
        Sky::Around { centre } => Ok(centre.extend(1.0).to_array()),
    }
}

/// Bakes (or loads from the cache) the volumes of `scene`.
pub fn bake(ctx: &GpuContext, scene: &Scene, config: &LightingConfig) -> Result<LightingVolumes> {
    let occ = occluders(scene);
    let params = bake_params_with(scene, config, &occ)?;
    let env = config
        .environment
        .clone()
        .unwrap_or_else(|| EnvMap::sky(&scene.lighting));
    let key = cache::key(&params, scene, &env, &occ);
    let t0 = std::time::Instant::now();
    let (planes, from_cache) = match config.cache.as_deref().map(|p| cache::load(p, key, &params)) {
        Some(Ok(planes)) => (planes, true),
        other => {
            if let Some(Err(e)) = other {
                log::warn!("lighting cache not used ({e}); baking");
            }
            let planes = bake_gpu(ctx, &params, scene, &env, &occ)?;
            if let Some(path) = &config.cache {
                if let Err(e) = cache::save(path, key, &params, &planes) {
                    log::warn!("could not write the lighting cache: {e}");
                }
            }
            (planes, false)
        }
    };
    let bake_ms = if from_cache {
        0.0
    } else {
        t0.elapsed().as_secs_f64() * 1e3
    };
    let mut volumes = upload(ctx, &params, &planes, bake_ms, from_cache, config)?;
    volumes.environment = environment_sh(&env, 1024);
    Ok(volumes)
}

/// Bindings 0-6 of `bake.wgsl`: params, heights, environment texels,
/// triangles, mesh spheres, mesh ranges, packed output planes.
fn bake_slots() -> [Slot; 7] {
    [
        Slot::uniform::<BakeParams>(),
        Slot::storage::<f32>(true),
        Slot::storage::<[f32; 4]>(true),
        Slot::storage::<[f32; 4]>(true),
        Slot::storage::<[f32; 4]>(true),
        Slot::storage::<[u32; 2]>(true),
        Slot::storage::<[u32; 2]>(false),
    ]
}

/// Runs the bake kernel; returns the four planes (padded rows of packed f16 RGBA).
pub fn bake_gpu(
    ctx: &GpuContext,
    params: &BakeParams,
    scene: &Scene,
    env: &EnvMap,
    occ: &Occluders,
) -> Result<Vec<[u32; 2]>> {
    let voxels = params.res[0] as u64 * params.res[1] as u64 * params.res[2] as u64;
    let texels = params.row_texels as u64 * params.res[1] as u64 * params.res[2] as u64 * 4;
    ctx.check_buffer_size("the lighting bake output", texels * 8)?;
    let device = &ctx.device;
    let storage = |label, bytes: &[u8]| {
        let fallback = [0u8; 16];
        device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents: if bytes.is_empty() { &fallback } else { bytes },
            usage: wgpu::BufferUsages::STORAGE,
        })
    };
    let env4: Vec<[f32; 4]> = env.texels.iter().map(|c| c.extend(0.0).to_array()).collect();
    let tris: Vec<[f32; 4]> = occ.triangles.iter().map(|p| p.extend(0.0).to_array()).collect();
    let spheres: Vec<[f32; 4]> = occ.spheres.iter().map(|(c, r)| c.extend(*r).to_array()).collect();
    let ranges: Vec<[u32; 2]> = occ.ranges.iter().map(|&(a, b)| [a, b]).collect();
    let out = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("sward lighting bake output"),
        size: texels * 8,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    ctx.checked("baking the lighting volumes", || {
        let module = crate::shaders::BAKE.module(device);
        let group = GroupLayout::new(
            device,
            "sward lighting bake",
            wgpu::ShaderStages::COMPUTE,
            &bake_slots(),
        );
        let pipeline =
            crate::gpu::pipeline::compute_pipeline(device, "sward lighting bake pipeline", &group.layout, &module, &[]);
        let uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("sward lighting bake params"),
            contents: bytemuck::bytes_of(params),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let heights = storage("sward bake heights", bytemuck::cast_slice(&scene.terrain.heights));
        let envb = storage("sward bake environment", bytemuck::cast_slice(&env4));
        let trib = storage("sward bake triangles", bytemuck::cast_slice(&tris));
        let sphb = storage("sward bake mesh spheres", bytemuck::cast_slice(&spheres));
        let ranb = storage("sward bake mesh ranges", bytemuck::cast_slice(&ranges));
        let bind = group.group(
            device,
            &layout::buffers(&[&uniform, &heights, &envb, &trib, &sphb, &ranb, &out]),
        );
        let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("sward lighting bake"),
        });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("sward lighting bake pass"),
                timestamp_writes: None,
            });
            pass.set_pipeline(&pipeline);
            pass.set_bind_group(0, &bind, &[]);
            let groups = (voxels as u32).div_ceil(64);
            let (x, y) = crate::sim::passes::dispatch_size(groups);
            pass.dispatch_workgroups(x, y, 1);
        }
        ctx.queue.submit([enc.finish()]);
    })?;
    readback::read_pod(ctx, &out, texels as usize)
}

fn upload(
    ctx: &GpuContext,
    p: &BakeParams,
    planes: &[[u32; 2]],
    bake_ms: f64,
    from_cache: bool,
    config: &LightingConfig,
) -> Result<LightingVolumes> {
    let res = UVec3::new(p.res[0], p.res[1], p.res[2]);
    let plane = (p.row_texels * res.y * res.z) as usize;
    let names = [
        "sward irradiance SH red",
        "sward irradiance SH green",
        "sward irradiance SH blue",
        "sward ambient occlusion",
    ];
    let textures: [wgpu::Texture; 4] = std::array::from_fn(|k| {
        let tex = ctx.device.create_texture(&wgpu::TextureDescriptor {
            label: Some(names[k]),
            size: wgpu::Extent3d {
                width: res.x,
                height: res.y,
                depth_or_array_layers: res.z,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D3,
            format: wgpu::TextureFormat::Rgba16Float,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        ctx.queue.write_texture(
            tex.as_image_copy(),
            bytemuck::cast_slice(&planes[k * plane..(k + 1) * plane]),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(p.row_texels * 8),
                rows_per_image: Some(res.y),
            },
            tex.size(),
        );
        tex
    });
    let views = std::array::from_fn(|k| textures[k].create_view(&Default::default()));
    Ok(LightingVolumes {
        textures,
        views,
        min: Vec3::from_slice(&p.volume_min[..3]),
        size: Vec3::from_slice(&p.volume_size[..3]),
        resolution: res,
        bake_ms,
        from_cache,
        self_occlusion: config.self_occlusion.clamp(0.0, 1.0),
        translucency: config.translucency.clamp(0.0, 1.0),
        environment: sh::ShRgb::default(),
        ambient: config.ambient,
        sky_centre: p.sky_centre,
    })
}

/// Sun visibility of voxel `v` from bake planes.
pub fn decode_sun(p: &BakeParams, planes: &[[u32; 2]], v: [u32; 3]) -> f32 {
    let plane = (p.row_texels * p.res[1] * p.res[2]) as usize;
    let k = ((v[2] * p.res[1] + v[1]) * p.row_texels + v[0]) as usize;
    crate::field::clump::unpack2x16float(planes[3 * plane + k][0]).y
}

/// Decodes voxel `v` from bake planes: (AO, SH).
pub fn decode_voxel(p: &BakeParams, planes: &[[u32; 2]], v: [u32; 3]) -> (f32, sh::ShRgb) {
    let plane = (p.row_texels * p.res[1] * p.res[2]) as usize;
    let k = ((v[2] * p.res[1] + v[1]) * p.row_texels + v[0]) as usize;
    let texel = |i: usize| {
        let t = planes[i];
        let a = crate::field::clump::unpack2x16float(t[0]);
        let b = crate::field::clump::unpack2x16float(t[1]);
        [a.x, a.y, b.x, b.y]
    };
    let (r, g, b, ao) = (texel(k), texel(plane + k), texel(2 * plane + k), texel(3 * plane + k));
    let mut sh = sh::ShRgb::default();
    for i in 0..4 {
        sh.coeffs[i] = Vec3::new(r[i], g[i], b[i]);
    }
    (ao[0], sh)
}

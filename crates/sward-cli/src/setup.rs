//! Scene, field, lighting, simulation and renderer set-up shared by
//! `sward render` and `sward view`, so both commands read the same options
//! the same way.

use anyhow::Result;
use std::path::PathBuf;
use sward::lighting::{env::EnvMap, LightingConfig, LightingVolumes};
use sward::render::GrassImages;
use sward::sim::{ColliderId, RecoverMode};
use sward::Camera;
use sward::{Field, FieldConfig, GpuContext, GrassLayer, LayerConfig, Renderer, RendererConfig, Scene, SimConfig};

/// How the meadow is lit.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum LightingMode {
    /// Baked ambient occlusion and irradiance volumes (paper §6.1).
    Volumes,
    /// The constant sky ambient.
    Flat,
}

/// How the sky light comes from the volumes (§6.1).
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ambient {
    /// The irradiance volume of what each voxel's rays see (occlusion per direction).
    Visible,
    /// As the paper: the baked ambient occlusion times the whole environment's irradiance.
    Paper,
}

/// What the collision pass pushes blades out of.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Colliders {
    /// Each shape's signed distance volume: out along the distance's gradient (default).
    Volumes,
    /// The paper's distance cube maps, eq. (1)-(5).
    CubeMaps,
    /// Bounding spheres only (a baseline).
    Spheres,
}

/// How deformed clumps recover.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Recover {
    /// The same trajectory at any frame rate (eq. (8) from the pose at the last contact).
    Independent,
    /// Eq. (8) as published, applied each frame.
    Paper,
}

/// A feature of the meadow's look (issue: the look) that `--look-off` switches off.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum LookFeature {
    /// The ground shaded from the layout (grass floor, textured soil): off gives the flat blend.
    Ground,
    /// The colour field, per-clump jitter and the 8 clump images: off gives 4 images, uniform colour.
    Variety,
}

/// The scene, grass, lighting and collision options of `render` and `view`.
#[derive(clap::Args, Clone, Debug)]
pub struct SceneArgs {
    /// Frame size in pixels, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720", value_parser = crate::parse_size)]
    pub size: (u32, u32),
    /// MSAA samples per pixel for alpha-to-coverage: 1, 2, 4 or 8.
    #[arg(long, default_value_t = 4)]
    pub msaa: u32,
    /// Turn alpha-to-coverage off (alpha test at 0.5 instead).
    #[arg(long)]
    pub no_alpha_to_coverage: bool,
    /// Plain alpha-to-coverage (the texels' soft alpha, as the paper) instead of sharpened to a one-pixel ramp at the blades' edges.
    #[arg(long)]
    pub soft_coverage: bool,
    /// Samples per cell side of the smooth patch drawn through deformed clumps (1 = faceted, as the paper).
    #[arg(long, default_value_t = LayerConfig::default().refined_tessellation)]
    pub smooth: u32,
    /// Refined meshes' level of detail: each deformed clump is drawn with the fewest segments that keep one within this many pixels (from --smooth down to one quad far off; 0 = always the full --smooth patch). Needs GPU culling.
    #[arg(long, default_value_t = LayerConfig::default().refined_segment_pixels)]
    pub refined_pixels: f32,
    /// Seed of the terrain, the maps and the clumps, replacing the scene's.
    #[arg(long)]
    pub seed: Option<u32>,
    /// Grass density in clumps per m² where the extent map is full, replacing the scene's.
    #[arg(long)]
    pub density: Option<f32>,
    /// Camera preset of the scene (default scene: meadow, overview, closeup, tracks, contact, trail, top); default: the scene's first.
    #[arg(long)]
    pub camera: Option<String>,
    /// Scene file (TOML, see scenes/); default: the embedded default scene.
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// Edge of the square terrain in metres, replacing the scene's (the scene stretched).
    #[arg(long, conflicts_with = "world")]
    pub terrain_size: Option<f32>,
    /// A streamed open world of this edge in metres (up to 65536): the scene stretched to it, the grass generated around the camera as it moves.
    #[arg(long)]
    pub world: Option<f32>,
    /// Metres about the camera within which a streamed world's grass is resident (default: the scene's, else 96).
    #[arg(long)]
    pub stream_radius: Option<f32>,
    /// Keep every tile of the field in a slot of its own so edits (the viewer's brush) can change it; the viewer does so by itself where it can.
    #[arg(long)]
    pub editable: bool,
    /// Extra balls rolling on seeded paths, besides the scene's own colliders.
    #[arg(long, default_value_t = 0)]
    pub extra_colliders: u32,
    /// Spring sweeps per frame (§5.4).
    #[arg(long, default_value_t = SimConfig::default().spring_iterations)]
    pub springs: u32,
    /// Spring stiffness k in [0, 1], eq. (6).
    #[arg(long, default_value_t = SimConfig::default().stiffness)]
    pub stiffness: f32,
    /// Heightfield PNG (8- or 16-bit grayscale) replacing the procedural hills; spans the scene's terrain size.
    #[arg(long)]
    pub heightfield: Option<PathBuf>,
    /// Height in metres of a white heightfield pixel.
    #[arg(long, default_value_t = 6.0)]
    pub height_scale: f32,
    /// Extent map PNG (grayscale: where and how densely grass grows).
    #[arg(long)]
    pub extent: Option<PathBuf>,
    /// Direction map PNG (RGB: growth direction, (128, 255, 128) is straight up).
    #[arg(long)]
    pub direction: Option<PathBuf>,
    /// Messiness map PNG (grayscale: amount of randomness).
    #[arg(long)]
    pub messiness: Option<PathBuf>,
    /// Clump images (comma-separated RGBA PNGs, square, same power-of-two size) replacing the procedural ones.
    #[arg(long, value_delimiter = ',')]
    pub grass_textures: Vec<PathBuf>,
    /// Darkening toward the clump base, 0 (none) to 1.
    #[arg(long, default_value_t = LightingConfig::default().self_occlusion)]
    pub self_occlusion: f32,
    /// Share of light passing through a blade from behind, 0 to 1.
    #[arg(long, default_value_t = LightingConfig::default().translucency)]
    pub translucency: f32,
    /// Lighting.
    #[arg(long, value_enum, default_value_t = LightingMode::Volumes)]
    pub lighting: LightingMode,
    /// How the sky light comes from the volumes.
    #[arg(long, value_enum, default_value_t = Ambient::Visible)]
    pub ambient: Ambient,
    /// Environment map for the irradiance: equirectangular .hdr (Radiance RGBE) or .png; default: the procedural sky.
    #[arg(long)]
    pub env: Option<PathBuf>,
    /// Cache file of the lighting bake (reused when it matches the scene, rebaked otherwise).
    #[arg(long)]
    pub lighting_cache: Option<PathBuf>,
    /// Lighting volume voxels XxYxZ (default: about 1 m across, 0.5 m up).
    #[arg(long, value_parser = parse_dims)]
    pub volume_res: Option<(u32, u32, u32)>,
    /// Ray directions per voxel of the lighting bake.
    #[arg(long, default_value_t = LightingConfig::default().directions)]
    pub bake_directions: u32,
    /// Leave the scene's colliders out (no collision system).
    #[arg(long)]
    pub no_collisions: bool,
    /// Recovery (paper §5.5).
    #[arg(long, value_enum, default_value_t = Recover::Independent)]
    pub recover: Recover,
    /// Seconds from the last contact until a clump is a quad again, replacing the scene's (up to 86400).
    #[arg(long)]
    pub recover_time: Option<f32>,
    /// No lasting trails: deformed clumps recover in their pool slots, as the paper (by default a clump leaving contact keeps its pose as a bent card without a slot).
    #[arg(long)]
    pub no_lasting_trails: bool,
    /// Refined meshes that can exist at once (the slot pool), replacing the scene's.
    #[arg(long)]
    pub pool: Option<u32>,
    /// Refined mesh ROWSxCOLUMNS (rows along the height).
    #[arg(long, default_value = "5x3", value_parser = crate::parse_size)]
    pub refine: (u32, u32),
    /// Texels per side of each distance cube-map face.
    #[arg(long, default_value_t = SimConfig::default().cube_resolution)]
    pub cube_resolution: u32,
    /// What blades are pushed out of.
    #[arg(long, value_enum, default_value_t = Colliders::Volumes)]
    pub colliders: Colliders,
    /// Voxels per side of a small shape's distance volume (a multiple of 4, 8..=128).
    #[arg(long, default_value_t = SimConfig::default().volume_resolution)]
    pub volume_resolution: u32,
    /// At most this many voxels per side for a larger shape's distance
    /// volume, so its voxels are about 3.5 cm (a multiple of 4, from
    /// --volume-resolution to 128; at least --volume-resolution).
    #[arg(long)]
    pub fine_volume_resolution: Option<u32>,
    /// Quads per clump near the eye, at angles about its root (1 = the paper's single billboard).
    #[arg(long, default_value_t = sward::layer::CrossedQuads::default().quads)]
    pub crossed_quads: u32,
    /// Metres from the eye within which clumps get their crossed quads.
    #[arg(long, default_value_t = sward::layer::CrossedQuads::default().distance)]
    pub crossed_distance: f32,
    /// No sun shadow map of the colliders and static meshes, no contact darkening under the colliders.
    #[arg(long)]
    pub no_shadows: bool,
    /// Draw near clumps as trimmed billboards (each clump image's outline polygon) instead of full quads.
    #[arg(long)]
    pub trim: bool,
    /// Look features to switch off, for comparison or low-end hardware (comma-separated).
    #[arg(long, value_enum, value_delimiter = ',')]
    pub look_off: Vec<LookFeature>,
    #[command(flatten)]
    pub cull: crate::cull_args::CullArgs,
}

fn parse_dims(s: &str) -> Result<(u32, u32, u32), String> {
    let v: Vec<u32> = s
        .split(['x', 'X'])
        .map(|p| p.trim().parse::<u32>().map_err(|e| format!("{p:?} in {s:?}: {e}")))
        .collect::<Result<_, _>>()?;
    match v[..] {
        [x, y, z] => Ok((x, y, z)),
        _ => Err(format!("{s:?} is not XxYxZ, e.g. 64x16x64")),
    }
}

/// What the calling command adds to the scene options.
#[derive(Clone, Copy, Debug)]
pub struct SetupOptions {
    /// Seconds the paths of `--extra-colliders` balls last.
    pub duration: f32,
    /// Colliders the caller adds to the simulation itself (the viewer's
    /// ball): room is made for them, and with any the simulation exists
    /// even when the scene has no colliders.
    pub own_colliders: u32,
    /// Whether the scene's scripted colliders take part.
    pub scene_colliders: bool,
    /// Make a heightfield's whole field editable when it can be (the
    /// viewer's brush); `--editable` asks for it anywhere.
    pub editable: bool,
}

/// Everything a frame needs besides the GPU context.
pub struct World {
    /// The scene (terrain, maps, wind, lights, colliders, cameras).
    pub scene: Scene,
    /// The camera chosen with `--camera`.
    pub camera: Camera,
    /// The grass layer: field, collision system, culling, grass pipelines.
    pub layer: GrassLayer,
    /// The demo scene's host: sky, terrain, meshes, lit like the layer.
    pub renderer: Renderer,
    /// Baked lighting, kept to light a rebuilt renderer.
    pub volumes: Option<LightingVolumes>,
}

impl World {
    /// Replaces the renderer with one of another configuration (MSAA) and
    /// rebuilds the layer's drawing part for it (alpha-to-coverage,
    /// culling); the field and the simulation state are kept.
    pub fn rebuild_renderer(&mut self, ctx: &GpuContext, config: FrameConfig) -> Result<()> {
        let mut renderer = Renderer::new(ctx, &self.scene, config.renderer)?;
        if let Some(v) = &self.volumes {
            renderer.set_lighting(ctx, v);
        }
        // The layer's own field, simulation and shadows: reconfigure keeps them.
        let own = self.layer.config();
        let layer = sward::LayerConfig {
            field: own.field,
            sim: own.sim,
            shadows: own.shadows,
            ..config.layer
        };
        self.layer.reconfigure(renderer.layer_targets(), layer)?;
        self.renderer = renderer;
        Ok(())
    }

    /// The frame configuration in use.
    pub fn frame_config(&self) -> FrameConfig {
        FrameConfig {
            renderer: self.renderer.config(),
            layer: *self.layer.config(),
        }
    }

    /// Moves the scene's scripted colliders to `time` (they are the
    /// layer's first colliders, in scene order).
    pub fn move_scene_colliders(&mut self, time: f32) -> Result<()> {
        if self.layer.simulation().is_none() {
            return Ok(());
        }
        for (i, c) in self.scene.colliders.iter().enumerate() {
            self.layer
                .set_rigid_transform(ColliderId(i as u32), c.transform(self.scene.rest_terrain(), time))?;
        }
        Ok(())
    }
}

/// The demo host's frame and the layer's drawing options.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameConfig {
    /// Size and MSAA.
    pub renderer: RendererConfig,
    /// Alpha-to-coverage, tessellation, culling (field and simulation are set at build).
    pub layer: LayerConfig,
}

impl FrameConfig {
    /// Whether alpha-to-coverage is in effect.
    pub fn uses_alpha_to_coverage(&self) -> bool {
        self.layer.uses_alpha_to_coverage(self.renderer.msaa)
    }
}

/// The frame configuration the options ask for.
pub fn frame_config(a: &SceneArgs) -> Result<FrameConfig> {
    let fc = FrameConfig {
        renderer: RendererConfig {
            width: a.size.0,
            height: a.size.1,
            msaa: a.msaa,
        },
        layer: LayerConfig {
            alpha_to_coverage: !a.no_alpha_to_coverage,
            sharpened_coverage: !a.soft_coverage,
            refined_tessellation: a.smooth,
            refined_segment_pixels: a.refined_pixels,
            culling: a.cull.config()?,
            trimmed_billboards: a.trim,
            shadows: (!a.no_shadows).then(Default::default),
            crossed: sward::layer::CrossedQuads {
                quads: a.crossed_quads,
                distance: a.crossed_distance,
            },
            ..LayerConfig::default()
        },
    };
    // Bad drawing options fail here, before the field is generated.
    fc.layer.validate()?;
    Ok(fc)
}

/// The collision settings the options ask for, over the scene's `base`.
/// `colliders` and `shapes` (distinct meshes) size the collider table.
fn sim_config(a: &SceneArgs, base: &SimConfig, colliders: u32, shapes: u32) -> Result<SimConfig> {
    let sc = SimConfig {
        rows: a.refine.0,
        cols: a.refine.1,
        recover_duration: a.recover_time.unwrap_or(base.recover_duration),
        recover_mode: match a.recover {
            Recover::Paper => RecoverMode::Paper,
            Recover::Independent => RecoverMode::FrameRateIndependent,
        },
        pool_capacity: a.pool.unwrap_or(base.pool_capacity),
        cube_resolution: a.cube_resolution,
        volume_resolution: a.volume_resolution,
        fine_volume_resolution: a
            .fine_volume_resolution
            .unwrap_or(base.fine_volume_resolution.max(a.volume_resolution)),
        collider_model: match a.colliders {
            Colliders::Volumes => sward::sim::ColliderModel::DistanceVolume,
            Colliders::CubeMaps => sward::sim::ColliderModel::DistanceCubeMap,
            Colliders::Spheres => sward::sim::ColliderModel::BoundingSphere,
        },
        spring_iterations: a.springs,
        max_colliders: colliders.clamp(1, sward::sim::MAX_COLLIDERS),
        max_shapes: shapes.clamp(1, sward::sim::MAX_COLLIDER_SHAPES),
        stiffness: a.stiffness,
        lasting_trails: base.lasting_trails && !a.no_lasting_trails,
        ..*base
    };
    sc.validate()?;
    Ok(sc)
}

/// The lighting settings the options ask for; `--env` is loaded here.
fn lighting_config(a: &SceneArgs) -> Result<LightingConfig> {
    let lc = LightingConfig {
        resolution: a.volume_res.map(|(x, y, z)| glam::UVec3::new(x, y, z)),
        directions: a.bake_directions,
        environment: a.env.as_ref().map(|p| EnvMap::load(p)).transpose()?,
        cache: a.lighting_cache.clone(),
        self_occlusion: a.self_occlusion,
        translucency: a.translucency,
        ambient: match a.ambient {
            Ambient::Visible => sward::lighting::AmbientModel::VisibleIrradiance,
            Ambient::Paper => sward::lighting::AmbientModel::OcclusionTimesEnvironment,
        },
    };
    lc.validate()?;
    Ok(lc)
}

/// Loads the scene, generates the field, bakes the lighting and creates the
/// simulation and the renderer, printing a line about each. Every option,
/// input file and size the device must hold is checked before the long
/// work (terrain, generation, bake) starts.
/// The scene file (`--scene`, or the embedded default) with the options
/// that replace its values.
fn load_scene(ctx: &GpuContext, a: &SceneArgs) -> Result<sward::scene::file::LoadedScene> {
    let limits = ctx.device.limits();
    let overrides = sward::scene::file::Overrides {
        terrain_size: a.world.or(a.terrain_size),
        stream: a.world.is_some(),
        seed: a.seed,
        density: a.density,
        max_clump_buffer_bytes: Some(limits.max_storage_buffer_binding_size.min(limits.max_buffer_size)),
        heightfield: a.heightfield.as_deref().map(|p| (p, a.height_scale)),
    };
    Ok(match &a.scene {
        Some(path) => sward::scene::file::load_with(path, &overrides)?,
        None => sward::scene::file::parse(
            sward::scene::file::DEFAULT_SCENE,
            "<embedded default scene>",
            std::path::Path::new("."),
            &overrides,
        )?,
    })
}

/// The scene with the options' layout maps, colliders and rolling balls.
fn adapt_scene(a: &SceneArgs, o: &SetupOptions, mut scene: Scene, seed: u32) -> Result<Scene> {
    if a.extent.is_some() || a.direction.is_some() || a.messiness.is_some() {
        let edits = std::mem::take(&mut scene.maps.edits);
        scene.maps = sward::LayoutMaps::from_pngs(
            a.extent.as_deref(),
            a.direction.as_deref(),
            a.messiness.as_deref(),
            &scene.maps,
        )?;
        if !edits.is_empty() {
            if edits.resolution() != scene.maps.resolution {
                anyhow::bail!(
                    "the scene's edit maps are {}x{} texels, the layout maps from --extent/--direction/--messiness {}x{}: the edits would not line up",
                    edits.resolution().0,
                    edits.resolution().1,
                    scene.maps.resolution.0,
                    scene.maps.resolution.1
                );
            }
            scene.maps.edits = edits;
        }
        scene.apply_keep_out(1.0 / a.density.unwrap_or(24.0).sqrt())?;
    }
    if !o.scene_colliders {
        scene.colliders.clear();
    }
    for f in &a.look_off {
        let plain = sward::scene::Look::plain();
        match f {
            LookFeature::Ground => scene.look.ground = false,
            LookFeature::Variety => {
                scene.look = sward::scene::Look {
                    ground: scene.look.ground,
                    ..plain
                }
            }
        }
    }
    scene.add_rolling_balls(a.extra_colliders, seed, o.duration);
    Ok(scene)
}

/// The scene file's clump textures, or procedural ones.
fn scene_textures(paths: &[PathBuf], seed: u32, variety: bool) -> Result<GrassImages> {
    if paths.is_empty() {
        // Without variety: sward's original four images.
        return Ok(match variety {
            true => GrassImages::procedural(256, sward::render::textures::DEFAULT_LAYERS, seed)?,
            false => GrassImages::original(256, seed)?,
        });
    }
    let paths: Vec<&std::path::Path> = paths.iter().map(|p| p.as_path()).collect();
    Ok(GrassImages::from_pngs(&paths)?)
}

pub fn build(ctx: &GpuContext, a: &SceneArgs, o: &SetupOptions) -> Result<World> {
    let fc = frame_config(a)?;
    let rc = fc.renderer;
    sward::render::targets::check_sample_count(ctx, rc.msaa)?;
    sward::render::targets::check_frame_size(ctx, rc.width, rc.height)?;
    fc.layer.validate()?;
    sim_config(a, &SimConfig::default(), 1, 1)?;
    let mut lc = lighting_config(a)?;
    let cli_textures = (!a.grass_textures.is_empty())
        .then(|| {
            let paths: Vec<&std::path::Path> = a.grass_textures.iter().map(|p| p.as_path()).collect();
            GrassImages::from_pngs(&paths)
        })
        .transpose()?;
    let loaded = load_scene(ctx, a)?;
    if lc.environment.is_none() && a.lighting == LightingMode::Volumes {
        lc.environment = loaded.environment.as_ref().map(|p| EnvMap::load(p)).transpose()?;
    }
    let seed = a.seed.unwrap_or(loaded.field.seed);
    let scene = adapt_scene(a, o, loaded.scene, seed)?;
    let camera = match &a.camera {
        Some(name) => scene.camera(name)?,
        None => scene.cameras[0].camera,
    };
    let colliders = scene.colliders.len() as u32 + o.own_colliders;
    let with_sim = !a.no_collisions && colliders > 0;
    let shapes = scene.distinct_collider_shapes() + o.own_colliders;
    let sc = sim_config(a, &loaded.sim, colliders, shapes)?;
    if with_sim && colliders > sward::sim::MAX_COLLIDERS {
        anyhow::bail!(
            "{colliders} colliders (the scene's and --extra-colliders); at most {}",
            sward::sim::MAX_COLLIDERS
        );
    }
    let images = match cli_textures {
        Some(images) => images,
        None => scene_textures(&loaded.textures, seed, !a.look_off.contains(&LookFeature::Variety))?,
    };
    let textures = images.upload(ctx);
    let stream = match (loaded.field.stream, a.stream_radius) {
        (Some(s), Some(radius)) => Some(sward::field::stream::StreamConfig { radius, ..s }),
        (None, Some(_)) => anyhow::bail!(
            "--stream-radius needs a streamed world (--world SIZE, or stream = true in the scene's [terrain])"
        ),
        (s, None) => s,
    };
    let tiles = sward::field::tiles::TileGrid::new(&scene.terrain, loaded.field.tile_size).len();
    let can_edit = scene.ground.is_none() && tiles <= sward::field::stream::StreamConfig::MAX_SLOTS as usize;
    let config = FieldConfig {
        seed,
        stream,
        editable: loaded.field.editable || a.editable || (o.editable && can_edit),
        ..loaded.field
    };
    let field = generate_field(ctx, &scene, &config, textures.layers)?;
    let mut renderer = Renderer::new(ctx, &scene, rc)?;
    let layer_config = LayerConfig {
        field: config,
        sim: with_sim.then_some(sc),
        ..fc.layer
    };
    let mut layer = GrassLayer::from_parts(ctx, &scene, field, textures, renderer.layer_targets(), layer_config)?;
    let volumes = if a.lighting == LightingMode::Volumes {
        let volumes = bake_lighting(ctx, &scene, &lc)?;
        renderer.set_lighting(ctx, &volumes);
        layer.set_volumes(&volumes);
        Some(volumes)
    } else {
        None
    };
    if with_sim {
        add_scene_colliders(&scene, &mut layer, &sc)?;
    }
    Ok(World {
        scene,
        camera,
        layer,
        renderer,
        volumes,
    })
}

/// Generates the field and says what it holds.
fn generate_field(ctx: &GpuContext, scene: &Scene, config: &FieldConfig, layers: u32) -> Result<Field> {
    let t0 = std::time::Instant::now();
    let field = Field::generate(ctx, scene, config, layers)?;
    if let (true, Some(s)) = (config.editable && config.stream.is_none(), field.stream()) {
        println!(
            "field: {} clumps, editable: {} tiles in slots of {} clumps, {:.1} MB clump buffer, generated in {:.0} ms",
            field.resident_clumps(),
            field.tiles.len(),
            s.capacity(),
            field.clump_bytes() as f64 / 1e6,
            t0.elapsed().as_secs_f64() * 1e3
        );
        return Ok(field);
    }
    if let Some(s) = field.stream() {
        println!(
            "field: streamed over {} x {} m ({} x {} tiles), tiles within {} m of the camera: a pool of {} tile slots of {} clumps, {:.1} MB clump buffer",
            scene.terrain.size.x,
            scene.terrain.size.y,
            field.tiles.count.x,
            field.tiles.count.y,
            s.config().radius,
            s.slots(),
            s.capacity(),
            field.clump_bytes() as f64 / 1e6
        );
        return Ok(field);
    }
    println!(
        "field: {} clumps, {} tiles ({} x {}), {} octree nodes, {:.1} MB clump buffer, generated in {:.0} ms",
        field.clump_count,
        field.tiles.len(),
        field.tiles.count.x,
        field.tiles.count.y,
        field.octree.nodes.len(),
        field.clump_bytes() as f64 / 1e6,
        t0.elapsed().as_secs_f64() * 1e3
    );
    Ok(field)
}

/// The scene's scripted colliders, in order, as the layer's first colliders.
fn add_scene_colliders(scene: &Scene, layer: &mut GrassLayer, sc: &SimConfig) -> Result<()> {
    for c in &scene.colliders {
        layer.add_collider(c.shape.mesh()?)?;
    }
    let gpu = layer.simulation().map_or(0, |s| s.gpu_bytes());
    let maps = layer.simulation().map_or(0, |s| s.shape_count());
    println!(
        "collisions: {} colliders, {}x{} refined meshes, pool of {} ({:.1} MB GPU), {maps} distinct meshes ({:?}: {}³ voxel volumes, up to {}³ for {} larger shapes, {} texel cube maps)",
        scene.colliders.len(),
        sc.rows,
        sc.cols,
        sc.pool_capacity,
        gpu as f64 / 1e6,
        sc.collider_model,
        sc.volume_resolution,
        sc.fine_volume_resolution,
        sc.max_fine_shapes,
        sc.cube_resolution
    );
    Ok(())
}

fn bake_lighting(ctx: &GpuContext, scene: &Scene, lc: &LightingConfig) -> Result<LightingVolumes> {
    let volumes = sward::lighting::bake(ctx, scene, lc)?;
    println!(
        "lighting: {}x{}x{} voxels, {} directions, {:.2} MB of volumes, {}",
        volumes.resolution.x,
        volumes.resolution.y,
        volumes.resolution.z,
        lc.directions,
        volumes.bytes() as f64 / 1e6,
        if volumes.from_cache {
            "loaded from the cache".to_string()
        } else {
            format!("baked in {:.0} ms", volumes.bake_ms)
        }
    );
    Ok(volumes)
}

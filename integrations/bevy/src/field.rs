//! The grass field a Bevy app asks for ([`GrassField`]), loaded into the
//! scene sward grows it on ([`GrassScene`]).

use crate::{GrassStats, GrassWind, SharedStats};
use bevy::asset::RenderAssetUsages;
use bevy::mesh::{Indices, PrimitiveTopology};
use bevy::prelude::*;
use std::path::PathBuf;
use std::sync::Arc;

/// Where the field's terrain, layout maps, wind and lighting come from.
#[derive(Clone, Debug)]
pub enum FieldSource {
    /// sward's default meadow (the embedded `scenes/default.toml`).
    DefaultMeadow,
    /// A sward scene file (TOML; its colliders and cameras are ignored:
    /// the app's entities are the colliders).
    SceneFile(PathBuf),
    /// A scene built in code: terrain heightfield and layout maps.
    Scene(Arc<sward::Scene>),
}

/// The grass field to grow: insert it (or change it) and the plugin builds
/// the layer. Without one there is no grass.
#[derive(Resource, Clone, Debug)]
pub struct GrassField {
    /// The terrain and layout maps.
    pub source: FieldSource,
    /// Replaces the scene's seed (terrain, maps and clumps).
    pub seed: Option<u32>,
    /// Replaces the scene's density, clumps per m².
    pub density: Option<f32>,
    /// Colliders the simulation holds at most (sward's default: 32).
    pub max_colliders: Option<u32>,
    /// Every tile in a slot of its own, so [`crate::GrassEdits`] can mow,
    /// paint and erase it (a scene file's `[grass] editable` also does).
    pub editable: bool,
}

impl GrassField {
    /// sward's default meadow.
    pub fn default_meadow() -> Self {
        Self::from_source(FieldSource::DefaultMeadow)
    }

    /// A sward scene file.
    pub fn scene_file(path: impl Into<PathBuf>) -> Self {
        Self::from_source(FieldSource::SceneFile(path.into()))
    }

    fn from_source(source: FieldSource) -> Self {
        Self {
            source,
            seed: None,
            density: None,
            max_colliders: None,
            editable: false,
        }
    }

    /// This field, editable at run time ([`crate::GrassEdits`]).
    pub fn editable(self) -> Self {
        Self { editable: true, ..self }
    }

    /// Loads the scene with this field's overrides.
    pub fn load(&self) -> sward::Result<GrassScene> {
        use sward::scene::file;
        let overrides = file::Overrides {
            seed: self.seed,
            density: self.density,
            ..Default::default()
        };
        let (scene, field, sim, textures) = match &self.source {
            FieldSource::DefaultMeadow => {
                let l = file::parse(
                    file::DEFAULT_SCENE,
                    "<embedded default scene>",
                    std::path::Path::new("."),
                    &overrides,
                )?;
                (Arc::new(l.scene), l.field, l.sim, l.textures)
            }
            FieldSource::SceneFile(path) => {
                let l = file::load_with(path, &overrides)?;
                (Arc::new(l.scene), l.field, l.sim, l.textures)
            }
            FieldSource::Scene(scene) => {
                let mut field = sward::FieldConfig::default();
                field.seed = self.seed.unwrap_or(field.seed);
                field.density = self.density.unwrap_or(field.density);
                field.validate()?;
                (scene.clone(), field, sward::SimConfig::default(), Vec::new())
            }
        };
        // The scene file's clump images (read now, so a bad one is the field's error).
        let images = if textures.is_empty() {
            None
        } else {
            let paths: Vec<&std::path::Path> = textures.iter().map(|p| p.as_path()).collect();
            Some(Arc::new(sward::render::GrassImages::from_pngs(&paths)?))
        };
        let mut sim = sim;
        if let Some(n) = self.max_colliders {
            sim.max_colliders = n;
        }
        let field = sward::FieldConfig {
            editable: field.editable || self.editable,
            ..field
        };
        let config = sward::LayerConfig {
            field,
            sim: Some(sim),
            ..Default::default()
        };
        config.validate()?;
        Ok(GrassScene { scene, config, images })
    }
}

/// The loaded field: the scene sward grows the grass on (terrain, layout
/// maps, static meshes, wind, lighting) and the layer's configuration.
/// Inserted by the plugin once a [`GrassField`] has loaded; an app builds
/// its ground from it ([`terrain_mesh`]).
#[derive(Resource, Clone, Debug)]
pub struct GrassScene {
    /// The scene.
    pub scene: Arc<sward::Scene>,
    /// Generation, simulation and drawing settings.
    pub config: sward::LayerConfig,
    /// The scene file's clump images (`None`: sward's procedural ones).
    pub images: Option<Arc<sward::render::GrassImages>>,
}

pub(crate) fn build(app: &mut App) {
    app.add_systems(PreUpdate, load_field.run_if(resource_changed::<GrassField>));
}

/// Loads the field when it is inserted or changed; on an error the app
/// keeps running without grass and [`GrassStats::error`] says why.
fn load_field(
    field: Res<GrassField>,
    shared: Res<SharedStats>,
    mut wind: ResMut<GrassWind>,
    mut stats: ResMut<GrassStats>,
    mut commands: Commands,
) {
    match field.load() {
        Ok(loaded) => {
            info!(
                "sward: field of {:?} loaded ({:.0} x {:.0} m)",
                field.source, loaded.scene.terrain.size.x, loaded.scene.terrain.size.y
            );
            wind.0 = loaded.scene.wind;
            commands.insert_resource(loaded);
        }
        Err(e) => {
            let message = format!("the grass field was rejected: {e}");
            error!("sward: {message}; the app runs without grass");
            if let Ok(mut s) = shared.0.lock() {
                s.error = Some(message.clone());
            }
            stats.error = Some(message);
            commands.remove_resource::<GrassScene>();
        }
    }
}

/// A Bevy mesh of sward's terrain heightfield (at most `max_quads` quads
/// a side), positions and normals in world space.
pub fn terrain_mesh(terrain: &sward::Terrain, max_quads: u32) -> Mesh {
    terrain_mesh_with(terrain, max_quads, |_| 1.0)
}

/// [`terrain_mesh`] with vertex colours from the scene's layout and look
/// (`sward::scene::Look`): the grass floor's albedo where the extent map
/// grows grass, the soil's where it does not, blended across the extent's
/// gradient, as sward's own renderer shades its ground. Give it a
/// `StandardMaterial` with a white `base_color`; Bevy multiplies the two.
pub fn ground_mesh(scene: &sward::Scene, max_quads: u32) -> Mesh {
    let look = scene.look;
    let mut mesh = terrain_mesh_with(&scene.terrain, max_quads, |p| scene.extent_at(p));
    let colors: Vec<[f32; 4]> = match mesh.attribute(Mesh::ATTRIBUTE_COLOR) {
        Some(bevy::mesh::VertexAttributeValues::Float32x4(extent)) => extent
            .iter()
            .map(|e| look.ground_at(e[0]).extend(1.0).to_array())
            .collect(),
        _ => Vec::new(),
    };
    mesh.insert_attribute(Mesh::ATTRIBUTE_COLOR, colors);
    mesh
}

/// The terrain mesh; the extent at each vertex goes into its colour's red
/// channel until [`ground_mesh`] turns it into an albedo.
fn terrain_mesh_with(terrain: &sward::Terrain, max_quads: u32, extent: impl Fn(Vec2) -> f32) -> Mesh {
    let (vertices, indices) = terrain.mesh(max_quads, extent);
    let extents: Vec<[f32; 4]> = vertices.iter().map(|v| [v.extent, 0.0, 0.0, 1.0]).collect();
    let positions: Vec<[f32; 3]> = vertices.iter().map(|v| v.position).collect();
    let normals: Vec<[f32; 3]> = vertices.iter().map(|v| v.normal).collect();
    let uvs: Vec<[f32; 2]> = vertices
        .iter()
        .map(|v| {
            let p = (Vec2::new(v.position[0], v.position[2]) - terrain.origin) / terrain.size;
            p.to_array()
        })
        .collect();
    Mesh::new(PrimitiveTopology::TriangleList, RenderAssetUsages::default())
        .with_inserted_attribute(Mesh::ATTRIBUTE_POSITION, positions)
        .with_inserted_attribute(Mesh::ATTRIBUTE_NORMAL, normals)
        .with_inserted_attribute(Mesh::ATTRIBUTE_UV_0, uvs)
        .with_inserted_attribute(Mesh::ATTRIBUTE_COLOR, extents)
        .with_inserted_indices(Indices::U32(indices))
}

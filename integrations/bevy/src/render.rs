//! The grass layer in Bevy's render world. Per frame:
//!
//! 1. extract: the loaded field, this frame's collider changes and
//!    transforms, the clock, the wind, the sun and the ambient light;
//! 2. prepare (`Render`, `PrepareResources`): the layer made or rebuilt for
//!    the cameras' targets, colliders added, moved and removed, then the
//!    first 3D camera prepared as the layer's main view and every other as
//!    an extra view (each culled on its own);
//! 3. `RenderGraph`, before the cameras: the simulation (cube maps,
//!    collision, recover);
//! 4. `Core3d`, per camera, between the opaque and the transparent pass:
//!    occlusion culling against the camera's depth, then the grass drawn
//!    into its colour and depth with its MSAA;
//! 5. `RenderGraph`, after the cameras: the frame's statistics copied for
//!    readback, the newest arrived ones published to the main world.

use crate::collider::ColliderFrame;
use crate::edit::{GrassEdits, GrassProbe, ProbeAnswers};
use crate::field::GrassScene;
use crate::{GrassWind, NoGrass, SharedStats};
use bevy::core_pipeline::core_3d::{main_opaque_pass_3d, main_transparent_pass_3d, CORE_3D_DEPTH_FORMAT};
use bevy::core_pipeline::schedule::camera_driver;
use bevy::core_pipeline::{Core3d, Core3dSystems};
use bevy::ecs::schedule::ScheduleLabel;
use bevy::prelude::*;
use bevy::render::camera::ExtractedCamera;
use bevy::render::render_resource::{RenderPassDescriptor, StoreOp, TextureUsages};
use bevy::render::renderer::{
    RenderAdapter, RenderContext, RenderDevice, RenderGraph, RenderGraphSystems, RenderQueue, ViewQuery,
};
use bevy::render::sync_world::RenderEntity;
use bevy::render::view::{ExtractedView, Msaa, ViewDepthStencilTexture, ViewTarget};
use bevy::render::{Extract, ExtractSchedule, Render, RenderApp, RenderSystems};
use std::collections::{HashMap, HashSet};
use std::sync::Arc;
use sward::base::collider::ColliderMesh;
use sward::sim::ColliderId;
use sward::{DepthConvention, FrameInput, GrassLayer, Targets, ViewId};

pub(crate) fn build(app: &mut App, shared: SharedStats) {
    // The depth must be sampleable for occlusion culling.
    app.add_systems(PostUpdate, sampleable_depth);
    let edits = app.world().resource::<GrassEdits>().clone();
    let answers = app.world().resource::<ProbeAnswers>().clone();
    let Some(render_app) = app.get_sub_app_mut(RenderApp) else {
        return;
    };
    render_app
        .insert_resource(shared)
        .insert_resource(edits)
        .insert_resource(answers)
        .init_resource::<GrassRender>()
        .add_systems(ExtractSchedule, extract)
        .add_systems(Render, prepare.in_set(RenderSystems::PrepareResources))
        .add_systems(
            RenderGraph,
            (
                simulate.before(camera_driver),
                end_frame.after(camera_driver).in_set(RenderGraphSystems::Render),
            ),
        )
        .add_systems(
            Core3d,
            draw.after(main_opaque_pass_3d)
                .before(main_transparent_pass_3d)
                .in_set(Core3dSystems::MainPass),
        );
}

fn sampleable_depth(mut cameras: Query<&mut Camera3d, Without<NoGrass>>) {
    for mut c in &mut cameras {
        let usage = TextureUsages::from_bits_truncate(c.depth_texture_usages.0);
        if !usage.contains(TextureUsages::TEXTURE_BINDING) {
            c.depth_texture_usages = (usage | TextureUsages::TEXTURE_BINDING).into();
        }
    }
}

/// Where a camera's grass is drawn from: the layer's main view or an extra one.
#[derive(Clone, Copy, PartialEq)]
enum View {
    Main,
    Extra(ViewId),
}

/// The layer and what it was built from.
#[derive(Resource, Default)]
struct GrassRender {
    layer: Option<GrassLayer>,
    /// The field the layer (or the last failed attempt) was built from.
    built_from: Option<Arc<sward::Scene>>,
    field: Option<GrassScene>,
    /// Every live collider's mesh and transform, by main-world entity
    /// (kept across layer rebuilds).
    colliders: HashMap<Entity, (Arc<ColliderMesh>, Mat4)>,
    ids: HashMap<Entity, ColliderId>,
    warned: HashSet<Entity>,
    /// Per-camera problems already logged.
    logged: HashSet<String>,
    names: HashMap<Entity, String>,
    views: HashMap<Entity, View>,
    no_grass: HashSet<Entity>,
    /// Grass probes: entity, ground position (x, z), radius.
    probes: Vec<(Entity, Vec2, f32)>,
    frame: FrameData,
    prepared: bool,
    /// CPU time of this frame's systems so far.
    cpu: std::time::Duration,
}

/// The main world's clock, wind and light of this frame.
#[derive(Default, Clone, Copy)]
struct FrameData {
    time: f32,
    dt: f32,
    wind: sward::Wind,
    sun: Option<(Vec3, Vec3)>,
    ambient: Vec3,
}

#[allow(clippy::too_many_arguments)]
fn extract(
    mut render: ResMut<GrassRender>,
    field: Extract<Option<Res<GrassScene>>>,
    colliders: Extract<Res<ColliderFrame>>,
    time: Extract<Res<Time>>,
    wind: Extract<Res<GrassWind>>,
    suns: Extract<Query<(&DirectionalLight, &GlobalTransform)>>,
    ambient: Extract<Option<Res<GlobalAmbientLight>>>,
    no_grass: Extract<Query<RenderEntity, With<NoGrass>>>,
    probes: Extract<Query<(Entity, &GrassProbe, &GlobalTransform)>>,
) {
    render.probes = probes
        .iter()
        .map(|(e, p, t)| {
            let at = t.translation();
            (e, Vec2::new(at.x, at.z), p.radius)
        })
        .collect();
    render.field = field.as_deref().cloned();
    for (e, name, mesh) in &colliders.added {
        render.colliders.insert(*e, (mesh.clone(), Mat4::IDENTITY));
        render.names.insert(*e, name.clone());
    }
    for (e, m) in &colliders.transforms {
        if let Some(c) = render.colliders.get_mut(e) {
            c.1 = *m;
        }
    }
    for e in &colliders.removed {
        render.colliders.remove(e);
        render.warned.remove(e);
        render.names.remove(e);
    }
    render.no_grass = no_grass.iter().collect();
    render.frame = FrameData {
        time: time.elapsed_secs_wrapped(),
        // A first frame (0 s) or a long hitch: keep the step sane.
        dt: time.delta_secs().clamp(1e-4, 0.1),
        wind: wind.0,
        sun: suns.iter().next().map(|(light, t)| {
            let c = light.color.to_linear();
            (
                t.back().as_vec3(),
                Vec3::new(c.red, c.green, c.blue) * light.illuminance,
            )
        }),
        ambient: ambient.as_deref().map_or(Vec3::ZERO, |a| {
            let c = a.color.to_linear();
            Vec3::new(c.red, c.green, c.blue) * a.brightness
        }),
    };
}

/// The layer's targets for a camera: its main texture's format, Bevy's
/// depth format, its MSAA and Bevy's reverse-Z.
fn targets_of(target: &ViewTarget, msaa: &Msaa) -> Targets {
    Targets {
        color: target.main_texture_format(),
        depth: CORE_3D_DEPTH_FORMAT,
        samples: msaa.samples(),
        depth_convention: DepthConvention::ReverseZ,
    }
}

fn frame_input(view: &ExtractedView, frame: &FrameData) -> FrameInput {
    let world_from_view = view.world_from_view.to_matrix();
    FrameInput {
        view: world_from_view.inverse(),
        proj: view.clip_from_view,
        eye: view.world_from_view.translation(),
        time: frame.time,
        dt: frame.dt,
        // Trimmed billboards need the target's size in pixels.
        viewport_size: view.viewport.zw(),
        ..Default::default()
    }
}

type CameraItem<'a> = (Entity, &'a ExtractedCamera, &'a ExtractedView, &'a ViewTarget, &'a Msaa);

// A Bevy system: its parameters are the resources and queries it reads.
#[allow(clippy::too_many_arguments)]
fn prepare(
    mut render: ResMut<GrassRender>,
    device: Res<RenderDevice>,
    queue: Res<RenderQueue>,
    adapter: Res<RenderAdapter>,
    cameras: Query<CameraItem>,
    shared: Res<SharedStats>,
    edits: Res<GrassEdits>,
    answers: Res<ProbeAnswers>,
) {
    let start = std::time::Instant::now();
    render.cpu = std::time::Duration::ZERO;
    prepare_views(
        &mut render,
        &device,
        &queue,
        &adapter,
        &cameras,
        &shared,
        (&edits, &answers),
    );
    render.cpu += start.elapsed();
}

fn prepare_views(
    render: &mut GrassRender,
    device: &RenderDevice,
    queue: &RenderQueue,
    adapter: &RenderAdapter,
    cameras: &Query<CameraItem>,
    shared: &SharedStats,
    (edits, answers): (&GrassEdits, &ProbeAnswers),
) {
    render.prepared = false;
    let core3d = Core3d.intern();
    let mut cams: Vec<CameraItem> = cameras
        .iter()
        .filter(|(e, c, ..)| c.schedule == core3d && !render.no_grass.contains(e))
        .collect();
    cams.sort_by_key(|(e, c, ..)| (c.order, *e));
    let Some(&(main_entity, main_camera, main_view, main_target, main_msaa)) = cams.first() else {
        return;
    };
    let targets = targets_of(main_target, main_msaa);
    if let Err(e) = ensure_layer(render, device, queue, adapter, targets) {
        report(shared, Some(e));
        return;
    }
    if render.layer.is_some() {
        report(shared, None);
    }
    sync_colliders(render);
    let frame = render.frame;
    let state = render;
    let Some(layer) = state.layer.as_mut() else {
        return;
    };
    // Between the layer's frames: edits, then the probes' answers.
    crate::edit::apply_and_answer(layer, edits, answers, &state.probes);
    layer.set_wind(frame.wind);
    layer.set_lighting(lighting(&frame, main_camera.exposure));
    if let Err(e) = layer.prepare(&frame_input(main_view, &frame)) {
        warn_once(&mut state.logged, format!("the main camera's frame was rejected: {e}"));
        return;
    }
    let mut views = HashMap::from([(main_entity, View::Main)]);
    for &(entity, _, view, target, msaa) in &cams[1..] {
        match extra_view(layer, state.views.get(&entity).copied(), targets_of(target, msaa)) {
            Ok(id) => {
                if let Err(e) = layer.prepare_view(id, &frame_input(view, &frame)) {
                    warn_once(&mut state.logged, format!("camera {entity}: {e}"));
                }
                views.insert(entity, View::Extra(id));
            }
            Err(e) => warn_once(&mut state.logged, format!("camera {entity} draws no grass: {e}")),
        }
    }
    for (entity, view) in state.views.drain() {
        if let (View::Extra(id), false) = (view, views.contains_key(&entity)) {
            let _ = layer.remove_view(id);
        }
    }
    state.views = views;
    state.prepared = true;
}

/// The extra view of a camera, made again when its targets changed.
fn extra_view(layer: &mut GrassLayer, old: Option<View>, targets: Targets) -> sward::Result<ViewId> {
    if let Some(View::Extra(id)) = old {
        if layer.view_targets(id).is_ok_and(|t| *t == targets) {
            return Ok(id);
        }
        let _ = layer.remove_view(id);
    }
    layer.add_view(targets)
}

/// sward's lighting from Bevy's sun and ambient light, in the camera's
/// exposed units: Bevy's Lambert term divides by π, sward's does not.
fn lighting(frame: &FrameData, exposure: f32) -> sward::scene::Lighting {
    let mut l = sward::scene::Lighting::default();
    if let Some((direction, color)) = frame.sun {
        l.sun_direction = direction.normalize_or(Vec3::Y);
        l.sun_color = color * exposure / std::f32::consts::PI;
    } else {
        l.sun_color = Vec3::ZERO;
    }
    l.ambient = frame.ambient * exposure;
    // Bevy's meshes have no fog unless the app adds it; neither has the grass.
    l.fog_density = 0.0;
    l
}

/// Builds the layer for the current field (once per field: a field sward
/// rejects is reported once), or rebuilds its drawing part for new targets.
fn ensure_layer(
    render: &mut GrassRender,
    device: &RenderDevice,
    queue: &RenderQueue,
    adapter: &RenderAdapter,
    targets: Targets,
) -> Result<(), String> {
    let Some(field) = render.field.clone() else {
        render.layer = None;
        render.built_from = None;
        return Ok(());
    };
    let same_field = render.built_from.as_ref().is_some_and(|s| Arc::ptr_eq(s, &field.scene));
    if same_field {
        if let Some(layer) = render.layer.as_mut() {
            if *layer.targets() != targets {
                let config = *layer.config();
                layer
                    .reconfigure(targets, config)
                    .map_err(|e| format!("the grass cannot draw into this camera's targets: {e}"))?;
            }
        }
        return Ok(());
    }
    render.built_from = Some(field.scene.clone());
    render.layer = None;
    render.ids.clear();
    render.views.clear();
    let wgpu_adapter: &wgpu::Adapter = adapter;
    let layer = build_layer(device.wgpu_device(), queue, wgpu_adapter, &field, targets)
        .map_err(|e| format!("the grass layer could not be built: {e}"))?;
    info!(
        "sward: {} clumps in {} tiles, {} MB of GPU memory",
        layer.field().clump_count,
        layer.field().tiles.len(),
        layer.gpu_bytes() / 1_000_000
    );
    render.layer = Some(layer);
    Ok(())
}

/// The layer over `field`, with the scene file's clump images if it names any.
fn build_layer(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    adapter: &wgpu::Adapter,
    field: &GrassScene,
    targets: Targets,
) -> sward::Result<GrassLayer> {
    let Some(images) = &field.images else {
        return GrassLayer::new(device, queue, Some(adapter), &field.scene, targets, field.config);
    };
    let ctx = sward::GpuContext::from_host(device, queue, Some(adapter));
    let textures = images.upload(&ctx);
    let clumps = sward::Field::generate(&ctx, &field.scene, &field.config.field, textures.layers)?;
    GrassLayer::from_parts(&ctx, &field.scene, clumps, textures, targets, field.config)
}

/// Adds new colliders to the layer, moves every live one, removes the gone.
fn sync_colliders(render: &mut GrassRender) {
    let Some(layer) = render.layer.as_mut() else {
        return;
    };
    let gone: Vec<Entity> = render
        .ids
        .keys()
        .filter(|e| !render.colliders.contains_key(e))
        .copied()
        .collect();
    for e in gone {
        if let Some(id) = render.ids.remove(&e) {
            let _ = layer.remove_collider(id);
        }
    }
    for (e, (mesh, transform)) in &render.colliders {
        let label = || render.names.get(e).cloned().unwrap_or_else(|| format!("entity {e}"));
        let id = match render.ids.get(e) {
            Some(id) => *id,
            None => match layer.add_collider((**mesh).clone()) {
                Ok(id) => {
                    render.ids.insert(*e, id);
                    id
                }
                Err(err) => {
                    if render.warned.insert(*e) {
                        warn!("sward: GrassCollider on {} is skipped: {err}", label());
                    }
                    continue;
                }
            },
        };
        if let Err(err) = layer.set_transform(id, *transform) {
            if render.warned.insert(*e) {
                warn!("sward: GrassCollider on {} keeps its last transform: {err}", label());
            }
        }
    }
}

fn report(shared: &SharedStats, error: Option<String>) {
    if let Ok(mut s) = shared.0.lock() {
        if s.error != error {
            if let Some(e) = &error {
                error!("sward: {e}; the app runs without grass");
            }
            s.error = error;
        }
    }
}

fn warn_once(logged: &mut HashSet<String>, message: String) {
    if logged.len() < 64 && logged.insert(message.clone()) {
        warn!("sward: {message}");
    }
}

fn simulate(mut render: ResMut<GrassRender>, mut ctx: RenderContext) {
    let start = std::time::Instant::now();
    if !render.prepared {
        return;
    }
    if let Some(layer) = render.layer.as_mut() {
        if let Err(e) = layer.record_compute(ctx.command_encoder()) {
            warn!("sward: {e}");
        }
    }
    render.cpu += start.elapsed();
}

fn draw(
    view: ViewQuery<(&ExtractedCamera, &ViewTarget, &ViewDepthStencilTexture)>,
    mut render: ResMut<GrassRender>,
    mut ctx: RenderContext,
) {
    let start = std::time::Instant::now();
    record_view(view, &mut render, &mut ctx);
    render.cpu += start.elapsed();
}

fn record_view(
    view: ViewQuery<(&ExtractedCamera, &ViewTarget, &ViewDepthStencilTexture)>,
    render: &mut GrassRender,
    ctx: &mut RenderContext,
) {
    let entity = view.entity();
    let Some(&which) = render.views.get(&entity) else {
        return;
    };
    if !render.prepared {
        return;
    }
    let Some(layer) = render.layer.as_mut() else {
        return;
    };
    let (camera, target, depth) = view.into_inner();
    let depth_view: &wgpu::TextureView = depth.attachment.depth_stencil_views().attachment_view();
    let sampleable = depth.texture().usage().contains(TextureUsages::TEXTURE_BINDING);
    let encoder = ctx.command_encoder();
    let occlusion = sampleable.then_some(depth_view);
    let culled = match which {
        View::Main => layer.record_culling(encoder, occlusion),
        View::Extra(id) => layer.record_view_culling(id, encoder, occlusion),
    };
    if let Err(e) = culled {
        warn!("sward: camera {entity}: {e}");
        return;
    }
    let color = [Some(target.get_color_attachment())];
    let timestamp_writes = match which {
        View::Main => layer.render_pass_timestamps("grass draw"),
        View::Extra(_) => None,
    };
    let mut pass = encoder.begin_render_pass(&RenderPassDescriptor {
        label: Some("sward grass"),
        color_attachments: &color,
        depth_stencil_attachment: Some(depth.get_attachment(StoreOp::Store)),
        timestamp_writes,
        occlusion_query_set: None,
        multiview_mask: None,
    });
    if let Some(vp) = camera.viewport.as_ref() {
        let (p, s) = (vp.physical_position.as_vec2(), vp.physical_size.as_vec2());
        pass.set_viewport(p.x, p.y, s.x, s.y, vp.depth.start, vp.depth.end);
    }
    match which {
        View::Main => {
            if let Err(e) = layer.draw(&mut pass) {
                warn!("sward: camera {entity}: {e}");
            }
        }
        View::Extra(id) => {
            let _ = layer.draw_view(id, &mut pass);
        }
    }
}

fn end_frame(mut render: ResMut<GrassRender>, mut ctx: RenderContext, shared: Res<SharedStats>) {
    let start = std::time::Instant::now();
    let prepared = render.prepared;
    let colliders = render.ids.len();
    let Some(layer) = render.layer.as_mut() else {
        return;
    };
    if prepared {
        if let Err(e) = layer.end_frame(ctx.command_encoder()) {
            warn!("sward: {e}");
        }
    }
    let latest = layer.latest_stats();
    let cpu_ms = (render.cpu + start.elapsed()).as_secs_f64() * 1e3;
    if let Ok(mut s) = shared.0.lock() {
        s.colliders = colliders;
        s.cpu_ms = cpu_ms;
        if let Some((frame, stats)) = latest {
            s.frame = Some(frame);
            s.stats = Some(stats);
        }
    }
}

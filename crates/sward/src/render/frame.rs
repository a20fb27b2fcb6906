//! The per-frame uniform shared by the render passes.

use crate::base::wind::WindUniform;
use crate::scene::{Camera, Lighting};
use glam::Mat4;

/// Mirrors `struct Frame` in `shaders/layout.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct FrameUniform {
    /// Clip from world.
    pub view_proj: [[f32; 4]; 4],
    /// World from clip.
    pub inv_view_proj: [[f32; 4]; 4],
    /// Eye position (w unused).
    pub camera_pos: [f32; 4],
    /// Unit vector toward the sun.
    pub sun_dir: [f32; 4],
    /// Sun radiance.
    pub sun_color: [f32; 4],
    /// Ambient sky light.
    pub ambient: [f32; 4],
    /// Sky at the zenith.
    pub sky_zenith: [f32; 4],
    /// Sky at the horizon, the fog colour.
    pub sky_horizon: [f32; 4],
    /// Fog density per metre.
    pub fog_density: f32,
    /// The simulation clock (s) of the last step: lasting trails' time.
    pub sim_clock: f32,
    /// Seconds a lasting trail takes to recover (0: no trails drawn).
    pub trail_duration: f32,
    /// Padding to 16 bytes.
    pub _pad_fog: f32,
    /// Wind of this frame.
    pub wind: WindUniform,
    /// World corner of the lighting volumes.
    pub volume_min: [f32; 4],
    /// 1 / size of the lighting volumes.
    pub volume_inv_size: [f32; 4],
    /// 1 with volumes (else the constant ambient lights).
    pub volumes_on: f32,
    /// Strength of the darkening toward the clump base.
    pub self_occlusion: f32,
    /// Share of light through a blade from behind.
    pub translucency: f32,
    /// Padding.
    pub _pad_light: f32,
    /// Alpha-to-coverage: 1 with sharpened coverage, 2 plain (the texels'
    /// alpha), 0 off (the alpha test at one half).
    pub alpha_to_coverage: u32,
    /// Layers of the grass texture array.
    pub texture_layers: u32,
    /// 1 when the refined-mesh pass draws the deformed clumps.
    pub refined_drawn: u32,
    /// Refined-mesh patch samples per grid cell side.
    pub refined_samples: u32,
    /// Distance LOD: fade start, fade end, density beyond, cut-off (metres).
    pub lod: [f32; 4],
    /// 1 when the quads' instances go through the GPU-culled list.
    pub culled_list: u32,
    /// 1 when the distance LOD is on.
    pub lod_on: u32,
    /// 1 draws the refined meshes as the edges of their grid (a debug view).
    pub wireframe: u32,
    /// Lighting view: 0 shaded, 1 light only, 2 AO only (see [`crate::render::LightingView`]).
    pub lighting_view: u32,
    /// 1 when the grass passes encode sRGB themselves (a non-sRGB 8-bit
    /// target such as `Rgba8Unorm`); 0 writes linear radiance (sRGB and float targets).
    pub encode_srgb: u32,
    /// 1: the bare-ground debug view (the visible terrain painted magenta).
    pub bare_ground: u32,
    /// Quads per clump within `crossed_distance` (1: the paper's one billboard).
    pub crossed_quads: u32,
    /// Metres from the eye within which clumps get their crossed quads.
    pub crossed_distance: f32,
    /// Linear albedo of the grass floor; w 1 when the ground is shaded from the layout.
    pub floor_color: [f32; 4],
    /// Linear albedo of bare soil.
    pub soil_color: [f32; 4],
    /// Metres per colour patch (0: none), dryness, hue jitter, brightness jitter.
    pub variety: [f32; 4],
    /// Frame size in pixels (0: unknown, then no trimmed billboards).
    pub viewport: [f32; 2],
    /// 1: trimmed billboards.
    pub trim: u32,
    /// 1: sky light = baked AO x the environment's irradiance (§6.1);
    /// 0: the visibility-weighted irradiance volume.
    pub ambient_model: u32,
    /// Sun shadow map clip from world.
    pub shadow_view_proj: [[f32; 4]; 4],
    /// 1 with a shadow map, one texel, depth bias, contact spheres set.
    pub shadow: [f32; 4],
    /// Contact spheres (centre, radius).
    pub contacts: [[f32; 4]; crate::render::shadow::MAX_CONTACTS],
    /// The unoccluded environment's L1 SH, red, green, blue.
    pub environment_sh: [[f32; 4]; 3],
    /// The centre of a sky around a ground mesh (w 1), or world up (w 0):
    /// the flat ambient and the blades' contact occlusion come from the
    /// local up, and `--ambient paper` turns the environment's zenith to it.
    /// The scene's sky; bound volumes set their bake's.
    pub sky_centre: [f32; 4],
}

impl FrameUniform {
    /// The uniform for a camera, lighting and wind.
    pub fn new(
        camera: &Camera,
        aspect: f32,
        lighting: &Lighting,
        wind: WindUniform,
        alpha_to_coverage: bool,
        layers: u32,
    ) -> Self {
        Self::from_view_proj(
            camera.view_proj(aspect),
            camera.eye,
            lighting,
            wind,
            alpha_to_coverage,
            layers,
        )
    }

    /// The uniform for a host's camera: clip from world `vp` (any depth
    /// convention, finite or infinite far plane) and the eye.
    pub fn from_view_proj(
        vp: Mat4,
        eye: glam::Vec3,
        lighting: &Lighting,
        wind: WindUniform,
        alpha_to_coverage: bool,
        layers: u32,
    ) -> Self {
        let v4 = |v: glam::Vec3| v.extend(0.0).to_array();
        Self {
            view_proj: vp.to_cols_array_2d(),
            inv_view_proj: vp.inverse().to_cols_array_2d(),
            camera_pos: eye.extend(1.0).to_array(),
            sun_dir: v4(lighting.sun_direction.normalize()),
            sun_color: v4(lighting.sun_color),
            ambient: v4(lighting.ambient),
            sky_zenith: v4(lighting.sky_zenith),
            sky_horizon: v4(lighting.sky_horizon),
            fog_density: lighting.fog_density,
            wind,
            volume_min: [0.0; 4],
            volume_inv_size: [0.0; 4],
            self_occlusion: 0.6,
            translucency: 0.45,
            alpha_to_coverage: alpha_to_coverage as u32,
            texture_layers: layers,
            sky_centre: sky_centre(lighting.sky),
            ..Default::default()
        }
    }

    /// Sets the sun shadow map's fields (`None`: no shadow map).
    pub fn set_shadow(&mut self, frame: Option<&crate::render::shadow::ShadowFrame>) {
        let Some(f) = frame else {
            self.shadow = [0.0; 4];
            return;
        };
        self.shadow_view_proj = f.light_view_proj.to_cols_array_2d();
        self.shadow = [1.0, f.texel, f.bias, f.contact_count as f32];
        self.contacts = f.contacts.map(|c| c.to_array());
    }

    /// Sets the ground colours and colour variety.
    pub fn set_look(&mut self, look: &crate::scene::Look) {
        self.floor_color = look.floor_color.extend(look.ground as u32 as f32).to_array();
        self.soil_color = look.soil_color.extend(0.0).to_array();
        self.variety = [look.patch_size, look.dryness, look.hue_jitter, look.brightness_jitter];
    }

    /// The view-projection matrix.
    pub fn view_proj(&self) -> Mat4 {
        Mat4::from_cols_array_2d(&self.view_proj)
    }
}

/// [`FrameUniform::sky_centre`] of `sky`: world up for [`Sky::Above`] and
/// for a centre that is not finite (which the lighting bake refuses).
fn sky_centre(sky: crate::scene::Sky) -> [f32; 4] {
    match sky {
        crate::scene::Sky::Around { centre } if centre.is_finite() => centre.extend(1.0).to_array(),
        _ => [0.0; 4],
    }
}

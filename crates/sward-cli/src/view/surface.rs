//! The window and its surface: a GPU context that can present to it, the
//! swap-chain configuration (size, vsync), and each frame's presentation:
//! the blit of the rendered frame, then egui on top.

use super::blit::Blit;
use anyhow::{bail, Context, Result};
use std::sync::Arc;
use sward::GpuContext;
use winit::event_loop::ActiveEventLoop;
use winit::window::Window;

/// The window and what presents to it.
pub struct Surface {
    /// The window.
    pub window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    modes: Vec<wgpu::PresentMode>,
    blit: Blit,
    egui: egui_wgpu::Renderer,
}

/// What egui drew this frame, ready to paint.
pub struct Overlay {
    /// Tessellated shapes.
    pub jobs: Vec<egui::ClippedPrimitive>,
    /// Font and image updates.
    pub textures: egui::TexturesDelta,
    /// Physical pixels per egui point.
    pub pixels_per_point: f32,
}

/// Opens a `width` x `height` window and a GPU context that presents to it.
/// Backends as `GpuContext::new_headless`: `WGPU_BACKEND` if set, else
/// Vulkan/Metal/DX12, then GL only when those have no adapter.
pub fn open(event_loop: &ActiveEventLoop, size: (u32, u32), vsync: bool) -> Result<(GpuContext, Surface)> {
    let attrs = Window::default_attributes()
        .with_title("sward view")
        .with_inner_size(winit::dpi::PhysicalSize::new(size.0, size.1));
    let window = Arc::new(event_loop.create_window(attrs).context("creating the window")?);
    let tries = match wgpu::Backends::from_env() {
        Some(b) => vec![b],
        None => vec![wgpu::Backends::PRIMARY, wgpu::Backends::all()],
    };
    let mut found = None;
    for backends in tries {
        let mut desc =
            wgpu::InstanceDescriptor::new_with_display_handle_from_env(Box::new(event_loop.owned_display_handle()));
        desc.backends = backends;
        let instance = wgpu::Instance::new(desc);
        let surface = instance
            .create_surface(window.clone())
            .context("creating the window's GPU surface")?;
        match GpuContext::for_surface(&instance, &surface) {
            Ok(ctx) => {
                found = Some((ctx, surface));
                break;
            }
            Err(e @ sward::Error::NoAdapter { .. }) => log::info!("{e}; trying more backends"),
            Err(e) => return Err(e.into()),
        }
    }
    let Some((ctx, surface)) = found else {
        bail!("no GPU adapter can present to the window; on a machine without a GPU install Mesa's lavapipe (Debian: mesa-vulkan-drivers)");
    };
    let adapter = ctx.adapter.as_ref().context("the viewer's context has its adapter")?;
    let caps = surface.get_capabilities(adapter);
    let format = caps
        .formats
        .iter()
        .copied()
        .find(|f| f.is_srgb())
        .or(caps.formats.first().copied())
        .context("the window surface offers no texture format")?;
    let (w, h) = (window.inner_size().width.max(1), window.inner_size().height.max(1));
    let mut config = surface
        .get_default_config(adapter, w, h)
        .context("the window surface cannot be configured on this adapter")?;
    config.format = format;
    config.present_mode = wgpu::PresentMode::Fifo;
    if caps.alpha_modes.contains(&wgpu::CompositeAlphaMode::Opaque) {
        config.alpha_mode = wgpu::CompositeAlphaMode::Opaque;
    }
    let mut s = Surface {
        blit: Blit::new(&ctx.device, format),
        egui: egui_wgpu::Renderer::new(&ctx.device, format, egui_wgpu::RendererOptions::default()),
        modes: caps.present_modes,
        window,
        surface,
        config,
    };
    s.configure(&ctx)?;
    if !vsync {
        s.set_vsync(&ctx, false)?;
    }
    Ok((ctx, s))
}

impl Surface {
    fn configure(&mut self, ctx: &GpuContext) -> Result<()> {
        ctx.checked("configuring the window surface", || {
            self.surface.configure(&ctx.device, &self.config)
        })?;
        Ok(())
    }

    /// Surface size in pixels.
    pub fn size(&self) -> (u32, u32) {
        (self.config.width, self.config.height)
    }

    /// Follows a resized window; a zero size (minimised) is skipped.
    pub fn resize(&mut self, ctx: &GpuContext, width: u32, height: u32) -> Result<()> {
        if width == 0 || height == 0 || (width, height) == self.size() {
            return Ok(());
        }
        self.config.width = width;
        self.config.height = height;
        self.configure(ctx)
    }

    /// The present mode in use.
    pub fn present_mode(&self) -> wgpu::PresentMode {
        self.config.present_mode
    }

    /// Vsync on (Fifo) or off (Immediate, else Mailbox). Returns what happened,
    /// for the HUD; without a mode that does not wait, it says so and keeps Fifo.
    pub fn set_vsync(&mut self, ctx: &GpuContext, on: bool) -> Result<String> {
        let mode = if on {
            Some(wgpu::PresentMode::Fifo)
        } else {
            [wgpu::PresentMode::Immediate, wgpu::PresentMode::Mailbox]
                .into_iter()
                .find(|m| self.modes.contains(m))
        };
        let Some(mode) = mode else {
            return Ok(format!(
                "vsync cannot be turned off: the surface offers only {:?}",
                self.modes
            ));
        };
        self.config.present_mode = mode;
        self.configure(ctx)?;
        Ok(format!("vsync {} ({mode:?})", if on { "on" } else { "off" }))
    }

    /// Draws `frame` over the whole window, then `overlay`, and presents.
    /// A frame the surface cannot take now (occluded, outdated) is skipped;
    /// egui's texture changes are applied either way (they are deltas).
    pub fn present(&mut self, ctx: &GpuContext, frame: &wgpu::TextureView, mut overlay: Overlay) -> Result<()> {
        for (id, deltas) in overlay.textures.set.drain() {
            for delta in &deltas {
                self.egui.update_texture(&ctx.device, &ctx.queue, id, delta);
            }
        }
        let free: Vec<egui::TextureId> = overlay.textures.free.drain().collect();
        let result = self.draw(ctx, frame, &overlay);
        for id in &free {
            self.egui.free_texture(id);
        }
        result
    }

    fn draw(&mut self, ctx: &GpuContext, frame: &wgpu::TextureView, overlay: &Overlay) -> Result<()> {
        let (texture, suboptimal) = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t) => (t, false),
            wgpu::CurrentSurfaceTexture::Suboptimal(t) => (t, true),
            wgpu::CurrentSurfaceTexture::Timeout | wgpu::CurrentSurfaceTexture::Occluded => return Ok(()),
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => return self.configure(ctx),
            wgpu::CurrentSurfaceTexture::Validation => bail!("the window surface reported a validation error"),
        };
        let view = texture.texture.create_view(&wgpu::TextureViewDescriptor {
            label: Some("sward view surface texture view"),
            ..Default::default()
        });
        let mut enc = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("sward view present"),
        });
        self.blit.draw(&ctx.device, &mut enc, frame, &view);
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [self.config.width, self.config.height],
            pixels_per_point: overlay.pixels_per_point,
        };
        let extra = self
            .egui
            .update_buffers(&ctx.device, &ctx.queue, &mut enc, &overlay.jobs, &screen);
        if !overlay.jobs.is_empty() {
            let mut pass = enc
                .begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("sward view HUD pass"),
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view: &view,
                        depth_slice: None,
                        resolve_target: None,
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Load,
                            store: wgpu::StoreOp::Store,
                        },
                    })],
                    depth_stencil_attachment: None,
                    timestamp_writes: None,
                    occlusion_query_set: None,
                    multiview_mask: None,
                })
                .forget_lifetime();
            self.egui.render(&mut pass, &overlay.jobs, &screen);
        }
        ctx.queue.submit(extra.into_iter().chain([enc.finish()]));
        self.window.pre_present_notify();
        ctx.queue.present(texture);
        if suboptimal {
            self.configure(ctx)?;
        }
        Ok(())
    }
}

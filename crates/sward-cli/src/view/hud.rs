//! The heads-up display (egui): frame rate and times, GPU ms per pass,
//! culling and collision counters, the switches' states and the key list.

use super::input::KEY_LIST;
use super::stats::Record;
use sward::render::LightingView;

/// What the HUD shows besides the frame record.
pub struct Hud<'a> {
    /// The last frame's numbers.
    pub record: &'a Record,
    /// Tile overlay on.
    pub tiles: bool,
    /// Wireframe view on.
    pub wireframe: bool,
    /// Lighting view.
    pub lighting: LightingView,
    /// The latest status message (a switch's effect, or why it did nothing).
    pub message: &'a str,
    /// Whether a script drives the viewer.
    pub scripted: bool,
    /// The brush's tool ("off", "mow", "paint", "erase").
    pub brush: &'static str,
    /// The grass query under the cursor, when it points at the terrain.
    pub query: Option<String>,
}

fn on(b: bool) -> &'static str {
    if b {
        "on"
    } else {
        "off"
    }
}

/// Human name of a lighting view.
pub fn lighting_name(v: LightingView) -> &'static str {
    match v {
        LightingView::Shaded => "shaded",
        LightingView::Light => "light only",
        LightingView::Occlusion => "AO only",
    }
}

/// Render passes first, in frame order, then the simulation's.
const PASS_ORDER: &[&str] = &[
    "clear",
    "meshes",
    "terrain depth",
    "grass quads",
    "refined meshes",
    "terrain",
    "sky + resolve",
    "cube maps",
    "collision",
    "recover",
];
const SIM_PASSES: &[&str] = &["cube maps", "collision", "recover"];

/// "name ms, name ms" of the simulation passes (`sim`) or the render passes, in frame order (unknown
/// names last), and their sum.
fn passes(r: &Record, sim: bool) -> (String, f64) {
    let mut v: Vec<(&String, &f64)> = r
        .gpu_ms
        .iter()
        .filter(|(k, _)| SIM_PASSES.contains(&k.as_str()) == sim)
        .collect();
    v.sort_by_key(|(k, _)| PASS_ORDER.iter().position(|p| p == k).unwrap_or(PASS_ORDER.len()));
    let text: Vec<String> = v.iter().map(|(k, ms)| format!("{k} {ms:.2}")).collect();
    (text.join(", "), v.iter().map(|(_, ms)| **ms).sum())
}

/// The HUD's lines.
pub fn lines(h: &Hud) -> Vec<String> {
    let r = h.record;
    let mut out = vec![
        format!(
            "{:.1} fps | CPU {:.1} ms per frame (median {:.1})",
            r.fps, r.cpu_frame_ms, r.cpu_frame_ms_median
        ),
        format!(
            "frame {}, t {:.2} s, {}",
            r.frame,
            r.time,
            if r.paused {
                "paused".to_string()
            } else {
                format!("time x{}", r.time_scale)
            }
        ),
    ];
    if r.gpu_ms.is_empty() {
        out.push("GPU ms: no timestamp queries on this adapter".into());
    } else {
        let (render, total) = passes(r, false);
        out.push(format!("GPU ms {total:.2}: {render}"));
        let (sim, total) = passes(r, true);
        if !sim.is_empty() {
            out.push(format!("sim GPU ms {total:.2}: {sim}"));
        }
    }
    out.push(format!(
        "clumps drawn {} / {}, {} tiles visible",
        r.drawn_clumps, r.clumps, r.visible_tiles
    ));
    if r.collisions {
        out.push(format!(
            "tiles {} colliding, {} recovering",
            r.colliding_tiles, r.recovering_tiles
        ));
        out.push(format!(
            "clumps {} tested, {} in contact, {} deformed",
            r.clumps_tested, r.contacts, r.deformed_clumps
        ));
        out.push(format!(
            "pool {} / {} ({:.2} %), overflow {}",
            r.deformed_clumps,
            r.pool_capacity,
            r.pool_occupancy * 100.0,
            r.pool_overflow
        ));
    } else {
        out.push("no collision system (no collider)".into());
    }
    out.push(format!(
        "MSAA {}x, A2C {}, vsync {} ({})",
        r.msaa,
        on(r.alpha_to_coverage),
        on(r.present_mode == "Fifo" || r.present_mode == "FifoRelaxed"),
        r.present_mode
    ));
    out.push(format!(
        "tiles {}, wireframe {}, lighting {}, brush {} (B)",
        on(h.tiles),
        on(h.wireframe),
        lighting_name(h.lighting),
        h.brush
    ));
    if let Some(q) = &h.query {
        out.push(q.clone());
    }
    out.push(format!(
        "{}x{} frame, {}x{} window{}",
        r.frame_size[0],
        r.frame_size[1],
        r.window[0],
        r.window[1],
        if h.scripted { ", scripted" } else { "" }
    ));
    if let Some(b) = r.ball {
        out.push(format!("ball at {:.1}, {:.1}, {:.1}", b[0], b[1], b[2]));
    }
    if !h.message.is_empty() {
        out.push(h.message.to_string());
    }
    out
}

/// Gives egui its fonts: Hack for the HUD's monospace text, Ubuntu Light
/// for the window title (egui's default fonts, from `epaint_default_fonts`).
pub fn install_fonts(ctx: &egui::Context) {
    use egui::{FontData, FontFamily};
    let data = |bytes| std::sync::Arc::new(FontData::from_static(bytes));
    let mut fonts = egui::FontDefinitions::default();
    fonts
        .font_data
        .insert("Hack".into(), data(epaint_default_fonts::HACK_REGULAR));
    fonts
        .font_data
        .insert("Ubuntu-Light".into(), data(epaint_default_fonts::UBUNTU_LIGHT));
    fonts
        .families
        .insert(FontFamily::Monospace, vec!["Hack".into(), "Ubuntu-Light".into()]);
    fonts
        .families
        .insert(FontFamily::Proportional, vec!["Ubuntu-Light".into(), "Hack".into()]);
    ctx.set_fonts(fonts);
}

/// Draws the HUD window.
pub fn show(ctx: &egui::Context, h: &Hud) {
    egui::Window::new("sward view")
        .default_pos([8.0, 8.0])
        .resizable(false)
        .show(ctx, |ui| {
            for line in lines(h) {
                ui.label(egui::RichText::new(line).monospace().size(11.0));
            }
            egui::CollapsingHeader::new("keys (H hides the HUD)")
                .default_open(false)
                .show(ui, |ui| {
                    ui.label(egui::RichText::new(KEY_LIST).monospace().size(10.0));
                });
        });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_show_counters_and_switches() {
        let mut record = Record {
            frame: 12,
            collisions: true,
            deformed_clumps: 345,
            pool_capacity: 1000,
            pool_occupancy: 0.345,
            msaa: 4,
            alpha_to_coverage: true,
            present_mode: "Immediate".into(),
            time_scale: 0.5,
            ..Default::default()
        };
        record.gpu_ms.insert("grass quads".into(), 1.25);
        record.gpu_ms.insert("terrain".into(), 0.5);
        record.gpu_ms.insert("collision".into(), 0.25);
        let hud = Hud {
            record: &record,
            tiles: true,
            wireframe: false,
            lighting: LightingView::Occlusion,
            message: "vsync off",
            scripted: false,
            brush: "mow",
            query: Some("grass at 1.0, 2.0: 24.0 clumps/m², 0.40 m tall, 3 % deformed".into()),
        };
        let text = lines(&hud).join("\n");
        for want in [
            "345 deformed",
            "brush mow (B)",
            "24.0 clumps/m²",
            "pool 345 / 1000 (34.50 %)",
            "GPU ms 1.75: grass quads 1.25, terrain 0.50\n",
            "sim GPU ms 0.25: collision 0.25\n",
            "MSAA 4x, A2C on, vsync off (Immediate)",
            "tiles on, wireframe off, lighting AO only",
            "time x0.5",
            "vsync off",
        ] {
            assert!(text.contains(want), "{want:?} missing in\n{text}");
        }
    }
}

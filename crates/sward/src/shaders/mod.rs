//! WGSL sources. Each kernel lives in its own file and names the shared
//! modules it uses (data layouts, wind, clump pose…) with `#import
//! file.wgsl` lines; [`Kernel::source`] resolves them, so every pass uses
//! the same wind function and the same structs. `constants.wgsl` is made
//! from [`constants`], where the constants shared with Rust are defined.

pub mod constants;

/// Shared structs and hashes.
pub const LAYOUT: &str = include_str!("layout.wgsl");
/// Paper §5 wind, shared by every pass that poses a clump.
pub const WIND: &str = include_str!("wind.wgsl");
/// The clump's quad and its wind pose.
pub const POSE: &str = include_str!("pose.wgsl");
/// Work chunks of the collision and recover passes.
pub const CHUNKS: &str = include_str!("chunks.wgsl");
/// Bilinear heightfield lookup.
pub const HEIGHTFIELD: &str = include_str!("heightfield.wgsl");
/// Collision records, cube-map faces and refined-mesh helpers (§5).
pub const COLLISION: &str = include_str!("collision.wgsl");
/// Signed distance volumes: voxel geometry, nearest point and winding.
pub const DISTANCE_VOLUME: &str = include_str!("distance_volume.wgsl");
/// §6.1 volume lighting: AO, irradiance SH, two-sided grass light.
pub const LIGHTING: &str = include_str!("lighting.wgsl");
/// Up and the turned environment of a sky around a ground mesh.
pub const SKY_FRAME: &str = include_str!("sky_frame.wgsl");
/// Colour field, clump variety and ground albedo (scene `[look]`).
pub const LOOK: &str = include_str!("look.wgsl");
/// Two-sided vertex light and clump-texture shading (§6).
pub const GRASS_SHADING: &str = include_str!("grass_shading.wgsl");
/// Distance LOD shared by the cull kernel and the quad vertex stage.
pub const LOD: &str = include_str!("lod.wgsl");
/// Structs of the GPU visibility passes.
pub const CULL: &str = include_str!("cull.wgsl");
/// The lasting trail a refined mesh leaves (collision and recover passes).
pub const TRAIL_MESH: &str = include_str!("trail_mesh.wgsl");
/// Levels of detail of the refined meshes (cull and draw).
pub const REFINED_LOD: &str = include_str!("refined_lod.wgsl");
/// The generation kernels' parameters, candidate attributes and accept scan.
pub const CLUMP_GEN: &str = include_str!("clump_gen.wgsl");

/// A WGSL entry file; its `#import` lines name the shared modules it uses.
#[derive(Clone, Copy, Debug)]
pub struct Kernel {
    /// File name, for labels and error messages.
    pub name: &'static str,
    /// The file's own text.
    pub body: &'static str,
}

impl Kernel {
    /// The complete WGSL: every imported module once (depth first, before
    /// the first file that imports it), then the body, `#import` lines removed.
    pub fn source(&self) -> String {
        resolve_imports(self.body, &|name| module_text(name))
            .unwrap_or_else(|e| panic!("{}: {e} (the embedded shaders are checked by the tests)", self.name))
    }

    /// Compiles the kernel on `device`.
    pub fn module(&self, device: &wgpu::Device) -> wgpu::ShaderModule {
        device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(self.name),
            source: wgpu::ShaderSource::Wgsl(self.source().into()),
        })
    }
}

/// §4 generation of the clumps of each tile.
pub const GENERATE: Kernel = Kernel {
    name: "generate.wgsl",
    body: include_str!("generate.wgsl"),
};
/// §4 on a ground mesh: clumps placed over its triangles by area.
pub const GENERATE_MESH: Kernel = Kernel {
    name: "generate_mesh.wgsl",
    body: include_str!("generate_mesh.wgsl"),
};
/// The sun shadow map of colliders and static meshes (depth only).
pub const SHADOW: Kernel = Kernel {
    name: "shadow.wgsl",
    body: include_str!("shadow.wgsl"),
};
/// §6 instanced quads of the undeformed clumps (or trimmed billboards).
pub const GRASS: Kernel = Kernel {
    name: "grass.wgsl",
    body: include_str!("grass.wgsl"),
};
/// Terrain mesh.
pub const TERRAIN: Kernel = Kernel {
    name: "terrain.wgsl",
    body: include_str!("terrain.wgsl"),
};
/// Sky background.
pub const SKY: Kernel = Kernel {
    name: "sky.wgsl",
    body: include_str!("sky.wgsl"),
};
/// Test kernel: wind pose of clumps.
pub const POSE_PROBE: Kernel = Kernel {
    name: "pose_probe.wgsl",
    body: include_str!("pose_probe.wgsl"),
};

/// §5.2 one face of a distance cube map.
pub const CUBEMAP: Kernel = Kernel {
    name: "cubemap.wgsl",
    body: include_str!("cubemap.wgsl"),
};
/// Issue 31: the signed distance volume of a collider shape.
pub const DISTANCE_VOLUME_BAKE: Kernel = Kernel {
    name: "distance_volume_bake.wgsl",
    body: include_str!("distance_volume_bake.wgsl"),
};
/// §5.2-5.4 collision pass.
pub const COLLIDE: Kernel = Kernel {
    name: "collide.wgsl",
    body: include_str!("collide.wgsl"),
};
/// §5.5 recover pass.
pub const RECOVER: Kernel = Kernel {
    name: "recover.wgsl",
    body: include_str!("recover.wgsl"),
};
/// Runtime edits: refined meshes of regenerated tiles back to the pool.
pub const RELEASE_SLOTS: Kernel = Kernel {
    name: "release_slots.wgsl",
    body: include_str!("release_slots.wgsl"),
};
/// Grass queries: deformed clumps per octree leaf.
pub const COUNT_DEFORMED: Kernel = Kernel {
    name: "count_deformed.wgsl",
    body: include_str!("count_deformed.wgsl"),
};
/// §6 refined meshes of deformed clumps.
pub const REFINED: Kernel = Kernel {
    name: "refined.wgsl",
    body: include_str!("refined.wgsl"),
};
/// Collider and static meshes.
pub const COLLIDER: Kernel = Kernel {
    name: "collider.wgsl",
    body: include_str!("collider.wgsl"),
};

/// Debug lines (tile states).
pub const DEBUG_LINES: Kernel = Kernel {
    name: "debug_lines.wgsl",
    body: include_str!("debug_lines.wgsl"),
};

/// §6.1 bake of the AO and irradiance volumes.
pub const BAKE: Kernel = Kernel {
    name: "bake.wgsl",
    body: include_str!("bake.wgsl"),
};

/// Test kernel: SH irradiance evaluation.
pub const SH_PROBE: Kernel = Kernel {
    name: "sh_probe.wgsl",
    body: include_str!("sh_probe.wgsl"),
};
/// Test kernel: the sky light of the ambient models (`sky_sample`).
pub const SKY_PROBE: Kernel = Kernel {
    name: "sky_probe.wgsl",
    body: include_str!("sky_probe.wgsl"),
};

/// Level 0 of the hierarchical depth pyramid (occlusion culling).
pub const HIZ_SEED: Kernel = Kernel {
    name: "hiz_seed.wgsl",
    body: include_str!("hiz_seed.wgsl"),
};
/// One reduction level of the hierarchical depth pyramid.
pub const HIZ_REDUCE: Kernel = Kernel {
    name: "hiz_reduce.wgsl",
    body: include_str!("hiz_reduce.wgsl"),
};
/// Per-tile and per-clump GPU culling into the quads' indirect draw.
pub const CULL_CLUMPS: Kernel = Kernel {
    name: "cull_clumps.wgsl",
    body: include_str!("cull_clumps.wgsl"),
};
/// GPU culling of the refined meshes into their indirect draw.
pub const CULL_REFINED: Kernel = Kernel {
    name: "cull_refined.wgsl",
    body: include_str!("cull_refined.wgsl"),
};

/// The text of shared module `name` (`constants.wgsl` is generated).
pub fn module_text(name: &str) -> Option<String> {
    if name == "constants.wgsl" {
        return Some(constants::wgsl());
    }
    MODULES.iter().find(|(n, _)| *n == name).map(|(_, t)| t.to_string())
}

/// `body` with its `#import` lines resolved through `lookup` (module name
/// to text): each module once, its own imports first. An unknown module is
/// an error naming it.
pub fn resolve_imports(body: &str, lookup: &dyn Fn(&str) -> Option<String>) -> Result<String, String> {
    fn visit(
        text: &str,
        lookup: &dyn Fn(&str) -> Option<String>,
        seen: &mut Vec<String>,
        out: &mut String,
    ) -> Result<(), String> {
        for line in text.lines() {
            if let Some(name) = import_of(line) {
                if !seen.iter().any(|s| s == name) {
                    seen.push(name.to_string());
                    let module = lookup(name).ok_or_else(|| format!("#import {name}: no such module"))?;
                    visit(&module, lookup, seen, out)?;
                }
            }
        }
        for line in text.lines().filter(|l| import_of(l).is_none()) {
            out.push_str(line);
            out.push('\n');
        }
        Ok(())
    }
    let mut out = String::new();
    visit(body, lookup, &mut Vec::new(), &mut out)?;
    Ok(out)
}

/// The module an `#import name` line names.
pub fn import_of(line: &str) -> Option<&str> {
    line.trim().strip_prefix("#import ").map(str::trim)
}

/// The shared modules by file name: what kernels import.
pub const MODULES: &[(&str, &str)] = &[
    ("layout.wgsl", LAYOUT),
    ("wind.wgsl", WIND),
    ("pose.wgsl", POSE),
    ("chunks.wgsl", CHUNKS),
    ("heightfield.wgsl", HEIGHTFIELD),
    ("collision.wgsl", COLLISION),
    ("distance_volume.wgsl", DISTANCE_VOLUME),
    ("sky_frame.wgsl", SKY_FRAME),
    ("lighting.wgsl", LIGHTING),
    ("look.wgsl", LOOK),
    ("grass_shading.wgsl", GRASS_SHADING),
    ("lod.wgsl", LOD),
    ("cull.wgsl", CULL),
    ("refined_lod.wgsl", REFINED_LOD),
    ("trail_mesh.wgsl", TRAIL_MESH),
    ("clump_gen.wgsl", CLUMP_GEN),
];

/// Every kernel, for validation tests (a test checks that every `.wgsl`
/// file of this folder is a kernel here or a module in [`MODULES`]).
pub const ALL: &[Kernel] = &[
    GENERATE,
    GENERATE_MESH,
    GRASS,
    SHADOW,
    TERRAIN,
    SKY,
    POSE_PROBE,
    CUBEMAP,
    DISTANCE_VOLUME_BAKE,
    COLLIDE,
    RECOVER,
    RELEASE_SLOTS,
    COUNT_DEFORMED,
    REFINED,
    COLLIDER,
    DEBUG_LINES,
    HIZ_SEED,
    HIZ_REDUCE,
    CULL_CLUMPS,
    CULL_REFINED,
    BAKE,
    SH_PROBE,
    SKY_PROBE,
];

//! Ground meshes from glTF 2.0 (`.gltf` with external or embedded buffers,
//! `.glb`): every triangle primitive of the default scene (or, without
//! scenes, of every mesh), placed by its node's world transform.

use super::ground_mesh::GroundMesh;
use crate::error::{Error, Result};
use base64::Engine;
use glam::{Mat4, Vec2, Vec3};
use std::path::Path;

/// Loads `path` (`.gltf` or `.glb`) as one ground mesh. Texture
/// coordinates (`TEXCOORD_0`) and normals (`NORMAL`, placed by the node's
/// transform; all dropped, with a warning, if one is zero) are each kept
/// when every primitive has them; glTF's (0, 0)
/// is already the image's top-left, the maps' first texel.
pub fn load(path: &Path) -> Result<GroundMesh> {
    let name = path.display().to_string();
    let bad = |reason: String| Error::InvalidGroundMesh {
        mesh: name.clone(),
        reason,
    };
    let bytes = std::fs::read(path).map_err(|reason| Error::Io {
        path: path.to_path_buf(),
        reason,
    })?;
    let gltf = gltf::Gltf::from_slice(&bytes).map_err(|e| bad(format!("not valid glTF: {e}")))?;
    let buffers = gltf
        .buffers()
        .map(|b| buffer_data(&b, gltf.blob.as_deref(), path).map_err(&bad))
        .collect::<Result<Vec<_>>>()?;
    let mut parts = Parts::default();
    match gltf.default_scene().or_else(|| gltf.scenes().next()) {
        Some(scene) => {
            for node in scene.nodes() {
                parts.node(&node, Mat4::IDENTITY, &buffers).map_err(&bad)?;
            }
        }
        None => {
            for mesh in gltf.meshes() {
                parts.mesh(&mesh, Mat4::IDENTITY, &buffers).map_err(&bad)?;
            }
        }
    }
    let every = |n: usize| n == parts.primitives && parts.primitives > 0;
    let uvs = every(parts.with_uvs).then_some(parts.uvs);
    let mut normals = every(parts.with_normals).then_some(parts.normals);
    // A bad normal only costs the file its normals (they are optional).
    if let Some(i) = normals.as_ref().and_then(|n| n.iter().position(|n| *n == Vec3::ZERO)) {
        log::warn!("ground mesh {name}: its NORMALs are not used (vertex {i}'s is zero or not finite); they come from the faces");
        normals = None;
    }
    let mesh = GroundMesh::new(&name, parts.positions, uvs, parts.indices)?;
    match normals {
        Some(n) => mesh.with_normals(n),
        None => Ok(mesh),
    }
}

/// A buffer's bytes: the `.glb` blob, a `data:` URI or a file beside `path`.
fn buffer_data(b: &gltf::Buffer, blob: Option<&[u8]>, path: &Path) -> std::result::Result<Vec<u8>, String> {
    let data = match b.source() {
        gltf::buffer::Source::Bin => blob
            .ok_or_else(|| format!("buffer {} is the binary chunk, which the file lacks", b.index()))?
            .to_vec(),
        gltf::buffer::Source::Uri(uri) if uri.starts_with("data:") => {
            let encoded = uri
                .split_once(";base64,")
                .ok_or_else(|| format!("buffer {}: a data URI that is not base64", b.index()))?
                .1;
            base64::engine::general_purpose::STANDARD
                .decode(encoded)
                .map_err(|e| format!("buffer {}: bad base64: {e}", b.index()))?
        }
        gltf::buffer::Source::Uri(uri) => {
            let file = path.parent().unwrap_or(Path::new(".")).join(uri);
            std::fs::read(&file).map_err(|e| format!("buffer {} ({}): {e}", b.index(), file.display()))?
        }
    };
    if data.len() < b.length() {
        return Err(format!(
            "buffer {} holds {} bytes, the file says {}",
            b.index(),
            data.len(),
            b.length()
        ));
    }
    Ok(data)
}

/// The triangles gathered so far.
#[derive(Default)]
struct Parts {
    positions: Vec<Vec3>,
    uvs: Vec<Vec2>,
    normals: Vec<Vec3>,
    indices: Vec<u32>,
    primitives: usize,
    with_uvs: usize,
    with_normals: usize,
}

impl Parts {
    fn node(&mut self, node: &gltf::Node, parent: Mat4, buffers: &[Vec<u8>]) -> std::result::Result<(), String> {
        let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
        if let Some(mesh) = node.mesh() {
            self.mesh(&mesh, world, buffers)?;
        }
        for child in node.children() {
            self.node(&child, world, buffers)?;
        }
        Ok(())
    }

    /// The triangle primitives of `mesh` (points and lines are not ground).
    fn mesh(&mut self, mesh: &gltf::Mesh, world: Mat4, buffers: &[Vec<u8>]) -> std::result::Result<(), String> {
        for p in mesh.primitives().filter(|p| p.mode() == gltf::mesh::Mode::Triangles) {
            let reader = p.reader(|b| buffers.get(b.index()).map(Vec::as_slice));
            let base = self.positions.len() as u32;
            let positions = reader
                .read_positions()
                .ok_or_else(|| format!("mesh {} primitive {} has no POSITION", mesh.index(), p.index()))?;
            self.positions
                .extend(positions.map(|q| world.transform_point3(Vec3::from(q))));
            let count = self.positions.len() as u32 - base;
            if let Some(t) = reader.read_tex_coords(0) {
                self.uvs.extend(t.into_f32().map(Vec2::from));
                self.with_uvs += 1;
            } else {
                self.uvs.resize(self.positions.len(), Vec2::ZERO);
            }
            if let Some(n) = reader.read_normals() {
                // Normals go by the inverse transpose; a zero or non-finite
                // one becomes zero, and the file's normals are not used.
                let to_world = glam::Mat3::from_mat4(world).inverse().transpose();
                self.normals
                    .extend(n.map(|n| (to_world * Vec3::from(n)).normalize_or_zero()));
                self.with_normals += 1;
            }
            self.normals.resize(self.positions.len(), Vec3::ZERO);
            let first = self.indices.len();
            match reader.read_indices() {
                Some(i) => self.indices.extend(i.into_u32().map(|i| base + i)),
                None => self.indices.extend(base..base + count),
            }
            // A mirroring transform turns the faces inside out: keep them
            // counter-clockwise seen from the side grass grows on.
            if world.determinant() < 0.0 {
                for tri in self.indices[first..].chunks_exact_mut(3) {
                    tri.swap(1, 2);
                }
            }
            self.primitives += 1;
        }
        Ok(())
    }
}

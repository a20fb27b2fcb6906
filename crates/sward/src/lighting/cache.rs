//! The optional bake cache: a versioned file keyed by a hash of every bake
//! input. A missing, corrupt or mismatched file is reported and rebaked,
//! never trusted.

use super::cpu::Occluders;
use super::env::EnvMap;
use super::BakeParams;
use crate::scene::Scene;
use crate::{Error, Result};
use std::path::Path;

const MAGIC: &[u8; 8] = b"SWARDLV\0";
const VERSION: u32 = 1;

fn fnv(mut h: u64, bytes: &[u8]) -> u64 {
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x100000001b3);
    }
    h
}

/// Hash of the bake's inputs.
pub fn key(p: &BakeParams, scene: &Scene, env: &EnvMap, occ: &Occluders) -> u64 {
    let mut h = fnv(0xcbf29ce484222325, bytemuck::bytes_of(p));
    h = fnv(h, bytemuck::cast_slice(&scene.terrain.heights));
    for c in &env.texels {
        h = fnv(h, bytemuck::cast_slice(&c.to_array()));
    }
    for t in &occ.triangles {
        h = fnv(h, bytemuck::cast_slice(&t.to_array()));
    }
    h
}

fn bad(path: &Path, reason: String) -> Error {
    Error::Cache {
        path: path.to_path_buf(),
        reason,
    }
}

/// Writes the planes with a header and a checksum.
pub fn save(path: &Path, key: u64, p: &BakeParams, planes: &[[u32; 2]]) -> Result<()> {
    let data: &[u8] = bytemuck::cast_slice(planes);
    let mut out = Vec::with_capacity(data.len() + 64);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&key.to_le_bytes());
    out.extend_from_slice(bytemuck::bytes_of(p));
    out.extend_from_slice(&(data.len() as u64).to_le_bytes());
    out.extend_from_slice(&fnv(0xcbf29ce484222325, data).to_le_bytes());
    out.extend_from_slice(data);
    std::fs::write(path, out).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        reason: source,
    })
}

/// Loads planes written for exactly these inputs.
pub fn load(path: &Path, key: u64, p: &BakeParams) -> Result<Vec<[u32; 2]>> {
    let bytes = std::fs::read(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        reason: source,
    })?;
    let psize = std::mem::size_of::<BakeParams>();
    let head = 8 + 4 + 8 + psize + 8 + 8;
    if bytes.len() < head || &bytes[..8] != MAGIC {
        return Err(bad(path, "not a sward lighting cache".into()));
    }
    let u64_at = |o: usize| u64::from_le_bytes(bytes[o..o + 8].try_into().unwrap());
    let version = u32::from_le_bytes(bytes[8..12].try_into().unwrap());
    if version != VERSION {
        return Err(bad(path, format!("version {version}, this sward writes {VERSION}")));
    }
    if u64_at(12) != key || &bytes[20..20 + psize] != bytemuck::bytes_of(p) {
        return Err(bad(
            path,
            "baked for other inputs (scene, environment or settings changed)".into(),
        ));
    }
    let len = u64_at(20 + psize) as usize;
    let sum = u64_at(28 + psize);
    let data = &bytes[head..];
    if data.len() != len || !len.is_multiple_of(8) {
        return Err(bad(path, format!("truncated: {} of {len} data bytes", data.len())));
    }
    if fnv(0xcbf29ce484222325, data) != sum {
        return Err(bad(path, "checksum mismatch (corrupt file)".into()));
    }
    Ok(bytemuck::pod_collect_to_vec(data))
}

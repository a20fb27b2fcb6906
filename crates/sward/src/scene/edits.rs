//! Runtime edits of the layout (issue 18): paint and erase grass, mow it,
//! kept in edit maps beside the layout maps, at their resolution.
//!
//! The edit maps change what the generator reads, never the base maps:
//! * **extent delta** (signed, added to the extent byte and clamped), painted
//!   by a soft round brush;
//! * **erased** (0 or 1): no grass at all, whatever the extent;
//! * **mow cap**: the most a clump's height may be, in centimetres.
//!
//! The generator reads them packed into the layout word
//! ([`EditMaps::packed`]): the extent byte replaced by the edited one, the
//! mow cap in the upper 16 bits of the first word. The extent test and the
//! cap are integer-exact, so an edit that is undone, or painted back,
//! gives the original clumps bit for bit. Every edit is checked whole
//! before any texel changes: nothing is half-applied.

use super::image_io;
use super::keep_out::{KeepOut, TEST_HEIGHT};
use super::Terrain;
use crate::{Error, Result};
use glam::{UVec2, Vec2, Vec3};
use std::path::Path;

pub use crate::shaders::constants::MOW_STEP;
/// Mow cap code meaning "not mowed" (codes 1.. are `(code - 1) * MOW_STEP` m).
pub const NOT_MOWED: u16 = 0;

/// A region of the ground, in world x and z.
#[derive(Clone, Debug, PartialEq)]
pub enum EditShape {
    /// A disc.
    Circle {
        /// Centre (x, z), metres.
        center: Vec2,
        /// Radius, metres.
        radius: f32,
    },
    /// An axis-aligned rectangle.
    Rect {
        /// Smallest corner (x, z).
        min: Vec2,
        /// Largest corner (x, z).
        max: Vec2,
    },
    /// The ground under a keep-out volume: texels whose point just above
    /// the ground lies inside it.
    Volume(KeepOut),
}

/// One edit of the grass.
#[derive(Clone, Debug, PartialEq)]
pub enum Edit {
    /// A soft round brush adding (`strength > 0`) or removing (`< 0`)
    /// extent: `strength` at the centre, fading to 0 at `radius`.
    Paint {
        /// Centre (x, z), metres.
        center: Vec2,
        /// Radius, metres.
        radius: f32,
        /// Extent added at the centre, -1..=1.
        strength: f32,
    },
    /// No grass inside the shape.
    Erase(EditShape),
    /// Clumps inside the shape are at most `height` metres tall.
    Mow {
        /// Where.
        shape: EditShape,
        /// The cap, metres (0..=600).
        height: f32,
    },
}

/// A rectangle of texels, `min` included, `max` excluded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TexelRect {
    /// First texel (x, z).
    pub min: UVec2,
    /// One past the last texel.
    pub max: UVec2,
}

impl TexelRect {
    /// Whether it holds no texel.
    pub fn is_empty(&self) -> bool {
        self.min.x >= self.max.x || self.min.y >= self.max.y
    }

    fn texels(&self) -> impl Iterator<Item = UVec2> + '_ {
        (self.min.y..self.max.y).flat_map(move |y| (self.min.x..self.max.x).map(move |x| UVec2::new(x, y)))
    }
}

/// The texels an edit changed and what they held before (for undo).
#[derive(Clone, Debug, PartialEq)]
struct Stroke {
    rect: TexelRect,
    before: Vec<(i16, u8, u16)>,
}

/// The edit maps of a layout (empty until the first edit).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EditMaps {
    resolution: (u32, u32),
    extent_delta: Vec<i16>,
    erased: Vec<u8>,
    mow: Vec<u16>,
    strokes: Vec<Stroke>,
}

impl EditShape {
    fn validate(&self) -> Result<()> {
        let bad = |why: String| Err(Error::invalid("edit shape", why));
        match self {
            EditShape::Circle { center, radius } => {
                if !center.is_finite() {
                    return bad(format!("circle centre {center} is not finite"));
                }
                if !(radius.is_finite() && *radius > 0.0) {
                    return bad(format!("circle radius {radius} must be finite and > 0"));
                }
            }
            EditShape::Rect { min, max } => {
                if !(min.is_finite() && max.is_finite()) {
                    return bad(format!("rectangle {min} to {max} is not finite"));
                }
                if min.x >= max.x || min.y >= max.y {
                    return bad(format!("rectangle {min} to {max} has no area (min must be below max)"));
                }
            }
            EditShape::Volume(v) => v.validate()?,
        }
        Ok(())
    }

    /// World (x, z) bounds.
    fn bounds(&self) -> (Vec2, Vec2) {
        match self {
            EditShape::Circle { center, radius } => (*center - *radius, *center + *radius),
            EditShape::Rect { min, max } => (*min, *max),
            EditShape::Volume(v) => {
                let b = v.bounds();
                (Vec2::new(b.min.x, b.min.z), Vec2::new(b.max.x, b.max.z))
            }
        }
    }

    fn contains(&self, p: Vec2, terrain: &Terrain) -> bool {
        match self {
            EditShape::Circle { center, radius } => p.distance_squared(*center) <= radius * radius,
            EditShape::Rect { min, max } => p.cmpge(*min).all() && p.cmplt(*max).all(),
            EditShape::Volume(v) => v.contains(Vec3::new(p.x, terrain.height(p) + TEST_HEIGHT, p.y)),
        }
    }
}

impl Edit {
    /// Checks the numbers and the shape.
    pub fn validate(&self) -> Result<()> {
        match self {
            Edit::Paint {
                center,
                radius,
                strength,
            } => {
                if !center.is_finite() {
                    return Err(Error::invalid("paint brush", format!("centre {center} is not finite")));
                }
                if !(radius.is_finite() && *radius > 0.0) {
                    return Err(Error::invalid(
                        "paint brush",
                        format!("radius {radius} must be finite and > 0"),
                    ));
                }
                if !(strength.is_finite() && (-1.0..=1.0).contains(strength)) {
                    return Err(Error::invalid(
                        "paint brush",
                        format!("strength {strength} must be in -1..=1"),
                    ));
                }
                Ok(())
            }
            Edit::Erase(s) => s.validate(),
            Edit::Mow { shape, height } => {
                if !(height.is_finite() && (0.0..=600.0).contains(height)) {
                    return Err(Error::invalid("mow height", format!("{height} m must be in 0..=600 m")));
                }
                shape.validate()
            }
        }
    }

    fn bounds(&self) -> (Vec2, Vec2) {
        match self {
            Edit::Paint { center, radius, .. } => (*center - *radius, *center + *radius),
            Edit::Erase(s) | Edit::Mow { shape: s, .. } => s.bounds(),
        }
    }

    /// The short name of the tool, for logs and the HUD.
    pub fn tool(&self) -> &'static str {
        match self {
            Edit::Paint { strength, .. } if *strength < 0.0 => "paint (remove)",
            Edit::Paint { .. } => "paint",
            Edit::Erase(_) => "erase",
            Edit::Mow { .. } => "mow",
        }
    }
}

/// The paint brush's extent change at distance `d` of `radius`, in extent
/// bytes: symmetric in the sign of `strength`, so painting back undoes it.
fn brush_delta(strength: f32, d: f32, radius: f32) -> i32 {
    let x = (d / radius).clamp(0.0, 1.0);
    let falloff = (1.0 - x * x) * (1.0 - x * x);
    (strength * falloff * 255.0).round() as i32
}

impl EditMaps {
    /// No edits, at a layout of `resolution` texels.
    pub fn new(resolution: (u32, u32)) -> Self {
        Self {
            resolution,
            ..Default::default()
        }
    }

    /// Whether no texel is edited (the generator then reads the base maps).
    pub fn is_empty(&self) -> bool {
        self.extent_delta.is_empty()
    }

    /// Texels along x and z.
    pub fn resolution(&self) -> (u32, u32) {
        self.resolution
    }

    fn texels(&self) -> usize {
        self.resolution.0 as usize * self.resolution.1 as usize
    }

    fn allocate(&mut self) {
        if self.is_empty() {
            let n = self.texels();
            self.extent_delta = vec![0; n];
            self.erased = vec![0; n];
            self.mow = vec![NOT_MOWED; n];
        }
    }

    /// The edited extent byte of texel `k` over the base map's `base`.
    pub fn extent(&self, k: usize, base: u8) -> u8 {
        if self.is_empty() {
            return base;
        }
        if self.erased[k] != 0 {
            return 0;
        }
        (base as i32 + self.extent_delta[k] as i32).clamp(0, 255) as u8
    }

    /// The mow cap of texel `k`, metres (`None`: not mowed).
    pub fn mow_cap(&self, k: usize) -> Option<f32> {
        let code = *self.mow.get(k)?;
        (code != NOT_MOWED).then(|| (code - 1) as f32 * MOW_STEP)
    }

    /// The generator's layout word of texel `k`: the base word with the
    /// edited extent and the mow cap code in bits 16..32.
    pub fn packed(&self, k: usize, base: [u32; 2]) -> [u32; 2] {
        if self.is_empty() {
            return base;
        }
        let extent = self.extent(k, (base[0] & 0xff) as u8) as u32;
        [(base[0] & 0xff00) | extent | (self.mow[k] as u32) << 16, base[1]]
    }

    /// The texels whose centres lie in the world (x, z) box `lo..hi` of a
    /// layout over `terrain` (clipped to it).
    fn texel_rect(&self, terrain: &Terrain, lo: Vec2, hi: Vec2) -> TexelRect {
        let res = Vec2::new(self.resolution.0 as f32, self.resolution.1 as f32);
        let to_texel = |p: Vec2| (p - terrain.origin) / terrain.size * res - 0.5;
        let a = to_texel(lo).ceil().max(Vec2::ZERO);
        let b = (to_texel(hi).floor() + 1.0).min(res);
        TexelRect {
            min: a.as_uvec2(),
            max: b.max(a).as_uvec2(),
        }
    }

    /// The world (x, z) centre of texel `t`.
    pub fn texel_center(&self, terrain: &Terrain, t: UVec2) -> Vec2 {
        let res = Vec2::new(self.resolution.0 as f32, self.resolution.1 as f32);
        terrain.origin + (t.as_vec2() + 0.5) / res * terrain.size
    }

    /// Applies `edit` over `terrain`: checks it whole first (bad numbers, a
    /// shape wholly outside the terrain are errors and change nothing),
    /// then edits the texels whose centres it covers. Returns them (`None`:
    /// the shape covers no texel centre). The edit can be undone.
    pub fn apply(&mut self, edit: &Edit, terrain: &Terrain) -> Result<Option<TexelRect>> {
        edit.validate()?;
        let (lo, hi) = edit.bounds();
        let (tlo, thi) = (terrain.origin, terrain.origin + terrain.size);
        if hi.x < tlo.x || hi.y < tlo.y || lo.x > thi.x || lo.y > thi.y {
            return Err(Error::invalid(
                "edit",
                format!(
                    "{} over x {:.2}..{:.2}, z {:.2}..{:.2} lies outside the terrain (x {:.2}..{:.2}, z {:.2}..{:.2})",
                    edit.tool(),
                    lo.x,
                    hi.x,
                    lo.y,
                    hi.y,
                    tlo.x,
                    thi.x,
                    tlo.y,
                    thi.y
                ),
            ));
        }
        let rect = self.texel_rect(terrain, lo, hi);
        if rect.is_empty() {
            return Ok(None);
        }
        self.allocate();
        let w = self.resolution.0 as usize;
        let before = rect
            .texels()
            .map(|t| {
                let k = t.y as usize * w + t.x as usize;
                (self.extent_delta[k], self.erased[k], self.mow[k])
            })
            .collect();
        for t in rect.texels().collect::<Vec<_>>() {
            let k = t.y as usize * w + t.x as usize;
            let p = self.texel_center(terrain, t);
            match edit {
                Edit::Paint {
                    center,
                    radius,
                    strength,
                } => {
                    let d = p.distance(*center);
                    if d < *radius {
                        let v = self.extent_delta[k] as i32 + brush_delta(*strength, d, *radius);
                        self.extent_delta[k] = v.clamp(-255, 255) as i16;
                    }
                }
                Edit::Erase(s) => {
                    if s.contains(p, terrain) {
                        self.erased[k] = 1;
                    }
                }
                Edit::Mow { shape, height } => {
                    if shape.contains(p, terrain) {
                        let code = ((height / MOW_STEP).round() as u32 + 1).min(u16::MAX as u32) as u16;
                        let old = self.mow[k];
                        self.mow[k] = if old == NOT_MOWED { code } else { old.min(code) };
                    }
                }
            }
        }
        self.strokes.push(Stroke { rect, before });
        Ok(Some(rect))
    }

    /// Undoes the last edit; returns its texels (`None`: nothing to undo).
    pub fn undo(&mut self) -> Option<TexelRect> {
        let s = self.strokes.pop()?;
        let w = self.resolution.0 as usize;
        for (t, (d, e, m)) in s.rect.texels().zip(s.before) {
            let k = t.y as usize * w + t.x as usize;
            self.extent_delta[k] = d;
            self.erased[k] = e;
            self.mow[k] = m;
        }
        Some(s.rect)
    }

    /// Edits that [`EditMaps::undo`] can take back.
    pub fn undo_depth(&self) -> usize {
        self.strokes.len()
    }

    /// File names of the three maps in an edits folder.
    pub const FILES: [&'static str; 3] = ["extent.png", "erase.png", "mow.png"];

    /// Writes the maps as PNGs into `dir` (created): `extent.png` (16-bit
    /// gray, the delta + 32768), `erase.png` (8-bit, 255 = erased) and
    /// `mow.png` (16-bit gray, 0 = not mowed, else the cap in cm + 1).
    /// Undo history is not saved.
    pub fn save(&self, dir: &Path) -> Result<()> {
        let (w, h) = self.resolution;
        let n = self.texels();
        let delta: Vec<u16> = (0..n)
            .map(|k| (self.extent_delta.get(k).copied().unwrap_or(0) as i32 + 32768) as u16)
            .collect();
        let erased: Vec<u8> = (0..n).map(|k| self.erased.get(k).map_or(0, |&e| e * 255)).collect();
        let mow: Vec<u16> = (0..n).map(|k| self.mow.get(k).copied().unwrap_or(NOT_MOWED)).collect();
        image_io::write_png_gray16(&dir.join(Self::FILES[0]), w, h, &delta)?;
        image_io::write_png_gray(&dir.join(Self::FILES[1]), w, h, &erased)?;
        image_io::write_png_gray16(&dir.join(Self::FILES[2]), w, h, &mow)
    }

    /// Reads the maps [`EditMaps::save`] wrote into `dir`, for a layout of
    /// `resolution` texels. A missing file, one of another size, or an
    /// extent map that is not 16-bit gray is an error naming the file.
    pub fn load(dir: &Path, resolution: (u32, u32)) -> Result<Self> {
        let read = |name: &str, sixteen: bool| -> Result<Vec<f32>> {
            let path = dir.join(name);
            let img = image_io::read_png_with_depth(&path)?;
            let bad = |why: String| Error::Image {
                path: path.clone(),
                reason: why,
            };
            if (img.0.width, img.0.height) != resolution {
                return Err(bad(format!(
                    "edit map is {}x{} texels; the layout maps are {}x{}",
                    img.0.width, img.0.height, resolution.0, resolution.1
                )));
            }
            if img.0.channels != 1 || (sixteen && img.1 != 16) {
                return Err(bad(format!(
                    "edit map must be {} gray (this one has {} channels of {} bits)",
                    if sixteen { "16-bit" } else { "8-bit" },
                    img.0.channels,
                    img.1
                )));
            }
            Ok(img.0.data)
        };
        let delta = read(Self::FILES[0], true)?;
        let erased = read(Self::FILES[1], false)?;
        let mow = read(Self::FILES[2], true)?;
        let mut out = Self::new(resolution);
        let u16_of = |v: f32| (v * 65535.0).round() as u32;
        if delta.iter().any(|&v| u16_of(v).abs_diff(32768) > 255) {
            return Err(Error::Image {
                path: dir.join(Self::FILES[0]),
                reason: "extent deltas must lie within 32768 ± 255".into(),
            });
        }
        out.allocate();
        for k in 0..out.texels() {
            out.extent_delta[k] = (u16_of(delta[k]) as i32 - 32768) as i16;
            out.erased[k] = (erased[k] >= 0.5) as u8;
            out.mow[k] = u16_of(mow[k]) as u16;
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec2;

    fn terrain() -> Terrain {
        Terrain::flat(Vec2::splat(16.0)).unwrap()
    }

    fn err(maps: &mut EditMaps, e: Edit) -> String {
        let before = maps.clone();
        let msg = maps.apply(&e, &terrain()).unwrap_err().to_string();
        assert_eq!(*maps, before, "a refused edit changes nothing: {msg}");
        msg
    }

    #[test]
    fn bad_brushes_and_edits_outside_the_terrain_are_refused_whole() {
        let mut m = EditMaps::new((32, 32));
        let c = |center: Vec2, radius: f32| EditShape::Circle { center, radius };
        let nan = Vec2::new(f32::NAN, 0.0);
        for (e, want) in [
            (
                Edit::Paint {
                    center: nan,
                    radius: 1.0,
                    strength: 0.5,
                },
                "paint brush: centre",
            ),
            (
                Edit::Paint {
                    center: Vec2::ZERO,
                    radius: -1.0,
                    strength: 0.5,
                },
                "radius -1 must be finite and > 0",
            ),
            (
                Edit::Paint {
                    center: Vec2::ZERO,
                    radius: 1.0,
                    strength: 2.0,
                },
                "strength 2 must be in -1..=1",
            ),
            (Edit::Erase(c(Vec2::ZERO, f32::INFINITY)), "circle radius inf"),
            (
                Edit::Erase(EditShape::Rect {
                    min: Vec2::ONE,
                    max: Vec2::ZERO,
                }),
                "has no area",
            ),
            (
                Edit::Mow {
                    shape: c(Vec2::ZERO, 1.0),
                    height: -0.1,
                },
                "mow height: -0.1 m",
            ),
            (
                Edit::Mow {
                    shape: c(Vec2::ZERO, 1.0),
                    height: f32::NAN,
                },
                "mow height: NaN",
            ),
            (Edit::Erase(c(Vec2::new(30.0, 0.0), 2.0)), "lies outside the terrain"),
            (
                Edit::Erase(EditShape::Volume(KeepOut::Capsule {
                    a: Vec3::ZERO,
                    b: Vec3::X,
                    radius: 0.0,
                })),
                "capsule radius 0 must be finite and > 0",
            ),
        ] {
            let msg = err(&mut m, e);
            assert!(msg.contains(want), "{msg:?} should say {want:?}");
        }
        assert!(m.is_empty() && m.undo_depth() == 0);
    }

    #[test]
    fn edit_maps_round_trip_and_bad_files_are_named() {
        let dir = std::env::temp_dir().join(format!("sward-edit-maps-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let mut m = EditMaps::new((20, 12));
        let t = Terrain::flat(Vec2::new(20.0, 12.0)).unwrap();
        let p = |x: f32, z: f32| t.origin + Vec2::new(x, z);
        m.apply(
            &Edit::Paint {
                center: p(5.0, 5.0),
                radius: 4.0,
                strength: -0.8,
            },
            &t,
        )
        .unwrap();
        m.apply(
            &Edit::Mow {
                shape: EditShape::Circle {
                    center: p(12.0, 6.0),
                    radius: 3.0,
                },
                height: 0.25,
            },
            &t,
        )
        .unwrap();
        m.apply(
            &Edit::Erase(EditShape::Rect {
                min: p(15.0, 1.0),
                max: p(19.0, 4.0),
            }),
            &t,
        )
        .unwrap();
        m.save(&dir).unwrap();
        let back = EditMaps::load(&dir, (20, 12)).unwrap();
        for k in 0..240 {
            assert_eq!(back.packed(k, [0x80ff, 0]), m.packed(k, [0x80ff, 0]), "texel {k}");
            assert_eq!(back.packed(k, [0x8000, 0]), m.packed(k, [0x8000, 0]), "texel {k}");
        }
        assert!(m.mow_cap(6 * 20 + 12).is_some_and(|c| (c - 0.25).abs() < 1e-6));
        // The wrong size, and an 8-bit extent map.
        let e = EditMaps::load(&dir, (40, 24)).unwrap_err().to_string();
        assert!(
            e.contains("extent.png") && e.contains("20x12") && e.contains("40x24"),
            "{e}"
        );
        image_io::write_png_gray(&dir.join("extent.png"), 20, 12, &[128; 240]).unwrap();
        let e = EditMaps::load(&dir, (20, 12)).unwrap_err().to_string();
        assert!(e.contains("extent.png") && e.contains("16-bit gray"), "{e}");
        std::fs::remove_file(dir.join("mow.png")).unwrap();
        m.save(&dir).unwrap();
        std::fs::remove_file(dir.join("mow.png")).unwrap();
        let e = EditMaps::load(&dir, (20, 12)).unwrap_err().to_string();
        assert!(e.contains("mow.png"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}

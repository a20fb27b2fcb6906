//! Scene TOML text through `sward::scene::file::parse` (parsing and
//! validation, terrain and maps included). The base folder holds no files,
//! so every file reference (heightfield, maps, OBJ meshes) fails to open.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::PathBuf;
use std::sync::OnceLock;
use sward::scene::file::{parse, Overrides};

fn empty_dir() -> &'static PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("sward-fuzz-scene-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("creating an empty base folder");
        dir
    })
}

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = parse(text, "fuzz.toml", empty_dir(), &Overrides::default());
    }
});

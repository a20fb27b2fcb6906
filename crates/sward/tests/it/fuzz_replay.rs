//! Replays the cargo-fuzz corpora (`fuzz/corpus/TARGET/`, see fuzz/README.md)
//! through the parsers they were found with, on stable Rust: every file
//! must give `Ok` or an `Err`, never a panic. The crash reproducers that
//! were fixed are part of the corpora, so a regression fails here.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use sward::base::collider::ColliderMesh;
use sward::lighting::env::EnvMap;
use sward::scene::file::{parse, Overrides};
use sward::scene::image_io::decode_png;

/// Runs `f` on every file of `fuzz/corpus/<target>/`; fails listing the
/// files that panicked, or when the folder is missing or empty.
fn replay(target: &str, f: impl Fn(&Path, &[u8])) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fuzz/corpus")
        .join(target);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("reading the corpus {}: {e}", dir.display()))
        .map(|entry| entry.expect("listing the corpus").path())
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    assert!(!files.is_empty(), "the corpus {} is empty", dir.display());
    let panicked: Vec<String> = files
        .iter()
        .filter(|path| {
            let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("reading {}: {e}", path.display()));
            catch_unwind(AssertUnwindSafe(|| f(path, &bytes))).is_err()
        })
        .map(|p| p.display().to_string())
        .collect();
    assert!(
        panicked.is_empty(),
        "{} of {} {target} inputs panicked: {panicked:#?}",
        panicked.len(),
        files.len()
    );
}

#[test]
fn scene_toml_corpus_never_panics() {
    // A base folder without files: every file the scenes name fails to open.
    let base = std::env::temp_dir().join(format!("sward-fuzz-replay-{}", std::process::id()));
    std::fs::create_dir_all(&base).unwrap();
    replay("scene_toml", |_, bytes| {
        if let Ok(text) = std::str::from_utf8(bytes) {
            let _ = parse(text, "fuzz.toml", &base, &Overrides::default());
        }
    });
}

#[test]
fn obj_corpus_never_panics() {
    replay("obj", |_, bytes| {
        if let Ok(text) = std::str::from_utf8(bytes) {
            let _ = ColliderMesh::parse_obj(text, "fuzz.obj");
        }
    });
}

#[test]
fn png_corpus_never_panics() {
    replay("png", |path, bytes| {
        if let Ok(img) = decode_png(bytes, path) {
            assert!((1..=4).contains(&img.channels), "{}", path.display());
            assert_eq!(
                img.data.len(),
                (img.width * img.height * img.channels) as usize,
                "{}",
                path.display()
            );
        }
    });
}

#[test]
fn hdr_corpus_never_panics() {
    replay("hdr", |_, bytes| {
        // The extension picks the decoder: these are all read as `.hdr`.
        if let Ok(env) = EnvMap::decode(bytes, Path::new("fuzz.hdr")) {
            assert_eq!(env.texels.len(), (env.width * env.height) as usize);
        }
    });
}

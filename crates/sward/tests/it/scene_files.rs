//! Scene files: the shipped scenes load; bad files are errors naming the
//! file, the line and the field.

use std::path::PathBuf;
use sward::scene::file::{self, Overrides};

fn scenes_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../scenes")
}

#[test]
fn shipped_scenes_load() {
    let mut names = Vec::new();
    for entry in std::fs::read_dir(scenes_dir()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let s = file::load(&path).unwrap_or_else(|e| panic!("{e}"));
            assert!(
                !s.scene.cameras.is_empty() && !s.scene.colliders.is_empty(),
                "{}",
                path.display()
            );
            names.push(path.file_name().unwrap().to_string_lossy().into_owned());
        }
    }
    names.sort();
    assert!(
        names.len() >= 3 && names.contains(&"default.toml".to_string()),
        "{names:?}"
    );
    // The embedded default is the shipped default.toml.
    assert_eq!(
        file::DEFAULT_SCENE,
        std::fs::read_to_string(scenes_dir().join("default.toml")).unwrap()
    );
}

fn error_of(text: &str) -> String {
    match file::parse(text, "test.toml", std::path::Path::new("."), &Overrides::default()) {
        Ok(_) => panic!("{text:?} should not load"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn unknown_field_names_file_line_and_field() {
    let e = error_of("[terrain]\nsize = 32.0\n\n[grass]\ndensty = 3.0\n");
    assert!(
        e.contains("test.toml") && e.contains("line 5") && e.contains("densty"),
        "{e}"
    );
}

#[test]
fn bad_values_name_the_field() {
    let e = error_of("[terrain]\nsize = 32.0\n[grass]\ndensity = -2.0\n");
    assert!(e.contains("test.toml") && e.contains("density"), "{e}");
    let e = error_of("[terrain]\nsize = 32.0\n[[collider]]\nshape = \"cone\"\npath = [[0.0, 0.0, 0.0]]\n");
    assert!(e.contains("collider.shape") && e.contains("cone"), "{e}");
    let e = error_of("[terrain]\nsize = 32.0\n[[collider]]\nshape = \"sphere\"\nradius = 0.5\npath = [[1.0, 0.0, 0.0], [0.5, 1.0, 1.0]]\n");
    assert!(e.contains("collider.path") && e.contains("increase"), "{e}");
    let e = error_of("[terrain]\nsize = \"big\"\n");
    assert!(e.contains("test.toml") && e.contains("line 2"), "{e}");
    let e = error_of("[terrain]\nsize = 1.0e9\n");
    assert!(e.contains("terrain"), "{e}");
}

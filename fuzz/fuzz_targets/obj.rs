//! Wavefront OBJ text through `sward::base::collider::ColliderMesh::parse_obj`.
#![no_main]

use libfuzzer_sys::fuzz_target;
use sward::base::collider::ColliderMesh;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = ColliderMesh::parse_obj(text, "fuzz.obj");
    }
});

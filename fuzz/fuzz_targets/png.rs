//! PNG bytes through `sward::scene::image_io::decode_png`. A decoded image
//! must hold exactly width x height x channels samples (its readers index
//! the samples without checks).
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use sward::scene::image_io::decode_png;

fuzz_target!(|data: &[u8]| {
    if let Ok(img) = decode_png(data, Path::new("fuzz.png")) {
        assert!((1..=4).contains(&img.channels));
        assert_eq!(img.data.len(), (img.width * img.height * img.channels) as usize);
    }
});

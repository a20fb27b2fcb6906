//! Environment maps through `sward::lighting::env::EnvMap::decode`: the
//! path ends in `.hdr`, so the bytes are read as a Radiance RGBE file.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use sward::lighting::env::{EnvMap, ENV_WIDTH};

fuzz_target!(|data: &[u8]| {
    if let Ok(env) = EnvMap::decode(data, Path::new("fuzz.hdr")) {
        assert_eq!((env.width, env.height), (ENV_WIDTH, ENV_WIDTH / 2));
        assert_eq!(env.texels.len(), (env.width * env.height) as usize);
    }
});

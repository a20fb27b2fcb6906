//! The card-ceiling kernels of the benchmarks do what they claim: the copy
//! kernel copies every word, the fill test covers every pixel.

use crate::common;
use sward::field::generate::pcg;
use sward::gpu::ceilings;

#[test]
fn copy_kernel_copies_random_words() {
    let Some(ctx) = common::gpu() else { return };
    let seed = common::fresh_seed("copy_kernel_copies_random_words");
    // Not a multiple of the workgroup: the tail must be copied too.
    let src: Vec<[u32; 4]> = (0..70_001u32)
        .map(|i| [0, 1, 2, 3].map(|k| pcg(seed ^ (i * 4 + k))))
        .collect();
    assert_eq!(ceilings::copy_once(&ctx, &src).unwrap(), ceilings::cpu_copy(&src));
}

#[test]
fn fill_test_covers_every_pixel() {
    let Some(ctx) = common::gpu() else { return };
    let rgba = ceilings::fill_once(&ctx, (67, 45)).unwrap();
    let srgb = |c: f32| {
        (if c <= 0.0031308 {
            12.92 * c
        } else {
            1.055 * c.powf(1.0 / 2.4) - 0.055
        } * 255.0)
            .round() as i32
    };
    let want = [srgb(0.25), srgb(0.5), srgb(0.75)];
    for px in rgba.chunks_exact(4) {
        for c in 0..3 {
            assert!((px[c] as i32 - want[c]).abs() <= 1, "pixel {px:?}, want {want:?}");
        }
    }
}

//! Writes the procedural clump images (every mip level of layer 0 too) as
//! PNGs, and prints each image's coverage (texels at the alpha cut-off)
//! and the area of its trimmed billboard.
fn main() -> sward::Result<()> {
    let out = std::path::Path::new("out/textures");
    let images = sward::render::GrassImages::procedural(256, sward::render::textures::DEFAULT_LAYERS, 1)?;
    for (i, layer) in images.layers.iter().enumerate() {
        sward::scene::image_io::write_png_rgba(&out.join(format!("layer{i}.png")), images.size, images.size, layer)?;
        let cut = sward::render::textures::COVERAGE_THRESHOLD;
        let (w, n) = (images.size as usize * 4, images.size as usize);
        let lower = &layer[w * (n * 2 / 3)..];
        let outline = sward::render::outline::Outline::of_mips(
            &images.mip_chain(i),
            images.size,
            sward::render::outline::TRIM_MAX_LOD,
        );
        println!(
            "layer {i}: coverage {:.3}, lower third {:.3}, trimmed outline {:.2} of the quad",
            sward::render::textures::coverage(layer, cut),
            sward::render::textures::coverage(lower, cut),
            outline.area()
        );
    }
    for (m, level) in images.mip_chain(0).iter().enumerate() {
        let s = images.size >> m;
        sward::scene::image_io::write_png_rgba(&out.join(format!("layer0_mip{m}.png")), s, s, level)?;
    }
    Ok(())
}

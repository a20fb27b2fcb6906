//! Places two frames side by side, each halved, with a 4 px white gap: the
//! README's before/after pictures (`docs/pictures.sh`).
//! Usage: `pair OUT LEFT RIGHT`, where a side is a frame's PNG (halved) or
//! `PAIR.png:left` / `PAIR.png:right`, a panel of an earlier pair as it is.
use sward::scene::image_io;

const GAP: u32 = 4;

/// The RGBA pixels and size of one panel.
fn panel(arg: &str) -> sward::Result<(Vec<u8>, u32, u32)> {
    let (path, side) = match arg.rsplit_once(':') {
        Some((p, s)) if s == "left" || s == "right" => (p, Some(s)),
        _ => (arg, None),
    };
    let img = image_io::read_png(std::path::Path::new(path))?;
    let mut rgba = Vec::with_capacity((img.width * img.height * 4) as usize);
    for y in 0..img.height {
        for x in 0..img.width {
            for c in 0..4 {
                rgba.push((img.channel(x, y, c) * 255.0).round() as u8);
            }
        }
    }
    let Some(side) = side else {
        return Ok(image_io::downsample_rgba(&rgba, img.width, img.height, 2));
    };
    let w = (img.width - GAP) / 2;
    let x0 = if side == "left" { 0 } else { w + GAP };
    let mut out = Vec::with_capacity((w * img.height * 4) as usize);
    for y in 0..img.height {
        let row = ((y * img.width + x0) * 4) as usize;
        out.extend_from_slice(&rgba[row..row + (w * 4) as usize]);
    }
    Ok((out, w, img.height))
}

fn main() -> sward::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [out, left, right] = args.as_slice() else {
        eprintln!("usage: pair OUT LEFT RIGHT (a side: FRAME.png, or PAIR.png:left / PAIR.png:right)");
        std::process::exit(2);
    };
    let (l, lw, lh) = panel(left)?;
    let (r, rw, rh) = panel(right)?;
    let (w, h) = (lw + GAP + rw, lh.max(rh));
    let mut px = vec![255u8; (w * h * 4) as usize];
    for (img, iw, ih, x0) in [(&l, lw, lh, 0), (&r, rw, rh, lw + GAP)] {
        for y in 0..ih {
            let src = (y * iw * 4) as usize;
            let dst = ((y * w + x0) * 4) as usize;
            px[dst..dst + (iw * 4) as usize].copy_from_slice(&img[src..src + (iw * 4) as usize]);
        }
    }
    image_io::write_png_rgba(std::path::Path::new(out), w, h, &px)
}

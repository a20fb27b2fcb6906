//! Small line plots written as PNG: axes with ticks, one coloured line per
//! series, a legend, text in a built-in 5x7 pixel font (no font files, so it
//! works on any machine).

use anyhow::Result;
use std::path::Path;

/// One line of a plot.
pub struct Series {
    pub label: &'static str,
    pub points: Vec<(f64, f64)>,
}

/// A plot of series against a shared x axis.
pub struct Plot {
    pub title: &'static str,
    pub x_label: &'static str,
    pub y_label: &'static str,
    pub log_x: bool,
    pub series: Vec<Series>,
}

const W: usize = 800;
const H: usize = 500;
const LEFT: usize = 70;
const RIGHT: usize = 20;
const TOP: usize = 40;
const BOTTOM: usize = 50;
const COLORS: [[u8; 3]; 6] = [
    [31, 119, 180],
    [214, 39, 40],
    [44, 160, 44],
    [148, 103, 189],
    [255, 127, 14],
    [23, 190, 207],
];

struct Canvas {
    px: Vec<u8>,
}

impl Canvas {
    fn set(&mut self, x: i64, y: i64, c: [u8; 3]) {
        if x >= 0 && y >= 0 && (x as usize) < W && (y as usize) < H {
            let i = (y as usize * W + x as usize) * 4;
            self.px[i..i + 3].copy_from_slice(&c);
        }
    }

    fn line(&mut self, (x0, y0): (f64, f64), (x1, y1): (f64, f64), c: [u8; 3], width: i64) {
        let steps = ((x1 - x0).abs().max((y1 - y0).abs()) as i64).max(1);
        for s in 0..=steps {
            let t = s as f64 / steps as f64;
            let (x, y) = ((x0 + (x1 - x0) * t).round() as i64, (y0 + (y1 - y0) * t).round() as i64);
            for dx in 0..width {
                for dy in 0..width {
                    self.set(x + dx - width / 2, y + dy - width / 2, c);
                }
            }
        }
    }

    /// Text with its top-left corner at (x, y), `scale` pixels per font pixel.
    fn text(&mut self, x: i64, y: i64, s: &str, c: [u8; 3], scale: i64) {
        for (k, ch) in s.chars().enumerate() {
            let rows = glyph(ch);
            for (r, bits) in rows.iter().enumerate() {
                for b in 0..5 {
                    if bits & (0x10 >> b) != 0 {
                        for sy in 0..scale {
                            for sx in 0..scale {
                                self.set(x + (k as i64 * 6 + b) * scale + sx, y + r as i64 * scale + sy, c);
                            }
                        }
                    }
                }
            }
        }
    }
}

fn text_width(s: &str, scale: i64) -> i64 {
    s.chars().count() as i64 * 6 * scale
}

/// "Nice" tick values covering [lo, hi].
fn linear_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let span = (hi - lo).max(1e-12);
    let raw = span / 5.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| span / s <= 6.0)
        .unwrap_or(mag * 10.0);
    let mut t = (lo / step).ceil() * step;
    let mut out = Vec::new();
    while t <= hi + step * 1e-9 {
        out.push(t);
        t += step;
    }
    out
}

fn label(v: f64) -> String {
    let a = v.abs();
    if a >= 1e6 {
        format!("{}m", trim(v / 1e6))
    } else if a >= 1e3 {
        format!("{}k", trim(v / 1e3))
    } else {
        trim(v)
    }
}

fn trim(v: f64) -> String {
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s.is_empty() || s == "-" {
        "0".into()
    } else {
        s.to_string()
    }
}

impl Plot {
    /// Renders the plot to an RGBA image of `W` x `H`.
    fn render(&self) -> Vec<u8> {
        let mut c = Canvas {
            px: [255u8, 255, 255, 255].repeat(W * H),
        };
        let pts: Vec<(f64, f64)> = self.series.iter().flat_map(|s| s.points.iter().copied()).collect();
        let fx = |x: f64| if self.log_x { x.max(1e-12).log10() } else { x };
        let (mut x0, mut x1) = pts
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(fx(p.0)), b.max(fx(p.0))));
        let y1 = pts.iter().fold(0.0f64, |a, p| a.max(p.1)) * 1.08 + 1e-9;
        if x1 <= x0 {
            x0 -= 1.0;
            x1 += 1.0;
        }
        let (pw, ph) = ((W - LEFT - RIGHT) as f64, (H - TOP - BOTTOM) as f64);
        let sx = |x: f64| LEFT as f64 + (fx(x) - x0) / (x1 - x0) * pw;
        let sy = |y: f64| TOP as f64 + ph - y / y1 * ph;
        let grey = [200, 200, 200];
        let black = [0, 0, 0];
        // Ticks and grid.
        for t in linear_ticks(0.0, y1) {
            let y = sy(t);
            c.line((LEFT as f64, y), ((W - RIGHT) as f64, y), grey, 1);
            let l = label(t);
            c.text(LEFT as i64 - 6 - text_width(&l, 1), y as i64 - 3, &l, black, 1);
        }
        let xticks: Vec<f64> = if self.log_x {
            (x0.floor() as i32..=x1.ceil() as i32)
                .map(|e| 10f64.powi(e))
                .filter(|&v| fx(v) >= x0 - 1e-9 && fx(v) <= x1 + 1e-9)
                .collect()
        } else {
            linear_ticks(x0, x1)
        };
        for t in xticks {
            let x = sx(t);
            c.line((x, TOP as f64), (x, (H - BOTTOM) as f64), grey, 1);
            let l = label(t);
            c.text(x as i64 - text_width(&l, 1) / 2, (H - BOTTOM) as i64 + 6, &l, black, 1);
        }
        let (l, b) = (LEFT as f64, (H - BOTTOM) as f64);
        c.line((l, TOP as f64), (l, b), black, 1);
        c.line((l, b), ((W - RIGHT) as f64, b), black, 1);
        // Series, with a dot at each point.
        for (i, s) in self.series.iter().enumerate() {
            let col = COLORS[i % COLORS.len()];
            for w in s.points.windows(2) {
                c.line((sx(w[0].0), sy(w[0].1)), (sx(w[1].0), sy(w[1].1)), col, 2);
            }
            for p in &s.points {
                c.line((sx(p.0) - 2.0, sy(p.1)), (sx(p.0) + 2.0, sy(p.1)), col, 5);
            }
            let ly = TOP as i64 + 8 + i as i64 * 14;
            c.line(
                (LEFT as f64 + 12.0, ly as f64 + 3.0),
                (LEFT as f64 + 30.0, ly as f64 + 3.0),
                col,
                3,
            );
            c.text(LEFT as i64 + 36, ly, s.label, black, 1);
        }
        c.text(LEFT as i64, 12, self.title, black, 2);
        let xl = if self.log_x {
            format!("{} (log scale)", self.x_label)
        } else {
            self.x_label.to_string()
        };
        c.text(
            (LEFT as i64 + W as i64 - RIGHT as i64) / 2 - text_width(&xl, 1) / 2,
            H as i64 - 18,
            &xl,
            black,
            1,
        );
        c.text(8, TOP as i64 - 14, self.y_label, black, 1);
        c.px
    }

    /// Writes the plot as a PNG.
    pub fn save(&self, path: &Path) -> Result<()> {
        sward::scene::image_io::write_png_rgba(path, W as u32, H as u32, &self.render())?;
        Ok(())
    }
}

/// 5x7 glyph rows (bit 4 = leftmost column); unknown characters draw a box.
fn glyph(ch: char) -> [u8; 7] {
    match ch.to_ascii_lowercase() {
        ' ' => [0; 7],
        '0' => [14, 17, 19, 21, 25, 17, 14],
        '1' => [4, 12, 4, 4, 4, 4, 14],
        '2' => [14, 17, 1, 2, 4, 8, 31],
        '3' => [31, 2, 4, 2, 1, 17, 14],
        '4' => [2, 6, 10, 18, 31, 2, 2],
        '5' => [31, 16, 30, 1, 1, 17, 14],
        '6' => [6, 8, 16, 30, 17, 17, 14],
        '7' => [31, 1, 2, 4, 8, 8, 8],
        '8' => [14, 17, 17, 14, 17, 17, 14],
        '9' => [14, 17, 17, 15, 1, 2, 12],
        'a' => [0, 0, 14, 1, 15, 17, 15],
        'b' => [16, 16, 22, 25, 17, 17, 30],
        'c' => [0, 0, 14, 16, 16, 17, 14],
        'd' => [1, 1, 13, 19, 17, 17, 15],
        'e' => [0, 0, 14, 17, 31, 16, 14],
        'f' => [6, 9, 8, 28, 8, 8, 8],
        'g' => [0, 15, 17, 17, 15, 1, 14],
        'h' => [16, 16, 22, 25, 17, 17, 17],
        'i' => [4, 0, 12, 4, 4, 4, 14],
        'j' => [2, 0, 6, 2, 2, 18, 12],
        'k' => [16, 16, 18, 20, 24, 20, 18],
        'l' => [12, 4, 4, 4, 4, 4, 14],
        'm' => [0, 0, 26, 21, 21, 17, 17],
        'n' => [0, 0, 22, 25, 17, 17, 17],
        'o' => [0, 0, 14, 17, 17, 17, 14],
        'p' => [0, 0, 30, 17, 30, 16, 16],
        'q' => [0, 0, 13, 19, 15, 1, 1],
        'r' => [0, 0, 22, 25, 16, 16, 16],
        's' => [0, 0, 14, 16, 14, 1, 30],
        't' => [8, 8, 28, 8, 8, 9, 6],
        'u' => [0, 0, 17, 17, 17, 19, 13],
        'v' => [0, 0, 17, 17, 17, 10, 4],
        'w' => [0, 0, 17, 17, 21, 21, 10],
        'x' => [0, 0, 17, 10, 4, 10, 17],
        'y' => [0, 0, 17, 17, 15, 1, 14],
        'z' => [0, 0, 31, 2, 4, 8, 31],
        '.' => [0, 0, 0, 0, 0, 12, 12],
        ',' => [0, 0, 0, 0, 12, 4, 8],
        '-' => [0, 0, 0, 31, 0, 0, 0],
        '+' => [0, 4, 4, 31, 4, 4, 0],
        '(' => [2, 4, 8, 8, 8, 4, 2],
        ')' => [8, 4, 2, 2, 2, 4, 8],
        '/' => [0, 1, 2, 4, 8, 16, 0],
        ':' => [0, 12, 12, 0, 12, 12, 0],
        '%' => [24, 25, 2, 4, 8, 19, 3],
        _ => [31, 17, 17, 17, 17, 17, 31],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_cover_the_range_and_lines_reach_the_canvas() {
        let t = linear_ticks(0.0, 7.3);
        assert!(t.first().unwrap().abs() < 1e-12 && *t.last().unwrap() <= 7.3 && t.len() >= 3);
        let p = Plot {
            title: "t",
            x_label: "x",
            y_label: "y",
            log_x: true,
            series: vec![Series {
                label: "a",
                points: vec![(1e4, 1.0), (1e6, 3.0)],
            }],
        };
        let px = p.render();
        let blue = px.chunks_exact(4).filter(|c| c[..3] == COLORS[0]).count();
        assert!(blue > 300, "the series line is drawn ({blue} px)");
        assert_eq!(label(250_000.0), "250k");
        assert_eq!(label(0.5), "0.5");
    }
}

//! sward's default meadow in a Bevy scene: a sun, a ball you roll with the
//! arrow keys and a capsule walking a loop through the grass.
//!
//! ```text
//! cargo +nightly run --ignore-rust-version --release --example meadow
//! cargo +nightly run --ignore-rust-version --example meadow -- --headless --frames 30 --out meadow.png
//! ```
//!
//! `--headless` renders offscreen at a fixed 60 Hz step, writes frame N
//! (once Bevy's pipelines are ready) and exits: the mode the tests use.

pub mod scene;

use clap::Parser;

fn main() {
    let mut options = scene::Options::parse();
    options.headless |= options.bench.is_some();
    let mut app = scene::app(&options);
    if let Some(frames) = options.bench {
        match scene::bench(&mut app, frames) {
            Ok(report) => print!("{report}"),
            Err(e) => {
                eprintln!("error: {e}");
                std::process::exit(1);
            }
        }
    } else if options.headless {
        match scene::run_headless(&mut app, &options) {
            Ok(path) => println!("wrote {}", path.display()),
            Err(e) => {
                eprintln!("error: {e}");
                std::process::exit(1);
            }
        }
    } else {
        app.run();
    }
}

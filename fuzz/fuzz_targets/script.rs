//! The viewer's input scripts through `Script::parse` of sward-cli. The CLI
//! is a binary crate, so its `view/input.rs` and `view/script.rs` are
//! compiled in here by path, side by side as in the CLI (`script` reaches
//! the keys as `super::input`).
#![no_main]

#[allow(dead_code)]
#[path = "../../crates/sward-cli/src/view/input.rs"]
mod input;
#[allow(dead_code)]
#[path = "../../crates/sward-cli/src/view/script.rs"]
mod script;

use libfuzzer_sys::fuzz_target;
use script::{Next, Runner, Script};
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(script) = Script::parse(text, Path::new("fuzz.script")) {
            // Play the first frames (a legal `wait` may ask for billions):
            // no command comes out twice.
            let commands = script.commands.len();
            let mut runner = Runner::new(script);
            let mut seen = 0;
            for _ in 0..10_000 {
                match runner.advance() {
                    Next::Frame(run) => seen += run.len(),
                    Next::End(run) => {
                        seen += run.len();
                        break;
                    }
                }
            }
            assert!(seen <= commands);
        }
    }
});

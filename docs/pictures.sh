#!/usr/bin/env bash
# Regenerates the README's pictures with a release build (the README's are
# lavapipe's). The before/after pairs keep their left panels, rendered by
# the binary of commit 3d5dac4 (before the look), and get a new right one.
# Usage: docs/pictures.sh (from the repository root, after
# `cargo build --release -p sward-cli`).
set -euo pipefail
bin=${SWARD:-target/release/sward}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
frame() { # name args... -> $tmp/name/frame_NNNN.png
  local name=$1
  shift
  "$bin" render --size 1280x720 --out "$tmp/$name" "$@" >/dev/null
}
pair() { # out left right
  cargo run -q --release -p sward --example pair -- "$@"
}
# Frame 100 of the default camera (frames are deterministic: 101 frames
# give the same frame 100 as the README's --frames 240).
frame meadow --frames 101
cp "$tmp/meadow/frame_0100.png" docs/meadow.png
frame overview --camera overview --frames 1
cp "$tmp/overview/frame_0000.png" docs/overview.png
for cam in closeup trail; do
  frame "$cam" --camera "$cam" --frames 1
  pair "docs/look-$cam.png" "docs/look-$cam.png:left" "$tmp/$cam/frame_0000.png"
done
frame bare --camera trail --frames 1 --debug-view bare-ground
pair docs/bare-ground.png docs/bare-ground.png:left "$tmp/bare/frame_0000.png"
frame flat --camera tracks --frames 1 --lighting flat
frame lit --camera tracks --frames 1
pair docs/lighting.png "$tmp/flat/frame_0000.png" "$tmp/lit/frame_0000.png"
"$bin" render --frames 120 --fps 15 --size 960x540 --camera trail --no-save --apng docs/collisions.png --apng-step 3 >/dev/null
# The herd at t = 8.5 s (frame 34 at 4 fps), 960x540: its 600 colliders make
# lavapipe slow (about 10 s a frame).
"$bin" render --scene scenes/herd.toml --camera herd --frames 35 --fps 4 --size 960x540 --out "$tmp/herd" >/dev/null
cp "$tmp/herd/frame_0034.png" docs/herd.png
# The streamed 4 km world from 60 m up, flat lighting (the volumes of a 4 km
# world take lavapipe over ten minutes to bake).
"$bin" render --scene scenes/open-world.toml --camera high --lighting flat --frames 1 --size 960x540 --out "$tmp/open" >/dev/null
cp "$tmp/open/frame_0000.png" docs/open-world.png
echo "pictures written under docs/"

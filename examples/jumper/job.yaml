# An articulated figure jumps (4 key poses, 36 frames in between); a new character with a head
# jumps the same way, with no split into sub-parts.
source:
  keys: source_keys.svg
  frames: source_frames.svg
target:
  keys: target_keys.svg
output:
  frames: out/frames
  animation: out/animation.svg
  fps: 12

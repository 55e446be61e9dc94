# A figure walks (4 key poses, 32 frames in between them); an abstract character with a hole
# walks the same way.
source:
  keys: source_keys.svg
  frames: source_frames.svg
target:
  keys: target_keys.svg
output:
  frames: out/frames
  animation: out/animation.svg
  fps: 12

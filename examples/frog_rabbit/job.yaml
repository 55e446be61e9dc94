# A frog hops (3 key poses, 30 frames); a rabbit with ears, an eye and a tail hops the same way.
source:
  keys: source_keys.svg
  frames: source_frames.svg
target:
  keys: target_keys.svg
output:
  frames: out/frames
  animation: out/animation.svg
  layered: out/layered.svg
  motion: out/motion.json
  fps: 12

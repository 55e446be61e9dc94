# A bean hops; a ghost with an eye hops the same way.
source:
  keys: source_keys.svg
  frames: source_frames.svg
target:
  keys: target_keys.svg
output:
  frames: out/frames
  animation: out/animation.svg
  fps: 12
# The default pipeline, spelled out; change a stage or its options here.
pipeline:
  - load
  - use: sample
    with: {samples: 256}
  - register
  - fourier
  - use: multiscale
    with: {iterations: 4, reparametrise: 0, extrapolate: 0.25}
  - retarget
  - use: write
    with: {precision: 2}

# The hop example's bean, as an animated GIF (traced by the trace stage); the ghost, drawn in the
# key-pose file that `svgretarget keys hop.gif -k 3` wrote, hops the same way.
source:
  keys: {frames: [8, 12, 23]}  # the frames `svgretarget keys` chose
  frames: hop.gif
target:
  keys: target_keys.svg  # key_poses.svg with the 'draw' sublayers filled in
output:
  frames: out/frames
  animation: out/animation.svg
  fps: 12
  video: out/side_by_side.mp4
  side_by_side: true

#!/usr/bin/env bash
# Regenerate docs/images/inkscape_dialog.png: the dialog of Extensions > Animation > Retarget,
# open on the hop example, in Inkscape under Xvfb.
#
#   docs/make_dialog_screenshot.sh [OUT.png]
#
# Needs: Inkscape 1.2 (inkscape), Xvfb, xdotool, ImageMagick (import, convert), and a Python with
# svgretarget installed (PYTHON, default: .venv/bin/python if it exists, else python3).
# On Debian/Ubuntu: apt-get install inkscape xvfb xdotool imagemagick
#
# It touches no real Inkscape profile: the effect is installed into a throwaway one
# (INKSCAPE_PROFILE_DIR=$(mktemp -d)), which is removed at the end with Inkscape and Xvfb.
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$root/docs/images/inkscape_dialog.png}
if [ -z "${PYTHON:-}" ]; then
  if [ -x "$root/.venv/bin/python" ]; then PYTHON=$root/.venv/bin/python; else PYTHON=python3; fi
fi
for tool in inkscape Xvfb xdotool import convert; do
  command -v "$tool" >/dev/null || { echo "$0: $tool is not on PATH (see the head of this script)" >&2; exit 1; }
done
"$PYTHON" -c 'import svgretarget' 2>/dev/null || { echo "$0: $PYTHON cannot import svgretarget" >&2; exit 1; }

work=$(mktemp -d)
xvfb_pid=
inkscape_pid=
cleanup() {
  status=$?
  set +e
  if [ -n "$inkscape_pid" ]; then kill "$inkscape_pid" 2>/dev/null; wait "$inkscape_pid" 2>/dev/null; fi
  if [ -n "$xvfb_pid" ]; then kill "$xvfb_pid" 2>/dev/null; wait "$xvfb_pid" 2>/dev/null; fi
  rm -rf "$work"
  exit "$status"
}
trap cleanup EXIT

# A throwaway profile, with the effect installed into its extensions folder (the install command
# uses $INKSCAPE_PROFILE_DIR/extensions by itself; --dir says it outright).
export INKSCAPE_PROFILE_DIR=$work/profile
mkdir -p "$INKSCAPE_PROFILE_DIR"
"$PYTHON" -m svgretarget inkscape install --dir "$INKSCAPE_PROFILE_DIR/extensions" >/dev/null

# The effect's input document: hop's three files as the layers source keys, source frames, target keys.
hop=$root/examples/hop
"$PYTHON" -m svgretarget inkscape document "$hop/source_keys.svg" "$hop/source_frames.svg" \
  "$hop/target_keys.svg" -o "$work/hop.svg" >/dev/null

# Xvfb on a free display, fixed screen size.
display=99
while [ -e "/tmp/.X$display-lock" ] || [ -e "/tmp/.X11-unix/X$display" ]; do display=$((display + 1)); done
Xvfb ":$display" -screen 0 1280x900x24 -nolisten tcp >"$work/xvfb.log" 2>&1 &
xvfb_pid=$!
export DISPLAY=:$display
for _ in $(seq 50); do xdotool getdisplaygeometry >/dev/null 2>&1 && break; sleep 0.1; done

# A shortcut for the effect's action (app.org.svgretarget.retarget: the dialog, as the menu item
# Extensions > Animation > Retarget... opens it), in the throwaway profile's keys. Running the
# action at start-up instead (inkscape --actions=org.svgretarget.retarget doc.svg) crashes
# Inkscape 1.2.2 (a segfault before the window exists), and clicking through the menu needs the
# menu's pixel positions.
mkdir -p "$INKSCAPE_PROFILE_DIR/keys"
cat >"$INKSCAPE_PROFILE_DIR/keys/default.xml" <<'KEYS'
<?xml version="1.0"?>
<keys name="svgretarget screenshot">
  <bind gaction="app.org.svgretarget.retarget" keys="&lt;ctrl&gt;&lt;shift&gt;&lt;alt&gt;F12"/>
</keys>
KEYS

# The id of the first visible window whose name matches $1, waiting up to 60 s while Inkscape runs.
window() {
  local id
  for _ in $(seq 120); do
    id=$(xdotool search --onlyvisible --name "$1" 2>/dev/null | head -n 1 || true)
    [ -n "$id" ] && { echo "$id"; return 0; }
    kill -0 "$inkscape_pid" 2>/dev/null || { cat "$work/inkscape.log" >&2; echo "$0: Inkscape exited" >&2; exit 1; }
    sleep 0.5
  done
  cat "$work/inkscape.log" >&2
  echo "$0: no $2 after 60 s" >&2
  exit 1
}

# Inkscape on the document; once its window is up, the shortcut opens the dialog. Its own
# application id: beside an Inkscape already open on this D-Bus session, a plain `inkscape` would
# hand the document to that one and exit.
inkscape --app-id-tag="svgretarget_screenshot_$$" "$work/hop.svg" >"$work/inkscape.log" 2>&1 &
inkscape_pid=$!
main=$(window ' - Inkscape$' "Inkscape window")
sleep 2  # let it finish loading the document
xdotool windowfocus --sync "$main"
xdotool key --clearmodifiers ctrl+shift+alt+F12

win=$(window '^Retarget' "window named Retarget")
sleep 2  # let the dialog draw itself

mkdir -p "$(dirname "$out")"
import -window "$win" "$work/dialog.png"
convert "$work/dialog.png" -strip -colors 64 "PNG8:$out"
echo "$out ($(xdotool getwindowname "$win"), $(identify -format '%wx%h' "$out"), $(wc -c <"$out") bytes)"

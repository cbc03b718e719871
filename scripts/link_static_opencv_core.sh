#!/bin/sh
# Link launcher of the sehdr program (RULE_LAUNCH_LINK, models/CMakeLists.txt):
# runs the link command given after "--" with OpenCV's shared core replaced by
# its static archive and the shared libraries that archive needs, so that the
# program does not load libopencv_core.so and the 13 libraries behind it
# (GLX, X11, LAPACK, ...) at start-up.  Why and what was measured:
# docs/sweep.md, "Start-up and sweep efficiency".
#
# usage: link_static_opencv_core.sh SHARED_CORE STATIC_CORE [LIB...] -- COMMAND...
set -eu
shared=$1
static=$2
shift 2
extra=""
while [ "$1" != "--" ]; do
  extra="$extra $1"
  shift
done
shift
found=0
for a in "$@"; do
  shift
  if [ "$a" = "$shared" ]; then
    found=1
    set -- "$@" "$static"
    for e in $extra; do set -- "$@" "$e"; done
  else
    set -- "$@" "$a"
  fi
done
if [ "$found" = 0 ]; then
  echo "link_static_opencv_core.sh: $shared is not on the link line; linking it as given" >&2
fi
exec "$@"

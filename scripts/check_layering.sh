#!/usr/bin/env bash
# Layering of the source tree: applications depend on models, never the
# reverse, and the physics is plain C++.  Every folder under models/ other
# than sc/ (the SystemC modules) and app/ (the applications), and stimuli/,
# must not include headers of sc/ or app/, nor SystemC or TLM.
#
#   scripts/check_layering.sh [ROOT]     check the tree at ROOT (default: this checkout)
#   scripts/check_layering.sh --self-test  show that the check fails on a violation
#
# Exit 0 when clean; 1 with one line per offending include otherwise.
set -euo pipefail

# Known exceptions, one "FILE|INCLUDED HEADER" per line, each with its reason (none today).
ALLOWED=()

check() {
  local root=$1 bad=0 dirs=()
  local d
  for d in "$root"/models/*/; do
    case "$(basename "$d")" in sc|app) continue ;; esac
    dirs+=("$d")
  done
  [[ -d $root/stimuli ]] && dirs+=("$root/stimuli/")
  ((${#dirs[@]})) || { echo "check_layering: no model folders under $root" >&2; return 2; }
  local line file inc rel ok a
  while IFS= read -r line; do
    file=${line%%:*}
    rel=${file#"$root"/}
    inc=$(sed -E 's/^[^:]*:[0-9]+:[[:space:]]*#[[:space:]]*include[[:space:]]*[<"]([^>"]*)[>"].*/\1/' <<<"$line")
    ok=0
    for a in ${ALLOWED[@]+"${ALLOWED[@]}"}; do
      [[ "$rel|$inc" == "$a" ]] && ok=1
    done
    ((ok)) && continue
    echo "layering: $rel includes \"$inc\": physics folders must not depend on sc/, app/ or SystemC"
    bad=1
  done < <(grep -rnE --include='*.hpp' --include='*.cpp' --include='*.h' --include='*.in' \
             '^[[:space:]]*#[[:space:]]*include[[:space:]]*[<"]((\.\./)*(sc|app|sysc)/|systemc|tlm)' "${dirs[@]}" || true)
  return $bad
}

self_test() {
  local tmp
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' RETURN
  mkdir -p "$tmp/models/kernels" "$tmp/models/sc" "$tmp/models/app" "$tmp/models/noise" "$tmp/stimuli"
  echo '#include "kernels/adc.hpp"' >"$tmp/models/kernels/a.cpp"
  echo '#include <systemc>' >"$tmp/models/sc/m.hpp"                             # sc/ may use SystemC
  echo '#include "noise/noise_model.hpp"' >"$tmp/models/app/r.cpp"             # app/ may use anything
  check "$tmp" >/dev/null || { echo "self-test: a clean tree was refused"; return 1; }
  local v
  for v in '#include "sc/sensor_chip.hpp"' '#include "app/full_config.hpp"' '#include <systemc>' \
           '  #  include <tlm_utils/simple_target_socket.h>' '#include "../sc/x.hpp"'; do
    for f in models/kernels/b.cpp stimuli/s.cpp models/noise/n.hpp; do
      echo "$v" >"$tmp/$f"
      if check "$tmp" >/dev/null; then echo "self-test: '$v' in $f was not caught"; return 1; fi
      rm "$tmp/$f"
    done
  done
  echo "self-test: every violation caught, the clean tree accepted"
}

if [[ ${1:-} == --self-test ]]; then
  self_test
  exit $?
else
  root=${1:-$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)}
  status=0
  check "$root" || status=$?
  ((status)) || echo "layering: physics folders are free of sc/, app/ and SystemC includes"
  exit "$status"
fi

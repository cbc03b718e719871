#!/usr/bin/env bash
# One-command set-up for a fresh Debian 12 machine (run as root), then one job:
#   scripts/bootstrap.sh run    install, build, run the main job (embedded default) into out/
#   scripts/bootstrap.sh test   install, build, run the whole test suite, then the whole suite
#                               again under ASan + UBSan + LeakSanitizer (clang, build-asan/)
#   scripts/bootstrap.sh sanitize  install, then only the sanitizer stage (build-asan/)
# Idempotent: packages already present are not reinstalled, the build is incremental.
set -euo pipefail
cd "$(dirname "$0")/.."

job="${1:-}"
case "$job" in run|test|sanitize) ;; *) echo "usage: $0 run|test|sanitize" >&2; exit 2 ;; esac

packages=(build-essential cmake pkg-config libsystemc-dev libopencv-dev libopencv-contrib-dev
          catch2 libyaml-cpp-dev libcli11-dev libfmt-dev nlohmann-json3-dev libtbb-dev
          libbenchmark-dev python3-numpy python3-matplotlib gtkwave
          python3-scipy python3-opencv ngspice parallel slurm-wlm munge chromium xvfb
          clang libclang-rt-14-dev)
packages+=(clang-format clang-tidy iwyu)  # tidy: scripts/lint.sh (format check, clang-tidy, include-what-you-use)
packages+=(python3-lxml python3-pil)  # EMVA 1288: the reference implementation run by testbenches/app/characterize (its process module)
packages+=(ccache)  # reliability: the sanitizer build (bootstrap.sh sanitize, second build directory)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "bootstrap: installing ${missing[*]}" >&2
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
fi

jobs=$(nproc)
# ccache for both builds (gcc in build/, clang in build-asan/): a rerun or a fresh
# clone with a warm cache recompiles nothing.  Paths are hashed relative to the
# checkout, so that clones in other places share the cache.
export CCACHE_BASEDIR="$PWD"
export CCACHE_NOHASHDIR=1  # line tables would otherwise put the build directory in the key
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)

# The whole ctest suite under ASan + UBSan + LeakSanitizer (clang, -O1, line
# tables for the reports; docs/reliability.md, "Fuzzing and sanitizers"), with the
# bounded libFuzzer runs; every test of the suite, with its normal workload.
sanitizer_stage() {
  local t0=$SECONDS
  cmake -S . -B build-asan -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -gline-tables-only" -DSEHDR_SANITIZE=address,undefined -DSEHDR_FUZZ=ON \
    "${launcher[@]}" >/dev/null
  cmake --build build-asan -j"$jobs"
  local t1=$SECONDS
  bash scripts/sanitizers/ctest_asan.sh build-asan
  echo "bootstrap: sanitizer stage: build $((t1 - t0)) s, suite $((SECONDS - t1)) s" >&2
}

if [ "$job" = sanitize ]; then
  sanitizer_stage
  exit 0
fi
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" >/dev/null
cmake --build build -j"$jobs"

if [ "$job" = run ]; then
  ./build/sehdr run --out out
  echo "bootstrap: outputs in out/ (start with out/index.md; waveforms: gtkwave -a waveforms/sehdr_default.gtkw out/sehdr.vcd)" >&2
else
  ctest --test-dir build -j"$jobs" --output-on-failure
  sanitizer_stage
fi

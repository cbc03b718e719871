#!/usr/bin/env bash
# One-command set-up for a fresh Debian 12 machine (run as root), then one job:
#   scripts/bootstrap.sh run    install, build, run the main job (embedded default) into out/
#   scripts/bootstrap.sh test   install, build, run the whole test suite
#   scripts/bootstrap.sh sanitize  install, then the reliability tests and the libFuzzer targets
#                               under ASan + UBSan + LeakSanitizer (clang, build-asan/)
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
if [ "$job" = sanitize ]; then
  # The reliability tests and the bounded libFuzzer runs under ASan + UBSan + LeakSanitizer
  # (clang, -O1; docs/reliability.md, "Fuzzing and sanitizers").
  export CCACHE_BASEDIR="$PWD"
  cmake -S . -B build-asan -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g" -DSEHDR_SANITIZE=address,undefined -DSEHDR_FUZZ=ON \
    -DCMAKE_CXX_COMPILER_LAUNCHER=ccache >/dev/null
  cmake --build build-asan -j"$jobs" --target sehdr test_reliability fuzz_config fuzz_scene_header fuzz_scene_file
  exec bash scripts/sanitizers/ctest_asan.sh build-asan -R "^(test_reliability|fuzz):"
fi
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$jobs"

if [ "$job" = run ]; then
  ./build/sehdr run --out out
  echo "bootstrap: outputs in out/ (start with out/index.md; waveforms: gtkwave -a waveforms/sehdr_default.gtkw out/sehdr.vcd)" >&2
else
  ctest --test-dir build -j"$jobs" --output-on-failure
fi

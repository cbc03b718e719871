#!/usr/bin/env bash
# Static checks of the C++ sources: clang-format (style, .clang-format) and clang-tidy
# (.clang-tidy profile) over the compilation database.
#
#   scripts/lint.sh                  format check + clang-tidy, build dir ./build
#   scripts/lint.sh --format         format check only (fast; what ctest runs)
#   scripts/lint.sh --tidy           clang-tidy only
#   scripts/lint.sh --fix-format     rewrite files in place with clang-format
#   options: -B DIR (build directory holding compile_commands.json, default build),
#            -j N (clang-tidy jobs, default 2), then optional files (default: every tracked
#            .cpp/.hpp for the format check, every project source in the database for tidy).
#
# Exit status: 0 clean, 1 findings, 2 bad usage or a missing tool. Configure with
# -DCMAKE_EXPORT_COMPILE_COMMANDS=ON (the default in this project) for the tidy part.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
mode=all
build=build
jobs=2
files=()
while [[ $# -gt 0 ]]; do
    case "$1" in
    --format) mode=format ;;
    --tidy) mode=tidy ;;
    --fix-format) mode=fix ;;
    -B) build=$2; shift ;;
    -j) jobs=$2; shift ;;
    -h | --help) sed -n '2,15p' "${BASH_SOURCE[0]}"; exit 0 ;;
    -*) echo "lint.sh: unknown option $1" >&2; exit 2 ;;
    *) files+=("$1") ;;
    esac
    shift
done
cd "$root"
[[ "$build" = /* ]] || build="$root/$build"

pick() {  # first tool found among the names given
    for t in "$@"; do command -v "$t" >/dev/null 2>&1 && { echo "$t"; return 0; }; done
    return 1
}

status=0
if [[ $mode == format || $mode == fix || $mode == all ]]; then
    fmt=$(pick clang-format clang-format-14) || { echo "lint.sh: clang-format not found (scripts/bootstrap.sh installs it)" >&2; exit 2; }
    if [[ ${#files[@]} -gt 0 ]]; then
        list=("${files[@]}")
    else
        mapfile -t list < <(git ls-files '*.cpp' '*.hpp' '*.h')
    fi
    if [[ $mode == fix ]]; then
        "$fmt" -i --style=file "${list[@]}"
        exit 0
    fi
    # One clang-format process for all files (a process per file costs minutes on a busy
    # machine); every violation line starts with the file name.
    mapfile -t badfiles < <("$fmt" --style=file --dry-run --Werror "${list[@]}" 2>&1 |
        sed -n 's/^\(.*\):[0-9]*:[0-9]*: error: code should be clang-formatted.*/\1/p' | sort -u)
    for f in "${badfiles[@]}"; do
        echo "format: $f differs from .clang-format (scripts/lint.sh --fix-format $f)"
    done
    bad=${#badfiles[@]}
    echo "format: ${#list[@]} files checked, $bad not formatted"
    [[ $bad -eq 0 ]] || status=1
fi

if [[ $mode == tidy || $mode == all ]]; then
    tidy=$(pick clang-tidy clang-tidy-14) || { echo "lint.sh: clang-tidy not found (scripts/bootstrap.sh installs it)" >&2; exit 2; }
    db="$build/compile_commands.json"
    [[ -f $db ]] || { echo "lint.sh: $db missing: configure with -DCMAKE_EXPORT_COMPILE_COMMANDS=ON" >&2; exit 2; }
    if [[ ${#files[@]} -gt 0 ]]; then
        srcs=("${files[@]}")
    else
        # Project translation units only (not generated sources in the build tree).
        mapfile -t srcs < <(/usr/bin/python3 - "$db" "$root" <<'PY'
import json, os, sys
db, root = sys.argv[1], sys.argv[2]
seen = set()
for e in json.load(open(db)):
    f = os.path.normpath(os.path.join(e["directory"], e["file"]))
    if f.startswith(root + "/") and "/build" not in f[len(root):] and f not in seen:
        seen.add(f)
        print(f)
PY
)
    fi
    log=$(mktemp)
    trap 'rm -f "$log"' EXIT
    printf '%s\n' "${srcs[@]}" | xargs -P "$jobs" -n 1 "$tidy" -p "$build" --quiet >"$log" 2>/dev/null || true
    # A header's finding is reported once per translation unit including it: count it once.
    grep -E '(warning|error): .*\[[a-z-]+.*\]$' "$log" | sort -u >"$log.u" || true
    cat "$log.u"
    findings=$(wc -l <"$log.u")
    rm -f "$log.u"
    echo "tidy: ${#srcs[@]} translation units checked, $findings findings"
    [[ $findings -eq 0 ]] || status=1
fi
exit $status

#!/usr/bin/env bash
# Static checks of the C++ sources: clang-format (style, .clang-format) and clang-tidy
# (.clang-tidy profile) over the compilation database.
#
#   scripts/lint.sh                  format check + clang-tidy, build dir ./build
#   scripts/lint.sh --format         format check only (fast; what ctest runs)
#   scripts/lint.sh --tidy           clang-tidy only
#   scripts/lint.sh --fix-format     rewrite files in place with clang-format
#   scripts/lint.sh --tidy --changed [REF]   clang-tidy on the translation units changed since
#                                    the merge base with REF (default main), plus every unit that
#                                    includes a changed project header (what the ctest lint:tidy runs)
#   options: -B DIR (build directory holding compile_commands.json, default build),
#            -j N (clang-tidy jobs, default 2), then optional files (default: every tracked
#            .cpp/.hpp for the format check, every project source in the database for tidy).
#   tidy keeps one log per translation unit in DIR/tidy-logs (--log-dir D to choose), models/
#   and stimuli/ first, so a long run's partial results survive an interruption;
#   --resume skips the units that already have a finished log there (an interrupted
#   whole-tree run continues where it stopped). The findings are read from the logs.
#
# Exit status: 0 clean, 1 findings, 2 bad usage or a missing tool. Configure with
# -DCMAKE_EXPORT_COMPILE_COMMANDS=ON (the default in this project) for the tidy part.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
mode=all
build=build
jobs=2
files=()
changed=""
logdir=""
resume=0
while [[ $# -gt 0 ]]; do
    case "$1" in
    --format) mode=format ;;
    --tidy) mode=tidy ;;
    --fix-format) mode=fix ;;
    -B) build=$2; shift ;;
    -j) jobs=$2; shift ;;
    --log-dir) logdir=$2; shift ;;
    --resume) resume=1 ;;
    --changed)
        changed=main
        if [[ $# -gt 1 && $2 != -* ]]; then changed=$2; shift; fi ;;
    -h | --help) sed -n '2,22p' "${BASH_SOURCE[0]}"; exit 0 ;;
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
        # C++ only: clang-format would rewrite Markdown, YAML or Python as if it were C++.
        list=()
        for f in "${files[@]}"; do
            case "$f" in
            *.cpp | *.hpp | *.h | *.cc) list+=("$f") ;;
            *) echo "lint.sh: $f is not a C++ source; left as it is" >&2 ;;
            esac
        done
        [[ ${#list[@]} -gt 0 ]] || exit 0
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
    elif [[ -n $changed ]]; then
        # Changed sources and headers since the merge base; a header is checked through the
        # translation units of the database that include it (clang-tidy reads it there).
        base=$(git merge-base HEAD "$changed" 2>/dev/null) || { echo "lint.sh: no merge base with $changed" >&2; exit 2; }
        mapfile -t touched < <( { git diff --name-only "$base" -- '*.cpp' '*.hpp' '*.h'; git ls-files --others --exclude-standard -- '*.cpp' '*.hpp' '*.h'; } | sort -u)
        mapfile -t srcs < <(/usr/bin/python3 - "$db" "$root" "${touched[@]}" <<'PY'
import json, os, re, sys
db, root = sys.argv[1], sys.argv[2]
changed = [c for c in sys.argv[3:] if os.path.exists(os.path.join(root, c))]
units = []
for e in json.load(open(db)):
    f = os.path.normpath(os.path.join(e["directory"], e["file"]))
    if f.startswith(root + "/") and "/build" not in f[len(root):] and f not in units:
        units.append(f)
heads = [c for c in changed if not c.endswith(".cpp")]
out = set(os.path.join(root, c) for c in changed if c.endswith(".cpp") and os.path.join(root, c) in units)
if heads:
    pat = re.compile(r'#\s*include\s*"([^"]+)"')
    # Transitive closure over the project's own quoted includes (paths relative to models/,
    # the repository root, the including file's folder or testbenches/common).
    inc_dirs = [root + "/models", root, root + "/testbenches/common", root + "/testbenches/sc"]
    cache = {}
    def includes(f):
        if f in cache:
            return cache[f]
        cache[f] = set()
        try:
            text = open(f, encoding="utf-8", errors="replace").read()
        except OSError:
            return cache[f]
        for name in pat.findall(text):
            for d in [os.path.dirname(f)] + inc_dirs:
                p = os.path.normpath(os.path.join(d, name))
                if os.path.exists(p):
                    cache[f].add(p)
                    cache[f] |= includes(p)
                    break
        return cache[f]
    targets = set(os.path.join(root, h) for h in heads)
    for u in units:
        if includes(u) & targets:
            out.add(u)
for f in sorted(out):
    print(f)
PY
)
        if [[ ${#srcs[@]} -eq 0 ]]; then
            echo "tidy: no translation unit changed since $(git rev-parse --short "$base")"
            exit $status
        fi
    else
        # Project translation units only (not generated sources in the build tree): the
        # models and stimuli first, then the testbenches.
        mapfile -t srcs < <(/usr/bin/python3 - "$db" "$root" <<'PY'
import json, os, sys
db, root = sys.argv[1], sys.argv[2]
seen = set()
for e in json.load(open(db)):
    f = os.path.normpath(os.path.join(e["directory"], e["file"]))
    if f.startswith(root + "/") and "/build" not in f[len(root):]:
        seen.add(f)
order = {"models": 0, "stimuli": 1, "testbenches": 2}
for f in sorted(seen, key=lambda f: (order.get(f[len(root) + 1:].split("/")[0], 3), f)):
    print(f)
PY
)
    fi
    [[ -n $logdir ]] || logdir="$build/tidy-logs"
    mkdir -p "$logdir"
    # One log per unit, named after its path; a unit's log is renamed to .log only when its
    # clang-tidy has finished, so --resume never trusts a half-written one.
    logs=()
    todo=()
    for f in "${srcs[@]}"; do
        rel=${f#"$root"/}
        l="$logdir/${rel//\//__}.log"
        logs+=("$l")
        if [[ $resume -eq 1 && -f $l ]]; then continue; fi
        rm -f "$l"
        todo+=("$f")
    done
    t0=$(date +%s)
    if [[ ${#todo[@]} -gt 0 ]]; then
        printf '%s\n' "${todo[@]}" | ROOT="$root" LOGDIR="$logdir" TIDY="$tidy" BUILD="$build" \
            xargs -P "$jobs" -I{} bash -c 'f=$1; rel=${f#"$ROOT"/}; l="$LOGDIR/${rel//\//__}.log"
                "$TIDY" -p "$BUILD" --quiet "$f" >"$l.part" 2>&1 || echo "tidy: clang-tidy exit $? on $rel" >>"$l.part"
                mv "$l.part" "$l"' _ {} || true
    fi
    t1=$(date +%s)
    # A header's finding is reported once per translation unit including it: count it once.
    found=$(mktemp)
    trap 'rm -f "$found"' EXIT
    missing=0
    for l in "${logs[@]}"; do [[ -f $l ]] || missing=$((missing + 1)); done
    for l in "${logs[@]}"; do
        if [[ -f $l ]]; then grep -E '((warning|error): .*\[[a-z-]+.*\]$)|^tidy: clang-tidy exit' "$l" || true; fi
    done | sort -u >"$found" || true
    cat "$found"
    findings=$(wc -l <"$found")
    echo "tidy: ${#srcs[@]} translation units (${#todo[@]} run now in $((t1 - t0)) s at -j $jobs), $findings findings; logs in $logdir"
    if [[ $missing -gt 0 ]]; then
        echo "tidy: $missing units have no finished log (interrupted): rerun with --resume"
        status=1
    fi
    [[ $findings -eq 0 ]] || status=1
fi
exit $status

#!/usr/bin/env bash
# scripts/check-includes (issue 17, item 4): the repository passes, and on a
# small tree it builds here each violation is found, named by file and line,
# with exit 1.
# Usage: check_includes_test.sh <repo root>
set -u
root=${1:?usage: check_includes_test.sh <repo root>}
check="$root/scripts/check-includes"
command -v python3 >/dev/null || { echo "SKIP: no python3"; exit 0; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
ok() { echo "ok: $*"; }
bad() { echo "FAIL: $*"; fail=1; }

# 1. The repository itself: no violation, every module linked directly.
out=$("$check" --root "$root" --strict 2>&1); rc=$?
if [ $rc -eq 0 ]; then ok "repository passes"; else bad "repository: rc $rc"; echo "$out"; fi
grep -q 'pgloc_io_gnss *lib/io/gnss' <<<"$out" || bad "no summary line for pgloc_io_gnss"

# A tree with modules a (bottom), b (links a), c (links b).
t="$tmp/tree"
mk() {  # mk <module> <cmake text> <file> <file text>
  mkdir -p "$t/lib/$1"
  printf '%s\n' "$2" >"$t/lib/$1/CMakeLists.txt"
  printf '%s\n' "$4" >"$t/lib/$1/$3"
}
reset() {
  rm -rf "$t"
  mk a 'add_library(pgloc_a a.cc)' a.h '// a'
  printf '#include "a/a.h"\n' >"$t/lib/a/a.cc"
  mk b 'add_library(pgloc_b b.cc)
target_link_libraries(pgloc_b PUBLIC pgloc_a)' b.h '#include "a/a.h"'
  printf '#include "b/b.h"\n' >"$t/lib/b/b.cc"
  mk c 'add_library(pgloc_c c.cc)
target_link_libraries(pgloc_c PRIVATE pgloc_b)' c.cc '#include "b/b.h"'
}
expect() {  # expect <rc> <regex> <what> [checker flags]
  local want=$1 rx=$2 what=$3; shift 3
  out=$("$check" --root "$t" "$@" 2>&1); rc=$?
  if [ $rc -ne "$want" ]; then bad "$what: rc $rc, want $want"; echo "$out"
  elif [ -n "$rx" ] && ! grep -Eq "$rx" <<<"$out"; then
    bad "$what: output lacks /$rx/"; echo "$out"
  else ok "$what"; fi
}

reset
expect 0 'pgloc_c .* includes: b' "clean tree passes"

# c includes a/a.h: reached through b's PUBLIC link: a note, not an error;
# --strict wants the direct link.
reset; printf '#include "b/b.h"\n#include "a/a.h"\n' >"$t/lib/c/c.cc"
expect 0 'note: lib/c/c.cc:2: "a/a.h": pgloc_c reaches pgloc_a only through pgloc_b' \
  "include through a PUBLIC link is a note"
expect 1 'error: lib/c/c.cc:2: includes "a/a.h" \(module a, pgloc_a\) but pgloc_c' \
  "--strict: the same include is an error" --strict

# b's link to a made PRIVATE: a/a.h is not visible to c any more.
reset; printf '#include "b/b.h"\n#include "a/a.h"\n' >"$t/lib/c/c.cc"
printf 'add_library(pgloc_b b.cc)\ntarget_link_libraries(pgloc_b PRIVATE pgloc_a)\n' \
  >"$t/lib/b/CMakeLists.txt"
expect 1 'error: lib/c/c.cc:2: includes "a/a.h" .* does not link pgloc_a \(nor through PUBLIC links\)' \
  "include through a PRIVATE link is an error"

# a includes b (upwards) without linking it.
reset; printf '#include "a/a.h"\n#include "b/b.h"\n' >"$t/lib/a/a.cc"
expect 1 'error: lib/a/a.cc:2: includes "b/b.h" \(module b, pgloc_b\) but pgloc_a \(lib/a/CMakeLists.txt\) does not link pgloc_b' \
  "upward include without a link"

# ... and with the link: a cycle.
printf 'add_library(pgloc_a a.cc)\ntarget_link_libraries(pgloc_a PRIVATE pgloc_b)\n' \
  >"$t/lib/a/CMakeLists.txt"
expect 1 'error: link cycle pgloc_a <-> pgloc_b' "link cycle"

# A header that does not exist.
reset; printf '#include "a/a.h"\n#include "a/gone.h"\n' >"$t/lib/a/a.cc"
expect 1 'error: lib/a/a.cc:2: "a/gone.h": no such header under lib/' "missing header"

# A link nothing includes (pgloc and a mapped third-party library).
reset
printf 'add_library(pgloc_c c.cc)\ntarget_link_libraries(pgloc_c PRIVATE pgloc_b Ceres::ceres)\n' \
  >"$t/lib/c/CMakeLists.txt"
expect 1 'error: lib/c/CMakeLists.txt: pgloc_c links Ceres::ceres but none of its files includes a header of it' \
  "unused third-party link"
printf '#include <ceres/ceres.h>\n' >"$t/lib/c/c.cc"
expect 1 'error: lib/c/CMakeLists.txt: pgloc_c links pgloc_b but none' "unused pgloc link"

# Sub-folder modules (lib/io/gnss): the deepest folder with a target.
reset; mk io/x 'add_library(pgloc_io_x x.cc)
target_link_libraries(pgloc_io_x PUBLIC pgloc_a)' x.h '#include "a/a.h"'
printf '#include "io/x/x.h"\n' >"$t/lib/io/x/x.cc"
printf '#include "b/b.h"\n#include "io/x/x.h"\n' >"$t/lib/c/c.cc"
expect 1 'includes "io/x/x.h" \(module io/x, pgloc_io_x\)' "sub-folder module named"

[ $fail -eq 0 ] && echo "check_includes_test: all passed"
exit $fail

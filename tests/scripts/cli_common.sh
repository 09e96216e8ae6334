# Sourced by the pgloc command-line tests (cli_test.sh, tight_flags_test.sh)
# once $pgloc names the binary: $tmp, a temp folder named after the test and
# removed on exit; fail MESSAGE (prints FAIL:, exit 1); expect.
tmp=$(mktemp -d "${TMPDIR:-/tmp}/$(basename "$0" .sh).XXXXXX")
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

# expect RC PATTERN ARGS...: exit code RC and PATTERN (grep -E) in stdout+stderr.
expect() {
  local rc="$1" pattern="$2"
  shift 2
  "$pgloc" "$@" >"$tmp/out" 2>&1
  local got=$?
  [ "$got" -eq "$rc" ] || fail "pgloc $*: exit $got, expected $rc: $(head -5 "$tmp/out")"
  grep -qE -- "$pattern" "$tmp/out" || fail "pgloc $*: no '$pattern' in: $(head -20 "$tmp/out")"
}

# Shared by the CLI test scripts (source it after setting bin): a scratch
# folder removed at exit, failure counting, and expect_error.
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# expect_error "<substring of the message>" args...
expect_error() {
  local want="$1"; shift
  if "$bin" "$@" >"$tmp/out" 2>"$tmp/err"; then
    fail "'$*' should have failed"
  elif ! grep -qi -- "$want" "$tmp/err" "$tmp/out"; then
    fail "'$*' error does not mention '$want': $(cat "$tmp/err")"
  fi
}

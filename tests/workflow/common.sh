# Sourced by the workflow tests, after `here` is set to their folder (tests/workflow).
# start_test NAME FLOCSIM WORK_DIR FILE...: sets `test_name`, `flocsim` and `work`, makes WORK_DIR
# afresh with the named files of tests/workflow in it, and enters it.
start_test() {
  test_name=$1
  flocsim=$2
  work=$3
  shift 3
  rm -rf "$work"
  mkdir -p "$work"
  local file
  for file in "$@"; do cp "$here/$file" "$work/"; done
  cd "$work"
}

# fail MESSAGE: ends the test, naming it.
fail() {
  echo "$test_name: FAIL: $*" >&2
  exit 1
}

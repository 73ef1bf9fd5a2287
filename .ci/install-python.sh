#!/usr/bin/env bash
# The Python side of the tests in two venvs:
#   .venv            fmpy, pytest, third-party masters, pymoo comparison, campaigns (Dask)
#   .venv-container  an older fmpy whose fmucontainer builds working FMI 2 container FMUs
#                    (see tests/python/requirements-container.txt for why)
# A venv whose stamp matches the hash of its requirements files is left alone (no pip run),
# so a second call returns at once.
set -euo pipefail
cd "$(dirname "$0")/.."
install_venv() {
  local dir=$1
  shift
  local stamp="$dir/.requirements.sha256"
  local hash
  hash=$(for req in "$@"; do echo "== $req"; [ ! -f "$req" ] || cat "$req"; done | sha256sum | cut -d' ' -f1)
  if [ -x "$dir/bin/python" ] && [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$hash" ]; then
    return 0
  fi
  [ -x "$dir/bin/python" ] || python3 -m venv "$dir"
  "$dir/bin/python" -m pip install -q --disable-pip-version-check --upgrade pip
  local req
  for req in "$@"; do
    if [ -f "$req" ]; then
      "$dir/bin/python" -m pip install -q --disable-pip-version-check -r "$req"
    fi
  done
  echo "$hash" >"$stamp"
}
install_venv .venv tests/python/requirements.txt benches/pymoo/requirements.txt python/requirements.txt
install_venv .venv-container tests/python/requirements-container.txt

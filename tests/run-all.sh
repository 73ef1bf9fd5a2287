#!/usr/bin/env bash
# The whole test suite on any machine: first the set-up (Debian packages, the Python venvs,
# fmi-sim; each install script skips what is already there, so a set-up machine passes
# through in well under a second), then the FMUs, the Rust tests against them, and the
# Python tests (fmpy, third-party masters). Where Wine and the mingw-w64 cross compiler are
# installed (.ci/install-system.sh installs them on Debian), the archives also get their win64
# DLL and the Windows binaries are run under Wine against the Linux ones; likewise, where
# qemu-aarch64 and the aarch64 cross compiler are, the aarch64-linux binaries under qemu.
set -euo pipefail
cd "$(dirname "$0")/.."
bash .ci/install-system.sh
bash .ci/install-python.sh
bash .ci/install-tools.sh
# Tools that .ci/install-tools.sh puts into .tools/ (fmi-sim).
export PATH="$PWD/.tools/bin:$PATH"
windows=0
if command -v wine >/dev/null && command -v x86_64-w64-mingw32-gcc >/dev/null; then
  windows=1
  bash .ci/build-windows.sh
else
  echo "run-all: no wine or x86_64-w64-mingw32-gcc: no win64 binaries, Windows tests skipped"
fi
aarch64=0
if command -v qemu-aarch64 >/dev/null && command -v aarch64-linux-gnu-gcc >/dev/null; then
  aarch64=1
  bash .ci/build-aarch64.sh
else
  echo "run-all: no qemu-aarch64 or aarch64-linux-gnu-gcc: no aarch64-linux binaries, aarch64 tests skipped"
fi
cargo run -p fmu-build --release
cargo test --workspace --release
if [ -d tests/python ]; then
  .venv/bin/python -m pytest tests/python -q
fi
if [ "$windows" = 1 ]; then
  bash tests/windows/run.sh
fi
if [ "$aarch64" = 1 ]; then
  bash tests/aarch64/run.sh
fi

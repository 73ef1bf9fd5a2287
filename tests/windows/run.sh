#!/usr/bin/env bash
# The Windows x86-64 binaries under Wine, against the Linux ones on the same archives:
#   - `terrafmu.exe cosim` on the TerraWheel, TractionController, Rover and Trivial FMUs
#     (their win64 DLLs) writes the same CSV as `terrafmu cosim` on Linux (linux64 .so);
#   - `terrafmu.exe system run` on the default scenario's SSP export (9 FMU instances) writes
#     the same CSV as on Linux;
#   "the same": identical bytes, or within the rule of tests/windows/compare.py (the C
#   runtimes' exp, pow, sin… differ in the last bit);
#   - every run unpacks into a temporary folder whose Windows path has a drive letter and a
#     space, so the FMUs are handed `file:///Z:/…%20…/resources` and must read their soil
#     library through it.
# Needs: wine, the mingw-w64 compiler, target/release/terrafmu, and target/fmu/*.fmu built with
# win64 binaries (.ci/build-windows.sh, then `cargo run -p fmu-build --release`); see docs/fmi.md.
# Prints `N passed, N failed` and exits non-zero on any failure.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
cd "$root"
target=${CARGO_TARGET_DIR:-target}
linux="$target/release/terrafmu"
win_dir="$target/cross/x86_64-pc-windows-gnu/release"
fmus="$target/fmu"
for need in "$linux" "$win_dir/terrafmu.exe" "$fmus/TerraWheel.fmu"; do
  [ -e "$need" ] || { echo "windows tests: $need is missing (see docs/fmi.md, Windows binaries)" >&2; exit 1; }
done

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# A private Wine prefix, kept between runs (creating one costs about 10 s); no Mono or Gecko
# installer dialogs, no Wine debug chatter in the compared output.
export WINEPREFIX=${WINEPREFIX:-"$root/$target/cross/wine-prefix"}
export WINEDLLOVERRIDES="mscoree,mshtml=" WINEDEBUG=-all
bin="$work/windows bin"
mkdir -p "$bin" "$work/temp dir"
cp "$win_dir/terrafmu.exe" "$bin/"
# Rust's std imports ProcessPrng from bcryptprimitives.dll, which Wine 8 lacks: a test-only
# stand-in beside the program (never packaged in an FMU).
x86_64-w64-mingw32-gcc -O2 -shared -o "$bin/bcryptprimitives.dll" \
  tests/windows/bcryptprimitives.c -ladvapi32
# Wine maps / to Z:, so the unpacked FMUs' resource URIs carry a drive letter and a space.
# Wine takes TMP and TEMP from the prefix's registry, not from the Unix environment.
windows_path() { echo "Z:$1" | tr / '\\'; }
set_windows_temp() {
  for v in TMP TEMP; do wine reg add 'HKCU\Environment' /v "$v" /t REG_SZ /d "$1" /f >/dev/null; done
}
set_windows_temp "$(windows_path "$work/temp dir")"
run_windows() { wine "$bin/terrafmu.exe" "$@"; }

passed=0 failed=0
check() { # name, Linux output, Windows output: same bytes, or within compare.py's tolerance
  local verdict
  if verdict=$(python3 tests/windows/compare.py "$2" "$3"); then
    passed=$((passed + 1)); echo "$1: $verdict"
  else
    failed=$((failed + 1)); echo "DIFFERENT: $1: $verdict"
  fi
}

cosim_case() { # FMU, input CSV of tests/cosim_inputs/, step, stop
  local name=$1 input=$root/tests/cosim_inputs/$2 step=$3 stop=$4
  "$linux" cosim --fmu "$fmus/$name.fmu" --input "$input" --step "$step" --stop "$stop" \
    --output "$work/$name-linux.csv" >/dev/null
  run_windows cosim --fmu "$fmus/$name.fmu" --input "$input" --step "$step" --stop "$stop" \
    --output "$work/$name-windows.csv" >/dev/null
  check "cosim $name" "$work/$name-linux.csv" "$work/$name-windows.csv"
}
cosim_case TerraWheel wheel.csv 0.01 4
cosim_case TractionController controller.csv 0.001 2
cosim_case Rover rover.csv 0.001 1
cosim_case Trivial trivial.csv 0.001 1

"$linux" system export scenarios/slope_ramp.toml --out "$work/ssp" --fmus "$fmus" >/dev/null
"$linux" system run "$work/ssp" --out "$work/system-linux.csv" --record-every 100 >/dev/null
run_windows system run "$work/ssp" --out "$work/system-windows.csv" --record-every 100 >/dev/null
check "system run slope_ramp" "$work/system-linux.csv" "$work/system-windows.csv"

# The runs above did unpack under the spaced folder: pointed at a missing one, the master fails
# naming it. And they removed what they unpacked.
set_windows_temp "$(windows_path "$work/missing dir")"
if run_windows cosim --fmu "$fmus/Trivial.fmu" --step 0.1 --stop 0.1 --output "$work/x.csv" \
  2>"$work/missing.err" || ! grep -q "missing dir" "$work/missing.err"; then
  failed=$((failed + 1)); echo "DIFFERENT: the master did not unpack into Windows' TMP"; cat "$work/missing.err"
else
  passed=$((passed + 1)); echo "unpacked under TMP: Z:\\...\\temp dir"
fi
[ -z "$(ls -A "$work/temp dir")" ] || { failed=$((failed + 1)); echo "DIFFERENT: leftovers in the temp folder"; }
echo "windows: $passed passed, $failed failed"
[ "$failed" -eq 0 ]

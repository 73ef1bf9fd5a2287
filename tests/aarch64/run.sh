#!/usr/bin/env bash
# The aarch64 (ARM64) Linux binaries under qemu user-mode emulation, against the x86-64 Linux
# ones on the same archives:
#   - the aarch64 `terrafmu cosim` on the TerraWheel, TractionController, Rover and Trivial
#     FMUs (their aarch64-linux .so) writes the same CSV as the x86-64 one (linux64 .so);
#   - `terrafmu system run` on the default scenario's SSP export (9 FMU instances), `run` on the
#     default scenario (FMU engine, with its plot), `wheel` and `optimize` the same files;
#   - the FMI C interface from a C caller (tests/aarch64/fmi_abi.c, built for each CPU), on
#     every FMU: a hundred instances alive at once, twice over; the variadic logger; an FMU
#     state serialized on one CPU and deserialized on the other continues the same way.
#   - the library's unit tests (the FMI layer's in-process C-ABI tests, the physics, the
#     master's archive and platform rules…) pass on aarch64;
#   "the same": identical bytes, else tests/windows/compare.py's rule for CSV (the libm's exp,
#   pow, sin… could differ in the last bit); any other difference fails.
# qemu-aarch64 is called explicitly, with -L for the target's loader and glibc, so no
# binfmt_misc registration is needed (CI containers may lack it); no emulated program here
# starts another one.
# Needs: qemu-aarch64, aarch64-linux-gnu-gcc, target/release/terrafmu, the aarch64 build
# (.ci/build-aarch64.sh) and target/fmu/*.fmu packaged after it (`cargo run -p fmu-build
# --release`); see docs/fmi.md. Prints `N passed, N failed`, exits non-zero on any failure.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
cd "$root"
target=${CARGO_TARGET_DIR:-target}
case "$target" in /*) ;; *) target="$root/$target" ;; esac
linux="$target/release/terrafmu"
arm="$target/cross/aarch64-unknown-linux-gnu/release/terrafmu"
unit_tests="$target/cross/aarch64-unknown-linux-gnu/release/terrafmu-unit-tests"
fmus="$target/fmu"
for need in "$linux" "$arm" "$unit_tests" "$fmus/TerraWheel.fmu"; do
  [ -e "$need" ] || { echo "aarch64 tests: $need is missing (see docs/fmi.md, aarch64 Linux binaries)" >&2; exit 1; }
done
[[ $(python3 -m zipfile -l "$fmus/TerraWheel.fmu") == *binaries/aarch64-linux/TerraWheel.so* ]] ||
  { echo "aarch64 tests: $fmus/TerraWheel.fmu has no aarch64-linux binary: run fmu-build after .ci/build-aarch64.sh" >&2; exit 1; }

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
qemu=(qemu-aarch64 -L /usr/aarch64-linux-gnu)
# Each side runs in a folder of its own with the same relative paths, so that what the
# programs print (file names included) can be compared too.
mkdir -p "$work/x86_64" "$work/aarch64"
on_x86_64() { (cd "$work/x86_64" && "$linux" "$@"); }
on_aarch64() { (cd "$work/aarch64" && "${qemu[@]}" "$arm" "$@"); }

passed=0 failed=0
pass() { passed=$((passed + 1)); echo "$1: $2"; }
fail() { failed=$((failed + 1)); echo "DIFFERENT: $1: $2"; }
check() { # name, file relative to each side's folder: same bytes, or compare.py's rule for CSV
  local verdict a="$work/x86_64/$2" b="$work/aarch64/$2"
  if cmp -s "$a" "$b"; then
    pass "$1" "same bytes"
  elif [[ "$2" == *.csv ]] && verdict=$(python3 tests/windows/compare.py "$a" "$b"); then
    pass "$1" "$verdict"
  else
    fail "$1" "$2 differs"
  fi
}
both() { # name, output file, command...: the command on each CPU, then the file compared
  local name=$1 file=$2
  shift 2
  on_x86_64 "$@" >"$work/x86_64/stdout"
  on_aarch64 "$@" >"$work/aarch64/stdout"
  check "$name" "$file"
  [ "$file" = stdout ] || check "$name (stdout)" stdout
}

cosim_case() { # FMU, input CSV (the Wine tests' too), step, stop
  both "cosim $1" "$1.csv" cosim --fmu "$fmus/$1.fmu" --input "$root/tests/cosim_inputs/$2" \
    --step "$3" --stop "$4" --output "$1.csv"
}
cosim_case TerraWheel wheel.csv 0.01 4
cosim_case TractionController controller.csv 0.001 2
cosim_case Rover rover.csv 0.001 1
cosim_case Trivial trivial.csv 0.001 1

"$linux" system export scenarios/slope_ramp.toml --out "$work/ssp" --fmus "$fmus" >/dev/null
# (what `system run` prints is its wall time: only the CSV is compared)
on_x86_64 system run "$work/ssp" --out system.csv --record-every 100 >/dev/null
on_aarch64 system run "$work/ssp" --out system.csv --record-every 100 >/dev/null
check "system run slope_ramp" system.csv
both "run (default scenario, FMU engine)" out/slope_ramp.csv run --fmus "$fmus"
check "run (default scenario, FMU engine) plot" out/slope_ramp.png
for soil in lete-sand dry-sand; do
  both "wheel $soil" stdout wheel --soil "$soil" --slip 0.2 --load 100 --json
  both "wheel $soil, integral model" stdout wheel --soil "$soil" --slip 0.3 --entry-angle-deg 25 --model integral --json
done
for preset in ani2013-run1 ani2013-run2; do
  both "optimize $preset" opt/pareto.csv optimize --preset "$preset" --out opt --quiet
  for f in pareto.json metrics.json setpoint.toml front_te_vs_dp.png front_te_vs_dtr.png; do
    check "optimize $preset $f" "opt/$f"
  done
done

# The C interface: fmi_abi built for each CPU, loading each CPU's binary of the same archive.
gcc -O2 -Wall -Wextra -Werror -o "$work/x86_64/fmi_abi" tests/aarch64/fmi_abi.c -ldl
aarch64-linux-gnu-gcc -O2 -Wall -Wextra -Werror -o "$work/aarch64/fmi_abi" tests/aarch64/fmi_abi.c -ldl
abi_case() { # FMU, Real inputs "vr=value,...", Real outputs "vr,..."
  local id=$1 inputs=$2 outputs=$3 guid
  local unpacked="$work/unpacked/$id"
  python3 -m zipfile -e "$fmus/$id.fmu" "$unpacked"
  guid=$(grep -o 'guid="[^"]*"' "$unpacked/modelDescription.xml" | head -1 | cut -d'"' -f2)
  local common=("$guid" "file://$unpacked/resources" "$inputs" "$outputs")
  abi_x86_64() { (cd "$work/x86_64" && ./fmi_abi "$unpacked/binaries/linux64/$id.so" "${common[@]}" "$@"); }
  abi_aarch64() { (cd "$work/aarch64" && "${qemu[@]}" ./fmi_abi "$unpacked/binaries/aarch64-linux/$id.so" "${common[@]}" "$@"); }
  abi_x86_64 many 100 2 20 >"$work/x86_64/many.txt"
  abi_aarch64 many 100 2 20 >"$work/aarch64/many.txt"
  check "C interface $id: 100 instances at once, twice" many.txt
  abi_x86_64 log >"$work/x86_64/log.txt"
  abi_aarch64 log >"$work/aarch64/log.txt"
  if grep -q "category=logStatusError" "$work/x86_64/log.txt"; then
    check "C interface $id: logger ($(grep -c '^log env=7' "$work/x86_64/log.txt") messages)" log.txt
  else
    fail "C interface $id: logger" "no error message logged"
  fi
  abi_x86_64 save state.bin 50 50 >"$work/x86_64/saved.txt"
  abi_aarch64 save state.bin 50 50 >"$work/aarch64/saved.txt"
  check "C interface $id: serialized state" state.bin
  check "C interface $id: continued after fmi2SetFMUstate" saved.txt
  abi_aarch64 load "$work/x86_64/state.bin" 50 50 >"$work/aarch64/loaded.txt"
  abi_x86_64 load "$work/aarch64/state.bin" 50 50 >"$work/x86_64/loaded.txt"
  if cmp -s "$work/x86_64/saved.txt" "$work/aarch64/loaded.txt" &&
    cmp -s "$work/aarch64/saved.txt" "$work/x86_64/loaded.txt"; then
    pass "C interface $id: state from x86-64 continued on aarch64 and back" "same outputs"
  else
    fail "C interface $id: state from x86-64 continued on aarch64 and back" "other outputs"
  fi
}
abi_case TerraWheel "0=80,1=2.0,2=0.1" "10,11,12,13,14,15,16"
abi_case DrivenTerraWheel "0=3,1=0.1,2=80,3=0" "10,11,12,13,14,15,16,17,18,19"
abi_case TractionController "0=2.0,1=0.1,2=80,3=5,4=2,6=0.3" "10,11,12,13,14,15"
abi_case Rover "10=5,11=2,12=2,20=5,21=2,22=2,30=5,31=2,32=2,40=5,41=2,42=2" "15,16,17,18,19,25,26,27,28,29"
abi_case Trivial "0=0.5" "1"

# (from the repository root, where they find the data files they read)
"${qemu[@]}" "$unit_tests" --test-threads 2 >"$work/unit-tests.txt" 2>&1 || true
summary=$(grep "^test result" "$work/unit-tests.txt" | tail -n 1 || true)
if [[ $summary == "test result: ok."* ]]; then
  pass "unit tests" "${summary#test result: }"
else
  fail "unit tests" "${summary:-no test result}"
  grep -E "^    |panicked" "$work/unit-tests.txt" | head -n 40 || true
fi

echo "aarch64: $passed passed, $failed failed"
[ "$failed" -eq 0 ]

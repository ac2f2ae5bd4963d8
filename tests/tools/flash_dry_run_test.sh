#!/usr/bin/env bash
# ./softjoint flash --dry-run: the printed command for each tool and image kind, and clear errors (exit 2, a
# message naming the problem) for a missing image, a wrong image kind, an unknown option or tool.
set -uo pipefail
root="$1"
sj="$root/softjoint"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
touch "$tmp/board.elf" "$tmp/board.bin" "$tmp/only.elf" "$tmp/image.hex" "$tmp/with space.elf" "$tmp/notes.txt"
failures=0

# expect_output DESCRIPTION EXPECTED ARGS...: exit 0 and exactly EXPECTED on stdout.
expect_output() {
  local what="$1" expected="$2"
  shift 2
  local out rc
  out=$("$sj" flash "$@" 2>/dev/null)
  rc=$?
  if [ "$rc" -ne 0 ] || [ "$out" != "$expected" ]; then
    echo "FAIL $what: rc=$rc"
    echo "  expected: $expected"
    echo "  got:      $out"
    failures=$((failures + 1))
  else
    echo "ok   $what"
  fi
}

# expect_error DESCRIPTION REGEX ARGS...: exit 2, nothing on stdout, stderr matching REGEX.
expect_error() {
  local what="$1" pattern="$2"
  shift 2
  local out err rc
  out=$("$sj" flash "$@" 2>"$tmp/stderr")
  rc=$?
  err=$(cat "$tmp/stderr")
  if [ "$rc" -ne 2 ] || [ -n "$out" ] || ! [[ "$err" =~ $pattern ]]; then
    echo "FAIL $what: rc=$rc stdout='$out' stderr='$err' (wanted /$pattern/)"
    failures=$((failures + 1))
  else
    echo "ok   $what"
  fi
}

expect_output "openocd, elf" \
  "openocd -f interface/stlink.cfg -f target/stm32f4x.cfg -c 'program $tmp/board.elf verify reset exit'" \
  --dry-run --image "$tmp/board.elf"
expect_output "openocd is the default tool and options may come in any order" \
  "openocd -f interface/stlink.cfg -f target/stm32f4x.cfg -c 'program $tmp/board.elf verify reset exit'" \
  --image "$tmp/board.elf" --tool openocd --dry-run
expect_output "openocd, bin needs the flash address" \
  "openocd -f interface/stlink.cfg -f target/stm32f4x.cfg -c 'program $tmp/board.bin 0x08000000 verify reset exit'" \
  --dry-run --image "$tmp/board.bin"
expect_output "openocd, hex" \
  "openocd -f interface/stlink.cfg -f target/stm32f4x.cfg -c 'program $tmp/image.hex verify reset exit'" \
  --dry-run --image="$tmp/image.hex"
expect_output "openocd, a path with a space is braced for Tcl" \
  "openocd -f interface/stlink.cfg -f target/stm32f4x.cfg -c 'program {$tmp/with space.elf} verify reset exit'" \
  --dry-run --image "$tmp/with space.elf"
expect_output "st-flash, bin" "st-flash --reset write $tmp/board.bin 0x08000000" \
  --dry-run --tool st-flash --image "$tmp/board.bin"
expect_output "st-flash, elf uses the bin beside it" "st-flash --reset write $tmp/board.bin 0x08000000" \
  --dry-run --tool=st-flash --image "$tmp/board.elf"
(cd "$tmp" && "$sj" flash --dry-run --image board.elf >"$tmp/relative" 2>/dev/null)
if grep -qx "openocd -f interface/stlink.cfg -f target/stm32f4x.cfg -c 'program $tmp/board.elf verify reset exit'" \
  "$tmp/relative"; then
  echo "ok   a relative image path is made absolute"
else
  echo "FAIL a relative image path is made absolute: $(cat "$tmp/relative")"
  failures=$((failures + 1))
fi

expect_error "missing image" "image not found: $tmp/absent.elf" --dry-run --image "$tmp/absent.elf"
expect_error "st-flash without a bin" "no $tmp/only.bin beside" --dry-run --tool st-flash --image "$tmp/only.elf"
expect_error "st-flash and a hex" "st-flash needs a .bin" --dry-run --tool st-flash --image "$tmp/image.hex"
expect_error "openocd and a text file" "openocd needs an .elf, .hex or .bin" --dry-run --image "$tmp/notes.txt"
expect_error "unknown option" "unknown option '--bogus'" --dry-run --bogus
expect_error "unknown tool" "unknown tool 'jlink'" --dry-run --tool jlink
expect_error "--tool without a value" "--tool needs a value" --dry-run --tool
expect_error "--image without a value" "--image needs a path" --dry-run --image

# An image the build's fit check marked as too large: a dry run warns and prints, a real run refuses before it
# looks for the tool.
touch "$tmp/big.elf"
echo '{"image": "big", "fits_chip": false}' >"$tmp/big.fit.json"
expect_output "dry run of an image that does not fit still prints the command" \
  "openocd -f interface/stlink.cfg -f target/stm32f4x.cfg -c 'program $tmp/big.elf verify reset exit'" \
  --dry-run --image "$tmp/big.elf"
if "$sj" flash --dry-run --image "$tmp/big.elf" 2>&1 >/dev/null | grep -q "does not fit"; then
  echo "ok   the dry run warns that it does not fit"
else
  echo "FAIL the dry run does not warn about the fit"
  failures=$((failures + 1))
fi
expect_error "a real run refuses an image that does not fit" "big.elf does not fit the STM32F405" --image "$tmp/big.elf"
echo '{"image": "board", "fits_chip": true}' >"$tmp/board.fit.json"
expect_output "an image that fits is not refused" \
  "openocd -f interface/stlink.cfg -f target/stm32f4x.cfg -c 'program $tmp/board.elf verify reset exit'" \
  --dry-run --image "$tmp/board.elf"

# The verb is listed with its one-line description.
help=$("$sj" --help)
if grep -q "^  flash .*ST-LINK" <<<"$help"; then
  echo "ok   listed in ./softjoint --help"
else
  echo "FAIL not listed in ./softjoint --help"
  failures=$((failures + 1))
fi

[ "$failures" -eq 0 ] || { echo "$failures failure(s)"; exit 1; }
echo "all passed"

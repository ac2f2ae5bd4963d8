#!/usr/bin/python3
"""The link check of the fixed-memory proof: no heap and no exceptions in a firmware image.

    check_no_heap.py IMAGE.elf [--nm arm-none-eabi-nm] [--expect-found SYMBOL]

Lists every symbol of the linked image with nm and fails if any allocation or exception entry point is there:
malloc and its relatives (newlib's reentrant _*_r variants included), every operator new / new[] (mangled _Znw*,
_Zna*: plain, nothrow, aligned), __cxa_throw and __cxa_allocate_exception. If the image's .map file lies next to
it, the report names the object that pulled each one in.

--expect-found SYMBOL inverts the check for the negative test: it passes only if nm ran, the image is non-empty
and SYMBOL is among the forbidden symbols found (the deliberately bad image fw_bad_malloc), proving that the
check catches a heap rather than passing vacuously.
"""
import argparse
import os
import re
import subprocess
import sys

FORBIDDEN_EXACT = {
    "malloc", "_malloc_r", "calloc", "_calloc_r", "realloc", "_realloc_r", "memalign", "_memalign_r",
    "aligned_alloc", "posix_memalign", "valloc", "pvalloc",
    "__cxa_throw", "__cxa_allocate_exception",
}
FORBIDDEN_PATTERN = re.compile(r"^_Zn[wa]")  # operator new, operator new[] in every overload


def symbols(image, nm):
    out = subprocess.run([nm, image], stdout=subprocess.PIPE, stderr=subprocess.PIPE, check=True, text=True).stdout
    names = []
    for line in out.splitlines():
        parts = line.split()
        if len(parts) >= 2:
            names.append(parts[-1])
    return names


def forbidden(names):
    return sorted({n for n in names if n in FORBIDDEN_EXACT or FORBIDDEN_PATTERN.match(n)})


def pulled_in_by(image):
    """symbol -> the object whose reference made the linker include it, from the map's archive-member table."""
    map_file = os.path.splitext(image)[0] + ".map"
    reasons = {}
    if not os.path.exists(map_file):
        return reasons
    with open(map_file) as f:
        lines = f.read().splitlines()
    for i, line in enumerate(lines):
        m = re.match(r"^\s+(\S.*) \((\S+)\)$", line)
        if m and i > 0:
            reasons.setdefault(m.group(2), m.group(1))
    return reasons


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("image")
    parser.add_argument("--nm", default="arm-none-eabi-nm")
    parser.add_argument("--expect-found", default=None)
    args = parser.parse_args()

    if not os.path.exists(args.image):
        print(f"check_no_heap: {args.image} does not exist (build the firmware preset first)", file=sys.stderr)
        return 2
    names = symbols(args.image, args.nm)
    if len(names) < 10:
        print(f"check_no_heap: only {len(names)} symbols in {args.image}; is it a linked image?", file=sys.stderr)
        return 2
    found = forbidden(names)
    reasons = pulled_in_by(args.image)
    for name in found:
        why = reasons.get(name)
        print(f"forbidden symbol {name}" + (f"  (referenced by {why})" if why else ""))

    if args.expect_found is not None:
        if args.expect_found in found:
            print(f"check_no_heap: {args.image}: caught {args.expect_found} as expected")
            return 0
        print(f"check_no_heap: {args.image}: expected to find {args.expect_found}, did not", file=sys.stderr)
        return 1
    if found:
        print(f"check_no_heap: {args.image} links {len(found)} forbidden symbol(s)", file=sys.stderr)
        return 1
    print(f"check_no_heap: {args.image}: {len(names)} symbols, no heap, no exceptions")
    return 0


if __name__ == "__main__":
    sys.exit(main())

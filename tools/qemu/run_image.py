#!/usr/bin/python3
"""Run a bare-metal image in QEMU with semihosting and check how it ends.

    run_image.py IMAGE.elf [--timeout S] [--expect-status N] [--expect-regex RE] [--output FILE]

The command line is exactly the one the project documents for the mps2_an386 board:
    qemu-system-arm -machine mps2-an386 -nographic -semihosting-config enable=on,target=native
                    -icount shift=0 -kernel IMAGE
(-icount shift=0: one instruction is 1 ns of virtual time, so runs are deterministic and the instruction counter
of softjoint_fw/instruction_counter.hpp is exact). The image's semihosting exit status becomes QEMU's. Exits 0 if
the status is the expected one (default 0) and, if given, the regex occurs in the output; prints the output either
way. Importable: run(image, timeout_s) -> (status, text).
"""
import argparse
import re
import subprocess
import sys

QEMU = "qemu-system-arm"


def qemu_command(image, machine="mps2-an386"):
    return [QEMU, "-machine", machine, "-nographic", "-monitor", "none",
            "-semihosting-config", "enable=on,target=native", "-icount", "shift=0", "-kernel", image]


def run(image, timeout_s=60.0, machine="mps2-an386"):
    """Returns (exit status, combined stdout and stderr). A timeout is reported as status None."""
    try:
        done = subprocess.run(qemu_command(image, machine), stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                              stderr=subprocess.STDOUT, timeout=timeout_s, check=False)
    except subprocess.TimeoutExpired as expired:
        out = expired.stdout.decode(errors="replace") if expired.stdout else ""
        return None, out
    return done.returncode, done.stdout.decode(errors="replace")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("image")
    parser.add_argument("--timeout", type=float, default=60.0, help="seconds of wall-clock time (default 60)")
    parser.add_argument("--machine", default="mps2-an386")
    parser.add_argument("--expect-status", type=int, default=0)
    parser.add_argument("--expect-regex", default=None)
    parser.add_argument("--output", default=None, help="also write the output to this file")
    args = parser.parse_args()

    status, text = run(args.image, args.timeout, args.machine)
    sys.stdout.write(text)
    if args.output:
        with open(args.output, "w") as f:
            f.write(text)
    if status is None:
        print(f"run_image: {args.image} did not finish within {args.timeout} s", file=sys.stderr)
        return 2
    if status != args.expect_status:
        print(f"run_image: {args.image} exited with {status}, expected {args.expect_status}", file=sys.stderr)
        return 1
    if args.expect_regex and not re.search(args.expect_regex, text):
        print(f"run_image: output of {args.image} does not match /{args.expect_regex}/", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())

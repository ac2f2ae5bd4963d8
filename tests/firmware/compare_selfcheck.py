#!/usr/bin/python3
"""The numeric half of the fixed-memory proof: the Cortex-M4F image prints what the host computes.

    compare_selfcheck.py --host HOST_EXE --image IMAGE.elf [--timeout S] [--machine mps2-an386|netduinoplus2]
    compare_selfcheck.py --self-test HOST_EXE

Runs the host executable (softjoint_selfcheck_host) and a firmware image (fw_selfcheck on mps2-an386, or
fw_stm32f405_selfcheck on netduinoplus2, an STM32F405 machine; in QEMU through tools/qemu/run_image.py), both built from tests/firmware/selfcheck/core_selfcheck.cpp, and compares their
"<label> <number>" lines between "selfcheck begin" and "selfcheck end":
  * the labels must be the same, in the same order, and there must be at least one;
  * integers (status codes, flags, counts) must be equal;
  * real numbers must agree to |fw - host| <= RTOL * max(|fw|, |host|) + ATOL, or, where the line states its own
    absolute tolerance (Printer::value_within, printed identically by both sides), within that.

Tolerance. Both sides run the same source with the same scalar types: the model's design-time functions in
double, everything on the controller's hot path (discrete model step, filters, PID, targets, MPC) in float. The
host is x86-64 (SSE2, Eigen vectorized, glibc libm), the firmware Cortex-M4F (VFPv4 single precision with fused
multiply-add contraction, software double, newlib libm), so the results differ only by rounding: operation order,
FMA, and the last ulp of libm functions (sinf, atan2f, sqrtf). One float operation contributes at most half an
ulp (6e-8 relative). Recursions carry it forward: 500 steps of the discrete model differ by 6e-6 relative, and a
Kalman filter's covariance update (P - K S K^T, a subtraction of nearly equal terms) amplifies it further: after
600 filter steps the two sides differ by 5e-5 relative. RTOL = 1e-3 keeps a factor of 20 over that for the
algorithms still to be added (the MPC's iterative solver in float) and is still far below anything an actual
defect produces (a wrong sign, a missed term, a truncation, a different branch: errors of order 1).
ATOL = 1e-6 (in the internal units rad, rad/s, kPa, N m, s) is the floor for results that cancel to about zero,
where a relative bound means nothing: 1e-6 rad is 6e-5 degrees. Integers (status codes, flags, rejection
counts) get no tolerance at all, so the self-check must not print integers that depend on rounding (an
iterative solver's iteration count can differ by one between the two sides; print its solution instead).
The report states the largest relative and absolute differences seen.

--self-test checks the comparator itself on the host output: an identical copy must pass, a copy with one number
off by 10 * RTOL relative, one with a line missing and one with a changed integer must each fail, and a stated
tolerance must widen the check of its own line exactly that far.
"""
import argparse
import os
import re
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools", "qemu"))
import run_image  # noqa: E402

RTOL = 1e-3
ATOL = 1e-6
INTEGER = re.compile(r"^[+-]?\d+$")


def parse(text):
    """[(label, token, tolerance token or None)] between the begin and end markers; None if a marker is missing.

    A line is "<label> <number>" or "<label> <number> <abs_tolerance>" (Printer::value_within)."""
    lines = text.splitlines()
    try:
        begin = lines.index("selfcheck begin")
        end = lines.index("selfcheck end")
    except ValueError:
        return None
    pairs = []
    for line in lines[begin + 1:end]:
        parts = line.split(" ")
        if len(parts) == 3:
            pairs.append((parts[0], parts[1], parts[2]))
        else:
            label, _, token = line.rpartition(" ")
            pairs.append((label, token, None))
    return pairs


def compare(host, fw):
    """Returns (list of problems, (max relative difference, its label), (max absolute difference, its label))."""
    problems = []
    max_rel = (0.0, "")
    max_abs = (0.0, "")
    if host is None or fw is None:
        return ["missing 'selfcheck begin'/'selfcheck end' in the " + ("host" if host is None else "firmware")
                + " output"], max_rel, max_abs
    if not host:
        problems.append("the self-check printed no values")
    if len(host) != len(fw):
        problems.append(f"host printed {len(host)} values, firmware {len(fw)}")
    for (h_label, h_tok, h_tol), (f_label, f_tok, f_tol) in zip(host, fw):
        if h_label != f_label:
            problems.append(f"label mismatch: host '{h_label}', firmware '{f_label}'")
            break
        if h_tol != f_tol:
            problems.append(f"{h_label}: tolerance printed differently: host {h_tol}, firmware {f_tol}")
            continue
        if INTEGER.match(h_tok) or INTEGER.match(f_tok):
            if h_tok != f_tok:
                problems.append(f"{h_label}: host {h_tok}, firmware {f_tok} (integers must be equal)")
            continue
        try:
            h, f = float(h_tok), float(f_tok)
        except ValueError:
            problems.append(f"{h_label}: not a number: host '{h_tok}', firmware '{f_tok}'")
            continue
        if h != h or f != f:  # NaN never agrees
            problems.append(f"{h_label}: NaN (host {h_tok}, firmware {f_tok})")
            continue
        diff = abs(f - h)
        scale = max(abs(f), abs(h))
        if h_tol is None:  # the figures quoted are those of values under the default tolerance
            max_abs = max(max_abs, (diff, h_label))
            if scale > 0:
                max_rel = max(max_rel, (diff / scale, h_label))
        if h_tol is not None:
            allowed = max(float(h_tol), RTOL * scale + ATOL)
            if diff > allowed:
                problems.append(f"{h_label}: host {h_tok}, firmware {f_tok}, |diff| {diff:.3g} > its stated "
                                f"tolerance {h_tol}")
            continue
        if diff > RTOL * scale + ATOL:
            problems.append(f"{h_label}: host {h_tok}, firmware {f_tok}, |diff| {diff:.3g} > "
                            f"{RTOL:g} * {scale:.3g} + {ATOL:g}")
    return problems, max_rel, max_abs


def run_host(exe):
    return subprocess.run([exe], stdout=subprocess.PIPE, check=True, text=True, timeout=120).stdout


def self_test(exe):
    host = parse(run_host(exe))
    assert host, "host output has no values"
    ok, _, _ = compare(host, list(host))
    failures = []
    if ok:
        failures.append("identical outputs were rejected: " + "; ".join(ok))
    real = next(i for i, (_, t, tol) in enumerate(host) if tol is None and not INTEGER.match(t) and float(t) != 0.0)
    perturbed = list(host)
    label, token, _ = perturbed[real]
    perturbed[real] = (label, repr(float(token) * (1 + 10 * RTOL)), None)
    integer = next(i for i, (_, t, _) in enumerate(host) if INTEGER.match(t))
    changed = list(host)
    changed[integer] = (changed[integer][0], str(int(changed[integer][1]) + 1), None)
    for name, bad in (("a number off by 10 * RTOL", perturbed), ("a missing line", host[:-1]),
                      ("a changed integer", changed)):
        if not compare(host, bad)[0]:
            failures.append(f"{name} was accepted")
    # A stated tolerance (Printer::value_within) widens the check for its line only, and only that far.
    stated = [("stated", "1.00000000e+00", "1.00e-02")]
    if compare(stated, [("stated", "1.00900000e+00", "1.00e-02")])[0]:
        failures.append("a difference inside a stated tolerance was rejected")
    if not compare(stated, [("stated", "1.01100000e+00", "1.00e-02")])[0]:
        failures.append("a difference beyond a stated tolerance was accepted")
    if not compare(stated, [("stated", "1.00000000e+00", "2.00e-02")])[0]:
        failures.append("differently printed tolerances were accepted")
    for f in failures:
        print("compare_selfcheck self-test: " + f, file=sys.stderr)
    if not failures:
        print(f"compare_selfcheck self-test: {len(host)} values; identical accepted, perturbed/missing/changed "
              "rejected, stated tolerances honoured")
    return 1 if failures else 0


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--host")
    parser.add_argument("--image")
    parser.add_argument("--timeout", type=float, default=120.0)
    parser.add_argument("--machine", default="mps2-an386", help="QEMU machine (netduinoplus2: the stm32f405 image)")
    parser.add_argument("--self-test", metavar="HOST_EXE")
    args = parser.parse_args()
    if args.self_test:
        return self_test(args.self_test)
    if not args.host or not args.image:
        parser.error("--host and --image are required")
    if not os.path.exists(args.image):
        print(f"compare_selfcheck: {args.image} does not exist (build the firmware preset first)", file=sys.stderr)
        return 2

    host_text = run_host(args.host)
    status, fw_text = run_image.run(args.image, args.timeout, args.machine)
    sys.stdout.write(fw_text)
    if status != 0:
        print(f"compare_selfcheck: the image exited with {status} (None: timed out after {args.timeout} s)",
              file=sys.stderr)
        return 1
    host, fw = parse(host_text), parse(fw_text)
    problems, max_rel, max_abs = compare(host, fw)
    for p in problems:
        print("MISMATCH " + p, file=sys.stderr)
    if problems:
        return 1
    print(f"compare_selfcheck: {len(host)} values agree (largest relative difference {max_rel[0]:.3g} in "
          f"{max_rel[1]}, largest absolute {max_abs[0]:.3g} in {max_abs[1]}; tolerance {RTOL:g} relative + "
          f"{ATOL:g} absolute)")
    return 0


if __name__ == "__main__":
    sys.exit(main())

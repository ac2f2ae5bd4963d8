#!/usr/bin/env python3
"""check_fit.cmake against the firmware build's own size report, and against made-up section tables.

usage: check_fit_test.py CHECK_FIT_CMAKE IMAGES_DIR ARM_SIZE
  1. fw_stm32f405_core.elf (a board image that fits): fits_chip and meets_budget are true, the flash total equals
     the size report's (cmake/SoftjointFirmware.cmake, an independent sum by section name), and SRAM + CCM equals
     its static RAM + stack reserve.
  2. A fake `size` whose table puts 200000 bytes of .bss in SRAM: fits_chip false.
  3. A table that fits the chip but not the issue budget (40 KiB of .bss): fits_chip true, meets_budget false.
  4. softjoint_stm32f405.elf, the application that ships: meets_budget (flash <= 96 KiB, static RAM + stack
     reserve <= 32 KiB), so a change that outgrows the budget fails here and not on the bench.
"""
import json
import os
import stat
import subprocess
import sys
import tempfile


def run_fit(check_fit, elf, size_tool, out):
    done = subprocess.run(["cmake", f"-DELF={elf}", f"-DSIZE={size_tool}", f"-DJSON={out}", "-P", check_fit],
                          capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(f"check_fit.cmake failed: {done.stderr}")
    with open(out) as f:
        return json.load(f), done.stdout + done.stderr


def fake_size(directory, bss_bytes):
    path = os.path.join(directory, f"fake_size_{bss_bytes}")
    with open(path, "w") as f:
        f.write("#!/bin/sh\n")
        f.write("cat <<'TABLE'\nfake.elf  :\nsection   size        addr\n")
        f.write(".isr_vector 392 134217728\n.text 50000 134218120\n.data 300 536870912\n")
        f.write(f".bss {bss_bytes} 536871212\n.stack 8192 268435456\n.noinit 32 268443648\nTABLE\n")
    os.chmod(path, os.stat(path).st_mode | stat.S_IEXEC)
    return path


def main():
    check_fit, images, size_tool = sys.argv[1:4]
    failures = []
    with tempfile.TemporaryDirectory() as tmp:
        elf = os.path.join(images, "fw_stm32f405_core.elf")
        fit, _ = run_fit(check_fit, elf, size_tool, os.path.join(tmp, "core.fit.json"))
        with open(os.path.join(images, "fw_stm32f405_core.size.json")) as f:
            size = json.load(f)
        if not (fit["fits_chip"] and fit["meets_budget"]):
            failures.append(f"fw_stm32f405_core should fit: {fit}")
        if fit["flash_bytes"] != size["flash_bytes"]:
            failures.append(f"flash {fit['flash_bytes']} != size report {size['flash_bytes']}")
        if fit["sram_bytes"] + fit["ccm_bytes"] != size["ram_bytes"] + size["stack_reserve_bytes"]:
            failures.append(f"SRAM + CCM {fit['sram_bytes']} + {fit['ccm_bytes']} != size report "
                            f"{size['ram_bytes']} + {size['stack_reserve_bytes']}")

        fit, text = run_fit(check_fit, "fake.elf", fake_size(tmp, 200000), os.path.join(tmp, "big.fit.json"))
        if fit["fits_chip"] or fit["sram_bytes"] != 200300 or "DOES NOT FIT" not in text:
            failures.append(f"200000 B of .bss must not fit: {fit}")

        fit, _ = run_fit(check_fit, "fake.elf", fake_size(tmp, 40960), os.path.join(tmp, "mid.fit.json"))
        if not fit["fits_chip"] or fit["meets_budget"] or fit["flash_bytes"] != 50692:
            failures.append(f"40 KiB of .bss fits the chip but not the budget: {fit}")

        app = os.path.join(images, "softjoint_stm32f405.elf")
        fit, _ = run_fit(check_fit, app, size_tool, os.path.join(tmp, "app.fit.json"))
        print(f"softjoint_stm32f405: flash {fit['flash_bytes']} of {fit['budget_flash_bytes']} B, SRAM + CCM "
              f"{fit['sram_bytes'] + fit['ccm_bytes']} of {fit['budget_ram_bytes']} B")
        if not (fit["fits_chip"] and fit["meets_budget"]):
            failures.append(f"softjoint_stm32f405 outgrows the budget: {fit}")
    for failure in failures:
        print("FAIL", failure)
    print("all passed" if not failures else f"{len(failures)} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())

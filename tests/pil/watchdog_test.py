#!/usr/bin/python3
"""The watchdog fires on the emulated board: softjoint_mps2_an386 in QEMU, free running, with "watchdog" (armed) and
"watchdog-test" (its inner tick hangs 300 ms after a power-on boot). Fails unless

  - before the hang, the heartbeats come every 100 ms with reset_cause power_on,
  - the board then goes silent and the CMSDK watchdog resets it: its NMI reports the expiry on the console and the
    image boots a second time (reset_cause 1 printed at that boot),
  - the first heartbeat after the reset has counter 0 (a new boot), reset_cause watchdog, state idle (disarmed),
    no error bits, and so does every heartbeat after it,
  - every valve_command after the reset vents both bladders (-1, -1),
  - an SLCAN close then prints the statistics (reset_cause 1) and QEMU exits 0.

    watchdog_test.py IMAGE.elf [--timeout S] [--out LOG]

The SLCAN client is a raw TCP socket (no python-can: after the reset the board's SLCAN state is closed again and
its frames still go out; this client needs no open handshake to read them).
"""
import argparse
import os
import socket
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools", "ctl"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import qemu_board  # noqa: E402
import sjproto  # noqa: E402

HEARTBEATS_AFTER_RESET = 5


def frames(sock, deadline, silence_s=10.0):
    """Yields (id, data) of every SLCAN frame line ('t' + 3 hex id + dlc + data) until the deadline or until the
    board has sent nothing for silence_s of wall time (a hung board that never resets)."""
    buf = b""
    last = time.time()
    while time.time() < deadline and time.time() - last < silence_s:
        try:
            chunk = sock.recv(4096)
        except socket.timeout:
            continue
        last = time.time()
        if not chunk:
            return
        buf += chunk
        while True:
            cut = min([i for i in (buf.find(b"\r"), buf.find(b"\a")) if i >= 0], default=-1)
            if cut < 0:
                break
            line, buf = buf[:cut], buf[cut + 1:]
            if len(line) >= 5 and line[:1] == b"t":
                try:
                    arb = int(line[1:4], 16)
                    dlc = int(line[4:5], 16)
                    data = bytes.fromhex(line[5:5 + 2 * dlc].decode())
                except ValueError:
                    continue
                yield arb, data


def main():
    p = argparse.ArgumentParser()
    p.add_argument("image")
    p.add_argument("--timeout", type=float, default=90.0)
    p.add_argument("--out", default="watchdog_qemu.log")
    a = p.parse_args()
    proto = sjproto.Protocol()
    power_on = proto.enum_value("ResetCause", "power_on")
    watchdog = proto.enum_value("ResetCause", "watchdog")
    idle = proto.enum_value("JointState", "idle")
    port = qemu_board.free_port()
    # sleep=off: while the guest sleeps its clock jumps to the next timer instead of following the host's, so a
    # host that is slow to schedule QEMU cannot fire the watchdog (only the hung tick can).
    qemu, _ = qemu_board.start(a.image, port, lockstep=False, output_path=a.out,
                               extra_args=["watchdog", "watchdog-test"], icount="shift=0,sleep=off")
    failures = []
    before, after, valves_after = [], [], []
    deadline = time.time() + a.timeout
    sock = None
    try:
        for _ in range(100):
            try:
                sock = socket.create_connection(("127.0.0.1", port), timeout=0.5)
                break
            except OSError:
                time.sleep(0.1)
        if sock is None:
            print("could not connect to the board's SLCAN port")
            return 1
        sock.sendall(b"O\r")
        reset_seen = False
        for arb, data in frames(sock, deadline):
            decoded = proto.decode(arb, data)
            if decoded is None:
                continue
            name, _, v = decoded
            if name == "heartbeat":
                # A counter that starts again at 0 after heartbeats went out is a new boot.
                if not reset_seen and before and v["counter"] == 0:
                    reset_seen = True
                (after if reset_seen else before).append(v)
                if len(after) >= HEARTBEATS_AFTER_RESET:
                    break
            elif name == "valve_command" and reset_seen:
                valves_after.append((v["valve_0"], v["valve_1"]))
        if not before:
            failures.append("no heartbeat before the hang")
        if any(hb["reset_cause"] != power_on for hb in before):
            failures.append(f"a heartbeat before the hang reports reset_cause other than power_on: {before}")
        if len(before) < 2:
            failures.append(f"only {len(before)} heartbeats before the hang (the tick hangs 300 ms after the boot)")
        if not after:
            failures.append("no heartbeat after the hang: the watchdog did not reset the board")
        else:
            first = after[0]
            print(f"first heartbeat after the reset: {first}")
            if first["reset_cause"] != watchdog:
                failures.append(f"the first heartbeat after the reset reports reset_cause {first['reset_cause']}")
            for hb in after:
                if hb["reset_cause"] != watchdog or hb["state"] != idle or hb["error_bits"] != 0:
                    failures.append(f"heartbeat after the reset: {hb} (expected reset_cause watchdog, idle, 0)")
        if not valves_after:
            failures.append("no valve_command after the reset")
        elif any(v != (-1.0, -1.0) for v in valves_after):
            failures.append(f"a valve_command after the reset does not vent: {set(valves_after)}")
        sock.sendall(b"C\r")
    finally:
        try:
            qemu.wait(timeout=10.0)
        except Exception:  # noqa: BLE001 - a hung emulator is a failure, not a crash
            qemu.kill()
            qemu.wait()
            failures.append("QEMU did not exit after the SLCAN close")
        if sock is not None:
            sock.close()
    text = open(a.out).read()
    print(text)
    print(f"heartbeats before the hang: {len(before)}, after the reset: {len(after)}, "
          f"valve commands after the reset: {len(valves_after)}")
    if text.count("softjoint_mps2_an386: free running") != 2:
        failures.append("the image did not boot exactly twice")
    if "watchdog: the inner tick stopped kicking" not in text:
        failures.append("the watchdog's NMI did not report the expiry")
    stats = qemu_board.statistics(text)
    if qemu.returncode != 0:
        failures.append(f"QEMU exit status {qemu.returncode}")
    if stats is None:
        failures.append("no statistics printed")
    elif stats.get("reset_cause") != watchdog:
        failures.append(f"statistics reset_cause {stats.get('reset_cause')}")
    for f in failures:
        print("FAIL:", f)
    print("PASS" if not failures else "FAILED")
    return 0 if not failures else 1


if __name__ == "__main__":
    sys.exit(main())

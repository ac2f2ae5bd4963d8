#!/usr/bin/python3
"""python-can's slcan interface talks to the emulated board (softjoint_mps2_an386 in QEMU, free running at 1 kHz):

  - the SLCAN version query answers V1013 (hardware 10, software 13 as python-can reads the digits),
  - the joint's heartbeat arrives every 100 ms of emulated time, decoded through the DBC (tools/ctl/sjproto.py):
    state idle, no error bits,
  - a version_request is answered with a version_reply carrying the protocol version,
  - a param get of firmware_build (id 50) answers the hash of the compiled-in parameter table (nonzero),
  - closing the bus (python-can sends 'C') makes the board print its statistics and QEMU exit with status 0.

    python_can_slcan_test.py IMAGE.elf [--timeout S]
"""
import argparse
import os
import sys
import time

import can

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools", "ctl"))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import qemu_board  # noqa: E402
import sjproto  # noqa: E402


def wait_for(bus, proto, name, deadline):
    while time.time() < deadline:
        msg = bus.recv(timeout=0.5)
        if msg is None:
            continue
        decoded = proto.decode(msg.arbitration_id, msg.data)
        if decoded and decoded[0] == name:
            return decoded[2]
    return None


def main():
    p = argparse.ArgumentParser()
    p.add_argument("image")
    p.add_argument("--timeout", type=float, default=60.0)
    p.add_argument("--out", default="python_can_qemu.log")
    a = p.parse_args()
    proto = sjproto.Protocol()
    port = qemu_board.free_port()
    qemu, _ = qemu_board.start(a.image, port, lockstep=False, output_path=a.out)
    failures = []
    deadline = time.time() + a.timeout
    bus = None
    try:
        for _ in range(100):
            try:
                bus = can.Bus(interface="slcan", channel=f"socket://127.0.0.1:{port}", sleep_after_open=0.0)
                break
            except can.CanError:
                time.sleep(0.1)
        if bus is None:
            print("could not connect to the board's SLCAN port")
            return 1
        hw, sw = bus.get_version(timeout=5.0)
        print(f"get_version: hardware {hw}, software {sw}")
        if (hw, sw) != (10, 13):
            failures.append(f"version ({hw}, {sw}) != (10, 13)")
        hb = wait_for(bus, proto, "heartbeat", deadline)
        print(f"heartbeat: {hb}")
        if hb is None:
            failures.append("no heartbeat")
        elif hb["state"] != proto.enum_value("JointState", "idle") or hb["error_bits"] != 0:
            failures.append(f"heartbeat state {hb['state']} errors {hb['error_bits']}: expected idle, 0")
        arb, data = proto.encode("version_request", 1)
        bus.send(can.Message(arbitration_id=arb, data=data, is_extended_id=False))
        vr = wait_for(bus, proto, "version_reply", deadline)
        print(f"version_reply: {vr}")
        if vr is None or vr["protocol_major"] != proto.spec["protocol_version"]["major"]:
            failures.append(f"version_reply {vr}")
        arb, data = proto.encode("param_request", 1, op="get", param_id=50)
        bus.send(can.Message(arbitration_id=arb, data=data, is_extended_id=False))
        pr = wait_for(bus, proto, "param_response", deadline)
        print(f"param_response (firmware_build): {pr}")
        if pr is None or pr["param_id"] != 50 or pr["value"] <= 0:
            failures.append(f"param_response {pr}")
    finally:
        if bus is not None:
            # python-can's close() sends 'C' (shutdown() would too, but then drops the connection at once, and
            # QEMU discards input the guest has not read yet): the board prints its statistics and exits.
            bus.close()
        try:
            qemu.wait(timeout=max(5.0, deadline - time.time()))
        except Exception:  # noqa: BLE001 - a hung emulator is a failure, not a crash
            qemu.kill()
            failures.append("QEMU did not exit after the SLCAN close")
        if bus is not None:
            try:
                bus.shutdown()
            except can.CanError:
                pass  # the board has gone: the second 'C' has nowhere to go
    text = open(a.out).read()
    stats = qemu_board.statistics(text)
    print(text)
    if qemu.returncode != 0:
        failures.append(f"QEMU exit status {qemu.returncode}")
    if stats is None:
        failures.append("no statistics printed")
    elif stats["slcan_bad_lines"] != 0:
        failures.append(f"the board counted {stats['slcan_bad_lines']} bad SLCAN lines")
    for f in failures:
        print("FAIL:", f)
    print("PASS" if not failures else "FAILED")
    return 0 if not failures else 1


if __name__ == "__main__":
    sys.exit(main())

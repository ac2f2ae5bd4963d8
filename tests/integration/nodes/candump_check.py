#!/usr/bin/python3
"""Checks on a `candump -l` log of the two buses (vcan0 system, vcan1 plant I/O) against the controller node.

  candump_check.py account DIR [--node N]
      DIR holds candump-*.log (of vcan0, or of both buses), candump.stdout and controller.txt (the controller node's stderr, whose last
      "[controller] ticks ..." line is its final counters). Nothing may be lost from either log:
        - candump reported no drop (DROPCOUNT) and every log line parses;
        - the joint's heartbeats in the log are as many as the controller sent, their counters consecutive;
        - its telemetry frames, and all the frames it sent on the system bus, are as many as it counted;
        - every other frame on the system bus (and on vcan1, if logged) was read by the controller or counted as
          dropped by its socket.
  candump_check.py states LOG [--from T] [--to T] [--node N] [--expect REGEX]
      Prints the heartbeat states in the time window, repeats collapsed (e.g. "1 2 3 1"); with --expect, fails
      unless that sequence matches REGEX (re.fullmatch).
  candump_check.py theta LOG [--from T] [--to T] [--node N]
      Prints the last telemetry theta (rad) in the window.
  candump_check.py acks LOG [--from T] [--to T] [--node N] [--expect-reason NAME]...
      Every operator command to the node in the window (emergency_stop, arm_request, set_mode, setpoint,
      direct_pressure, param_request; any length) has its command_ack after it (same command and data byte 0),
      and every param_request a param_response. Prints the refusals by AckReason; each --expect-reason must occur;
      --all-accepted: none may be refused.
  candump_check.py reach LOG --theta-deg D [--tol-deg T] [--stiffer] [--node N]
      The telemetry theta came within T deg of D while closed loop (heartbeat state 3); prints when. --stiffer:
      afterwards, still near D, both bladder pressures rose by 5 kPa or more (a stiffer setpoint took effect).
Times are candump's (seconds since the epoch, as `date +%s.%N` prints them). Exit 1 when a check fails.
"""
import argparse
import glob
import os
import re
import struct
import sys

HEARTBEAT, TELEMETRY_STATE, TELEMETRY_CONTROL, VERSION_REPLY, PARAM_RESPONSE = 0x01, 0x07, 0x08, 0x0A, 0x0C
COMMAND_ACK, PARAM_REQUEST = 0x0E, 0x0B
ACKED_COMMANDS = (0x02, 0x03, 0x04, 0x05, 0x06, PARAM_REQUEST)
VALVE_COMMAND = 0x10
JOINT_SENT = (HEARTBEAT, TELEMETRY_STATE, TELEMETRY_CONTROL, VERSION_REPLY, PARAM_RESPONSE, COMMAND_ACK)
SPEC = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "protocol", "softjoint.json")
LINE = re.compile(r"^\((\d+\.\d+)\) (\S+) ([0-9A-Fa-f]{3})#([0-9A-Fa-f]*)$")


def read_log(path, complete=True):
    """[(time_s, interface, id, data bytes)]; raises ValueError on a line that is not a classic frame.
    complete=False: the log is still being written, its last line may be partial (it is skipped)."""
    frames = []
    with open(path) as f:
        for n, line in enumerate(f, 1):
            if not complete and not line.endswith("\n"):
                break
            line = line.rstrip("\n")
            m = LINE.match(line)
            if not m or len(m.group(4)) % 2:
                raise ValueError(f"{path}:{n}: not a candump -l frame line: {line!r}")
            frames.append((float(m.group(1)), m.group(2), int(m.group(3), 16), bytes.fromhex(m.group(4))))
    return frames


def final_counters(controller_txt):
    lines = [l for l in open(controller_txt) if l.startswith("[controller] ticks")]
    if not lines:
        raise ValueError(f"{controller_txt}: no counters line (the controller did not finish cleanly)")
    line = lines[-1]
    pick = lambda pattern: int(re.search(pattern, line).group(1))
    return {
        "system_rx": pick(r"system rx (\d+)"), "system_dropped": pick(r"system rx \d+ \(socket dropped (\d+)\)"),
        "plant_rx": pick(r"plant rx (\d+)"), "plant_dropped": pick(r"plant rx \d+ \(socket dropped (\d+)\)"),
        "system_tx": pick(r"system tx (\d+)"), "heartbeat_tx": pick(r"\(heartbeat (\d+)"),
        "telemetry_tx": pick(r"telemetry (\d+)\)"), "line": line.strip(),
    }


def account(args):
    logs = sorted(glob.glob(os.path.join(args.dir, "candump-*.log")))
    if len(logs) != 1:
        print(f"FAILED: expected one candump log in {args.dir}, found {len(logs)}")
        return 1
    problems = []
    stdout = os.path.join(args.dir, "candump.stdout")
    if os.path.exists(stdout) and "DROPCOUNT" in open(stdout).read():
        problems.append("candump dropped frames: " + open(stdout).read().strip().splitlines()[-1])
    try:
        frames = read_log(logs[0])
        c = final_counters(os.path.join(args.dir, "controller.txt"))
    except (ValueError, OSError, AttributeError) as e:
        print(f"FAILED: {e}")
        return 1
    node = args.node
    joint_ids = {node << 5 | cmd for cmd in JOINT_SENT}
    sys_frames = [f for f in frames if f[1] == "vcan0"]
    plant_frames = [f for f in frames if f[1] == "vcan1"]
    heartbeats = [f for f in sys_frames if f[2] == node << 5 | HEARTBEAT]
    telemetry = [f for f in sys_frames if f[2] in (node << 5 | TELEMETRY_STATE, node << 5 | TELEMETRY_CONTROL)]
    joint_sent = [f for f in sys_frames if f[2] in joint_ids]
    others = len(sys_frames) - len(joint_sent)
    plant_in = [f for f in plant_frames if f[2] != node << 5 | VALVE_COMMAND]

    def expect(what, logged, counted):
        if logged != counted:
            problems.append(f"{what}: {logged} in the candump log, {counted} by the controller")
    expect("heartbeats", len(heartbeats), c["heartbeat_tx"])
    expect("telemetry frames", len(telemetry), c["telemetry_tx"])
    expect("frames the joint sent on vcan0", len(joint_sent), c["system_tx"])
    expect("other frames on vcan0 (read + dropped by its socket)", others, c["system_rx"] + c["system_dropped"])
    if plant_frames:  # the plant I/O bus when it was captured too
        expect("frames to the controller on vcan1 (read + dropped)", len(plant_in),
               c["plant_rx"] + c["plant_dropped"])
    gaps = [(a[3][7], b[3][7]) for a, b in zip(heartbeats, heartbeats[1:]) if len(a[3]) == 8 and len(b[3]) == 8
            and (a[3][7] + 1) % 256 != b[3][7]]
    if gaps or any(len(h[3]) != 8 for h in heartbeats):
        problems.append(f"heartbeat counters not consecutive: {gaps[:5]}")
    if not heartbeats:
        problems.append("no heartbeat in the log")
    print(f"{os.path.basename(logs[0])}: {len(frames)} frames ({len(sys_frames)} vcan0, {len(plant_frames)} vcan1); "
          f"{len(heartbeats)} heartbeats with consecutive counters, {len(telemetry)} telemetry frames; "
          f"the controller read {c['system_rx']} on vcan0 and its socket dropped {c['system_dropped']}")
    for p in problems:
        print(f"FAILED: {p}")
    return 1 if problems else 0


def window(args):
    frames = read_log(args.log, complete=False)
    lo = args.__dict__["from"] if args.__dict__["from"] is not None else float("-inf")
    hi = args.to if args.to is not None else float("inf")
    return [f for f in frames if lo <= f[0] <= hi and f[1] == "vcan0"]


def states(args):
    seq = []
    for f in window(args):
        if f[2] == args.node << 5 | HEARTBEAT and f[3]:
            if not seq or seq[-1] != f[3][0]:
                seq.append(f[3][0])
    text = " ".join(str(s) for s in seq)
    if args.expect is not None and not re.fullmatch(args.expect, text):
        print(f"FAILED: heartbeat states in the window: '{text}', expected /{args.expect}/")
        return 1
    print(f"heartbeat states in the window: {text}")
    return 0


def theta(args):
    last = None
    for f in window(args):
        if f[2] == args.node << 5 | TELEMETRY_STATE and len(f[3]) == 8:
            last = struct.unpack("<h", f[3][0:2])[0] * 1e-4
    print("none" if last is None else f"{last:.4f}")
    return 0


def acks(args):
    import json
    with open(SPEC, encoding="utf-8") as f:
        reasons = {v: k for k, v in json.load(f)["enums"]["AckReason"]["values"].items()}
    frames = window(args)
    node = args.node
    pending, missing, refused, params_waiting, commands = [], [], {}, 0, 0
    for t, _, ident, data in frames:
        if ident >> 5 != node:
            continue
        cmd = ident & 0x1F
        if cmd in ACKED_COMMANDS:
            commands += 1
            pending.append((t, cmd, data[0] if data else 0, data))
            params_waiting += cmd == PARAM_REQUEST
        elif cmd == COMMAND_ACK and len(data) == 8:
            match = next((p for p in pending if p[1] == data[0] and p[2] == data[1]), None)
            if match is None:
                missing.append(f"an ack at {t:.6f} for command 0x{data[0]:02X} that was not sent")
                continue
            pending.remove(match)
            if not data[2] & 1:
                name = reasons.get(data[3], str(data[3]))
                refused[name] = refused.get(name, 0) + 1
        elif cmd == PARAM_RESPONSE:
            params_waiting -= 1
    missing += [f"no ack for {node << 5 | c:03X}#{d.hex().upper()} sent at {t:.6f}" for t, c, _, d in pending]
    if params_waiting:
        missing.append(f"{params_waiting} param_request(s) without a param_response")
    if args.all_accepted and refused:
        missing.append("refusals: " + ", ".join(sorted(refused)))
    for r in args.expect_reason or []:
        if r not in refused:
            missing.append(f"no refusal with reason {r}")
    print(f"{commands} commands, {commands - len(pending)} acknowledged; refused: "
          + (", ".join(f"{k} {v}" for k, v in sorted(refused.items())) or "none"))
    for m in missing[:20]:
        print(f"FAILED: {m}")
    return 1 if missing else 0


def reach(args):
    state, reached, p_at_reach, stiffer = None, None, None, False
    for t, _, ident, data in window(args):
        if ident == args.node << 5 | HEARTBEAT and data:
            state = data[0]
        elif ident == args.node << 5 | TELEMETRY_STATE and len(data) == 8 and state == 3:
            theta_deg = struct.unpack("<h", data[0:2])[0] * 1e-4 * 57.29577951308232
            p0, p1 = (x * 0.01 for x in struct.unpack("<hh", data[4:8]))
            near = abs(theta_deg - args.theta_deg) <= args.tol_deg
            if near and reached is None:
                reached, p_at_reach = t, (p0, p1)
                print(f"theta {theta_deg:.2f} deg at {t:.3f} (P0 {p0:.1f}, P1 {p1:.1f} kPa)")
            elif near and reached is not None and min(p0 - p_at_reach[0], p1 - p_at_reach[1]) >= 5.0 and not stiffer:
                stiffer = True
                print(f"stiffer at {t:.3f}: P0 {p0:.1f}, P1 {p1:.1f} kPa at theta {theta_deg:.2f} deg")
    if reached is None:
        print(f"FAILED: theta never within {args.tol_deg} deg of {args.theta_deg} deg in closed loop")
        return 1
    if args.stiffer and not stiffer:
        print("FAILED: the bladder pressures did not rise at that angle (no stiffer setpoint seen)")
        return 1
    return 0


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)
    a = sub.add_parser("account")
    a.add_argument("dir")
    a.add_argument("--node", type=int, default=1)
    a.set_defaults(run=account)
    for name, run in (("states", states), ("theta", theta), ("acks", acks), ("reach", reach)):
        s = sub.add_parser(name)
        s.add_argument("log")
        s.add_argument("--from", type=float, default=None)
        s.add_argument("--to", type=float, default=None)
        s.add_argument("--node", type=int, default=1)
        s.add_argument("--expect", default=None)
        s.add_argument("--expect-reason", action="append", default=None)
        s.add_argument("--all-accepted", action="store_true")
        s.add_argument("--theta-deg", type=float, default=0.0)
        s.add_argument("--tol-deg", type=float, default=1.0)
        s.add_argument("--stiffer", action="store_true")
        s.set_defaults(run=run)
    args = p.parse_args()
    return args.run(args)


if __name__ == "__main__":
    sys.exit(main())

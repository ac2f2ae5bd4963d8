#!/usr/bin/python3
"""softjoint operator CLI (python3-can). Angles in degrees and stiffness in psig (or kPa) at this edge; the bus
carries rad and kPa.

  ./softjoint ctl arm                       ./softjoint ctl set --angle-deg 30 --stiffness-psig 10
  ./softjoint ctl mode mpc                  ./softjoint ctl param get supervisor.command_timeout_s
  ./softjoint ctl stream --duration 5       ./softjoint ctl record --log run.log --csv run.csv --duration 10
  ./softjoint ctl plot run.log --out run.png    ./softjoint ctl keepalive &   (operator heartbeat, 10 Hz)
  ./softjoint ctl arm --hold                (arm, keep the operator heartbeat going until Ctrl-C, disarm)
  ./softjoint ctl session < cmds.txt        (one command a line, the operator heartbeat on throughout)
  candump -L vcan0 | ./softjoint ctl decode -
Every command waits for the joint's command_ack and says why it was refused (the AckReason).
An armed joint faults after supervisor.command_timeout_s without an operator_heartbeat: single commands do not keep it; use
`arm --hold`, `session` or `keepalive &`.
Bus options: --interface socketcan|slcan|virtual (default socketcan), --channel (default vcan0), --node (default 1).
Exit status: 0 done (and confirmed by the joint where a reply is expected), 1 no or negative reply, 2 bad usage.
"""
import argparse
import math
import os
import shlex
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import logs  # noqa: E402
from sjproto import PSI_TO_KPA, Protocol, ProtocolError  # noqa: E402

MODES = {"vent": "vent", "hold": "hold_pressures", "mpc": "mpc", "baseline": "baseline",
         "direct": "direct_pressure"}

# What an AckReason means for the operator (protocol/softjoint.json's AckReason; PROTOCOL.md).
ACK_EXPLAINED = {
    "fault_latched": "a fault is latched: clear-faults first, once its cause is gone",
    "not_armed": "the joint is not armed: arm first",
    "booting": "the joint has not finished booting",
    "invalid_mode": "not a control mode",
    "fault_still_active": "the cause of a fault is still present (see the error bits)",
    "armed": "allowed only while disarmed: disarm first",
    "out_of_range": "a value outside its limits (param list shows the parameters' limits)",
    "malformed": "the frame had the wrong length",
    "unknown_param": "no parameter has that id",
    "not_integer": "the parameter takes whole numbers only",
    "read_only": "the parameter is read-only",
    "bad_op": "not a parameter operation",
}


class Joint:
    """One node on one bus: send commands, wait for the answers."""

    def __init__(self, args, protocol):
        import can

        self.can = can
        self.protocol = protocol
        self.node = args.node
        self.channel = args.channel
        kwargs = {"interface": args.interface, "channel": args.channel}
        if args.bitrate:
            kwargs["bitrate"] = args.bitrate
        self.bus = can.Bus(**kwargs)

    def start_keepalive(self, period_s=0.1):
        """Sends operator_heartbeat every period_s from a thread, so an armed joint sees the operator as present."""
        import threading

        self._keepalive_stop = threading.Event()

        def run():
            counter = 0
            while not self._keepalive_stop.is_set():
                self.send("operator_heartbeat", counter=counter)
                counter = (counter + 1) % 256
                self._keepalive_stop.wait(period_s)

        self._keepalive = threading.Thread(target=run, daemon=True)
        self._keepalive.start()

    def close(self):
        if getattr(self, "_keepalive", None) is not None:
            self._keepalive_stop.set()
            self._keepalive.join(timeout=1.0)
        self.bus.shutdown()

    def send(self, name, **values):
        ident, data = self.protocol.encode(name, self.node, **values)
        self.bus.send(self.can.Message(arbitration_id=ident, data=data, is_extended_id=False))

    def frames(self, timeout):
        """Yields (can.Message, decoded or None) until `timeout` seconds have passed (None: forever)."""
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            left = None if deadline is None else deadline - time.monotonic()
            if left is not None and left <= 0:
                return
            msg = self.bus.recv(timeout=0.1 if left is None else min(left, 0.1))
            if msg is None or msg.is_error_frame or msg.is_extended_id:
                continue
            yield msg, self.protocol.decode(msg.arbitration_id, bytes(msg.data))

    def wait_for(self, name, timeout, accept=lambda values: True):
        for _, decoded in self.frames(timeout):
            if decoded and decoded[0] == name and decoded[1] == self.node and accept(decoded[2]):
                return decoded[2]
        return None

    def command(self, name, timeout, **values):
        """Sends a command and returns its command_ack's values (None when none came within timeout)."""
        ident, data = self.protocol.encode(name, self.node, **values)
        self.bus.send(self.can.Message(arbitration_id=ident, data=data, is_extended_id=False))
        command = ident & ((1 << 5) - 1)
        return self.wait_for("command_ack", timeout,
                             lambda v: int(v["command"]) == command and int(v["detail"]) == data[0])


def ack_ok(p, what, ack, timeout):
    """True for an accepting ack; otherwise says on stderr why not."""
    if ack is None:
        print(f"{what}: no command_ack from the joint within {timeout} s", file=sys.stderr)
        return False
    if int(ack["accepted"]):
        return True
    reason = p.enum_name("AckReason", int(ack["reason"]))
    print(f"{what}: refused: {reason} ({ACK_EXPLAINED.get(reason, 'see PROTOCOL.md')})", file=sys.stderr)
    return False


def describe_heartbeat(p, hb):
    errors = int(hb["error_bits"])
    names = [k for k, bit in p.spec["bitfields"]["ErrorBit"]["bits"].items() if errors & (1 << bit)]
    return (f"state={p.enum_name('JointState', int(hb['state']))} mode={p.enum_name('ControlMode', int(hb['mode']))} "
            f"errors=0x{errors:08X}{' (' + ','.join(names) + ')' if names else ''} "
            f"overrun={int(hb['loop_overrun'])}")


def cmd_arm_like(args, p, joint):
    action = {"arm": "arm", "disarm": "disarm", "clear-faults": "clear_faults"}[args.command]
    if getattr(args, "hold", False):
        joint.start_keepalive()  # before the arm: the joint's command timeout starts with it
    ack = joint.command("arm_request", args.timeout, action=action)
    if not ack_ok(p, args.command, ack, args.timeout):
        hb = joint.wait_for("heartbeat", args.timeout)
        if hb is not None:
            print(f"{args.command}: the joint: {describe_heartbeat(p, hb)}", file=sys.stderr)
        return 1
    if args.no_wait:
        return 0
    wanted = {"arm": ("armed", "closed_loop"), "disarm": ("idle",), "clear-faults": ("idle", "armed", "closed_loop")}
    states = [p.enum_value("JointState", s) for s in wanted[args.command]]
    hb = joint.wait_for("heartbeat", args.timeout, lambda v: int(v["state"]) in states)
    if hb is None:
        print(f"{args.command}: no heartbeat in state {'/'.join(wanted[args.command])} within {args.timeout} s",
              file=sys.stderr)
        return 1
    print(describe_heartbeat(p, hb))
    if getattr(args, "hold", False):
        print(f"holding the joint armed (operator heartbeat every 100 ms) "
              f"{'for %g s' % args.duration if args.duration else 'until Ctrl-C'}; then disarm", flush=True)
        try:
            time.sleep(args.duration if args.duration else 1e9)
        except KeyboardInterrupt:
            pass
        return 0 if ack_ok(p, "disarm", joint.command("arm_request", args.timeout, action="disarm"),
                           args.timeout) else 1
    return 0


def cmd_estop(args, p, joint):
    ack = joint.command("emergency_stop", args.timeout)
    print("emergency stop sent" + (", acknowledged" if ack is not None and int(ack["accepted"]) else ""))
    return 0 if ack_ok(p, "estop", ack, args.timeout) else 1


def cmd_mode(args, p, joint):
    if not ack_ok(p, "mode", joint.command("set_mode", args.timeout, mode=MODES[args.mode]), args.timeout):
        return 1
    if args.no_wait:
        return 0
    want = p.enum_value("ControlMode", MODES[args.mode])
    hb = joint.wait_for("heartbeat", args.timeout, lambda v: int(v["mode"]) == want)
    if hb is None:
        print(f"mode: no heartbeat showing mode {args.mode} within {args.timeout} s", file=sys.stderr)
        return 1
    print(describe_heartbeat(p, hb))
    return 0


def stiffness_kpa(args):
    if args.stiffness_kpa is not None:
        return args.stiffness_kpa
    return args.stiffness_psig * PSI_TO_KPA


def cmd_set(args, p, joint):
    theta = math.radians(args.angle_deg) if args.angle_rad is None else args.angle_rad
    if args.stiffness_nm_per_rad is not None:
        # The joint maps N m/rad to P_S through its identified K(P_S) curve (setpoint_stiffness).
        ack = joint.command("setpoint_stiffness", args.timeout, theta_goal_rad=theta,
                            stiffness_Nm_per_rad=args.stiffness_nm_per_rad)
        print(f"setpoint theta_goal={math.degrees(theta):.3f} deg K={args.stiffness_nm_per_rad:.2f} N m/rad")
        return 0 if ack_ok(p, "set", ack, args.timeout) else 1
    ack = joint.command("setpoint", args.timeout, theta_goal_rad=theta, stiffness_pressure_kPa=stiffness_kpa(args))
    print(f"setpoint theta_goal={math.degrees(theta):.3f} deg P_S={stiffness_kpa(args):.2f} kPa")
    return 0 if ack_ok(p, "set", ack, args.timeout) else 1


def cmd_pressure(args, p, joint):
    scale = 1.0 if args.kpa else PSI_TO_KPA
    ack = joint.command("direct_pressure", args.timeout, pressure_d0_kPa=args.p0 * scale,
                        pressure_d1_kPa=args.p1 * scale)
    print(f"direct pressure P_D0={args.p0 * scale:.2f} kPa P_D1={args.p1 * scale:.2f} kPa")
    return 0 if ack_ok(p, "pressure", ack, args.timeout) else 1


def cmd_param(args, p, joint):
    if args.param_command == "list":
        for q in p.spec["params"]:
            flags = ("persisted " if q["persisted"] else "") + ("read-only" if q.get("read_only") else "")
            print(f"{q['id']:5d} {q['name']:52s} {q['type']:8s} [{q['min']}, {q['max']}] default {q['default']} "
                  f"{q['unit']} {flags}".rstrip())
        return 0
    info = p.param(args.key)
    if args.param_command == "get":
        joint.send("param_request", op="get", param_id=info["id"], value=0.0)
    else:
        joint.send("param_request", op="set", param_id=info["id"], value=args.value)
    reply = joint.wait_for("param_response", args.timeout, lambda v: int(v["param_id"]) == info["id"])
    if reply is None:
        print(f"param {args.param_command} {info['name']}: no reply within {args.timeout} s", file=sys.stderr)
        return 1
    status = p.enum_name("ParamStatus", int(reply["status"]))
    value = reply["value"]
    shown = f"{int(value)}" if info["type"] != "float32" else f"{value:.7g}"
    print(f"{info['name']} = {shown} {info['unit']}".rstrip() + ("" if status == "ok" else f"  [{status}]"))
    if status != "ok" and args.param_command == "set":
        limit = f"[{info['min']}, {info['max']}]" + (" integer" if info["type"] != "float32" else "")
        print(f"param set {info['name']} = {args.value:g}: refused ({status}); limits {limit}, "
              f"the joint keeps {shown}", file=sys.stderr)
    return 0 if status == "ok" else 1


def cmd_session(args, p, joint):
    """Commands from stdin (or --commands), one a line, with the operator heartbeat on throughout; disarms at
    the end. A line 'sleep S' waits S seconds; '#' starts a comment."""
    joint.start_keepalive()
    lines = args.commands.split(";") if args.commands is not None else sys.stdin
    parser = build_parser()
    failures = 0
    try:
        for line in lines:
            words = shlex.split(line, comments=True)
            if not words:
                continue
            print(f"> {' '.join(words)}", flush=True)
            if words[0] == "sleep" and len(words) == 2:
                time.sleep(float(words[1]))
                continue
            try:
                sub = parser.parse_args(["--timeout", str(args.timeout), *words])
            except SystemExit:
                failures += 1
                continue
            if sub.command not in ONLINE or sub.command in ("session", "keepalive"):
                print(f"session: '{words[0]}' is not a session command", file=sys.stderr)
                failures += 1
                continue
            sub.node = args.node
            rc = ONLINE[sub.command](sub, p, joint)
            failures += rc != 0
            sys.stdout.flush()
    except KeyboardInterrupt:
        pass
    ack = joint.command("arm_request", args.timeout, action="disarm")
    print("session over: disarm " + ("acknowledged" if ack is not None and int(ack["accepted"]) else "not confirmed"))
    return 1 if failures else 0


def cmd_version(args, p, joint):
    joint.send("version_request")
    reply = joint.wait_for("version_reply", args.timeout)
    if reply is None:
        print(f"version: no reply within {args.timeout} s", file=sys.stderr)
        return 1
    r = {k: int(v) for k, v in reply.items()}
    print(f"protocol {r['protocol_major']}.{r['protocol_minor']} (this tool: {p.version}) firmware "
          f"{r['firmware_major']}.{r['firmware_minor']}.{r['firmware_patch']} param schema {r['param_schema']}")
    return 0 if f"{r['protocol_major']}.{r['protocol_minor']}" == p.version else 1


def cmd_status(args, p, joint):
    hb = joint.wait_for("heartbeat", args.timeout)
    if hb is None:
        print(f"status: no heartbeat within {args.timeout} s", file=sys.stderr)
        return 1
    print(describe_heartbeat(p, hb))
    return 0


def stream_rows(args, p, joint, on_frame=None):
    rows = logs.TelemetryRows(p)
    count = 0
    for msg, decoded in joint.frames(args.duration):
        if on_frame:
            on_frame(msg)
        if decoded is None:
            continue
        row = rows.feed(msg.timestamp, *decoded)
        if row is not None:
            count += 1
            yield row
            if args.count and count >= args.count:
                return


def cmd_keepalive(args, p, joint):
    joint.start_keepalive()
    try:
        time.sleep(args.duration if args.duration is not None else 1e9)
    except KeyboardInterrupt:
        pass
    return 0


def cmd_stream(args, p, joint):
    if args.keepalive:
        joint.start_keepalive()
    n = 0
    for row in stream_rows(args, p, joint):
        n += 1
        print(f"{row['time_s']:.3f} theta={math.degrees(row['theta_rad']):8.3f} deg "
              f"thetadot={row['thetadot_rad_per_s']:8.3f} rad/s P0={row['pressure_0_kPa']:7.2f} "
              f"P1={row['pressure_1_kPa']:7.2f} PD0={row['pressure_d0_kPa']:7.2f} PD1={row['pressure_d1_kPa']:7.2f} "
              f"mpc={row['mpc_status']}/{row['mpc_iterations']} {row['solve_time_s'] * 1e6:.0f} us", flush=True)
    return 0 if n else 1


def cmd_record(args, p, joint):
    if args.keepalive:
        joint.start_keepalive()
    with open(args.log, "w", encoding="utf-8") as log:
        def write(msg):
            if not msg.is_extended_id and not msg.is_error_frame:
                log.write(logs.format_candump(msg.timestamp, joint.channel, msg.arbitration_id, msg.data))

        rows = []
        try:
            for row in stream_rows(args, p, joint, on_frame=write):
                rows.append(row)
        except KeyboardInterrupt:
            pass  # Ctrl-C ends an open-ended recording; keep what was recorded
    if args.csv:
        logs.write_csv(rows, args.csv)
    print(f"recorded {len(rows)} telemetry rows to {args.log}" + (f" and {args.csv}" if args.csv else ""))
    return 0


def cmd_decode(args, p):
    """Prints every softjoint frame of a candump -l / -L log (or stdin with '-'), decoded."""
    source = sys.stdin if args.log == "-" else open(args.log, encoding="utf-8")
    try:
        for line in source:
            m = logs.CANDUMP_LINE.match(line)
            if not m or len(m.group(4)) % 2:
                continue
            ident, data = int(m.group(3), 16), bytes.fromhex(m.group(4))
            decoded = p.decode(ident, data)
            if decoded is None:
                print(f"({m.group(1)}) {ident:03X}#{data.hex().upper()} not a valid softjoint frame", flush=True)
                continue
            name, node, values = decoded
            fields = " ".join(f"{k}={v:.7g}" for k, v in values.items())
            print(f"({m.group(1)}) node {node} {name} {fields}".rstrip(), flush=True)
    finally:
        if source is not sys.stdin:
            source.close()
    return 0


def cmd_csv(args, p):
    n = logs.write_csv(logs.rows_from_candump(p, args.log), args.out)
    print(f"{n} rows to {args.out}")
    return 0 if n else 1


def cmd_plot(args, p):
    rows = logs.read_csv(args.input) if args.input.endswith(".csv") else list(logs.rows_from_candump(p, args.input))
    logs.plot_rows(rows, args.out, title=os.path.basename(args.input))
    print(f"plotted {len(rows)} rows to {args.out}")
    return 0


def build_parser():
    ap = argparse.ArgumentParser(prog="softjoint ctl", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--interface", default="socketcan", help="python-can interface (socketcan, slcan, virtual)")
    ap.add_argument("--channel", default="vcan0", help="vcan0, can0, /dev/ttyACM0@115200 for slcan, ...")
    ap.add_argument("--bitrate", type=int, default=None, help="for interfaces that set it (slcan)")
    ap.add_argument("--node", type=int, default=1, help="joint node id (parameter node_id)")
    ap.add_argument("--timeout", type=float, default=1.0, help="seconds to wait for a reply")
    sub = ap.add_subparsers(dest="command", required=True)
    for name, text in (("arm", "arm the joint"), ("disarm", "disarm (valves vent)"),
                       ("clear-faults", "clear latched faults")):
        s = sub.add_parser(name, help=text)
        s.add_argument("--no-wait", action="store_true", help="do not wait for the heartbeat to confirm")
        if name == "arm":
            s.add_argument("--hold", action="store_true",
                           help="keep the operator heartbeat going until Ctrl-C (or --duration), then disarm")
            s.add_argument("--duration", type=float, default=None, help="with --hold: seconds to hold")
    s = sub.add_parser("session", help="run commands from stdin (one a line) with the operator heartbeat on")
    s.add_argument("--commands", default=None, help="the commands, ';'-separated, instead of stdin")
    sub.add_parser("estop", help="emergency stop")
    s = sub.add_parser("mode", help="select the controller")
    s.add_argument("mode", choices=sorted(MODES))
    s.add_argument("--no-wait", action="store_true")
    s = sub.add_parser("set", help="goal angle and stiffness (pressure P_S, or N m/rad)")
    g = s.add_mutually_exclusive_group()
    g.add_argument("--angle-deg", type=float, default=0.0)
    g.add_argument("--angle-rad", type=float, default=None)
    g = s.add_mutually_exclusive_group(required=True)
    g.add_argument("--stiffness-psig", type=float)
    g.add_argument("--stiffness-kpa", type=float)
    g.add_argument("--stiffness-nm-per-rad", type=float, help="stiffness in N m/rad (the joint's K(P_S) curve)")
    s = sub.add_parser("pressure", help="direct desired pressures P_D0 P_D1 (psig; --kpa for kPa)")
    s.add_argument("p0", type=float)
    s.add_argument("p1", type=float)
    s.add_argument("--kpa", action="store_true")
    s = sub.add_parser("param", help="parameters: list, get KEY, set KEY VALUE (KEY: name or id)")
    psub = s.add_subparsers(dest="param_command", required=True)
    psub.add_parser("list")
    g = psub.add_parser("get")
    g.add_argument("key")
    g = psub.add_parser("set")
    g.add_argument("key")
    g.add_argument("value", type=float)
    sub.add_parser("version", help="protocol and firmware versions")
    sub.add_parser("status", help="print the next heartbeat")
    for name, text in (("stream", "print telemetry"), ("record", "record a candump log (and CSV)")):
        s = sub.add_parser(name, help=text)
        s.add_argument("--duration", type=float, default=None, help="seconds (default: until Ctrl-C)")
        s.add_argument("--count", type=int, default=0, help="stop after this many telemetry rows")
        s.add_argument("--keepalive", action="store_true",
                       help="also send operator_heartbeat every 100 ms (keeps an armed joint from timing out)")
        if name == "record":
            s.add_argument("--log", required=True, help="candump -l format output")
            s.add_argument("--csv", help="telemetry CSV output")
    s = sub.add_parser("keepalive", help="send operator_heartbeat every 100 ms (until Ctrl-C or --duration)")
    s.add_argument("--duration", type=float, default=None)
    s = sub.add_parser("decode", help="print the frames of a candump -l/-L log (or - for stdin) decoded")
    s.add_argument("log")
    s = sub.add_parser("csv", help="telemetry CSV from a candump log (offline)")
    s.add_argument("log")
    s.add_argument("--out", required=True)
    s = sub.add_parser("plot", help="plot a candump log or telemetry CSV to PNG (offline)")
    s.add_argument("input")
    s.add_argument("--out", required=True)
    return ap


ONLINE = {"arm": cmd_arm_like, "disarm": cmd_arm_like, "clear-faults": cmd_arm_like, "estop": cmd_estop,
          "mode": cmd_mode, "set": cmd_set, "pressure": cmd_pressure, "param": cmd_param, "version": cmd_version,
          "status": cmd_status, "stream": cmd_stream, "record": cmd_record, "keepalive": cmd_keepalive,
          "session": cmd_session}
OFFLINE = {"csv": cmd_csv, "plot": cmd_plot, "decode": cmd_decode}


def main(argv=None):
    args = build_parser().parse_args(argv)
    p = Protocol()
    try:
        if args.command in OFFLINE:
            return OFFLINE[args.command](args, p)
        if args.command == "param" and args.param_command == "list":
            return cmd_param(args, p, None)
        joint = Joint(args, p)
        try:
            return ONLINE[args.command](args, p, joint)
        except KeyboardInterrupt:
            return 0
        finally:
            joint.close()
    except ProtocolError as e:
        print(f"softjoint ctl: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())

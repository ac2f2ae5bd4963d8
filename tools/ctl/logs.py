"""Logs of the operator CLI: candump -l text (replays with canplayer), telemetry CSV, and plots.

candump -l line: `(1436509052.249713) vcan0 123#DEADBEEF`. The CSV has one row per telemetry_control frame,
joined with the telemetry_state frame before it and the last heartbeat, in internal units.
"""
import csv
import re

CANDUMP_LINE = re.compile(r"^\((\d+\.\d+)\)\s+(\S+)\s+([0-9A-Fa-f]{3}|[0-9A-Fa-f]{8})#([0-9A-Fa-f]*)\s*$")

CSV_COLUMNS = [
    "time_s", "node", "state", "error_bits",
    "theta_rad", "thetadot_rad_per_s", "pressure_0_kPa", "pressure_1_kPa",
    "pressure_d0_kPa", "pressure_d1_kPa", "mpc_status", "mpc_iterations", "solve_time_s",
]


def format_candump(timestamp, channel, arbitration_id, data):
    return f"({timestamp:.6f}) {channel} {arbitration_id:03X}#{bytes(data).hex().upper()}\n"


def read_candump(path):
    """Yields (timestamp, channel, id, data) for every well-formed line; other lines are skipped."""
    with open(path, encoding="utf-8") as f:
        for line in f:
            m = CANDUMP_LINE.match(line)
            if m and len(m.group(4)) % 2 == 0:
                yield float(m.group(1)), m.group(2), int(m.group(3), 16), bytes.fromhex(m.group(4))


class TelemetryRows:
    """Turns decoded messages into CSV rows (dicts with CSV_COLUMNS)."""

    def __init__(self, protocol):
        self.protocol = protocol
        self.state = {}
        self.heartbeat = {}

    def feed(self, timestamp, name, node, values):
        """Returns a completed row or None."""
        if name == "heartbeat":
            self.heartbeat[node] = values
        elif name == "telemetry_state":
            self.state[node] = values
        elif name == "telemetry_control" and node in self.state:
            hb = self.heartbeat.get(node, {})
            row = {"time_s": timestamp, "node": node,
                   "state": self.protocol.enum_name("JointState", int(hb["state"])) if hb else "",
                   "error_bits": int(hb["error_bits"]) if hb else ""}
            row.update(self.state[node])
            row.update(values)
            row["mpc_status"] = self.protocol.enum_name("MpcStatus", int(values["mpc_status"]))
            row["mpc_iterations"] = int(values["mpc_iterations"])
            return row
        return None


def rows_from_candump(protocol, path):
    rows = TelemetryRows(protocol)
    for timestamp, _, ident, data in read_candump(path):
        decoded = protocol.decode(ident, data)
        if decoded is None:
            continue
        row = rows.feed(timestamp, *decoded)
        if row is not None:
            yield row


def write_csv(rows, path):
    n = 0
    with open(path, "w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, fieldnames=CSV_COLUMNS, extrasaction="ignore")
        writer.writeheader()
        for row in rows:
            writer.writerow(row)
            n += 1
    return n


def read_csv(path):
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def plot_rows(rows, png_path, title="softjoint telemetry"):
    import math

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if not rows:
        raise ValueError("no telemetry rows to plot")
    t0 = float(rows[0]["time_s"])
    t = [float(r["time_s"]) - t0 for r in rows]
    fig, (ax_theta, ax_p) = plt.subplots(2, 1, sharex=True, figsize=(9, 6))
    ax_theta.plot(t, [math.degrees(float(r["theta_rad"])) for r in rows], label="theta")
    ax_theta.set_ylabel("angle [deg]")
    ax_theta.grid(True)
    ax_theta.legend(loc="upper right")
    for key, label in (("pressure_0_kPa", "P_0"), ("pressure_1_kPa", "P_1"),
                       ("pressure_d0_kPa", "P_D0"), ("pressure_d1_kPa", "P_D1")):
        ax_p.plot(t, [float(r[key]) for r in rows], label=label, linestyle="--" if "_d" in key else "-")
    ax_p.set_ylabel("pressure [kPa gauge]")
    ax_p.set_xlabel("time [s]")
    ax_p.grid(True)
    ax_p.legend(loc="upper right", ncol=4)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(png_path, dpi=100)
    plt.close(fig)

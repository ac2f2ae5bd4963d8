"""Start softjoint_mps2_an386 in qemu-system-arm with its SLCAN UART on a local TCP port (shared by the PIL tests).

The board's UART0 is QEMU's first -serial, a TCP server that waits for its client before the guest starts, so no
byte is lost. The semihosting arguments select the board's mode (app_main.cpp): "lockstep" (ticks come from the
plant's lockstep_tick frames) and "exit-on-close" (an SLCAN 'C' prints the statistics and ends the emulation); extra_args adds more (e.g.
"watchdog"); icount "shift=0,sleep=off" keeps the guest's clock off the host's while it sleeps.
"""
import re
import socket
import subprocess


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start(image, port, lockstep, output_path, extra_args=(), icount="shift=0"):
    args = "sj" + (",arg=lockstep" if lockstep else "") + ",arg=exit-on-close" + "".join(f",arg={w}" for w in extra_args)
    cmd = ["qemu-system-arm", "-machine", "mps2-an386", "-nographic", "-monitor", "none", "-icount", icount,
           "-semihosting-config", f"enable=on,target=native,arg={args}",
           "-serial", f"tcp:127.0.0.1:{port},server=on,wait=on,nodelay=on", "-kernel", image]
    out = open(output_path, "w")
    return subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=out, stderr=subprocess.STDOUT), cmd


def statistics(text):
    """The "label value" lines between the board's statistics markers, as {label: float or hex int}."""
    m = re.search(r"softjoint_mps2_an386 statistics\n(.*?)end of statistics", text, re.S)
    if not m:
        return None
    stats = {}
    for line in m.group(1).splitlines():
        parts = line.split()
        if len(parts) == 2:
            stats[parts[0]] = int(parts[1], 16) if parts[1].startswith("0x") else float(parts[1])
    return stats

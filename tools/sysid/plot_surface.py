#!/usr/bin/python3
"""Plot the steady-state surface measured by softjoint_sysid (--surface-csv) with the identified tangent plane.

usage: /usr/bin/python3 tools/sysid/plot_surface.py SURFACE.csv CONTROLLER_PARAMS.ini OUT.png
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

PSI_KPA = 6.894757


def read_ini(path):
    values = {}
    with open(path) as f:
        for line in f:
            line = line.split("#", 1)[0].strip()
            if "=" in line:
                key, value = (part.strip() for part in line.split("=", 1))
                values[key] = float(value)
    return values


def main(argv):
    if len(argv) != 4:
        print(__doc__)
        return 2
    with open(argv[1]) as f:
        rows = [tuple(float(r[k]) for k in ("p0_kPa", "p1_kPa", "theta_rad")) for r in csv.DictReader(f)]
    p = read_ini(argv[2])
    data = np.array(rows)
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.5))
    sc = ax[0].scatter(data[:, 0] / PSI_KPA, data[:, 1] / PSI_KPA, c=np.degrees(data[:, 2]), cmap="coolwarm", s=60)
    fig.colorbar(sc, ax=ax[0], label="steady-state angle (deg)")
    ax[0].set_xlabel("P_0 (psig)")
    ax[0].set_ylabel("P_1 (psig)")
    ax[0].set_title("measured steady-state surface")
    plane = p["alpha1_rad"] + p["alpha2_rad_per_kPa"] * data[:, 0] + p["alpha3_rad_per_kPa"] * data[:, 1]
    ax[1].scatter(np.degrees(data[:, 2]), np.degrees(plane), s=20)
    lim = [np.degrees(data[:, 2]).min(), np.degrees(data[:, 2]).max()]
    ax[1].plot(lim, lim, "k--", lw=1)
    ax[1].set_xlabel("measured angle (deg)")
    ax[1].set_ylabel("tangent plane (deg)")
    ax[1].set_title("tangent plane at the operating point vs the surface")
    fig.tight_layout()
    fig.savefig(argv[3], dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))

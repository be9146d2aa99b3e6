"""
The two planned motions and their feed-forward torques
======================================================

Plot the two planned motions of the Gluon-6L3::

    python examples/plot_motions.py --out figures/

Writes motion_1.png and motion_2.png: joint angles, speeds, accelerations and the joint-side
drive torques from CasADi inverse dynamics (what ``gluondiag torques`` writes for the FMU).
The gallery plots them at 50 Hz.
"""

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from gluondiag.robot import GLUON_6L3, feedforward_table, motion  # noqa: E402

PANELS = [  # (title, unit, how to get the (n, 6) values)
    ("joint angle q", "deg", lambda tr, tab: np.rad2deg(tr.q)),
    ("joint speed q̇", "rad/s", lambda tr, tab: tr.qd),
    ("joint acceleration q̈", "rad/s²", lambda tr, tab: tr.qdd),
    ("feed-forward torque τ_ff (joint side)", "N·m",
     lambda tr, tab: np.column_stack([tab[f"tau_ff[{j}]"] for j in range(1, 7)])),
]


def plot_motion(motion_id: int, out: Path, fs: float) -> Path:
    trajectory = motion(motion_id, fs=fs)
    table = feedforward_table(trajectory)
    fig, axes = plt.subplots(len(PANELS), 1, figsize=(9, 10), sharex=True)
    for ax, (title, unit, values) in zip(axes, PANELS):
        ax.plot(trajectory.t, values(trajectory, table), lw=1.2)
        ax.set_title(title, fontsize=10)
        ax.set_ylabel(unit)
        ax.grid(alpha=0.3)
    axes[0].legend([f"joint {j}" for j in range(1, GLUON_6L3.n_joints + 1)], ncol=6,
                   fontsize=8, loc="upper center", bbox_to_anchor=(0.5, 1.45))
    axes[-1].set_xlabel("time t [s]")
    fig.suptitle(f"{GLUON_6L3.name}: motion {motion_id} (one 10 s cycle)", y=0.995)
    fig.tight_layout()
    path = out / f"motion_{motion_id}.png"
    fig.savefig(path, dpi=110)  # left open: the docs' gallery shows it
    return path


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=Path("figures"))
    parser.add_argument("--fs", type=float, default=200.0, help="sample rate of the plot [Hz]")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    for motion_id in (1, 2):
        print(f"wrote {plot_motion(motion_id, args.out, args.fs)}")


if __name__ == "__main__":
    main()

"""
Envelope spectra of a healthy and a faulty joint
================================================

Simulate one joint turning at constant speed, healthy, with each race fault and with a ball
defect (beyond the paper), and plot the squared envelope spectra of its accelerometer with the
bearing's fault frequencies marked::

    python examples/envelope_spectrum.py --out figures/ [--joint 3 --speed 1.5 --seconds 2]

The gallery runs it for 0.6 s of motion.
"""

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from gluondiag import bearing  # noqa: E402
from gluondiag.features import squared_envelope_spectrum  # noqa: E402
from gluondiag.plant import Scenario, simulate  # noqa: E402
from gluondiag.robot import GLUON_6L3, constant_speed  # noqa: E402

CASES = {"healthy (JF0)": 0, "inner race (JF1)": 1, "outer race, Y (JF3)": 3,
         "ball (JF6): 2 x BSF, FTF sidebands; the defect meets the track in ~1 spin in 5": 6}
POSE = np.deg2rad([0.0, 30.0, -60.0, 0.0, 30.0, 0.0])


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=Path("figures"))
    parser.add_argument("--joint", type=int, default=3)
    parser.add_argument("--speed", type=float, default=1.5, help="joint speed [rad/s]")
    parser.add_argument("--seconds", type=float, default=2.0)
    args = parser.parse_args(argv)
    trajectory = constant_speed(args.joint, args.speed, args.seconds, pose=POSE)
    shaft = GLUON_6L3.links[args.joint - 1].gear_ratio * args.speed / (2 * np.pi)
    ball, cage = 2 * float(bearing.bsf(shaft)), float(bearing.ftf(shaft))
    marks = {"f_r": shaft, "BPFO": float(bearing.bpfo(shaft)), "BPFI": float(bearing.bpfi(shaft)),
             "2 x BSF": ball}
    fig, axes = plt.subplots(len(CASES), 1, figsize=(9, 10), sharex=True)
    for ax, (title, fault) in zip(axes, CASES.items()):
        faults = [0] * 6
        faults[args.joint - 1] = fault
        run = simulate(Scenario(motion=trajectory, faults=tuple(faults), seed=1))
        settled = run.acc[int(0.2 * run.fs):, args.joint - 1]
        freqs, ses = squared_envelope_spectrum(settled, run.fs, band=(1500.0, 4500.0))
        keep = freqs <= 400
        ax.plot(freqs[keep], ses[keep], lw=0.8)
        for (name, f), color in zip(marks.items(), ("tab:gray", "tab:red", "tab:green",
                                                    "tab:purple")):
            ax.axvline(f, color=color, ls="--", lw=0.8, label=f"{name} = {f:.1f} Hz")
        if fault == 6:
            for f in (ball - cage, ball + cage):
                ax.axvline(f, color="tab:purple", ls=":", lw=0.8)
        ax.set_title(f"joint {args.joint}, {title}", fontsize=10, loc="left")
        ax.set_ylabel("SES [(m/s²)²]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, loc="upper right")
    axes[-1].set_xlabel("frequency [Hz]")
    fig.suptitle(f"Squared envelope spectra, 1.5-4.5 kHz band, joint {args.joint} at "
                 f"{args.speed} rad/s (shaft {shaft:.1f} Hz)")
    fig.tight_layout()
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / "envelope_spectra.png"
    fig.savefig(path, dpi=110)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()

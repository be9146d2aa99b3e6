"""
A real bearing, physics only: the CWRU drive-end records
========================================================

Fit the bearing diagnoser on the rig's normal record alone (no fault record is learned from),
diagnose an inner-race, an outer-race and a ball record of the paper's 6205-2RS, and plot
each one's order spectrum against the normal record's with the fault orders marked; then the
fan-end 6203, whose race lines lie on the shaft's orders::

    python examples/real_bearing.py --cwru ../shared/cwru --out figures/

The records are the CWRU Bearing Data Center's (``../shared/cwru/README.md``); without them
the script says where to put them and stops.
"""

import argparse
from pathlib import Path

from gluondiag.experiments.real_report import order_spectrum_figure
from gluondiag.recordings import rig_bearings
from gluondiag.features import resonance_band
from gluondiag.pipeline import BearingDiagnoser
from gluondiag.recordings import read_recording

DEFAULT_CWRU = Path("../shared/cwru")   # from the repository's root
RECORDS = {105: "inner race, 0.18 mm, 0 hp", 130: "outer race, 0.18 mm, 0 hp",
           188: "ball, 0.36 mm, 3 hp"}


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--cwru", type=Path, default=DEFAULT_CWRU)
    parser.add_argument("--out", type=Path, default=Path("figures"))
    args = parser.parse_args(argv)
    if not all((args.cwru / f"{n}.mat").is_file() for n in (97, *RECORDS)):
        print(f"the CWRU records 97, 105, 130 and 188 (.mat) are not in {args.cwru}: see "
              "../shared/cwru/README.md, or give --cwru DIR")
        return
    args.out.mkdir(parents=True, exist_ok=True)

    normal = read_recording(args.cwru / "97.mat")
    model = BearingDiagnoser(fs=normal.fs, **rig_bearings("DE")).fit(normal.windows(1.0, "DE"))
    print(f"fitted on {model.n_healthy_} healthy windows; a location shows above "
          f"z = {model.threshold_:.2f} (1 % false alarms)")
    healthy_spectrum = model.record_spectrum(normal.windows(1.0, "DE"))[:2]
    for number, label in RECORDS.items():
        recording = read_recording(args.cwru / f"{number}.mat")
        verdict = model.verdict(recording.windows(1.0, "DE"))
        low, high = resonance_band(recording.channel("DE"), recording.fs)
        print(f"{number}.mat ({label}): {verdict.label}\n  z " + ", ".join(
            f"{name} {z:.1f}" for name, z in verdict.z.items())
            + f"; most impulsive band {low:g}-{high:g} Hz")
        order_spectrum_figure(args.out / f"cwru_{number}.png",
                              (verdict.orders, verdict.spectrum), healthy_spectrum,
                              model.orders_, title=f"{number}.mat, {label}: {verdict.label}")

    fan_end = BearingDiagnoser(fs=normal.fs, **rig_bearings("FE")).fit(normal.windows(1.0, "FE"))
    verdict = fan_end.verdict(read_recording(args.cwru / "105.mat").windows(1.0, "FE"))
    print(f"fan end (6203-2RS, healthy) of 105.mat: {verdict.label}")
    for location, why in verdict.unreadable.items():
        print(f"  {location} unreadable: {why}")


if __name__ == "__main__":
    main()

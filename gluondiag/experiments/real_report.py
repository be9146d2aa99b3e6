"""The real-data report: every CWRU drive-end record diagnosed physics only, a table a reader
can check and one order spectrum per record with the fault lines marked.

A :class:`~gluondiag.pipeline.BearingDiagnoser` is fitted on the normal record's windows
alone (the set's only healthy record) and gives each fault record one verdict from all its
windows. A record is *diagnosable by the physics-only method* when its verdict names its
label (:func:`names_label`). The false alarms on healthy data are measured on windows the fit
did not see (:func:`healthy_false_alarms`).
"""

from __future__ import annotations

import csv
import time
from pathlib import Path

import numpy as np

from ..pipeline import BearingDiagnoser
from ..bearing import BEARING_6203_2RS, BEARING_6205_2RS
from ..features.order_tracking import PAIR_HALFWIDTH, PAIR_HARMONICS
from ..labels import BALL, INNER_RACE, OUTER_RACE
from ..recordings import CWRU_RECORDS, read_recording

WINDOW_S = 1.0
CHANNEL = "DE"
RIG_BEARINGS = {"DE": BEARING_6205_2RS, "FE": BEARING_6203_2RS}
"""The CWRU rig's bearings by the channel beside them: both on the motor's shaft, so each
sensor hears the other's lines too."""
NORMAL = "normal"
INCH = 0.0254


def rig_bearings(channel: str = CHANNEL) -> dict:
    """``BearingDiagnoser`` parameters for the rig's bearing beside ``channel``: its geometry,
    and the other bearing on the shaft, whose lines that sensor hears too."""
    return {"bearing": RIG_BEARINGS[channel],
            "other_bearings": tuple(b for c, b in RIG_BEARINGS.items() if c != channel)}


def names_label(verdict, fault: str) -> bool:
    """Whether a verdict names a record's labelled fault: its strongest location for a race,
    a rolling-element defect among its locations for a ball (the 0.021 in ball records show
    inner-race lines too), no location for a normal record."""
    if fault == BALL:
        return BALL in verdict.locations
    if fault == NORMAL:
        return not verdict.locations
    return bool(verdict.locations) and verdict.locations[0] == fault


def healthy_false_alarms(windows: np.ndarray, fs: float, **params) -> dict:
    """Healthy windows judged by diagnosers that did not fit on them: each window by one fitted
    on all the others (leave one out), each half of the record by one fitted on the other."""
    flagged = [BearingDiagnoser(fs=fs, **params).fit(np.delete(windows, k, axis=0))
               .predict(windows[k:k + 1])[0] != NORMAL for k in range(len(windows))]
    half = len(windows) // 2
    halves = (windows[:half], windows[half:2 * half])
    records = [BearingDiagnoser(fs=fs, **params).fit(halves[1 - k]).verdict(halves[k]).label
               for k in range(2)]
    return {"windows": len(windows), "windows_flagged": int(np.sum(flagged)),
            "half_records": records}


def diagnose_records(directory, *, window_s: float = WINDOW_S, channel: str = CHANNEL,
                     **params) -> dict:
    """Fit on the normal record of ``directory`` and diagnose every known CWRU fault record in
    it: the bearing beside ``channel`` (``RIG_BEARINGS``), the other one's lines left out.

    Returns a dict: ``model`` (the fitted diagnoser), ``normal`` (its file number),
    ``healthy`` (:func:`healthy_false_alarms`), ``records`` (one row per record: file, fault,
    size [in], load [hp], verdict, z and p per location, diagnosable, seconds) and
    ``spectra`` (file -> the record's mean order spectrum, see
    :meth:`BearingDiagnoser.record_spectrum`).
    """
    directory = Path(directory)
    normal = next(n for n, label in CWRU_RECORDS.items() if label["fault"] == NORMAL)
    present = sorted(n for n in CWRU_RECORDS if n != normal
                     and (directory / f"{n}.mat").is_file())
    if not (directory / f"{normal}.mat").is_file() or not present:
        raise FileNotFoundError(f"{directory} must hold the CWRU normal record {normal}.mat and "
                                f"at least one drive-end fault record ({min(present or [105])}"
                                f".mat ...): the thresholds come from the normal record")
    params = {**rig_bearings(channel), **params}
    healthy_recording = read_recording(directory / f"{normal}.mat")
    healthy = healthy_recording.windows(window_s, channel)
    model = BearingDiagnoser(fs=healthy_recording.fs, **params).fit(healthy)
    rows, spectra = [], {normal: model.record_spectrum(healthy)[:2]}
    for number in present:
        started = time.perf_counter()
        recording = read_recording(directory / f"{number}.mat")
        windows = recording.windows(window_s, channel)
        verdict = model.verdict(windows)
        spectra[number] = verdict.orders, verdict.spectrum
        seconds = time.perf_counter() - started
        label = recording.label
        rows.append({"file": number, "fault": label["fault"],
                     "size_in": round(label["diameter_m"] / INCH, 3),
                     "load_hp": label["load_hp"], "verdict": verdict.label,
                     **{f"z {name}": verdict.z[name] for name in verdict.z},
                     **{f"p {name}": verdict.p[name] for name in verdict.p},
                     "diagnosable": names_label(verdict, label["fault"]),
                     "seconds": seconds})
    return {"model": model, "normal": normal,
            "healthy": healthy_false_alarms(healthy, healthy_recording.fs, **params),
            "records": rows, "spectra": spectra}


def named_counts(rows) -> list[str]:
    """Per fault type, how many of its records the verdicts name, overall and by size."""
    lines = []
    for fault in (INNER_RACE, OUTER_RACE, BALL):
        cells = {}
        for row in rows:
            if row["fault"] == fault:
                cells.setdefault(row["size_in"], []).append(row["diagnosable"])
        lines.append(f"{fault}: {sum(map(sum, cells.values()))} of "
                     f"{sum(map(len, cells.values()))} ("
                     + ", ".join(f"{size:.3f} in {sum(v)}/{len(v)}"
                                 for size, v in sorted(cells.items())) + ")")
    return lines


def real_report(directory, out, **params) -> Path:
    """Write ``records.csv``, one figure per record and ``real_report.md`` into ``out``."""
    started = time.perf_counter()
    out = Path(out)
    (out / "figures").mkdir(parents=True, exist_ok=True)
    result = diagnose_records(directory, **params)
    rows, model = result["records"], result["model"]
    with open(out / "records.csv", "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    normal_spectrum = result["spectra"][result["normal"]]
    for row in rows:
        order_spectrum_figure(out / "figures" / f"{row['file']}.png",
                              result["spectra"][row["file"]], normal_spectrum, model.orders_,
                              title=f"{row['file']}.mat: {row['fault']} {row['size_in']} in, "
                              f"{row['load_hp']} hp; verdict: {row['verdict']}")
    (out / "real_report.md").write_text(_markdown(result, time.perf_counter() - started))
    return out / "real_report.md"


def order_spectrum_figure(path, spectrum, normal, orders: dict, *, title: str) -> Path:
    """A record's mean order spectrum of the log band power beside the normal record's, with
    the outer-race (BPFO), inner-race (BPFI) and ball (2 x BSF) orders and the pairs' regions
    marked."""
    from .figures import _pyplot, _save

    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7.0, 3.2))
    for (centres, values), name, style in ((normal, "normal record", dict(color="0.6")),
                                           (spectrum, "this record", dict(color="k"))):
        ax.plot(centres, 10 * np.log10(np.maximum(values, 1e-30)), lw=0.9, label=name, **style)
    marks = (("bpfo", 3, "tab:blue", "BPFO"), ("bpfi", 2, "tab:red", "BPFI"),
             ("2bsf", PAIR_HARMONICS, "tab:green", "2×BSF"))
    for key, harmonics, color, name in marks:
        for k in range(1, harmonics + 1):
            ax.axvline(k * orders[key], color=color, lw=0.8, ls="--",
                       label=name if k == 1 else None)
    for k in range(1, PAIR_HARMONICS + 1):
        ax.axvspan(k * orders["2bsf"] - PAIR_HALFWIDTH, k * orders["2bsf"] + PAIR_HALFWIDTH,
                   color="tab:green", alpha=0.08)
    ax.set_xlim(0.5, spectrum[0][-1])
    ax.set_xlabel("order [events per shaft revolution]")
    ax.set_ylabel("log band power spectrum [dB]")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7, ncol=5, loc="upper right")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return _save(fig, path)


def _markdown(result: dict, seconds: float) -> str:
    model, rows, healthy = result["model"], result["records"], result["healthy"]
    lines = ["# Real bearings: the CWRU drive-end records, physics only", "",
             f"Fitted on the {model.n_healthy_} windows of {result['normal']}.mat alone; a "
             f"location is shown where its statistic exceeds {model.threshold_:.2f} "
             f"(false-alarm rate {model.false_alarm_rate} per window or record, Student's t). "
             f"Healthy windows the fit did not see: {healthy['windows_flagged']} of "
             f"{healthy['windows']} flagged (each by a model fitted on the others); the normal "
             f"record's halves, each judged by a model fitted on the other: "
             f"{', '.join(healthy['half_records'])}.", "",
             *(line for location, why in model.unreadable_.items() for line in
               (f"Unreadable on this machine, never shown: {location} ({why}).", "")),
             "| file | fault | size in | load hp | verdict | z outer | z inner | z ball | "
             "z 2×BSF line | p (strongest) | diagnosable |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for row in rows:
        p = min(row["p outer race"], row["p inner race"], row["p ball"])
        lines.append(f"| [{row['file']}](figures/{row['file']}.png) | {row['fault']} | "
                     f"{row['size_in']:.3f} | {row['load_hp']} | {row['verdict']} | "
                     f"{row['z outer race']:.1f} | {row['z inner race']:.1f} | "
                     f"{row['z ball']:.1f} | {row['z 2bsf line']:.1f} | {p:.2g} | "
                     f"{'yes' if row['diagnosable'] else 'no'} |")
    lines += ["", "Named by type and size:", "", *(f"- {line}" for line in named_counts(rows))]
    lines += ["", f"Written in {seconds:.1f} s; one record read and diagnosed in "
              f"{max(row['seconds'] for row in rows):.2f} s at most.", ""]
    return "\n".join(lines)

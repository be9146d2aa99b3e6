"""The report's figures: signals, accuracy bars, confusion matrices, scalograms, curves."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    _pyplot().close(fig)
    return path


def signal_panels(path, panels, *, title: str, ylabel: str) -> Path:
    """One row per case and one column per rate: ``panels[case][column] = (t, x)``."""
    plt = _pyplot()
    cases = list(panels)
    columns = list(panels[cases[0]])
    fig, axes = plt.subplots(len(cases), len(columns), figsize=(6 * len(columns), 1.9 * len(cases)),
                             sharex=True, sharey="col", squeeze=False)
    for row, case in enumerate(cases):
        for col, column in enumerate(columns):
            t, x = panels[case][column]
            ax = axes[row, col]
            ax.plot(t, x, lw=0.4, rasterized=True)
            ax.set_ylabel(ylabel)
            ax.set_title(f"{case} — {column}", fontsize=9)
            ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    fig.suptitle(title)
    fig.tight_layout()
    return _save(fig, path)


def accuracy_bars(path, accuracies, *, title: str, chance: float | None = None) -> Path:
    """Grouped bars: ``accuracies[group][model]`` = test accuracy (groups on the x axis), with
    the accuracy of guessing (``chance``) as a dashed line."""
    plt = _pyplot()
    groups = list(accuracies)
    models = list(accuracies[groups[0]])
    width = 0.8 / len(models)
    fig, ax = plt.subplots(figsize=(1.6 + 1.3 * len(groups) * len(models) / 4, 3.6))
    x = np.arange(len(groups))
    for k, model in enumerate(models):
        values = [accuracies[group][model] for group in groups]
        bars = ax.bar(x + (k - (len(models) - 1) / 2) * width, values, width, label=model)
        ax.bar_label(bars, fmt="%.2f", fontsize=6, padding=1)
    if chance is not None:
        ax.axhline(chance, color="0.4", ls="--", lw=1, label="chance")
    ax.set_xticks(x, groups)
    ax.set_ylim(0, 1.08)
    ax.set_ylabel("test accuracy")
    ax.set_xlabel("dataset")
    ax.set_title(title)
    ax.legend(fontsize=7, ncol=len(models) + 1, loc="upper center", bbox_to_anchor=(0.5, -0.18))
    fig.tight_layout()
    return _save(fig, path)


def confusion(path, matrix, labels, *, title: str) -> Path:
    """A confusion matrix with counts in the cells (rows: truth, columns: prediction)."""
    plt = _pyplot()
    matrix = np.asarray(matrix)
    fig, ax = plt.subplots(figsize=(1.2 + 0.55 * len(labels), 1.0 + 0.5 * len(labels)))
    image = ax.imshow(matrix, cmap="Blues")
    for (i, j), count in np.ndenumerate(matrix):
        ax.text(j, i, str(count), ha="center", va="center", fontsize=7,
                color="white" if count > matrix.max() / 2 else "black")
    ax.set_xticks(range(len(labels)), labels, rotation=45)
    ax.set_yticks(range(len(labels)), labels)
    ax.set_xlabel("predicted label")
    ax.set_ylabel("true label")
    ax.set_title(title, fontsize=9)
    fig.colorbar(image, ax=ax, label="windows")
    fig.tight_layout()
    return _save(fig, path)


def scalograms(path, images, titles, *, duration_s: float, frequencies, title: str) -> Path:
    """Gray scalograms (n, 1, H, W) side by side, time on x and frequency on y."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, len(images), figsize=(max(4.5, 2.3 * len(images)), 2.8),
                             squeeze=False)
    extent = (0.0, duration_s, float(frequencies[-1]), float(frequencies[0]))
    for ax, image, name in zip(axes[0], images, titles):
        ax.imshow(image[0], aspect="auto", extent=extent, cmap="viridis")
        ax.set_yscale("log")
        ax.set_title(name, fontsize=9)
        ax.set_xlabel("time [s]")
    axes[0, 0].set_ylabel("frequency [Hz]")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return _save(fig, path)


def curves(path, x, series, *, xlabel: str, ylabel: str, title: str) -> Path:
    """Lines ``series[name] = y`` over ``x``."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(5.5, 3.4))
    for name, y in series.items():
        ax.plot(x, y, marker="o", label=name)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_ylim(0, 1.05)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return _save(fig, path)


def pod_curves(path, curves: dict, *, title: str) -> Path:
    """Probability of detection against defect width: each ``curves[name]``
    (:class:`~gluondiag.metrics.detection.DetectionCurve`) as its fitted curve and its
    binned hit rates, a90 marked; the 0.9 level dashed."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 3.8))
    for k, (name, curve) in enumerate(curves.items()):
        if not curve.n_faults:
            continue
        color = f"C{k % 10}"
        low, high = curve.width_range_mm
        grid = np.linspace(low, high, 100)
        if curve.coefficients is not None:
            ax.plot(grid, curve.predict(grid), color=color, label=f"{name}: a90 {curve.a90_text()}")
        else:
            ax.plot([], [], color=color, label=f"{name}: a90 {curve.a90_text()}")
        centres = [_bin_centre(label, low, high) for label, _, _ in curve.bins]
        rates = [hits / n for _, n, hits in curve.bins]
        ax.plot(centres, rates, "o", color=color, ms=4)
    ax.axhline(0.9, ls="--", color="gray", lw=0.8)
    ax.set_xlabel("defect width [mm]")
    ax.set_ylabel("probability of detection")
    ax.set_ylim(-0.02, 1.02)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="lower right")
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    return _save(fig, path)


def _bin_centre(label: str, low: float, high: float) -> float:
    """Where to plot a width bin labelled ``"0.3-0.35"`` or ``">= 0.6"`` (clipped to the data)."""
    if label.startswith(">="):
        edge = float(label[2:])
        return (max(edge, low) + high) / 2
    a, b = (float(v) for v in label.split("-"))
    return (max(a, low) + min(b, high)) / 2

"""The arguments the docs' gallery runs each example with: the tiny scale, files written
under ``docs/_build/gallery_out`` (the examples' own defaults are the README's scale)."""

from pathlib import Path

CWRU = Path(__file__).resolve().parents[2] / "shared" / "cwru"
TINY = {"quickstart.py": ["--scale", "tiny"], "envelope_spectrum.py": ["--seconds", "0.6"],
        "plot_motions.py": ["--fs", "50"], "real_bearing.py": ["--cwru", str(CWRU)]}


def tiny_arguments(gallery_conf, script_vars) -> list[str]:
    """``sys.argv[1:]`` of one example (sphinx-gallery's ``reset_argv``)."""
    name = Path(script_vars["src_file"]).name
    out = Path(gallery_conf["src_dir"]) / "_build" / "gallery_out" / Path(name).stem
    return [*TINY[name], "--out", str(out)]

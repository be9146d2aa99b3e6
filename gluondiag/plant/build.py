"""Build ``fmu/fault_robot.fmu`` from ``modelica/`` — the one way the FMU is made.

Steps: regenerate the Modelica constants from the Python sources of truth, compile the model with
pymoca to a sorted explicit ODE, generate C (CasADi) and compile it with the FMI wrapper
(``fmu/fmi2_cosim.c``), tabulate the embedded motions (CasADi inverse dynamics) and zip
modelDescription.xml, binaries/linux64/, sources/ and resources/. The FMU records a hash of
everything it was built from (``resources/source_hash.txt``) and its motion tables, so
:func:`is_current` can tell a stale FMU.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
import time
import uuid
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import __version__
from ..robot import actuator_torque, motion
from . import codegen, explicit_ode, model_description, modelica_data

PACKAGE_ROOT = Path(__file__).resolve().parents[1]
REPOSITORY_ROOT = PACKAGE_ROOT.parent
MODEL_NAME = "GluonRobot.FaultRobot"
TABLE_RATE_HZ = 1000.0
# x86-64-v2 (SSE4.2, 2009 on) gives single-instruction floor(), which the model uses a lot.
# -fno-math-errno and -fno-trapping-math let loops with sqrt() and guarded divisions vectorise
# (the same values: the model reads neither errno nor floating-point exception flags; a host
# that enables floating-point traps would trip over it, as over the values that the lane
# functions compute and discard in switched-off lanes).
CFLAGS = ("-O3", "-march=x86-64-v2", "-fno-math-errno", "-fno-trapping-math", "-shared", "-fPIC",
          "-fvisibility=hidden", "-std=c99")
ZIP_DATE = (2026, 1, 1, 0, 0, 0)  # fixed, so that equal inputs give equal archives
SOURCE_HASH_FILE = "resources/source_hash.txt"
# Last-bit differences between CPUs are ~1e-16 relative; a changed motion or robot constant
# moves the tables far more.
MOTION_TABLE_RTOL = 1e-9


@dataclass(frozen=True)
class BuildReport:
    path: Path
    seconds: float
    source_hash: str
    n_slow: int
    n_fast: int
    instructions: dict[str, int]


def default_paths(root: Path | None = None) -> tuple[Path, Path, Path]:
    """(modelica dir, fmu dir, FMU path) of a source checkout (the repository, or ``root``)."""
    root = Path(root) if root else REPOSITORY_ROOT
    return root / "modelica", root / "fmu", root / "fmu" / "fault_robot.fmu"


EXPORTER_MODULES = ("build", "codegen", "explicit_ode", "gated_c", "model_description",
                    "modelica_data", "pymoca_compat")


def source_files(modelica_dir: Path, fmu_dir: Path) -> list[Path]:
    """The files the FMU is built from: the Modelica package (its generated constants too),
    the C wrapper and the exporter's modules."""
    exporter = [PACKAGE_ROOT / "plant" / f"{name}.py" for name in EXPORTER_MODULES]
    return [*sorted(Path(modelica_dir).rglob("*.mo")), *sorted(Path(fmu_dir).glob("*.c")),
            *exporter]


def source_hash(modelica_dir: Path, fmu_dir: Path) -> str:
    """Hash of the files the FMU is built from (:func:`source_files`) and the joint count the C
    code is generated for.

    The Python sources of the robot, bearing and label constants are not hashed as files:
    what the plant reads of them is in the generated Modelica constants
    (:mod:`~gluondiag.plant.modelica_data`, checked current by the tests) and in the motion
    tables (:func:`is_current` compares those), so a docstring or a bearing catalogue entry
    leaves the FMU current while a changed plant constant makes it stale."""
    digest = hashlib.sha256()
    for path in source_files(modelica_dir, fmu_dir):
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    digest.update(f"joints={codegen.N_JOINTS}".encode())
    return digest.hexdigest()


def is_current(fmu_path: Path, modelica_dir: Path, fmu_dir: Path) -> bool:
    """Whether the FMU was built from today's sources (:func:`source_hash`) and holds today's
    motion tables (:func:`motion_tables_match`)."""
    return built_hash(fmu_path) == source_hash(modelica_dir, fmu_dir) \
        and motion_tables_match(fmu_path)


def motion_tables_match(fmu_path: Path) -> bool:
    """Whether the FMU's embedded motion tables are :func:`motion_table`'s, to within
    ``MOTION_TABLE_RTOL``: they are computed anew on this machine, whose vectorised math
    (numpy's SIMD paths differ by CPU) may differ from the builder's in the last bits."""
    with zipfile.ZipFile(fmu_path) as archive:
        names = set(archive.namelist())
        for motion_id in codegen.MOTION_IDS:
            name = motion_resource(motion_id)
            if name not in names:
                return False
            stored = np.frombuffer(archive.read(name), "<f8")
            fresh = motion_table(motion_id)
            if stored.shape != fresh.shape or not np.allclose(
                    stored, fresh, rtol=MOTION_TABLE_RTOL, atol=MOTION_TABLE_RTOL):
                return False
    return True


def motion_resource(motion_id: int) -> str:
    """Where the FMU holds the table of embedded motion ``motion_id``."""
    return f"resources/motion_{motion_id}.bin"


def motion_table(motion_id: int) -> np.ndarray:
    """Header (rows, dt, period) then rows of q, qd, qdd, tau_ff (joint side) per joint."""
    trajectory = motion(motion_id, fs=TABLE_RATE_HZ)
    tau = actuator_torque(trajectory.q, trajectory.qd, trajectory.qdd)
    rows = np.hstack([trajectory.q, trajectory.qd, trajectory.qdd, tau])
    header = [len(rows), 1.0 / TABLE_RATE_HZ, trajectory.duration]
    return np.concatenate([header, rows.ravel()]).astype("<f8")


def _fmi_headers() -> Path:
    import fmpy

    return Path(fmpy.__file__).parent / "c-code"


def _compile(sources: Path, library: Path, defines: tuple[str, ...] = (),
             cflags: tuple[str, ...] = CFLAGS) -> None:
    compiler = os.environ.get("CC", "gcc")
    command = [compiler, *cflags, *(f"-D{d}" for d in defines), f"-I{sources}", "-o", str(library),
               str(sources / "fmi2_cosim.c"), str(sources / "model.c"), "-lm"]
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        raise RuntimeError(f"compiling the FMU failed:\n{result.stderr[-4000:]}")


def build_fmu(output: Path | None = None, modelica_dir: Path | None = None,
              fmu_dir: Path | None = None, log=None) -> BuildReport:
    """Build the FMU (see the module docstring); returns where it went and what it took.

    ``log``, a function of one string (e.g. ``print``), hears of each step as it starts.
    """
    def step(text: str) -> None:
        if log is not None:
            log(f"  {text} ({time.perf_counter() - start:.1f} s)")

    default_modelica, default_fmu_dir, default_output = default_paths()
    modelica_dir = Path(modelica_dir or default_modelica)
    fmu_dir = Path(fmu_dir or default_fmu_dir)
    output = Path(output or default_output)
    start = time.perf_counter()
    step("generating the Modelica constants")
    modelica_data.write_generated(modelica_dir / MODEL_NAME.split(".")[0])
    digest = source_hash(modelica_dir, fmu_dir)
    guid = "{" + str(uuid.uuid5(uuid.NAMESPACE_URL, "gluondiag:" + digest)) + "}"
    step("flattening the Modelica model (pymoca) and sorting its equations")
    model = explicit_ode.load(modelica_dir, MODEL_NAME)
    step("generating C (CasADi, gated_c)")
    functions = codegen.model_functions(model)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        sources = tmp / "sources"
        sources.mkdir()
        (sources / "model.c").write_text(codegen.model_c(functions))
        (sources / "model.h").write_text(codegen.model_h(model, functions, guid))
        shutil.copy(fmu_dir / "fmi2_cosim.c", sources)
        for header in ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h"):
            shutil.copy(_fmi_headers() / header, sources)
        library = tmp / f"{model_description.MODEL_IDENTIFIER}.so"
        step("compiling")
        _compile(sources, library)
        step("tabulating the motions and writing the FMU")
        tool = f"gluondiag {__version__} (pymoca, CasADi)"
        entries = {
            "modelDescription.xml": model_description.model_description(model, guid, tool).encode(),
            f"binaries/linux64/{library.name}": library.read_bytes(),
            SOURCE_HASH_FILE: (digest + "\n").encode(),
            **{motion_resource(k): motion_table(k).tobytes() for k in codegen.MOTION_IDS},
            **{f"sources/{p.name}": p.read_bytes() for p in sorted(sources.iterdir())},
        }
        _write_zip(output, entries)
    return BuildReport(
        path=output, seconds=time.perf_counter() - start, source_hash=digest,
        n_slow=model.xs.numel(), n_fast=model.xf.numel(),
        instructions={f.name(): f.n_instructions() for f in functions},
    )


def _write_zip(path: Path, entries: dict[str, bytes]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    try:
        with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as archive:
            for name, data in entries.items():
                info = zipfile.ZipInfo(name, date_time=ZIP_DATE)
                info.compress_type = zipfile.ZIP_DEFLATED
                info.external_attr = 0o644 << 16
                archive.writestr(info, data)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def recompiled(fmu_path: Path, output: Path, defines: tuple[str, ...] = (),
               cflags: tuple[str, ...] = CFLAGS) -> Path:
    """A copy of an FMU at ``output`` whose binary is compiled again from the FMU's own sources
    with the C macros ``defines`` (e.g. ``GLUONDIAG_PROFILE``: the wrapper's timers;
    ``MODEL_WIDE=``: the baseline instruction set alone) and the compiler flags ``cflags``. An
    FMU without a Linux binary gets one."""
    with tempfile.TemporaryDirectory() as tmp:
        with zipfile.ZipFile(fmu_path) as archive:
            names = [name for name in archive.namelist() if not name.endswith("/")]
            if not any(name.startswith("sources/") for name in names):
                raise ValueError(f"{fmu_path} holds no C sources to compile")
            archive.extractall(tmp)
        library = f"binaries/linux64/{model_description.MODEL_IDENTIFIER}.so"
        (Path(tmp) / library).parent.mkdir(parents=True, exist_ok=True)
        _compile(Path(tmp) / "sources", Path(tmp) / library, defines, cflags)
        names = sorted(set(names) | {library})
        _write_zip(Path(output), {name: (Path(tmp) / name).read_bytes() for name in names})
    return Path(output)


def built_hash(fmu_path: Path) -> str | None:
    """The source hash recorded in an FMU (None if it has none)."""
    with zipfile.ZipFile(fmu_path) as archive:
        try:
            return archive.read(SOURCE_HASH_FILE).decode().strip()
        except KeyError:
            return None

"""Model artifacts: a joblib-pickled estimator, its torch tensors and a JSON manifest in one
zip file; or a plain joblib file.

An artifact (any file name but ``*.joblib``, e.g. ``model.zip``) is a zip archive holding:

- ``manifest.json``: what the payload is (estimator class, classes, input shape, sampling
  rate), the versions it was made with (gluondiag, Python, NumPy, scikit-learn, torch,
  skorch, joblib), the user's metadata, and the SHA-256 and size of every other member.
- ``model.joblib``: the estimator written by joblib (its NumPy arrays as joblib stores them)
  without the data of its torch tensors (the weights of skorch nets, their optimizer state):
  those are references into
- ``weights.safetensors``: every torch tensor of the estimator in the safetensors format,
  which is plain data and cannot run code. Absent when the estimator holds no tensor.

One file, so a copy or an upload cannot separate the members; ``unzip -p model.zip
manifest.json`` shows the manifest without Python. :func:`save` writes it atomically (a
temporary file beside the target, then ``os.replace``); :func:`load` checks the manifest,
the versions and every member's hash before it unpickles anything. Artifacts of format 1
(``model.joblib`` with the tensors inside) and 2 (``model.pkl``, a plain pickle) still load.

``save(model, "model.joblib")`` writes a plain joblib file instead, tensors inside, that
``joblib.load`` opens directly, as scikit-learn's persistence guide does it: no manifest, no
hashes, no version check, and :func:`load` refuses it (nothing to verify).

.. warning::
   Unpickling a payload runs code chosen by whoever wrote it (the weights cannot). Load only
   artifacts you trust. The manifest's hashes catch corruption and members swapped without
   updating the manifest, but anyone able to write the file can rewrite the manifest too:
   pin ``expected_sha256`` to a hash obtained from a trusted place to rule that out. A plain
   joblib file has none of these checks.
"""

from __future__ import annotations

import contextlib
import contextvars
import hashlib
import io
import json
import os
import pickle
import platform
import re
import sys
import tempfile
import warnings
import zipfile
from datetime import datetime, timezone
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

import joblib
from joblib.numpy_pickle import NumpyPickler

import gluondiag

from ._worded import WordedError
from .introspection import describe

FORMAT = "gluondiag-artifact"
FORMAT_VERSION = 3
READABLE_VERSIONS = (1, 2, 3)
MANIFEST_NAME = "manifest.json"
PAYLOAD_NAMES = {1: "model.joblib", 2: "model.pkl", 3: "model.joblib"}
"""The payload member of each format version (1: joblib, tensors inside; 2: a plain pickle;
3: joblib), beside the weights of formats 2 and 3."""
WEIGHTS_NAME = "weights.safetensors"
PLAIN_JOBLIB_SUFFIX = ".joblib"
# Distributions whose versions every manifest records, and those that must be compatible to load.
RECORDED_PACKAGES = ("numpy", "scikit-learn", "torch", "skorch", "joblib")
CHECKED_PACKAGES = ("gluondiag", "scikit-learn", "torch")
# mkstemp creates files readable by their owner only; artifacts get the usual file mode.
ARTIFACT_MODE = 0o644


class ArtifactError(WordedError):
    """An artifact that cannot be loaded: not one, damaged, tampered with or incompatible.

    A refusal the caller can override names the override as a placeholder,
    ``{allow_version_mismatch}``; :meth:`worded` spells it another way (a command's flag).
    """

    NAMES = {"allow_version_mismatch": "pass allow_version_mismatch=True"}


def save(estimator, path, *, metadata=None) -> dict:
    """Write ``estimator`` to an artifact file: payload, tensors and manifest, atomically.

    Parameters
    ----------
    estimator : object
        Usually a fitted scikit-learn estimator (e.g. a :class:`TwoStageDiagnoser`); any
        picklable object. Its torch tensors, skorch nets' included, go to the safetensors
        member.
    path : str or path-like
        The artifact file: a zip archive (any suffix but ``.joblib``, e.g. ``.zip``), or,
        named ``*.joblib``, a plain joblib file that ``joblib.load`` opens (no manifest is
        written; the one returned describes it). Missing folders are created; an existing
        file is replaced.
    metadata : dict or None, default=None
        JSON-serialisable user information (data set, scores, ...), stored under
        ``"metadata"``.

    Returns
    -------
    manifest : dict
        The manifest written; ``manifest["payload"]["sha256"]``, a hash over every member's
        hash, is what ``load``'s ``expected_sha256`` pins.

    Raises
    ------
    ValueError
        If ``metadata`` is not a JSON-serialisable dict.
    TypeError
        If the estimator cannot be pickled (it holds a lambda, an open file, ...).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from sklearn.linear_model import LogisticRegression
    >>> from gluondiag import persist
    >>> clf = LogisticRegression().fit([[0.0], [1.0]], [0, 1])
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "model.zip"
    >>> manifest = persist.save(clf, path, metadata={"run": 7})
    >>> manifest["estimator"]["class"], manifest["estimator"]["classes_"]
    ('sklearn.linear_model._logistic.LogisticRegression', [0, 1])
    >>> restored = persist.load(path, expected_sha256=manifest["payload"]["sha256"])
    >>> restored.predict([[0.9]]).tolist()
    [1]
    """
    path = Path(path)
    _check_metadata(metadata)
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.suffix == PLAIN_JOBLIB_SUFFIX:
        return _save_plain_joblib(estimator, path, metadata)
    members = _serialise(estimator)
    manifest = _manifest(estimator, members, metadata)
    _write_atomically(path, _zipped(manifest, members))
    return manifest


def load(path, *, expected_sha256=None, allow_version_mismatch=False, trusted=False):
    """Read an artifact written by :func:`save`, verifying it before unpickling.

    The checks, in order, all before the payload is unpickled: the file is a zip with a
    manifest of a known format version; every member's SHA-256 and size match the
    manifest's, and their combined hash matches the manifest's (and ``expected_sha256`` if
    given); the release series (the major version, or major.minor while it is 0) of
    gluondiag, scikit-learn and torch match the running ones. The tensors are then read from
    the safetensors member (no code runs there) and the payload is unpickled.

    .. warning::
       Unpickling runs code from the file. Load only trusted artifacts, and pin
       ``expected_sha256`` where the file could have been replaced as a whole.

    Parameters
    ----------
    path : str or path-like
        The artifact file.
    expected_sha256 : str or None, default=None
        Hex SHA-256 of the artifact's content (``save``'s ``manifest["payload"]["sha256"]``);
        an artifact whose members hash to anything else is refused.
    allow_version_mismatch : bool, default=False
        Load despite incompatible package versions, with a warning instead of an error. An
        artifact of the running release series loads as its release judged (the estimators
        migrate what a later release of the series added); one of another series is unpickled
        as it is, without migrations.
    trusted : bool, default=False
        The caller vouches for the file: a plain joblib file (``*.joblib``, which ``save``
        writes without a manifest: nothing to verify) is opened with ``joblib.load``. An
        artifact is verified as always.

    Returns
    -------
    estimator : object
        The saved object.

    Raises
    ------
    ArtifactError
        If the file is not an artifact, is truncated or damaged, has an unknown format
        version, a member that does not match its hash, content that does not match
        ``expected_sha256``, or was made with incompatible versions.
    FileNotFoundError
        If there is no file at ``path``.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from gluondiag import persist
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "model.zip"
    >>> _ = persist.save({"weights": [1, 2]}, path)
    >>> persist.load(path)
    {'weights': [1, 2]}
    >>> persist.load(path, expected_sha256="0" * 64)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    gluondiag.persist.ArtifactError: ... does not match the pinned expected_sha256 ...
    """
    path = Path(path)
    if trusted and path.suffix == PLAIN_JOBLIB_SUFFIX and not zipfile.is_zipfile(path):
        if expected_sha256 is not None:
            raise ArtifactError(f"{path} is a plain joblib file: it has no content hash to "
                                "compare with expected_sha256")
        return joblib.load(path)
    manifest, members = _read(path)
    _check_members(path, manifest, members, expected_sha256)
    _check_versions(path, manifest, allow_version_mismatch)
    return _deserialise(path, manifest["format_version"], members)


def read_manifest(path) -> dict:
    """The manifest of an artifact, checked for format, without touching the payload.

    Parameters
    ----------
    path : str or path-like
        The artifact file.

    Returns
    -------
    manifest : dict
        As :func:`save` returned it.

    Raises
    ------
    ArtifactError
        If the file is not an artifact or its manifest is missing, damaged or of an
        unknown format version.
    """
    with _open_archive(Path(path)) as archive:
        return _read_manifest(path, archive)


# --- writing ----------------------------------------------------------------------------------


def _check_metadata(metadata) -> None:
    if metadata is not None and not isinstance(metadata, dict):
        raise ValueError(f"metadata must be a dict or None, got {type(metadata).__name__}")
    try:
        json.dumps(metadata, allow_nan=False)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"metadata must be JSON-serialisable: {exc}") from exc


def _save_plain_joblib(estimator, path: Path, metadata) -> dict:
    """Write ``estimator`` with ``joblib.dump`` (atomically); a manifest that describes it."""
    buffer = io.BytesIO()
    with _picklable(estimator):
        joblib.dump(estimator, buffer)
    data = buffer.getvalue()
    _write_atomically(path, lambda file: file.write(data))
    manifest = _manifest(estimator, {}, metadata)
    del manifest["format_version"]
    return manifest | {"format": "joblib", "payload": {
        "name": path.name, "sha256": hashlib.sha256(data).hexdigest(), "size": len(data)}}


@contextlib.contextmanager
def _picklable(estimator):
    """Turn pickling errors (lambdas, open files, ...) into one TypeError naming the estimator."""
    try:
        yield
    except (pickle.PicklingError, AttributeError, TypeError) as exc:
        raise TypeError(f"cannot save a {type(estimator).__name__}: it cannot be pickled "
                        f"({exc})") from exc


def _serialise(estimator) -> dict[str, bytes]:
    """The payload member and, if the estimator holds torch tensors, the weights member."""
    buffer = io.BytesIO()
    pickler = _TensorPickler(buffer)
    with _picklable(estimator):
        pickler.dump(estimator)
    members = {PAYLOAD_NAMES[FORMAT_VERSION]: buffer.getvalue()}
    if pickler.tensors:
        from safetensors.torch import save as save_tensors

        members[WEIGHTS_NAME] = save_tensors(
            pickler.tensors, metadata={"devices": json.dumps(pickler.devices)})
    return members


def _manifest(estimator, members: dict[str, bytes], metadata) -> dict:
    records = {name: {"sha256": hashlib.sha256(data).hexdigest(), "size": len(data)}
               for name, data in members.items()}
    return {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "created": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "estimator": describe(estimator),
        "versions": _versions(),
        "metadata": metadata or {},
        "payload": {
            "sha256": _content_sha256(records),
            "size": sum(record["size"] for record in records.values()),
            "members": records,
        },
    }


def _content_sha256(records: dict) -> str:
    """One hash over the names, hashes and sizes of the members (what a pin covers)."""
    lines = "".join(f"{name} {record['sha256']} {record['size']}\n"
                    for name, record in sorted(records.items()))
    return hashlib.sha256(lines.encode()).hexdigest()


class _TensorPickler(NumpyPickler):
    """Pickles an object the way ``joblib.dump`` does, its torch tensors left out, collected
    in ``tensors``.

    Each tensor becomes a call of :func:`_stored_tensor` with its key in ``tensors`` (a CPU
    copy; its device goes to ``devices``), so that ``joblib.load`` reads the payload back
    while :func:`load` provides the tensors. Skorch nets are pickled by their attributes:
    skorch's own pickling would hide their modules, tensors and all, in a nested pickle.
    """

    def __init__(self, file):
        super().__init__(file, protocol=pickle.HIGHEST_PROTOCOL)
        self.tensors, self.devices = {}, {}
        # id -> (key, tensor): the tensor is kept so that its id is not reused while pickling
        # (``Parameter.data`` makes a new tensor at every access).
        self._keys = {}
        torch, skorch = sys.modules.get("torch"), sys.modules.get("skorch")
        self._tensor_type = torch.Tensor if torch else None  # no torch imported: no tensors
        self._net_type = skorch.NeuralNet if skorch else None

    def reducer_override(self, obj):
        # Parameters pickle as their .data, a plain tensor, which lands here.
        if self._tensor_type is not None and type(obj) is self._tensor_type:
            return _stored_tensor, (self._key(obj),)
        if self._net_type is not None and isinstance(obj, self._net_type):
            return _rebuild_net, (type(obj), dict(vars(obj)))
        return NotImplemented

    def _key(self, tensor) -> str:
        if id(tensor) not in self._keys:
            key = f"tensor_{len(self._keys)}"
            self._keys[id(tensor)] = key, tensor
            self.tensors[key] = tensor.detach().to("cpu", copy=True).contiguous()
            self.devices[key] = str(tensor.device)
        return self._keys[id(tensor)][0]


_LOADED_TENSORS = contextvars.ContextVar("gluondiag_loaded_tensors")
"""The tensors of the artifact being loaded (path, {key: tensor}), for :func:`_stored_tensor`."""


def _stored_tensor(key: str):
    """A tensor of the weights member, by its key (called by the payload as it unpickles)."""
    try:
        path, tensors = _LOADED_TENSORS.get()
    except LookupError:
        raise ArtifactError("this payload's tensors are in the artifact's "
                            f"{WEIGHTS_NAME}: load the artifact with gluondiag.persist.load"
                            ) from None
    try:
        return tensors[key]
    except (KeyError, TypeError):
        raise ArtifactError(f"{path}: the payload refers to a tensor {key!r} that "
                            f"{WEIGHTS_NAME} does not hold") from None


def _rebuild_net(cls, state: dict):
    """A skorch net from its attributes, on CPU if its CUDA device is not available here."""
    import torch

    device = state.get("device")
    if device is not None and torch.device(device).type == "cuda" and not torch.cuda.is_available():
        warnings.warn(f"{cls.__name__} was saved on {device}, which is not available: it runs "
                      "on cpu", UserWarning, stacklevel=2)
        state = state | {"device": "cpu"}
    net = cls.__new__(cls)
    net.__dict__.update(state)
    return net


def _versions() -> dict:
    versions = {"gluondiag": gluondiag.__version__, "python": platform.python_version()}
    for package in RECORDED_PACKAGES:
        try:
            versions[package] = version(package)
        except PackageNotFoundError:
            versions[package] = None
    return versions


def _zipped(manifest: dict, members: dict[str, bytes]):
    """A writer of the artifact's zip: the manifest, then the members."""
    def write(file) -> None:
        # Stored, not deflated: damage then shows as a CRC error, and weights barely compress.
        with zipfile.ZipFile(file, "w", compression=zipfile.ZIP_STORED) as archive:
            archive.writestr(MANIFEST_NAME, json.dumps(manifest, indent=2) + "\n")
            for name, data in members.items():
                archive.writestr(name, data)
    return write


def _write_atomically(path: Path, write) -> None:
    """``write(file)`` into a temporary file beside ``path``, then rename it over ``path``."""
    handle, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(handle, "wb") as file:
            write(file)
            file.flush()
            os.fsync(file.fileno())
        os.chmod(temporary, ARTIFACT_MODE)
        os.replace(temporary, path)
    except BaseException:
        os.unlink(temporary)
        raise


# --- reading ----------------------------------------------------------------------------------


def _read(path: Path) -> tuple[dict, dict[str, bytes]]:
    """The manifest and the bytes of every member it lists."""
    with _open_archive(path) as archive:
        manifest = _read_manifest(path, archive)
        extra = set(archive.namelist()) - {MANIFEST_NAME, *_records(manifest)}
        if extra:
            raise ArtifactError(f"{path}: members {sorted(extra)} are not in {MANIFEST_NAME}")
        members = {}
        for name in _records(manifest):
            try:
                members[name] = archive.read(name)
            except KeyError:
                raise ArtifactError(f"{path}: the member {name!r} is missing") from None
            except (zipfile.BadZipFile, EOFError, OSError) as exc:  # CRC error, truncation
                raise ArtifactError(f"{path}: the member {name!r} is damaged ({exc})") from exc
    return manifest, members


def _records(manifest: dict) -> dict:
    """Name -> {"sha256", "size"} of every member but the manifest."""
    payload = manifest["payload"]
    if manifest["format_version"] == 1:
        return {PAYLOAD_NAMES[1]: payload}
    return payload["members"]


def _open_archive(path: Path) -> zipfile.ZipFile:
    try:
        return zipfile.ZipFile(path)
    except zipfile.BadZipFile:
        if path.suffix == PLAIN_JOBLIB_SUFFIX:
            raise ArtifactError(
                f"{path} is a plain joblib file (gluondiag.persist.save wrote it without a "
                f"manifest or hashes): there is nothing to verify; if you trust its source, "
                f"open it with persist.load(path, trusted=True) or joblib.load") from None
        raise ArtifactError(
            f"{path} is not a gluondiag artifact (not a zip archive, or a truncated one); "
            f"artifacts are written by gluondiag.persist.save"
        ) from None


def _read_manifest(path, archive: zipfile.ZipFile) -> dict:
    try:
        manifest = json.loads(archive.read(MANIFEST_NAME))
    except KeyError:
        raise ArtifactError(f"{path}: no {MANIFEST_NAME} in the archive") from None
    except (zipfile.BadZipFile, EOFError, OSError, ValueError) as exc:
        raise ArtifactError(f"{path}: {MANIFEST_NAME} is damaged ({exc})") from exc
    if not isinstance(manifest, dict) or manifest.get("format") != FORMAT:
        raise ArtifactError(f"{path}: {MANIFEST_NAME} is not a {FORMAT} manifest")
    found = manifest.get("format_version")
    if type(found) is not int or found not in READABLE_VERSIONS:  # True == 1 must not pass
        raise ArtifactError(
            f"{path}: artifact format version {found!r} is not one this gluondiag "
            f"{gluondiag.__version__} reads {READABLE_VERSIONS}; use the gluondiag that wrote it"
        )
    if not _describes_members(manifest):
        raise ArtifactError(f"{path}: {MANIFEST_NAME} does not describe the payload")
    return manifest


def _describes_members(manifest: dict) -> bool:
    payload = manifest.get("payload")
    if not (isinstance(payload, dict) and {"sha256", "size"} <= payload.keys()):
        return False
    found = manifest["format_version"]
    if found == 1:
        return payload.get("name") == PAYLOAD_NAMES[1]
    members = payload.get("members")
    return (isinstance(members, dict) and PAYLOAD_NAMES[found] in members
            and set(members) <= {PAYLOAD_NAMES[found], WEIGHTS_NAME}
            and all(isinstance(record, dict) and {"sha256", "size"} <= record.keys()
                    for record in members.values()))


def _check_members(path, manifest: dict, members: dict[str, bytes], expected_sha256) -> None:
    for name, data in members.items():
        digest, recorded = hashlib.sha256(data).hexdigest(), _records(manifest)[name]
        if len(data) != recorded["size"] or digest != recorded["sha256"]:
            raise ArtifactError(
                f"{path}: {name} does not match the manifest (sha256 {digest}, {len(data)} "
                f"bytes; recorded {recorded['sha256']}, {recorded['size']} bytes): it was "
                f"modified or damaged, and nothing was unpickled"
            )
    content = (manifest["payload"]["sha256"] if manifest["format_version"] == 1
               else _content_sha256(_records(manifest)))
    if content != manifest["payload"]["sha256"]:
        raise ArtifactError(f"{path}: the content hash in {MANIFEST_NAME} does not match its "
                            "members; nothing was unpickled")
    if expected_sha256 is not None and content != str(expected_sha256).lower():
        raise ArtifactError(
            f"{path}: the content sha256 {content} does not match the pinned "
            f"expected_sha256 {expected_sha256}; nothing was unpickled"
        )


def _deserialise(path, format_version: int, members: dict[str, bytes]):
    """Unpickle the payload of a verified artifact, its tensors read from the weights."""
    payload = io.BytesIO(members[PAYLOAD_NAMES[format_version]])
    if format_version == 1:
        return joblib.load(payload)
    tensors = {}
    if WEIGHTS_NAME in members:
        tensors = _read_tensors(path, members[WEIGHTS_NAME])
    if format_version == 2:
        return _PickleTensorUnpickler(payload, path, tensors).load()
    token = _LOADED_TENSORS.set((path, tensors))
    try:
        return joblib.load(payload)
    finally:
        _LOADED_TENSORS.reset(token)


def _read_tensors(path, data: bytes) -> dict:
    """The tensors of the weights member, each on its saved device where that exists here."""
    import torch
    from safetensors.torch import load as load_tensors

    try:
        tensors = load_tensors(data)
        # The format: an 8-byte little-endian length, then a JSON header with the metadata.
        header = json.loads(data[8:8 + int.from_bytes(data[:8], "little")])
        devices = json.loads(header.get("__metadata__", {}).get("devices", "{}"))
    except Exception as exc:  # safetensors raises its own SafetensorError, among others
        raise ArtifactError(f"{path}: {WEIGHTS_NAME} is not a readable safetensors file "
                            f"({exc})") from exc
    available = {"cpu"} | ({"cuda"} if torch.cuda.is_available() else set())
    return {key: tensor.to(device) if torch.device(device).type in available else tensor
            for key, tensor in tensors.items()
            for device in [devices.get(key, "cpu")]}


class _PickleTensorUnpickler(pickle.Unpickler):
    """Unpickles a format-2 payload (a plain pickle whose tensors are persistent references
    into ``tensors``)."""

    def __init__(self, file, path, tensors: dict):
        super().__init__(file)
        self._path, self._tensors = path, tensors

    def persistent_load(self, key):
        try:
            return self._tensors[key]
        except (KeyError, TypeError):
            raise ArtifactError(f"{self._path}: the payload refers to a tensor {key!r} that "
                                f"{WEIGHTS_NAME} does not hold") from None


def _check_versions(path, manifest: dict, allow_mismatch: bool) -> None:
    saved = manifest.get("versions")
    if not isinstance(saved, dict):
        raise ArtifactError(f"{path}: {MANIFEST_NAME} records no package versions")
    running = _versions()
    mismatches = [
        f"{package} {saved[package]} (running {running[package]})"
        for package in CHECKED_PACKAGES
        if saved.get(package) and running.get(package)
        and _release_series(saved[package]) != _release_series(running[package])
    ]
    if not mismatches:
        return
    message = f"{path} was saved with incompatible versions: {', '.join(mismatches)}"
    if not allow_mismatch:
        raise ArtifactError(f"{message}; {{allow_version_mismatch}} to load it anyway")
    warnings.warn(message, UserWarning, stacklevel=3)


def _release_series(text: str) -> tuple[int, ...]:
    """The compatible-release key of a version: (major,), or (0, minor) before 1.0."""
    numbers = [int(part) for part in re.findall(r"\d+", str(text))[:2]] or [-1]
    return tuple(numbers[:2]) if numbers[0] == 0 else (numbers[0],)

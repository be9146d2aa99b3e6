"""Tests of gluondiag.persist: round trips (also into a fresh process), tensors kept out of
the pickle, verification before unpickling, hash pinning, version checks, format-1 artifacts,
damaged files and atomic writes."""

from __future__ import annotations

import hashlib
import io
import json
import os
import pickle
import subprocess
import sys
import textwrap
import zipfile

import joblib
import numpy as np
import pytest
import torch
from sklearn.linear_model import LogisticRegression

import gluondiag
from gluondiag import labels, persist
from gluondiag.pipeline import TwoStageDiagnoser, make_baseline, make_locator, make_typer
from artifact_helpers import edit_manifest, rewrite

FS = 10_000.0


@pytest.fixture(autouse=True, scope="module")
def one_torch_thread():
    """Train on one core: the tests share the machine with other work."""
    previous = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(previous)


@pytest.fixture(scope="module")
def windows():
    """Random windows (24, 64, 6) and fault codes of SF labels; nothing needs to be learned."""
    rng = np.random.default_rng(0)
    faulty = labels.label_to_mask(rng.choice(labels.SF_LABELS, 24))
    Y = np.where(faulty, rng.integers(1, 6, size=faulty.shape), 0)
    return rng.normal(size=(24, 64, 6)).astype(np.float32), Y


@pytest.fixture(scope="module")
def diagnoser(windows):
    """A two-stage diagnoser of tiny nets (LSTM, CWT + DenseNet), trained for one epoch each."""
    locator = make_locator(lstm__max_epochs=1, lstm__module__hidden_size=8, lstm__random_state=0)
    typer = make_typer(
        fs=FS,
        cwt__n_scales=16,
        cwt__image_size=(16, 16),
        dcnn__max_epochs=1,
        dcnn__module__block_layers=(1, 1),
        dcnn__random_state=0,
    )
    return TwoStageDiagnoser(locator, typer, fs=FS).fit(*windows)


@pytest.fixture
def artifact(tmp_path):
    """An artifact of a small scikit-learn classifier, and its manifest."""
    path = tmp_path / "model.zip"
    return path, persist.save(LogisticRegression().fit([[0.0], [1.0]], [0, 1]), path)


class CreatesMarker:
    """Unpickling an instance opens (so creates) the file ``marker``: code run by a pickle."""

    def __init__(self, marker):
        self.marker = str(marker)

    def __reduce__(self):
        return open, (self.marker, "w")


# --- round trips -----------------------------------------------------------------------------


def test_fresh_process_predicts_the_same(tmp_path, diagnoser, windows):
    X, _ = windows
    np.save(tmp_path / "X.npy", X)
    persist.save(diagnoser, tmp_path / "diagnoser.zip", metadata={"data": "synthetic"})
    script = textwrap.dedent(
        f"""
        import numpy as np, torch
        from gluondiag import persist
        torch.set_num_threads(1)
        model = persist.load({str(tmp_path / "diagnoser.zip")!r})
        X = np.load({str(tmp_path / "X.npy")!r})
        np.save({str(tmp_path / "Y.npy")!r}, model.predict(X))
        np.save({str(tmp_path / "proba.npy")!r}, model.predict_proba(X))
        """
    )
    subprocess.run([sys.executable, "-c", script], check=True, capture_output=True, timeout=120)
    np.testing.assert_array_equal(np.load(tmp_path / "Y.npy"), diagnoser.predict(X))
    np.testing.assert_allclose(np.load(tmp_path / "proba.npy"), diagnoser.predict_proba(X),
                               rtol=1e-6, atol=1e-7)


def test_a_joblib_file_opens_with_joblib_load(tmp_path, diagnoser, windows):
    """save(..., "*.joblib") writes what joblib.load reads, as scikit-learn users do it: the
    two-stage diagnoser and its skorch LSTM predict the same after it."""
    X, _ = windows
    path = tmp_path / "model.joblib"
    described = persist.save(diagnoser, path, metadata={"data": "synthetic"})
    loaded = joblib.load(path)
    np.testing.assert_array_equal(loaded.predict(X), diagnoser.predict(X))
    np.testing.assert_allclose(loaded.predict_proba(X), diagnoser.predict_proba(X), rtol=1e-6)
    assert described["format"] == "joblib" and described["metadata"] == {"data": "synthetic"}
    assert described["payload"] == {"name": "model.joblib", "size": path.stat().st_size,
                                     "sha256": hashlib.sha256(path.read_bytes()).hexdigest()}
    net = diagnoser.locator_.steps[-1][1]
    inputs = diagnoser.locator_[:-1].transform(X)
    persist.save(net, tmp_path / "net.joblib")
    np.testing.assert_allclose(joblib.load(tmp_path / "net.joblib").predict_proba(inputs),
                               net.predict_proba(inputs), rtol=1e-6)
    assert not list(tmp_path.glob(".*.tmp"))


def test_a_per_joint_diagnoser_round_trips_through_joblib(joint_model, joint_data, tmp_path):
    from gluondiag.data import load as load_dataset

    model = persist.load(joint_model)
    X = load_dataset(joint_data).X[:3]
    persist.save(model, tmp_path / "joint.joblib")
    again = joblib.load(tmp_path / "joint.joblib")
    np.testing.assert_array_equal(again.predict(X), model.predict(X))
    np.testing.assert_allclose(again.predict_proba(X), model.predict_proba(X))


def test_an_unpicklable_estimator_is_refused_in_either_form(tmp_path):
    for name in ("model.zip", "model.joblib"):
        with pytest.raises(TypeError, match="cannot save a dict: it cannot be pickled"):
            persist.save({"f": lambda x: x}, tmp_path / name)
        assert not list(tmp_path.iterdir())


def test_manifest_describes_estimator_versions_and_payload(tmp_path, diagnoser):
    path = tmp_path / "diagnoser.zip"
    returned = persist.save(diagnoser, path, metadata={"split": "by run", "score": 0.99})
    manifest = persist.read_manifest(path)
    assert manifest == returned
    assert manifest["format"] == "gluondiag-artifact" and manifest["format_version"] == 3
    estimator = manifest["estimator"]
    assert estimator["class"] == "gluondiag.pipeline.two_stage.TwoStageDiagnoser"
    assert estimator["classes_"] == [0, 1, 2, 3, 4, 5]
    assert estimator["stage1_classes_"] == diagnoser.stage1_classes_.tolist()
    assert estimator["n_features_in_"] == 64 and estimator["n_channels_in_"] == 6
    assert estimator["fs"] == FS
    assert {"gluondiag", "python", "numpy", "scikit-learn", "torch", "skorch", "joblib"} <= (
        manifest["versions"].keys()
    )
    assert manifest["metadata"] == {"split": "by run", "score": 0.99}
    with zipfile.ZipFile(path) as archive:
        assert sorted(archive.namelist()) == ["manifest.json", "model.joblib", "weights.safetensors"]
        members = {name: archive.read(name) for name in ("model.joblib", "weights.safetensors")}
    records = manifest["payload"]["members"]
    for name, data in members.items():
        assert records[name] == {"sha256": hashlib.sha256(data).hexdigest(), "size": len(data)}
    lines = "".join(f"{name} {r['sha256']} {r['size']}\n" for name, r in sorted(records.items()))
    assert manifest["payload"]["sha256"] == hashlib.sha256(lines.encode()).hexdigest()
    assert manifest["payload"]["size"] == sum(map(len, members.values()))


def test_manifest_of_pipelines_and_plain_objects(tmp_path):
    baseline = make_baseline("envelope", features__fs=FS)
    estimator = persist.save(baseline, tmp_path / "baseline.zip")["estimator"]
    outline = estimator.pop("outline")
    assert estimator == {"class": "sklearn.pipeline.Pipeline", "fs": FS}  # unfitted: no shape
    assert outline.startswith("Pipeline(features: ") and " → " in outline
    X = np.random.default_rng(0).normal(size=(8, 64, 3))
    fitted = persist.save(baseline.fit(X, np.arange(8) % 2), tmp_path / "fitted.zip")
    assert fitted["estimator"]["n_channels_in_"] == 3 and fitted["estimator"]["classes_"] == [0, 1]
    two_stage = TwoStageDiagnoser(locator=make_baseline("nbc"), typer=make_baseline("svm"), fs=FS)
    parts = persist.save(two_stage, tmp_path / "two.zip")["estimator"]["outline"]
    assert parts.startswith("TwoStageDiagnoser(locator=Pipeline(") and "typer=Pipeline(" in parts
    plain = persist.save({"a": 1}, tmp_path / "plain.zip")["estimator"]
    assert plain == {"class": "builtins.dict", "fs": None}
    assert persist.load(tmp_path / "plain.zip") == {"a": 1}


@pytest.mark.parametrize("metadata", [[1, 2], {"when": object()}, {"x": float("nan")}])
def test_metadata_must_be_a_json_dict(tmp_path, metadata):
    with pytest.raises(ValueError, match="metadata must be"):
        persist.save({}, tmp_path / "model.zip", metadata=metadata)
    assert not list(tmp_path.iterdir())


# --- verification before unpickling ----------------------------------------------------------


def test_tampered_payload_is_refused_before_unpickling(artifact, tmp_path):
    path, _ = artifact
    malicious = pickle.dumps(CreatesMarker(tmp_path / "proof"))
    pickle.loads(malicious)  # the payload is live: unpickling it does create a file
    assert (tmp_path / "proof").exists()
    rewrite(path, {"model.joblib": pickle.dumps(CreatesMarker(tmp_path / "marker"))})
    with pytest.raises(persist.ArtifactError,
                       match="model.joblib does not match the manifest .* nothing was unpickled"):
        persist.load(path)
    assert not (tmp_path / "marker").exists()


def record_member(path, name, data):
    """Put ``data`` in member ``name`` and its hash and size in the manifest's member record."""
    rewrite(path, {name: data})
    edit_manifest(path, lambda m: m["payload"]["members"].__setitem__(
        name, {"sha256": hashlib.sha256(data).hexdigest(), "size": len(data)}))


def test_a_manifest_with_a_stale_content_hash_is_refused(artifact, tmp_path):
    path, _ = artifact
    record_member(path, "model.joblib", pickle.dumps(CreatesMarker(tmp_path / "marker")))
    with pytest.raises(persist.ArtifactError, match="content hash .* does not match its members"):
        persist.load(path)
    assert not (tmp_path / "marker").exists()


def test_pinned_hash_catches_a_rewritten_manifest(artifact, tmp_path):
    path, manifest = artifact
    pinned = manifest["payload"]["sha256"]
    record_member(path, "model.joblib", pickle.dumps(CreatesMarker(tmp_path / "marker")))
    edit_manifest(path, lambda m: m["payload"].update(
        sha256=persist._content_sha256(m["payload"]["members"])))
    with pytest.raises(persist.ArtifactError, match="does not match the pinned expected_sha256"):
        persist.load(path, expected_sha256=pinned)
    assert not (tmp_path / "marker").exists()


def test_members_the_manifest_does_not_list_are_refused(artifact):
    path, _ = artifact
    rewrite(path, {"extra.pkl": b"anything"})
    with pytest.raises(persist.ArtifactError, match=r"members \['extra.pkl'\] are not in"):
        persist.load(path)


# --- torch tensors in safetensors ------------------------------------------------------------


def test_skorch_weights_are_stored_as_safetensors_not_pickled(tmp_path, diagnoser):
    from safetensors.torch import load as load_tensors

    path = tmp_path / "diagnoser.zip"
    persist.save(diagnoser, path)
    with zipfile.ZipFile(path) as archive:
        payload, weights = archive.read("model.joblib"), archive.read("weights.safetensors")
    with pytest.raises(persist.ArtifactError, match="load the artifact with gluondiag.persist"):
        joblib.load(io.BytesIO(payload))  # the tensors are references into the weights
    stored = load_tensors(weights)  # plain data, read without unpickling
    lstm = diagnoser.locator_.steps[-1][1]
    for name, tensor in lstm.module_.state_dict().items():
        assert sum(torch.equal(tensor, other) for other in stored.values()) >= 1, name
    assert len(weights) > len(payload)


def test_nets_keep_weights_and_optimizer_state_and_train_on(tmp_path, diagnoser, windows):
    X, _ = windows
    persist.save(diagnoser, tmp_path / "diagnoser.zip")
    loaded = persist.load(tmp_path / "diagnoser.zip")
    before, after = (d.locator_.steps[-1][1] for d in (diagnoser, loaded))
    for (name, a), b in zip(before.module_.state_dict().items(),
                            after.module_.state_dict().values()):
        assert torch.equal(a, b), name
    moments = [state["exp_avg"] for state in after.optimizer_.state.values()]
    assert moments and all(m.abs().sum() > 0 for m in moments)  # Adam's state came back
    assert {id(p) for group in after.optimizer_.param_groups for p in group["params"]} == {
        id(p) for p in after.module_.parameters()}
    inputs = loaded.locator_[:-1].transform(X)
    after.partial_fit(inputs, after.classes_[np.arange(len(inputs)) % len(after.classes_)])
    assert len(after.history_) == len(before.history_) + 1


def test_tampered_weights_are_refused_before_unpickling(tmp_path, diagnoser):
    path = tmp_path / "diagnoser.zip"
    persist.save(diagnoser, path)
    with zipfile.ZipFile(path) as archive:
        weights = bytearray(archive.read("weights.safetensors"))
    weights[-1] ^= 0x01  # one bit of one weight
    rewrite(path, {"weights.safetensors": bytes(weights),
                   "model.joblib": pickle.dumps(CreatesMarker(tmp_path / "marker"))})
    with pytest.raises(persist.ArtifactError, match="does not match the manifest"):
        persist.load(path)
    assert not (tmp_path / "marker").exists()


def test_format_1_artifacts_still_load(artifact, tmp_path):
    """What gluondiag 0.1.0 wrote before safetensors: model.joblib with the manifest's payload
    record naming it."""
    path, manifest = artifact
    payload = io.BytesIO()
    joblib.dump({"weights": np.arange(3)}, payload)
    data = payload.getvalue()
    old = manifest | {"format_version": 1, "payload": {
        "name": "model.joblib", "sha256": hashlib.sha256(data).hexdigest(), "size": len(data)}}
    with zipfile.ZipFile(path, "w") as archive:
        archive.writestr("manifest.json", json.dumps(old))
        archive.writestr("model.joblib", data)
    loaded = persist.load(path, expected_sha256=old["payload"]["sha256"])
    assert loaded["weights"].tolist() == [0, 1, 2]
    rewrite(path, {"model.joblib": data + b"x"})
    with pytest.raises(persist.ArtifactError, match="model.joblib does not match the manifest"):
        persist.load(path)


def test_format_2_artifacts_still_load(artifact, tmp_path):
    """What gluondiag 0.2-0.4 wrote: model.pkl, a plain pickle whose tensors are persistent
    references ("tensor_0", ...) into weights.safetensors."""
    from safetensors.torch import save as save_tensors

    path, manifest = artifact

    class Format2Pickler(pickle.Pickler):
        def persistent_id(self, obj):
            return "tensor_0" if isinstance(obj, torch.Tensor) else None

    payload = io.BytesIO()
    Format2Pickler(payload).dump({"weight": torch.arange(3.0), "name": "net"})
    members = {"model.pkl": payload.getvalue(),
               "weights.safetensors": save_tensors({"tensor_0": torch.arange(3.0)})}
    records = {name: {"sha256": hashlib.sha256(data).hexdigest(), "size": len(data)}
               for name, data in members.items()}
    lines = "".join(f"{n} {r['sha256']} {r['size']}\n" for n, r in sorted(records.items()))
    old = manifest | {"format_version": 2, "payload": {
        "sha256": hashlib.sha256(lines.encode()).hexdigest(), "size": 0, "members": records}}
    with zipfile.ZipFile(path, "w") as archive:
        archive.writestr("manifest.json", json.dumps(old))
        for name, data in members.items():
            archive.writestr(name, data)
    loaded = persist.load(path, expected_sha256=old["payload"]["sha256"])
    assert loaded["name"] == "net" and loaded["weight"].tolist() == [0.0, 1.0, 2.0]


def test_pinned_hash_accepts_the_right_payload_only(artifact):
    path, manifest = artifact
    sha256 = manifest["payload"]["sha256"]
    assert persist.load(path, expected_sha256=sha256.upper()).predict([[1.0]]).tolist() == [1]
    with pytest.raises(persist.ArtifactError, match="pinned expected_sha256"):
        persist.load(path, expected_sha256=hashlib.sha256(b"other").hexdigest())


# --- versions --------------------------------------------------------------------------------


@pytest.mark.parametrize("found", [4, 0, None, "1", True])
def test_other_format_versions_are_refused(artifact, found):
    path, _ = artifact
    edit_manifest(path, lambda m: m.update(format_version=found))
    with pytest.raises(persist.ArtifactError, match=f"format version {found!r} is not one"):
        persist.load(path)


def test_incompatible_package_versions_are_refused_unless_allowed(artifact):
    path, _ = artifact
    edit_manifest(path, lambda m: m["versions"].update(gluondiag="7.0.0", torch="1.13.1"))
    with pytest.raises(persist.ArtifactError,
                       match=r"gluondiag 7\.0\.0 \(running .*torch 1\.13\.1 .*allow_version_mism"
                       ) as refused:
        persist.load(path)
    assert str(refused.value).endswith("; pass allow_version_mismatch=True to load it anyway")
    assert refused.value.worded({"allow_version_mismatch": "give --flag"}).endswith(
        "; give --flag to load it anyway")
    with pytest.warns(UserWarning, match="incompatible versions"):
        clf = persist.load(path, allow_version_mismatch=True)
    assert clf.predict([[1.0]]).tolist() == [1]


def test_artifacts_of_an_earlier_series_are_refused(artifact):
    """0.9 changed what a fitted bearing diagnoser holds and reads (statistics by name, its
    healthy reference in ``healthy_``): an artifact of 0.8 is stopped by the release check."""
    path, _ = artifact
    assert persist._release_series(gluondiag.__version__) == (0, 9)
    edit_manifest(path, lambda m: m["versions"].update(gluondiag="0.8.0"))
    with pytest.raises(persist.ArtifactError, match=r"gluondiag 0\.8\.0 \(running 0\.9"):
        persist.load(path)


def test_compatible_versions_load(artifact):
    path, manifest = artifact
    running = manifest["versions"]
    major = running["scikit-learn"].split(".")[0]
    edit_manifest(path, lambda m: m["versions"].update({"scikit-learn": f"{major}.0.0"}))
    assert persist.load(path).predict([[0.0]]).tolist() == [0]


@pytest.mark.parametrize(
    "saved, running, compatible",
    [("2.13.0+cpu", "2.4.1", True), ("1.9.1", "2.0.0", False), ("0.1.0", "0.1.5", True),
     ("0.1.0", "0.2.0", False), ("0.0.0+unknown", "0.1.0", False)],
)
def test_release_series(saved, running, compatible):
    assert (persist._release_series(saved) == persist._release_series(running)) is compatible


# --- damaged and wrong files -----------------------------------------------------------------


def test_truncated_file_is_refused(artifact):
    path, _ = artifact
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(persist.ArtifactError, match="not a gluondiag artifact"):
        persist.load(path)


def test_plain_joblib_file_is_refused_unless_the_caller_trusts_it(tmp_path, artifact):
    persist.save({"a": 1}, tmp_path / "model.joblib")
    with pytest.raises(persist.ArtifactError, match=r"plain joblib file .* trusted=True"):
        persist.load(tmp_path / "model.joblib")
    assert persist.load(tmp_path / "model.joblib", trusted=True) == {"a": 1}
    with pytest.raises(persist.ArtifactError, match="no content hash"):
        persist.load(tmp_path / "model.joblib", trusted=True, expected_sha256="0" * 64)
    # an artifact is verified as always, trusted or not
    path, _ = artifact
    with pytest.raises(persist.ArtifactError, match="expected_sha256"):
        persist.load(path, trusted=True, expected_sha256="0" * 64)
    joblib.dump({"a": 1}, tmp_path / "model.bin")
    with pytest.raises(persist.ArtifactError, match="not a zip archive"):
        persist.load(tmp_path / "model.bin")


def test_damaged_payload_bytes_are_refused(artifact):
    path, _ = artifact
    with zipfile.ZipFile(path) as archive:
        info = archive.getinfo("model.joblib")
    # A local file header is 30 bytes, then the name and the extra field, then the data.
    start = info.header_offset + 30 + len(info.filename) + len(info.extra)
    data = bytearray(path.read_bytes())
    data[start + 20] ^= 0xFF
    path.write_bytes(bytes(data))
    with pytest.raises(persist.ArtifactError, match="member 'model.joblib' is damaged"):
        persist.load(path)


@pytest.mark.parametrize(
    "members, match",
    [
        ({"manifest.json": None}, "no manifest.json"),
        ({"manifest.json": b"{not json"}, "manifest.json is damaged"),
        ({"manifest.json": b"[1, 2]"}, "not a gluondiag-artifact manifest"),
        ({"manifest.json": b'{"format": "other"}'}, "not a gluondiag-artifact manifest"),
        ({"model.joblib": None}, "member 'model.joblib' is missing"),
    ],
    ids=["no manifest", "not JSON", "not a dict", "other format", "no payload"],
)
def test_broken_members_are_refused(artifact, members, match):
    path, _ = artifact
    rewrite(path, members)
    with pytest.raises(persist.ArtifactError, match=match):
        persist.load(path)


def test_manifest_without_payload_record_is_refused(artifact):
    path, _ = artifact
    edit_manifest(path, lambda m: m.pop("payload"))
    with pytest.raises(persist.ArtifactError, match="does not describe the payload"):
        persist.read_manifest(path)


def test_missing_file(tmp_path):
    with pytest.raises(FileNotFoundError):
        persist.load(tmp_path / "absent.zip")


# --- atomic writes ---------------------------------------------------------------------------


def test_failed_write_keeps_the_old_artifact(artifact, monkeypatch):
    path, _ = artifact
    before = path.read_bytes()

    def fail(source, target):
        raise OSError("disk full")

    monkeypatch.setattr(persist.os, "replace", fail)
    with pytest.raises(OSError, match="disk full"):
        persist.save({"new": True}, path)
    assert path.read_bytes() == before
    assert os.listdir(path.parent) == [path.name]  # the temporary file is gone


def test_save_creates_missing_folders(tmp_path):
    path = tmp_path / "not" / "yet" / "model.zip"
    persist.save({"x": 1}, path)
    assert persist.load(path) == {"x": 1}


def test_save_replaces_and_leaves_no_temporary_files(artifact):
    path, _ = artifact
    persist.save({"new": True}, path)
    assert persist.load(path) == {"new": True}
    assert os.listdir(path.parent) == [path.name]
    assert path.stat().st_mode & 0o777 == 0o644

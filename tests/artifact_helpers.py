"""Artifacts edited as an attacker, a damaged disk or another release would leave them."""

from __future__ import annotations

import json
import zipfile

from gluondiag import persist


def rewrite(path, members):
    """Replace (bytes) or delete (None) members of the zip at ``path``, keeping the others."""
    with zipfile.ZipFile(path) as archive:
        contents = {name: archive.read(name) for name in archive.namelist()}
    contents.update(members)
    with zipfile.ZipFile(path, "w") as archive:
        for name, data in contents.items():
            if data is not None:
                archive.writestr(name, data)


def edit_manifest(path, change):
    """Apply ``change`` (a function of the manifest dict) to the artifact's manifest."""
    manifest = persist.read_manifest(path)
    change(manifest)
    rewrite(path, {"manifest.json": json.dumps(manifest).encode()})

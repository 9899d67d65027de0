"""python/Cargo.lock (the extension's own workspace) holds the root Cargo.lock's version of every
crate both use, so that the physics in the wheel is compiled from the same sources as the CLI's."""

import tomllib


def versions(path):
    with open(path, "rb") as f:
        return {(p["name"], p["version"]) for p in tomllib.load(f)["package"]}


def test_the_extension_locks_the_root_versions(root):
    workspace = versions(root / "Cargo.lock")
    names = {n for n, _ in workspace}
    extension = versions(root / "python" / "Cargo.lock")
    drift = sorted(x for x in extension - workspace if x[0] in names)
    assert not drift, f"python/Cargo.lock differs from Cargo.lock: {drift}; copy Cargo.lock to python/ and run cargo update -p <pyo3 crates> there"

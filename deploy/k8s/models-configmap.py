#!/usr/bin/python3
"""deploy/k8s/models-configmap.py DIR [NAME]: prints the ConfigMap (JSON, which kubectl applies as
it does YAML) that holds the humanoid and motion files of DIR for the striderd Deployment, which
mounts it at /models: `deploy/k8s/models-configmap.py models | kubectl apply -f -`.

Each .xml, .x3d and .bvh file there is loaded when a replica starts and may be named by
humanoid.load's "file". A ConfigMap holds at most 1 MiB, so larger model sets belong on a volume of
their own."""

import json
import pathlib
import sys

SUFFIXES = (".xml", ".x3d", ".bvh")
LIMIT_BYTES = 1 << 20


def configmap(directory: pathlib.Path, name: str) -> dict:
    files = sorted(p for p in directory.iterdir() if p.is_file() and p.name.endswith(SUFFIXES))
    data = {p.name: p.read_text(encoding="utf-8") for p in files}
    size = sum(len(key) + len(text.encode("utf-8")) for key, text in data.items())
    if size > LIMIT_BYTES:
        sys.exit(f"models-configmap.py: {directory} holds {size} bytes of models, more than a ConfigMap's 1 MiB")
    return {
        "apiVersion": "v1",
        "kind": "ConfigMap",
        "metadata": {"name": name, "labels": {"app.kubernetes.io/name": "strider"}},
        "data": data,
    }


def main() -> None:
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    directory = pathlib.Path(sys.argv[1])
    if not directory.is_dir():
        sys.exit(f"models-configmap.py: {directory} is not a directory")
    name = sys.argv[2] if len(sys.argv) == 3 else "strider-models"
    json.dump(configmap(directory, name), sys.stdout, indent=2)
    print()


if __name__ == "__main__":
    main()

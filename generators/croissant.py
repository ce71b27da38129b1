"""MLCommons Croissant 1.0 metadata (``croissant.json``) for a dataset card.

One FileObject per shard (with its sha256), one FileSet over all shards, and one RecordSet
``samples`` whose fields read the Parquet columns; the split comes from each shard's file name.
The files beside the shards (``assets/``) are FileObjects too, with their sha256.
"""

from __future__ import annotations

import json
from typing import Any

from generators.card import DatasetCard
from generators.features import from_dict

LICENSE = "https://creativecommons.org/publicdomain/zero/1.0/"

CONTEXT: dict[str, Any] = {
    "@language": "en",
    "@vocab": "https://schema.org/",
    "citeAs": "cr:citeAs",
    "column": "cr:column",
    "conformsTo": "dct:conformsTo",
    "cr": "http://mlcommons.org/croissant/",
    "rai": "http://mlcommons.org/croissant/RAI/",
    "data": {"@id": "cr:data", "@type": "@json"},
    "dataType": {"@id": "cr:dataType", "@type": "@vocab"},
    "dct": "http://purl.org/dc/terms/",
    "examples": {"@id": "cr:examples", "@type": "@json"},
    "extract": "cr:extract",
    "field": "cr:field",
    "fileProperty": "cr:fileProperty",
    "fileObject": "cr:fileObject",
    "fileSet": "cr:fileSet",
    "format": "cr:format",
    "includes": "cr:includes",
    "isLiveDataset": "cr:isLiveDataset",
    "jsonPath": "cr:jsonPath",
    "key": "cr:key",
    "md5": "cr:md5",
    "parentField": "cr:parentField",
    "path": "cr:path",
    "recordSet": "cr:recordSet",
    "references": "cr:references",
    "regex": "cr:regex",
    "repeated": "cr:repeated",
    "replace": "cr:replace",
    "sc": "https://schema.org/",
    "separator": "cr:separator",
    "source": "cr:source",
    "subField": "cr:subField",
    "transform": "cr:transform",
}

_SPLIT_FROM_FILENAME = r"^(.+)-\d{5}-of-\d{5}\.parquet$"
_ENCODINGS = {"ply": "application/x-ply"}


def _semver(version: str) -> str:
    parts = (version.split(".") + ["0", "0"])[:3]
    return ".".join(parts)


def croissant(card: DatasetCard) -> dict[str, Any]:
    files = [
        {
            "@type": "cr:FileObject", "@id": s.file, "name": s.file, "contentUrl": s.file,
            "encodingFormat": "application/x-parquet", "sha256": s.sha256, "contentSize": f"{s.bytes} B",
        }
        for s in card.shards
    ]
    files += [
        {
            "@type": "cr:FileObject", "@id": f.file, "name": f.file, "contentUrl": f.file,
            "encodingFormat": _ENCODINGS.get(f.file.rpartition(".")[2], "application/octet-stream"),
            "sha256": f.sha256, "contentSize": f"{f.bytes} B",
        }
        for f in card.files
    ]
    fileset = {"@type": "cr:FileSet", "@id": "parquet-shards", "name": "parquet-shards",
               "encodingFormat": "application/x-parquet", "includes": "data/*.parquet"}
    fields = [{
        "@type": "cr:Field", "@id": "samples/split", "name": "split", "dataType": "sc:Text",
        "description": "train, val_ic, test_ic (unseen objects) or test_cc (unseen categories)",
        "source": {"fileSet": {"@id": "parquet-shards"}, "extract": {"fileProperty": "filename"},
                   "transform": {"regex": _SPLIT_FROM_FILENAME}},
    }]
    for name, spec in card.features.items():
        desc = from_dict(spec).croissant()
        transform = desc.pop("transform", None)
        source: dict[str, Any] = {"fileSet": {"@id": "parquet-shards"}, "extract": {"column": name}}
        if transform:
            source["transform"] = transform
        fields.append({"@type": "cr:Field", "@id": f"samples/{name}", "name": name,
                       **desc, "source": source})
    return {
        "@context": CONTEXT,
        "@type": "sc:Dataset",
        "conformsTo": "http://mlcommons.org/croissant/1.0",
        "name": card.name,
        "description": card.description,
        "license": LICENSE,
        "url": "https://github.com/mvsuite/mvsuite",
        "version": _semver(card.recipe_version),
        "citeAs": f"mvsuite {card.recipe} recipe v{card.recipe_version}, fingerprint {card.fingerprint}",
        "distribution": [*files, fileset],
        "recordSet": [{"@type": "cr:RecordSet", "@id": "samples", "name": "samples",
                       "field": fields}],
    }


def croissant_json(card: DatasetCard) -> str:
    return json.dumps(croissant(card), indent=2) + "\n"

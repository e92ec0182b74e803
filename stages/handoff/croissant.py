"""``croissant.json``: the bundle described in Croissant 1.0 (MLCommons), the JSON-LD that dataset hubs
and search engines read, written with the standard library.

It lists every file a user needs as a ``cr:FileObject`` (``manifest.json`` and each episode, with its
SHA-256 and size) plus a ``cr:FileSet`` of ``episodes/*.mcap``, and two record sets:

- ``episodes``: one record per episode, its fields read from ``manifest.json`` by JSON path;
- ``frames``: one record per kept frame, the features of ``info.json`` (dtype, unit, frame of reference),
  each naming the MCAP channel and the JSON path of the message field it is decoded from. MCAP is not a
  format Croissant loaders decode, so the fields say where the values are; ``miracle_reader`` (in
  ``reader/``) builds exactly these columns (``MiracleDataset.frames()``).

``miracle verify`` and ``python -m miracle_reader verify`` check that the episode files listed here are
exactly the manifest's, with the same SHA-256 (:func:`miracle_reader.verify.croissant_findings`).
"""

from __future__ import annotations

from typing import Any
from urllib.parse import quote

from stages.handoff.citation import PAPER
from stages.handoff.licence import LICENCES

__all__ = ["CONFORMS_TO", "CONTEXT", "MCAP_MEDIA_TYPE", "croissant_record"]

CONFORMS_TO = "http://mlcommons.org/croissant/1.0"
MCAP_MEDIA_TYPE = "application/x-mcap"
#: The JSON-LD context of the Croissant 1.0 specification.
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
_TYPES = {"float64": "sc:Float", "int64": "sc:Integer", "bool": "sc:Boolean", "string": "sc:Text"}
#: manifest entry field -> (data type, description)
_EPISODE_FIELDS = {
    "path": ("sc:Text", "the episode file, relative to the bundle"),
    "sha256": ("sc:Text", "SHA-256 of the episode file"),
    "participant": ("sc:Text", "pseudonym of the participant (keyed hash; no DeFINE id)"),
    "session": ("sc:Integer", "session number of the participant"),
    "trial": ("sc:Integer", "trial number within the session"),
    "block": ("sc:Integer", "DeFINE block number"),
    "block_name": ("sc:Text", "DeFINE block: training or test"),
    "tier": ("sc:Integer", "curriculum tier (1 = the latest trials); empty when none was assigned"),
    "rows": ("sc:Integer", "kept frames"),
    "source_rows": ("sc:Integer", "rows of the source movement file"),
    "duration_s": ("sc:Float", "duration in seconds"),
    "messages": ("sc:Integer", "MCAP messages in the file"),
}
_POSE, _STIMULUS, _RAW = "/participant/pose", "/stimulus/pose", "/participant/raw"
#: frame feature -> (MCAP channel, JSON path of the message field it is decoded from)
_SOURCES = {
    "t": (_POSE, "$.timestamp"),
    "x": (_POSE, "$.pose.position.x"),
    "y": (_POSE, "$.pose.position.y"),
    "yaw": (_POSE, "$.pose.orientation"),
    "stimulus_x": (_STIMULUS, "$.pose.position.x"),
    "stimulus_y": (_STIMULUS, "$.pose.position.y"),
    "stimulus_reconstructed": (_STIMULUS, "$.timestamp"),
    "row_index": (_RAW, "$.row_index"),
    "repaired": (_RAW, "$.repaired"),
}


def _episode_objects(entries: list[dict[str, Any]], sizes: dict[str, int]) -> list[dict[str, Any]]:
    return [
        {
            "@type": "cr:FileObject",
            "@id": entry["path"],
            "name": entry["path"].rsplit("/", 1)[-1],
            "contentUrl": entry["path"],
            "contentSize": f"{sizes[entry['path']]} B",
            "encodingFormat": MCAP_MEDIA_TYPE,
            "sha256": entry["sha256"],
        }
        for entry in entries
    ]


def _field(
    record: str, name: str, data_type: str, description: str, source: dict[str, Any]
) -> dict[str, Any]:
    return {
        "@type": "cr:Field",
        "@id": f"{record}/{quote(name)}",  # an IRI: DeFINE's column names have spaces
        "name": name,
        "description": description,
        "dataType": data_type,
        "source": source,
    }


def _frame_fields(features: dict[str, dict[str, Any]]) -> list[dict[str, Any]]:
    fields = []
    for name, feature in features.items():
        channel, path = _SOURCES.get(name, (_RAW, f"$.fields['{name.removeprefix('raw_')}']"))
        where = f"MCAP channel {channel}, {path}"
        unit = f" [{feature['unit']}]" if feature.get("unit") else ""
        frame = f"; frame: {feature['frame']}" if feature.get("frame") else ""
        description = f"{feature['description']}{unit}{frame} ({where})"
        source = {"fileSet": {"@id": "episode-files"}, "extract": {"jsonPath": path}}
        fields.append(_field("frames", name, _TYPES.get(feature["dtype"], "sc:Text"), description, source))
    return fields


def croissant_record(
    *,
    title: str,
    description: str,
    licence: str,
    version: str,
    manifest: dict[str, Any],
    manifest_sha256: str,
    episode_sizes: dict[str, int],
    features: dict[str, dict[str, Any]],
    keywords: tuple[str, ...],
) -> dict[str, Any]:
    """The Croissant record of a bundle (see the module docstring); the same bytes for the same inputs."""
    authors = ", ".join(f"{family} {given[0]}." for family, given in PAPER["authors"])
    episodes = _episode_objects(manifest["episodes"], episode_sizes)
    manifest_object = {
        "@type": "cr:FileObject",
        "@id": "manifest.json",
        "name": "manifest.json",
        "contentUrl": "manifest.json",
        "encodingFormat": "application/json",
        "sha256": manifest_sha256,
    }
    file_set = {
        "@type": "cr:FileSet",
        "@id": "episode-files",
        "name": "episode-files",
        "description": "every episode file: MCAP, JSON-encoded messages (schemas in schemas/json)",
        "encodingFormat": MCAP_MEDIA_TYPE,
        "includes": "episodes/*.mcap",
    }
    episode_fields = [
        _field(
            "episodes",
            name,
            data_type,
            text,
            {"fileObject": {"@id": "manifest.json"}, "extract": {"jsonPath": f"$.episodes[*].{name}"}},
        )
        for name, (data_type, text) in _EPISODE_FIELDS.items()
    ]
    return {
        "@context": CONTEXT,
        "@type": "sc:Dataset",
        "conformsTo": CONFORMS_TO,
        "name": title,
        "description": description,
        "license": LICENCES[licence].url,
        "version": version,
        "isAccessibleForFree": True,
        "keywords": list(keywords),
        "citeAs": f"{authors} {PAPER['title']}. {PAPER['identifier']} ({PAPER['year']}). {PAPER['url']}",
        "distribution": [manifest_object, *episodes, file_set],
        "recordSet": [
            {
                "@type": "cr:RecordSet",
                "@id": "episodes",
                "name": "episodes",
                "description": "one record per episode, from manifest.json",
                "key": {"@id": "episodes/path"},
                "field": episode_fields,
            },
            {
                "@type": "cr:RecordSet",
                "@id": "frames",
                "name": "frames",
                "description": "one record per kept frame of every episode, decoded from the MCAP files "
                "(miracle_reader's MiracleDataset.frames() builds these columns; info.json describes them)",
                "field": _frame_fields(features),
            },
        ],
    }

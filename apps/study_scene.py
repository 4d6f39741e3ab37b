"""The study's scene files: the knobs' keys, reading a scene and writing a variant of it.

A variant changes only the knob's keys: tomlkit keeps every other line, comment and the layout as
the user wrote them.
"""
import sys
import tomllib

import tomlkit

# Where each knob lives in the scene ([section], key; section None: top level), and the default a
# scene without the key gets. skin is in units of R_min here, in metres in the scene.
# volume is 0 for the pore-water constraint, 1 for the constant-volume shortcut ([shear] lateral).
# k is the hydraulic conductivity (m/s) with the z walls drained.
KNOB_KEY = {"dt": ("run", "dt_safety", 0.3), "kw": ("pore_water", "kw", 10e6),
            "nc": ("pore_water", "cells_per_part", 33), "skin": ("run", "skin", 0.1),
            "n": ("grains", "count", None), "volume": ("shear", "lateral", 0),
            "k": ("pore_water", "hydraulic_conductivity", 0.0)}
VOLUME_METHODS = ["pore_water", "constant_volume"]


def fail(message):
    print(f"quicksand study: {message}", file=sys.stderr)
    sys.exit(2)


def fmt_value(knob, v):
    if knob == "volume":
        return VOLUME_METHODS[int(v)]
    if knob in ("nc", "n"):
        return str(int(v))
    if knob in ("kw", "k"):
        return f"{v:.0e}".replace("+0", "").replace("+", "") if v else "0"
    return f"{v:g}"


def with_keys(text, edits):
    """The scene text with each (section, key, value) of `edits` set (section None: the top
    level): replaced where the key is, added where it is not, the section appended if missing;
    (section, None, None) removes the section."""
    doc = tomlkit.parse(text)
    for section, key, value in edits:
        if key is None:
            doc.pop(section, None)
            continue
        if section is None:
            doc[key] = value
            continue
        if section not in doc:
            doc.add(section, tomlkit.table())
        doc[section][key] = value
    return tomlkit.dumps(doc)


def read_scene(path):
    try:
        with open(path) as f:
            text = f.read()
    except OSError as e:
        fail(f"{path}: cannot read the scene ({e.strerror})")
    try:
        return text, tomllib.loads(text)
    except ValueError as e:
        fail(f"{path}: not TOML ({e})")

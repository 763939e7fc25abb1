"""armscye: a physics digital twin of bimanual robot-assisted dressing, from Python.

The C++ library is the single source of truth; this package is its pybind11 module
(``_armscye``) plus two pure-Python helpers:

* :func:`scenario` loads a scenario from a YAML file or from a dict of the same keys;
* :class:`DressingEnv` (``armscye.env``) is a reset/step environment in Gymnasium's shape.

A study in a few lines::

    import armscye
    for psi in (100, 140):
        sc = armscye.scenario({**armscye.default_scenario_dict(),
                               "posture": {"elbow_angle_deg": psi}})
        r = armscye.Episode(sc).run()
        print(psi, r.label, r.metrics["peak_force_on_arm_N"])
"""

import json as _json
import math as _math
import os as _os

from . import _armscye
from ._armscye import *  # noqa: F401,F403  (the compiled API)
from ._armscye import (  # noqa: F401
    InputError, SetupError, SOURCE_DIR, load_scenario, parse_scenario, scenario_dict, scenario_keys)


def package_asset_dir(package_dir):
    """The shipped assets' folder for the package at ``package_dir``, found as the programs find
    theirs beside their ``bin/`` (``engine/io/asset_dir.hpp``): an installed package,
    ``PREFIX/lib/python3/dist-packages/armscye``, reads ``PREFIX/share/armscye/assets``; the
    build tree's package (``build/python/armscye``) reads the source tree's ``assets/``. Whether
    the folder holds the assets is checked when they are first used."""
    here = _os.path.realpath(package_dir)
    build = _armscye.BUILD_PACKAGE_DIR
    if build and here == _os.path.realpath(build):
        return _os.path.join(SOURCE_DIR, "assets")
    return _os.path.normpath(_os.path.join(here, _armscye.ASSETS_FROM_PACKAGE))


# The C++ side's lookup, in the programs' order: $ARMSCYE_ASSET_DIR, then this package's folder
# (in the place of a program's setAssetDir), then beside the interpreter and the configured
# install prefix; asset_dir() names every place it looked when none holds them.
_armscye._set_asset_dir(package_asset_dir(_os.path.dirname(_os.path.abspath(__file__))))


def _assets_dir():
    """The assets folder: the one the C++ side uses ($ARMSCYE_ASSET_DIR, else this package's:
    :func:`package_asset_dir`)."""
    return asset_dir()  # noqa: F405


def _yaml_scalar(key, value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        if isinstance(value, float) and not _math.isfinite(value):
            raise InputError(f"<dict>: {key}: expected a finite number, got {value!r}")
        return repr(value)
    if isinstance(value, str):
        return _json.dumps(value)  # a JSON string is a YAML double-quoted scalar
    if hasattr(value, "tolist"):  # numpy scalars and arrays
        return _yaml_value(key, value.tolist())
    raise InputError(f"<dict>: {key}: expected a number, a string or a list, got "
                     f"{type(value).__name__}")


def _yaml_value(key, value):
    if isinstance(value, dict):
        items = ", ".join(f"{k}: {_yaml_value(f'{key}.{k}', v)}" for k, v in value.items())
        return "{" + items + "}"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_yaml_value(key, v) for v in value) + "]"
    return _yaml_scalar(key, value)


def scenario_yaml(keys):
    """YAML text of a scenario dict: one top-level key per line, so the strict reader's
    messages ("<dict>:LINE:COLUMN: key: ...") point at the key that is wrong. Every key is
    optional: ``{}`` is the empty map, the defaults (as a file of ``format_version: 1`` alone)."""
    if not isinstance(keys, dict):
        raise InputError(f"<dict>: expected a dict of scenario keys, got {type(keys).__name__}")
    if not keys:
        return "{}\n"
    lines = []
    for k, v in keys.items():
        if not isinstance(k, str):
            raise InputError(f"<dict>: keys must be strings, got {k!r}")
        lines.append(f"{k}: {_yaml_value(k, v)}")
    return "\n".join(lines) + "\n"


def scenario(source, base_dir=None):
    """A Scenario from a YAML file path or a dict of the file's keys (every key optional:
    ``scenario({})`` is the defaults, as a file holding only ``format_version: 1``).

    Relative paths in a dict (``policy.file``, ``garment.file``) resolve against ``base_dir``,
    by default the shipped ``assets/scenarios`` folder, so ``../policies/...`` works as in the
    shipped files. Bad keys or values raise :class:`InputError` (a ``ValueError``) naming them.
    """
    if isinstance(source, (str, _os.PathLike)):
        return load_scenario(_os.fspath(source))
    if base_dir is None:
        base_dir = _os.path.join(_assets_dir(), "scenarios")
    return parse_scenario(scenario_yaml(source), "<dict>", _os.fspath(base_dir))


def default_scenario_dict():
    """The settings of the shipped default scenario (assets/scenarios/default.yaml) as the dict
    of a scenario file: every key, walked from the one key table the reader uses
    (:func:`scenario_dict` of the loaded file), so ``scenario(default_scenario_dict())`` is the
    shipped default exactly."""
    return scenario_dict(load_scenario(_os.path.join(_assets_dir(), "scenarios", "default.yaml")))


from .env import DressingEnv  # noqa: E402,F401

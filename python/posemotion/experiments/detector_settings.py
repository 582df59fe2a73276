"""Detector settings and inputs shared by the experiments, checked with errors that name them."""

from __future__ import annotations

from typing import Tuple

from ..io.mesh import Mesh
from ..linemod import MODALITIES, Detector

__all__ = ["DEFAULT_MODALITIES", "check_mesh", "check_modalities", "detector_settings"]

DEFAULT_MODALITIES = ("color_gradient", "depth_normal")


def check_modalities(modalities) -> Tuple[str, ...]:
    if isinstance(modalities, str):
        modalities = (modalities,)
    mods = tuple(modalities)
    if not mods:
        raise ValueError("modalities: needs at least one modality")
    for m in mods:
        if m not in MODALITIES:
            raise ValueError(f"modalities: unknown modality {m!r}; expected some of {MODALITIES}")
    if len(set(mods)) != len(mods):
        raise ValueError(f"modalities: repeated modality in {mods}")
    return mods


def detector_settings(det_or_settings, modalities):
    """A function building fresh, empty detectors like ``det_or_settings`` (a Detector: its
    modalities, T, num_features, opencv_parity; a dict: Detector keyword arguments; None:
    defaults), with ``modalities`` overriding when given."""
    if det_or_settings is None:
        kwargs: dict = {}
    elif isinstance(det_or_settings, Detector):
        d = det_or_settings
        kwargs = dict(
            modalities=tuple(d.modalities),
            T=tuple(d.T),
            num_features=d.num_features,
            opencv_parity=d.opencv_parity,
            num_threads=d.num_threads,
        )
    elif isinstance(det_or_settings, dict):
        kwargs = dict(det_or_settings)
    else:
        raise ValueError(
            f"det_or_settings: expected a Detector, a dict of Detector settings or None, "
            f"got {type(det_or_settings).__name__}"
        )
    if modalities is not None:
        kwargs["modalities"] = modalities
    kwargs["modalities"] = check_modalities(kwargs.get("modalities", DEFAULT_MODALITIES))
    try:
        Detector(**kwargs)  # fail early on bad settings
    except TypeError as e:
        raise ValueError(f"det_or_settings: not valid Detector settings ({e})") from None
    return kwargs


def check_mesh(mesh) -> Mesh:
    if not isinstance(mesh, Mesh):
        raise ValueError(f"mesh: expected a posemotion.Mesh, got {type(mesh).__name__}")
    return mesh

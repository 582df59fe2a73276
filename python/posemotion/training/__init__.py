"""Learning LINEMOD template sets of an object (C++: ``cpp/training``).

:func:`train_object` renders a mesh over a set of views and adds one template set, with
the view's ``T_cam_obj``, per view (report section 3.4); :func:`train_objects` trains
several objects into one detector, in-process or one Dask task per object.
"""

from __future__ import annotations

from .objects import train_objects
from .train import PAD_PX, TrainResult, train_object

__all__ = ["PAD_PX", "TrainResult", "train_object", "train_objects"]

"""LINEMOD template matching of texture-less objects in RGB(-D) images (report section 3.3).

Images are numpy arrays: colour ``HxWx3 uint8`` in **RGB** order, depth ``HxW uint16`` in
millimetres (0 = no measurement), masks ``HxW uint8`` or ``bool``. ``K`` is the 3x3 camera
matrix (required with the ``depth_normal`` modality), ``T_cam_obj`` the 4x4 pose of the object
in the camera frame (metres) of the training view.

Modalities: ``"color_gradient"`` (strongest-channel gradient orientation, 8 bins),
``"depth_normal"`` (surface-normal azimuth, 8 bins plus frontal), ``"color_names"`` (the 11
basic colour names of Berlin and Kay, nearest prototype in CIELab).

Scores: ``Match.raw`` is the sum of the per-feature lookup-table scores, ``Match.similarity``
the same in percent of the template set's maximum; a threshold means the same percentage at
every pyramid level. ``Match.x, Match.y`` is the top-left corner of the template box in the
query image (the training view's ``template_info(id)["offset"]`` maps it back to the training
image), ``width, height`` its size.

``Detector(..., opencv_parity=True)`` reproduces OpenCV's ``cv::linemod`` (score table 4..0,
contour-ring features, its threshold remapping) for comparisons. Such a detector (with the
``color_gradient`` modality) exchanges templates with OpenCV: ``det.save_opencv(directory)``
writes ``detector.yml`` and ``templates_<class_id>.yml`` per class in cv::linemod's YAML layout,
which ``cv2.linemod`` loads and matches with the same results::

    fs = cv2.FileStorage(directory + "/detector.yml", cv2.FILE_STORAGE_READ)
    cv_det = cv2.linemod.Detector()
    cv_det.read(fs.root())
    cv_det.readClasses(class_ids, directory + "/templates_%s.yml")

and ``Detector.load_opencv(directory)`` reads such a directory, also one written by OpenCV
(``Detector::write`` into ``detector.yml``, ``writeClasses``), back into a parity-mode detector.
OpenCV numbers templates per class, posemotion over all classes. Poses, ``K``, offsets and the
other data OpenCV's format lacks are kept under ``posemotion`` keys that OpenCV ignores; sets
written by OpenCV load without them (no pose, offset ``(0, 0)``).

Example::

    from posemotion import linemod
    det = linemod.Detector(modalities=("color_gradient", "depth_normal"), T=(5, 8))
    tid = det.add_template("cup", color, mask, depth=depth, K=K, T_cam_obj=T)
    for m in det.match(color2, depth=depth2, K=K, threshold=80.0):
        print(m.class_id, m.template_id, m.x, m.y, m.similarity)
"""

from __future__ import annotations

from .._core import LinemodDetector as Detector
from .._core import LinemodLearnResult as LearnResult
from .._core import LinemodMatch as Match
from .._core import linemod_color_name as color_name

MODALITIES = ("color_gradient", "depth_normal", "color_names")

__all__ = ["Detector", "LearnResult", "MODALITIES", "Match", "color_name"]

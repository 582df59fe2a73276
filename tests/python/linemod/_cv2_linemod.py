"""The cv2.linemod side of test_opencv_yaml.py, run in a subprocess of its own.

The opencv-contrib-python wheel bundles its own OpenCV, and posemotion's extension links the
system's; keeping them in separate processes rules out any clash of their symbols. This script
imports only cv2 and numpy. It reads a JSON request from the file named by its argument and
prints a JSON answer on stdout.

Requests (``mode``):
- ``"probe"``: answers ``{"version": cv2.__version__}`` when cv2.linemod is usable.
- ``"read"``: loads ``dir`` as cv::linemod does (``Detector.read`` on detector.yml's root,
  ``readClasses`` with ``dir/templates_%s.yml``, the class ids from detector.yml's
  ``posemotion.class_ids``) and answers its templates and its matches.
- ``"train"``: trains ``getDefaultLINE()`` on the requested masks (.npy files), writes detector.yml
  (the keys of ``Detector::write``, which cv2 does not wrap) and ``writeClasses(dir +
  "/templates_%s.yml.gz")``, and answers its templates and its matches.

Matches are answered per frame and threshold as ``[class_id, template_id, x, y, similarity]``.
"""

from __future__ import annotations

import json
import sys

import cv2
import numpy as np


def write_detector(det, path):
    # Detector::write's layout; the modality's parameters are getDefaultLINE()'s (cv2 does not
    # expose them).
    fs = cv2.FileStorage(path, cv2.FILE_STORAGE_WRITE)
    fs.write("pyramid_levels", det.pyramidLevels())
    fs.startWriteStruct("T", cv2.FileNode_SEQ | cv2.FileNode_FLOW)
    for level in range(det.pyramidLevels()):
        fs.write("", det.getT(level))
    fs.endWriteStruct()
    fs.startWriteStruct("modalities", cv2.FileNode_SEQ)
    fs.startWriteStruct("", cv2.FileNode_MAP)
    fs.write("type", "ColorGradient")
    fs.write("weak_threshold", 10.0)
    fs.write("num_features", 63)
    fs.write("strong_threshold", 55.0)
    fs.endWriteStruct()
    fs.endWriteStruct()
    fs.release()


def read_detector(directory):
    fs = cv2.FileStorage(directory + "/detector.yml", cv2.FILE_STORAGE_READ)
    det = cv2.linemod.Detector()
    det.read(fs.root())
    ids = fs.getNode("posemotion").getNode("class_ids")
    class_ids = [ids.at(i).string() for i in range(ids.size())]
    fs.release()
    det.readClasses(class_ids, directory + "/templates_%s.yml")
    return det


def answer(det, request):
    templates = {}
    for class_id in det.classIds():
        templates[class_id] = [
            [
                {
                    "width": t.width,
                    "height": t.height,
                    "pyramid_level": t.pyramid_level,
                    "features": [[f.x, f.y, f.label] for f in t.features],
                }
                for t in det.getTemplates(class_id, tid)
            ]
            for tid in range(det.numTemplates(class_id))
        ]
    matches = []
    for frame in request["frames"]:
        bgr = cv2.imread(frame, cv2.IMREAD_COLOR)
        for threshold in request["thresholds"]:
            found, _ = det.match([bgr], threshold)
            matches.append([[m.class_id, m.template_id, m.x, m.y, float(m.similarity)] for m in found])
    return {"version": cv2.__version__, "class_ids": list(det.classIds()), "templates": templates, "matches": matches}


def main():
    with open(sys.argv[1]) as f:
        request = json.load(f)
    if request["mode"] == "probe":
        cv2.linemod.getDefaultLINE()
        out = {"version": cv2.__version__}
    elif request["mode"] == "read":
        out = answer(read_detector(request["dir"]), request)
    else:
        det = cv2.linemod.getDefaultLINE()
        for t in request["templates"]:
            bgr = cv2.imread(t["frame"], cv2.IMREAD_COLOR)
            mask = np.load(t["mask"]).astype(np.uint8) * 255
            if det.addTemplate([bgr], t["class_id"], mask)[0] < 0:
                raise SystemExit(f"cv2.linemod refused the template {t}")
        write_detector(det, request["dir"] + "/detector.yml")
        det.writeClasses(request["dir"] + "/templates_%s.yml.gz")
        out = answer(det, request)
    json.dump(out, sys.stdout)


if __name__ == "__main__":
    main()

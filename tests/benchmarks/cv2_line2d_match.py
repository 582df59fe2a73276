"""OpenCV's LINE-2D (cv2.linemod) on a detector saved by ``Detector.save_opencv``: the cv2 side
of bench_lmo_known.py, in a process of its own (the opencv-contrib wheel bundles its own
OpenCV; posemotion's extension links the system's).

Reads a JSON request ``{"dir", "threshold", "frames": [{"path", "class_ids"}]}`` from the file
named by its argument; prints ``{"version", "frames": [{"matches": [[class_id, template_id, x, y,
similarity], ...], "seconds"}]}``.
"""

import json
import sys
import time

import cv2


def main(request_path: str) -> None:
    request = json.loads(open(request_path).read())
    directory = request["dir"]
    fs = cv2.FileStorage(directory + "/detector.yml", cv2.FILE_STORAGE_READ)
    det = cv2.linemod.Detector()
    det.read(fs.root())
    ids = fs.getNode("posemotion").getNode("class_ids")
    class_ids = [ids.at(i).string() for i in range(ids.size())]
    fs.release()
    det.readClasses(class_ids, directory + "/templates_%s.yml")
    out = []
    for frame in request["frames"]:
        bgr = cv2.imread(frame["path"], cv2.IMREAD_COLOR)
        t0 = time.perf_counter()
        found, _ = det.match([bgr], float(request["threshold"]), frame["class_ids"])
        seconds = time.perf_counter() - t0
        out.append(
            {"matches": [[m.class_id, m.template_id, m.x, m.y, float(m.similarity)] for m in found], "seconds": seconds}
        )
    print(json.dumps({"version": cv2.__version__, "frames": out}))


if __name__ == "__main__":
    main(sys.argv[1])

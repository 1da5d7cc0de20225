#!/usr/bin/env python3
"""The quadrilaterals OpenCV's ArUco detector (default parameters) rejects in images: one line
per image, `FILE FOUND REJECTED`, and with `--draw DIR` each image with the markers found
(green) and the rejected quadrilaterals (red) as DIR/NAME.png, to look at what they are. With
OpenCV 5.1 from pip (opencv-contrib-python-headless), on the ChArUco photographs they are the
board's black squares and slivers of the paper's edge
(`vision/tests/vision/markers_undecoded.rs`):

    python3 scripts/vision_opencv_rejected.py DICT_6X6_250 data/real/img_0*.jpg --draw out

DICTIONARY: an OpenCV predefined name or a dictionary file (readDictionary format)."""
import os
import sys

import cv2
import numpy as np

from vision_opencv_ids import dictionary


def main():
    args = sys.argv[1:]
    draw = None
    if "--draw" in args:
        k = args.index("--draw")
        if k + 1 >= len(args):
            sys.exit(__doc__)
        draw = args[k + 1]
        del args[k : k + 2]
        os.makedirs(draw, exist_ok=True)
    if len(args) < 2:
        sys.exit(__doc__)
    detector = cv2.aruco.ArucoDetector(dictionary(args[0]), cv2.aruco.DetectorParameters())
    for path in args[1:]:
        grey = cv2.imread(path, cv2.IMREAD_GRAYSCALE)
        if grey is None:
            sys.exit(f"{path}: cannot read the image")
        corners, ids, rejected = detector.detectMarkers(grey)
        print(path, 0 if ids is None else len(ids), len(rejected))
        if draw:
            colour = cv2.cvtColor(grey, cv2.COLOR_GRAY2BGR)
            for quads, bgr in [(rejected, (0, 0, 255)), (corners, (0, 255, 0))]:
                for q in quads:
                    cv2.polylines(colour, [q.reshape(4, 2).astype(np.int32)], True, bgr, 1)
            name = os.path.splitext(os.path.basename(path))[0] + ".png"
            cv2.imwrite(os.path.join(draw, name), colour)


if __name__ == "__main__":
    main()

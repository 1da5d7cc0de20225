#!/usr/bin/env python3
"""The marker ids OpenCV's ArUco detector (default parameters) finds in images, one line per
image: `FILE COUNT [IDS]`. With OpenCV 5.1 from pip (opencv-contrib-python-headless), this
gives the ids `vision/tests/vision/markers_corners.rs` expects on the real photographs:

    python3 scripts/vision_opencv_ids.py DICT_6X6_250 data/real/img_0*.jpg
    python3 scripts/vision_opencv_ids.py data/real/tutorial_dict.yml data/real/gboriginal.png

DICTIONARY: an OpenCV predefined name or a dictionary file (readDictionary format)."""
import sys

import cv2


def dictionary(name):
    if hasattr(cv2.aruco, name):
        return cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, name))
    fs = cv2.FileStorage(name, cv2.FILE_STORAGE_READ)
    d = cv2.aruco.Dictionary()
    d.readDictionary(fs.root())
    return d


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    detector = cv2.aruco.ArucoDetector(dictionary(sys.argv[1]), cv2.aruco.DetectorParameters())
    for path in sys.argv[2:]:
        grey = cv2.imread(path, cv2.IMREAD_GRAYSCALE)
        if grey is None:
            sys.exit(f"{path}: cannot read the image")
        _, ids, _ = detector.detectMarkers(grey)
        found = [] if ids is None else sorted(ids.flatten().tolist())
        print(path, len(found), found)


if __name__ == "__main__":
    main()

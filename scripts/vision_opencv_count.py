#!/usr/bin/python3
"""Markers OpenCV's own ArUco detector (OpenCV 4.7+ / 5 API, default parameters) finds per
image, for recall comparisons with `tarantula track detect` and `track poses`.
Usage: vision_opencv_count.py DICTIONARY IMAGE|FOLDER...  (DICTIONARY: ARUCO_MIP_36h12,
6X6_250, ...). Prints one line per image (file, count, ids) and the mean per image."""
import glob, os, sys
import cv2


def main(name, inputs):
    key = "DICT_" + name.upper().removeprefix("DICT_").replace("36H12", "36h12")
    det = cv2.aruco.ArucoDetector(cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, key)),
                                  cv2.aruco.DetectorParameters())
    files = []
    for i in inputs:
        files += sorted(glob.glob(os.path.join(i, "*.png"))) if os.path.isdir(i) else [i]
    total = 0
    for f in files:
        _, ids, _ = det.detectMarkers(cv2.imread(f, cv2.IMREAD_GRAYSCALE))
        ids = [] if ids is None else sorted(int(i) for i in ids.ravel())
        total += len(ids)
        print(f"{f},{len(ids)},{' '.join(map(str, ids))}")
    print(f"opencv {cv2.__version__}: {len(files)} images, {total / max(len(files), 1):.2f} markers per image")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2:])

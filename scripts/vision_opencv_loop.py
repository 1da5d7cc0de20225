#!/usr/bin/python3
"""The plain OpenCV-Python tracking loop, for speed comparison with `tarantula track poses`:
decode every frame, detect ARUCO_MIP_36H12 markers (cornerSubPix), one SQPnP + LM over all
mapped corners. Works with OpenCV 4.6 (aruco contrib API) and 4.7+ / 5 (ArucoDetector, the
dictionary predefined) and says which it used. Usage: vision_opencv_loop.py VIDEO MAP.json CAMERA.yml"""
import json, re, sys, time
import cv2
import numpy as np


def dictionary(path):
    bits, n = {}, 0
    for line in open(path):
        m = re.match(r'\s*marker_(\d+):\s*"([01]+)"', line)
        if m:
            bits[int(m.group(1))] = m.group(2)
        m = re.match(r"\s*nmarkers:\s*(\d+)", line)
        if m:
            n = int(m.group(1))
    d = cv2.aruco.custom_dictionary(n, 6)
    rows = [cv2.aruco.Dictionary_getByteListFromBits(
        np.array([int(c) for c in bits[i]], np.uint8).reshape(6, 6)) for i in range(n)]
    d.bytesList = np.vstack(rows)
    d.maxCorrectionBits = 5
    return d


def main(video, map_path, camera_path):
    corners = {m["id"]: np.array(m["corners_m"], np.float64) for m in json.load(open(map_path))["markers"]}
    fs = cv2.FileStorage(camera_path, cv2.FILE_STORAGE_READ)
    K, dist = fs.getNode("camera_matrix").mat(), fs.getNode("distortion_coefficients").mat()
    if hasattr(cv2.aruco, "ArucoDetector"):  # OpenCV 4.7+
        p = cv2.aruco.DetectorParameters()
        p.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX
        det = cv2.aruco.ArucoDetector(cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_ARUCO_MIP_36h12), p)
        detect = det.detectMarkers
    else:
        d = dictionary("data/aruco_mip_36h12.yml")
        p = cv2.aruco.DetectorParameters_create()
        p.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX
        detect = lambda g: cv2.aruco.detectMarkers(g, d, parameters=p)
    cap = cv2.VideoCapture(video)
    start, n, located = time.time(), 0, 0
    while True:
        ok, frame = cap.read()
        if not ok:
            break
        n += 1
        grey = cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY)
        found, ids, _ = detect(grey)
        if ids is None:
            continue
        obj = [corners[i] for i in ids.ravel() if i in corners]
        img = [c.reshape(4, 2) for c, i in zip(found, ids.ravel()) if i in corners]
        if not obj:
            continue
        obj, img = np.vstack(obj), np.vstack(img).astype(np.float64)
        ok, r, t = cv2.solvePnP(obj, img, K, dist, flags=cv2.SOLVEPNP_SQPNP)
        r, t = cv2.solvePnPRefineLM(obj, img, K, dist, r, t)
        located += 1
    dt = time.time() - start
    print(f"opencv-python {cv2.__version__} loop: {n} frames, {located} located, {dt:.2f} s, {n / dt:.1f} frames/s")


if __name__ == "__main__":
    main(*sys.argv[1:4])

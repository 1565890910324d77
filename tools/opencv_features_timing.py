#!/usr/bin/env python3
"""OpenCV's SIFT and ORB on the same frames as the `surf_208x160` benchmark, one thread.

pip's and Debian's OpenCV leave SURF out (it is in the non-free contrib module), so the
comparison is with the two detectors they have: SIFT (detect + compute, 128 floats) and ORB
(500 features, 32-byte binary descriptors). Prints one line per detector: the median and the
minimum of the per-frame time over repeated runs, and the keypoint counts.

    pip install opencv-python-headless
    python3 tools/opencv_features_timing.py snapshots/vision/frames/*.png
"""

import statistics
import sys
import time

import cv2


def main(paths):
    if not paths:
        sys.exit("usage: opencv_features_timing.py FRAME.png ...")
    cv2.setNumThreads(1)
    frames = []
    for p in paths:
        img = cv2.imread(p, cv2.IMREAD_GRAYSCALE)
        if img is None:
            sys.exit(f"{p}: cannot read the image")
        frames.append(img)
    detectors = {
        "SIFT": cv2.SIFT_create(),
        "ORB": cv2.ORB_create(nfeatures=500),
    }
    print(f"OpenCV {cv2.__version__}, {len(frames)} frames of "
          f"{frames[0].shape[1]}x{frames[0].shape[0]}, 1 thread")
    for name, det in detectors.items():
        times, counts = [], []
        for _ in range(20):
            for img in frames:
                t0 = time.perf_counter()
                kps, _desc = det.detectAndCompute(img, None)
                times.append((time.perf_counter() - t0) * 1e3)
                counts.append(len(kps))
        print(f"{name}: median {statistics.median(times):.2f} ms, min {min(times):.2f} ms, "
              f"{min(counts)}-{max(counts)} keypoints")


if __name__ == "__main__":
    main(sys.argv[1:])
